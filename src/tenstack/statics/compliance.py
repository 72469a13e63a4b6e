"""A compliant cable (axial stiffness EA): its holding eyelets are springs.

With ``Cables(stiffness=EA)`` a piece of unstretched length m carrying T is
rho = m (1 + T/EA) long (:func:`tenstack.statics.capstan.material`). A
sticking eyelet (or a winch) keeps the unstretched length beyond it,
M_e = sum_{k >= e} rho_k / (1 + T_k/EA), so the condition M_e = M_ref
depends on alpha and on the multipliers B (the governors' tensions): the
Newton matrix gains the block D = dM/dB (:func:`stretch_rows`), which makes
the tensions of any set of sticking eyelets determinate -- the statically
indeterminate states of an inextensible cable (every eyelet of a cable
sticking while a second cable goes taut; :mod:`tenstack.statics.return_mapping`)
have one solution. The multipliers then follow alpha, dB = -D^-1 G dalpha,
and the stability test takes the Schur complement J - C D^-1 G with no
holding constraint (:func:`stretched`): each held piece adds the stiffness
EA/rho of a spring. As EA -> infinity (D -> 0) both become the inextensible
cable's.
"""

from __future__ import annotations

import numpy as np

from tenstack.statics.capstan import Chain, Eyelets, stretch_rates
from tenstack.statics.model import Eval, FloatArray


def stretch_rows(ey: Eyelets, ev: Eval, ch: Chain, hj: np.ndarray, he: np.ndarray
                  ) -> tuple[FloatArray, FloatArray]:
    """A compliant cable's holding rows: d/dalpha and d/dB (the holding eyelets'
    multipliers) of the unstretched lengths beyond them
    (:func:`~tenstack.statics.capstan.material`).

    Piece k's unstretched length m_k = rho_k / (1 + c T_k) moves with alpha_k
    through rho_k and with every alpha and its governor B through T_k = B c_k.
    """
    w, dm = stretch_rates(ey, ev.rho, ch.tensions)
    n = ev.rho.shape[1]
    idx = np.arange(n)
    G = np.array([ev.drho[j] * w[j] * (idx >= e) + np.einsum(
        "k,km->m", dm[j] * (idx >= e), ch.dtension[j]) for j, e in zip(hj, he, strict=True)])
    D = np.array([[float(np.sum(dm[j] * ch.factor[j] * (idx >= e) * (ch.governor[j] == g)))
                   if i == j else 0.0 for i, g in zip(hj, he, strict=True)]
                  for j, e in zip(hj, he, strict=True)])
    return G.reshape(-1, n), D


def stretched(ey: Eyelets, K: FloatArray, jac: FloatArray, G: FloatArray
               ) -> tuple[FloatArray, FloatArray]:
    """(J, holding rows) for the stability test. A compliant cable's holding eyelets
    are springs, no constraints: their multipliers follow alpha
    (dB = -D^-1 G dalpha), so J becomes the Schur complement J - C D^-1 G and
    no holding row restricts the motions; an inextensible cable's are unchanged."""
    k, n = G.shape
    if not ey.compliance or not k:
        return jac, G
    try:
        return jac - K[:n, n:n + k] @ np.linalg.solve(K[n:n + k, n:n + k], G), G[:0]
    except np.linalg.LinAlgError:
        return jac, G
