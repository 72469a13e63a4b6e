"""Fitting the eyelet friction coefficient (and the spring stiffness) to measurements.

Data: pairs of actuator tensions and bend, measured loading from rest (the
tension raised monotonically). CSV, one header line, columns by name:

* ``tension_left``, ``tension_right``: the actuators' tensions (>= 0);
* ``tip_angle`` (theta = 2 sum alpha, radians), and/or ``alpha_A``,
  ``alpha_B``, ... (segment angles, radians): every bend column given is fitted.

Model: the equilibrium on the loading path with friction mu at every eyelet
(:func:`tenstack.statics.equilibrium`), optionally with both spring
stiffnesses scaled by a factor s (``stiffness=True``). Least squares on the
residuals (scipy's trust-region reflective, mu >= 0, s > 0); the confidence
interval is the linearised one, estimate +- t_{0.975, N-p} sqrt(diag(sigma^2
(J^T J)^-1)) with sigma^2 the residual variance and J the Jacobian at the
optimum. Rows that drive one cable only are solved as one loading trajectory
through the sorted tensions (the same equilibria: the path is monotone).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from scipy import stats
from scipy.optimize import least_squares

from tenstack.model.cables import Cables
from tenstack.model.stack import Stack, segment_names
from tenstack.statics.equilibria import equilibrium
from tenstack.statics.model import FloatArray
from tenstack.statics.trajectory import trajectory

#: The level of the confidence interval.
CONFIDENCE = 0.95


@dataclass(frozen=True)
class FrictionData:
    """Measured tensions (N, 2), the bend columns' names and values (N, c)."""

    tensions: FloatArray
    columns: tuple[str, ...]
    bend: FloatArray


@dataclass(frozen=True)
class FrictionFit:
    """The fitted mu (and stiffness factor), their confidence intervals, the residuals."""

    mu: float
    mu_interval: tuple[float, float]
    stiffness: float | None
    stiffness_interval: tuple[float, float] | None
    rms: float
    residuals: FloatArray
    predicted: FloatArray
    points: int
    success: bool
    reason: str

    def to_dict(self) -> dict[str, object]:
        return {"mu": self.mu, "mu_interval": list(self.mu_interval),
                "stiffness_factor": self.stiffness,
                "stiffness_interval": None if self.stiffness_interval is None
                else list(self.stiffness_interval), "rms": self.rms, "points": self.points,
                "confidence": CONFIDENCE, "success": self.success, "reason": self.reason}


def parse_data(text: str, stack: Stack) -> FrictionData:
    """The measurements of a CSV text (module docstring); ValueError names a bad line."""
    lines = [ln for ln in text.splitlines() if ln.strip() and not ln.lstrip().startswith("#")]
    if len(lines) < 2:
        raise ValueError("friction data needs a header line and at least one row")
    header = [h.strip() for h in lines[0].split(",")]
    bends = ("tip_angle", *(f"alpha_{n}" for n in segment_names(stack.n)))
    for need in ("tension_left", "tension_right"):
        if need not in header:
            raise ValueError(f"friction data: missing column {need!r}")
    unknown = [h for h in header if h not in (*bends, "tension_left", "tension_right")]
    if unknown:
        raise ValueError(f"friction data: unknown column {unknown[0]!r}")
    cols = tuple(h for h in header if h in bends)
    if not cols:
        raise ValueError("friction data: give a tip_angle or alpha_* column")
    rows = []
    for k, ln in enumerate(lines[1:], start=2):
        cells = [c.strip() for c in ln.split(",")]
        if len(cells) != len(header):
            raise ValueError(f"friction data line {k}: {len(cells)} values, {len(header)} "
                             "columns")
        try:
            vals = [float(c) for c in cells]
        except ValueError:
            raise ValueError(f"friction data line {k}: not a number") from None
        if not all(math.isfinite(v) for v in vals):
            raise ValueError(f"friction data line {k}: not finite")
        rows.append(dict(zip(header, vals, strict=True)))
    t = np.array([[r["tension_left"], r["tension_right"]] for r in rows])
    if (t < 0).any():
        raise ValueError("friction data: tensions must be >= 0")
    return FrictionData(t, cols, np.array([[r[c] for c in cols] for r in rows]))


def _bend(stack: Stack, alphas: FloatArray, cols: tuple[str, ...]) -> FloatArray:
    names = segment_names(stack.n)
    return np.array([2.0 * float(np.sum(alphas)) if c == "tip_angle"
                     else float(alphas[names.index(c[6:])]) for c in cols])


def predict(stack: Stack, data: FrictionData, mu: float) -> FloatArray:
    """The model's bend (N, c) for every measured row at friction ``mu``."""
    cables = Cables(max(mu, 0.0))
    out = np.full(data.bend.shape, np.nan)
    one = [j for j in (0, 1) if not np.any(data.tensions[:, 1 - j] > 0)]
    if one:
        order = np.argsort(data.tensions[:, one[0]], kind="stable")
        cmds = np.vstack([np.zeros((1, 2)), data.tensions[order]])
        tr = trajectory(stack, cmds, cables=cables)
        for r, i in enumerate(order):
            if tr.ok[r + 1]:
                out[i] = _bend(stack, tr.alphas[r + 1], data.columns)
        return out
    for i, t in enumerate(data.tensions):
        eq = equilibrium(stack, tensions=t, cables=cables)
        if eq.success:
            out[i] = _bend(stack, eq.alphas, data.columns)
    return out


def fit_friction(stack: Stack, data: FrictionData, stiffness: bool = False,
                 mu0: float = 0.1) -> FrictionFit:
    """Least squares for mu (and a stiffness factor) with a confidence interval."""
    def scaled(s: float) -> Stack:
        return Stack(stack.segments, tuple(sp.replaced(sp.k1 * s, sp.k2 * s, None, None, None)
                                           for sp in stack.springs), stack.clearance)

    def resid(p: FloatArray) -> FloatArray:
        st = scaled(float(p[1])) if stiffness else stack
        r = (predict(st, data, float(p[0])) - data.bend).reshape(-1)
        return np.where(np.isfinite(r), r, 10.0)  # no equilibrium: a large residual

    p0 = np.array([mu0, 1.0]) if stiffness else np.array([mu0])
    lo = np.array([0.0, 1e-3]) if stiffness else np.array([0.0])
    res = least_squares(resid, p0, bounds=(lo, np.inf), x_scale=np.ones_like(p0),
                        diff_step=1e-6, xtol=1e-12, ftol=1e-12)
    N, p = res.fun.size, len(p0)
    dof = max(N - p, 1)
    s2 = float(res.fun @ res.fun) / dof
    try:
        cov = s2 * np.linalg.inv(res.jac.T @ res.jac)
    except np.linalg.LinAlgError:
        cov = np.full((p, p), np.inf)
    half = float(stats.t.ppf(0.5 + CONFIDENCE / 2, dof)) * np.sqrt(np.abs(np.diag(cov)))
    mu = float(res.x[0])
    st = scaled(float(res.x[1])) if stiffness else stack
    predicted = predict(st, data, mu)
    ok = bool(res.success) and bool(np.all(np.isfinite(predicted)))
    return FrictionFit(mu, (mu - float(half[0]), mu + float(half[0])),
                       float(res.x[1]) if stiffness else None,
                       (float(res.x[1] - half[1]), float(res.x[1] + half[1])) if stiffness
                       else None, math.sqrt(float(res.fun @ res.fun) / N), res.fun.copy(),
                       predicted, len(data.tensions), ok,
                       "ok" if ok else f"least squares: {res.message}")
