"""Design search over a :class:`~tenstack.design.space.DesignSpace` (paper, section 5).

Objectives (eq. 12 and the abstract's "same workspace, different stability"):

* ``"alpha_sing"`` -- maximise alpha_sing (eq. 12), the travel of a segment;
* ``"energy"`` -- minimise the total energy E_t (section 4) among the designs
  whose alpha_sing lies within ``workspace_tol`` of a given ``target``;
* ``"pareto"`` -- the designs not dominated in (alpha_sing up, E_t down),
  among those with alpha_sing > 0 (a design singular at home, alpha_sing = 0,
  has E_t = 0 over an empty range: it would sit on every front while no
  mechanism can use it);
* ``"usable_range"`` -- maximise min(alpha_sing, alpha_contact) at a given
  clearance: eq. (12) on the poses a real segment can take (its bodies do not
  pass through each other, :mod:`tenstack.analysis.contact`).

Two independent methods: :func:`grid_search` (the paper's discretisation;
chunked, memory bounded, reports progress through a callback -- the library
never prints) and :func:`global_search` (scipy's differential evolution,
seeded), used as a cross-check of the grid.

The optimum of eq. (12) is not unique (alpha_sing = pi/2 on a whole region),
so the grid search returns the *optimal set* -- every grid design whose score
is within ``tol`` of the best -- summarised by parameter ranges, and one
representative chosen by an explicit, stable tie-breaking rule.

E_t scales with the square of the design's size at fixed stiffness while
alpha_sing does not depend on size, so the minimum of E_t in a box sits at its
smallest designs; fix ``l1`` (an :class:`~tenstack.design.space.Axis` of one value) to
compare shapes.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Iterator, Sequence
from typing import Any, Literal

import numpy as np
from numpy.typing import NDArray
from scipy import optimize as sopt

from tenstack.analysis.singularity import alpha_sing_certified
from tenstack.batch.alpha_contact import usable_range, usable_range_certified
from tenstack.batch.alpha_sing import alpha_sing
from tenstack.batch.parallel import kernel_threads
from tenstack.batch.total_energy import check_linear_law, total_energy_for
from tenstack.design.backends import Backend, map_ordered
from tenstack.design.chunks import chunk, chunk_count, designs_at
from tenstack.design.search_results import DEFAULT_TIE_BREAK, DEFAULT_TOL, GlobalResult, GridResult
from tenstack.design.space import DesignSpace
from tenstack.model.segment import PARAMETERS, Segment
from tenstack.model.springs import Springs

FloatArray = NDArray[np.float64]
Objective = Literal["alpha_sing", "energy", "pareto", "usable_range"]
OBJECTIVES: tuple[str, ...] = ("alpha_sing", "energy", "pareto", "usable_range")
#: The objectives whose score is an angle (radians) to maximise.
ANGLE_OBJECTIVES = ("alpha_sing", "usable_range")
#: The batch kernels' stated error on alpha_sing (rad): a Pareto front compares angles
#: at this resolution, so a rounding-level excess (pi/2 + 6e-15 beside pi/2) is a tie
#: decided by E_t, not a point of its own with a jump in E_t.
ALPHA_RESOLUTION = 1e-9

#: progress(done, total): designs evaluated so far and in all.
ProgressCallback = Callable[[int, int], None]

# ----------------------------------------------------------------- scoring


#: Designs whose usable range is computed first in a chunk (largest alpha_sing first).
_USABLE_FIRST = 4096


def _usable_scores(arrays: tuple[FloatArray, ...], a: FloatArray, clearance: float,
                   tol: float) -> FloatArray:
    """The usable range of the designs that can be optimal, -inf for the others.

    The usable range never exceeds alpha_sing (the kernel takes alpha_sing as
    its cap), so once the designs of largest alpha_sing have given a best
    usable range u, a design with alpha_sing < u - tol cannot come within tol
    of the optimum and is not evaluated.
    """
    u = np.full(a.shape, -np.inf)
    order = np.argsort(-a, kind="stable")
    for take in (order[:_USABLE_FIRST], order[_USABLE_FIRST:]):
        if take.size and u.max() > -np.inf:
            take = take[a[take] >= u.max() - tol]
        if take.size:
            h1, h2, h3, l1, l2 = (x[take] for x in arrays)
            u[take] = usable_range(h1, h2, h3, l1, l2, clearance, alpha_sing=a[take])
    return u


def _scores(objective: str, params: dict[str, FloatArray], springs: Springs,
            target: float | None, workspace_tol: float, clearance: float = 0.0,
            tol: float = DEFAULT_TOL) -> tuple[FloatArray, FloatArray, FloatArray]:
    """(score to maximise, alpha_sing, E_t or nan) for one chunk."""
    arrays = tuple(params[p] for p in PARAMETERS)
    a = alpha_sing(*arrays)
    et = np.full(a.shape, np.nan)
    if objective == "alpha_sing":
        return a, a, et
    if objective == "usable_range":
        return _usable_scores(arrays, a, clearance, tol), a, et
    if objective == "energy":
        assert target is not None
        feasible = np.abs(a - target) <= workspace_tol
        if feasible.any():
            et[feasible] = total_energy_for(tuple(x[feasible] for x in arrays),
                                              a[feasible], springs)
        score = np.where(feasible, -et, -np.inf)
        return score, a, et
    et = total_energy_for(arrays, a, springs)
    return a, a, et


def _chunk_scores(space: DesignSpace, chunk_size: int, index: int, objective: str,
                  springs: Springs, target: float | None, workspace_tol: float,
                  threads: int | None = None, clearance: float = 0.0,
                  tol: float = DEFAULT_TOL
                  ) -> tuple[int, int, FloatArray, FloatArray, FloatArray]:
    """(start, stop, score, alpha_sing, E_t) of chunk ``index``: a pure function of
    its arguments, the unit of work a backend runs (``threads``: numba's, in it)."""
    ch = chunk(space, chunk_size, index)
    with kernel_threads(threads):
        scores = _scores(objective, ch.params, springs, target, workspace_tol, clearance, tol)
    return (ch.start, ch.stop, *scores)


def _scored_chunks(space: DesignSpace, chunk_size: int, objective: str,
                   springs: Springs, target: float | None, workspace_tol: float,
                   backend: Backend | None, clearance: float = 0.0,
                   tol: float = DEFAULT_TOL
                   ) -> Iterator[tuple[int, int, FloatArray, FloatArray, FloatArray]]:
    """:func:`_chunk_scores` of every chunk in order, on ``backend`` (None: here)."""
    threads = None if backend is None else backend.threads_per_task
    args = [(space, chunk_size, i, objective, springs, target, workspace_tol, threads,
             clearance, tol) for i in range(chunk_count(space, chunk_size))]
    yield from map_ordered(backend, _chunk_scores, args)


def _check(objective: str, target: float | None, tol: float, chunk_size: int,
           springs: Springs | None, clearance: float) -> None:
    if objective not in OBJECTIVES:
        raise ValueError(f"objective must be one of {', '.join(OBJECTIVES)}, got {objective!r}")
    if not (math.isfinite(clearance) and clearance >= 0):
        raise ValueError(f"clearance must be finite and >= 0, got {clearance!r}")
    if objective in ("energy", "pareto") and springs is not None:
        check_linear_law(springs)
    if objective == "energy":
        if target is None or not (math.isfinite(target) and 0 <= target <= math.pi / 2):
            raise ValueError("objective 'energy' needs a target alpha_sing in [0, pi/2] rad, "
                             f"got {target!r}")
    if not (math.isfinite(tol) and tol >= 0):
        raise ValueError(f"tolerance must be finite and >= 0, got {tol!r}")
    if chunk_size < 1:
        raise ValueError(f"chunk size must be >= 1, got {chunk_size!r}")


def _tie_break_order(rows: dict[str, FloatArray], flat: NDArray[np.int64],
                     rule: Sequence[tuple[str, str]]) -> NDArray[np.int64]:
    """Indices of ``rows`` sorted by the rule (first = the representative)."""
    keys: list[Any] = [flat]  # last resort: grid order (np.lexsort: last key is primary)
    for name, direction in reversed(rule):
        if direction not in ("min", "max"):
            raise ValueError(f"tie-break direction must be min or max, got {direction!r}")
        v = rows[name]
        keys.append(-v if direction == "max" else v)
    return np.lexsort(keys)


def tie_break(rows: dict[str, FloatArray],
              rule: Sequence[tuple[str, str]] = DEFAULT_TIE_BREAK) -> int:
    """Index of the representative of ``rows`` under ``rule``, as :func:`grid_search`
    chooses it: ``rows`` are equal-length columns in grid order (e.g.
    :attr:`GridResult.optimal`), the last resort is the first row."""
    n = len(next(iter(rows.values())))
    return int(_tie_break_order(rows, np.arange(n, dtype=np.int64), rule)[0])


def _rows(space: DesignSpace, flat: NDArray[np.int64]) -> dict[str, FloatArray]:
    params, axes = designs_at(space, flat)
    rows = {**axes, **params}
    return {k: np.asarray(v, dtype=np.float64) for k, v in rows.items()}


def grid_search(space: DesignSpace, objective: str = "alpha_sing", *,
                springs: Springs | None = None, target: float | None = None,
                workspace_tol: float = 1e-3, tol: float | None = None,
                chunk_size: int = 1 << 20, keep: int = 100_000,
                max_candidates: int = 10_000_000,
                tie_break: Sequence[tuple[str, str]] = DEFAULT_TIE_BREAK,
                progress: ProgressCallback | None = None,
                backend: Backend | None = None, clearance: float = 0.0) -> GridResult:
    """Evaluate every design of ``space`` and return the optimum and optimal set.

    Streams the grid in chunks (memory O(chunk_size + candidates)); keeps the
    flat index and score of every design within ``tol`` of the running best
    and prunes when the best improves. ``tol`` defaults to :data:`DEFAULT_TOL`
    rad for ``alpha_sing`` and 1e-9 relative for ``energy``. Fails (``success``
    False) if no design is feasible or the candidate set outgrows
    ``max_candidates``. With a ``backend`` (such as the Dask one of
    :mod:`tenstack.design.distributed`) the chunks are scored there and folded
    here in the same order: the same result. ``clearance`` is the bodies'
    (``usable_range`` only).
    """
    springs = Springs() if springs is None else springs
    rule = tuple(tie_break)
    tol_ = (DEFAULT_TOL if objective != "energy" else 1e-9) if tol is None else float(tol)
    clearance = float(clearance)
    _check(objective, target, tol_, chunk_size, springs, clearance)
    total = space.size
    done = 0
    if progress is not None:
        progress(0, total)
    if objective == "pareto":
        return _pareto(space, springs, chunk_size, keep, progress, backend)
    best = -np.inf
    cand_idx: list[NDArray[np.int64]] = []
    cand_score: list[FloatArray] = []
    stored = 0
    for start, stop, score, _a, _et in _scored_chunks(space, chunk_size, objective, springs,
                                                      target, workspace_tol, backend,
                                                      clearance, tol_):
        done += stop - start
        m = float(score.max()) if score.size else -np.inf
        if m > best:
            best = m
            thr = _threshold(objective, best, tol_)
            cand_idx = [i[s >= thr] for i, s in zip(cand_idx, cand_score, strict=True)]
            cand_score = [s[s >= thr] for s in cand_score]
            stored = sum(x.size for x in cand_idx)
        if math.isfinite(best):
            sel = score >= _threshold(objective, best, tol_)
            if sel.any():
                cand_idx.append(np.flatnonzero(sel) + start)
                cand_score.append(score[sel])
                stored += int(sel.sum())
        if stored > max_candidates:
            return GridResult(False, f"optimal set exceeds {max_candidates} designs; lower "
                              "the resolution or the tolerance", objective, space, done,
                              tolerance=tol_, tie_break=rule, target=target,
                              clearance=clearance)
        if progress is not None:
            progress(done, total)
    if not math.isfinite(best):
        # only the energy objective leaves designs out (a space is never empty, every
        # design's alpha_sing and usable range are finite)
        return GridResult(False, "no design has alpha_sing within the workspace tolerance "
                          "of the target", objective, space, done, tolerance=tol_,
                          tie_break=rule, target=target, clearance=clearance)
    flat = np.concatenate(cand_idx)
    scores = np.concatenate(cand_score)
    sel = scores >= _threshold(objective, best, tol_)
    flat, scores = flat[sel], scores[sel]
    rows = _rows(space, flat)
    order = _tie_break_order(rows, flat, rule)
    first = int(order[0])
    best_row = {k: float(v[first]) for k, v in rows.items()}
    value = best if objective in ANGLE_OBJECTIVES else -best
    if objective in ANGLE_OBJECTIVES:
        # the kernels are right to 1e-9; the optimum itself is reported to the last digit
        top = Segment(*(float(rows[p][int(np.argmax(scores))]) for p in PARAMETERS))
        value = (alpha_sing_certified(top) if objective == "alpha_sing"
                 else usable_range_certified(top, clearance))
    if objective == "energy":
        best_row["alpha_sing"] = float(alpha_sing(*(best_row[p] for p in PARAMETERS)))
        best_row["total_energy"] = value
    ranges = {k: (float(v.min()), float(v.max())) for k, v in rows.items()}
    o = np.argsort(flat, kind="stable")
    shown = flat[o][:keep]
    optimal = _rows(space, shown)
    optimal["score"] = scores[o][:keep] if objective in ANGLE_OBJECTIVES else -scores[o][:keep]
    return GridResult(True, "", objective, space, done, value, best_row, tol_, int(flat.size),
                      ranges, optimal, bool(flat.size > keep), rule, target, clearance)


def _threshold(objective: str, best: float, tol: float) -> float:
    # energy scores are -E_t: a relative tolerance keeps the meaning unit-free
    if objective == "energy":
        return best - tol * abs(best)
    return best - tol


def _pareto(space: DesignSpace, springs: Springs, chunk_size: int, keep: int,
            progress: ProgressCallback | None, backend: Backend | None = None) -> GridResult:
    """Non-dominated designs for (alpha_sing max, E_t min), streamed chunk by chunk;
    degenerate designs (alpha_sing = 0: singular at home) are left out."""
    front_idx = np.empty(0, dtype=np.int64)
    front_a = np.empty(0)
    front_e = np.empty(0)
    done = 0
    for start, stop, _s, a, et in _scored_chunks(space, chunk_size, "pareto", springs, None,
                                                 0.0, backend):
        usable = a > 0.0
        idx = np.concatenate([front_idx, np.arange(start, stop, dtype=np.int64)[usable]])
        aa = np.concatenate([front_a, a[usable]])
        ee = np.concatenate([front_e, et[usable]])
        keep_mask = _non_dominated(aa, ee, idx)
        front_idx, front_a, front_e = idx[keep_mask], aa[keep_mask], ee[keep_mask]
        done += stop - start
        if progress is not None:
            progress(done, space.size)
    order = np.lexsort((front_idx, front_a))
    front_idx, front_a, front_e = front_idx[order], front_a[order], front_e[order]
    rows = _rows(space, front_idx[:keep])
    rows["alpha_sing"] = front_a[:keep]
    rows["total_energy"] = front_e[:keep]
    # an empty front (every design singular at home) has no ranges: a failure, not an error
    ranges = ({k: (float(v.min()), float(v.max())) for k, v in rows.items()}
              if front_idx.size else {})
    top = {k: float(v[-1]) for k, v in rows.items()} if front_idx.size else {}
    return GridResult(bool(front_idx.size), "" if front_idx.size else
                      "no design with alpha_sing > 0 in the space",
                      "pareto", space, done, float(front_a.max()) if front_a.size else math.nan,
                      top, 0.0, int(front_idx.size), ranges, rows,
                      bool(front_idx.size > keep))


def _non_dominated(a: FloatArray, e: FloatArray, idx: NDArray[np.int64]) -> NDArray[np.bool_]:
    """Mask of points no other point beats (a >=, e <=, one strictly); ties: first index.
    Angles are compared at :data:`ALPHA_RESOLUTION` (rounded to it: the same for every
    chunking and order of the points)."""
    key = np.round(a / ALPHA_RESOLUTION)
    order = np.lexsort((idx, e, -key))         # alpha desc, then E asc, then grid order
    e_sorted = e[order]
    running = np.minimum.accumulate(np.concatenate([[np.inf], e_sorted[:-1]]))
    keep_sorted = e_sorted < running           # strictly better E than every larger alpha
    mask = np.zeros(a.size, dtype=bool)
    mask[order[keep_sorted]] = True
    return mask


# ----------------------------------------------------------------- global


def global_search(space: DesignSpace, objective: str = "alpha_sing", *,
                  springs: Springs | None = None, target: float | None = None,
                  workspace_tol: float = 1e-3, seed: int = 0, maxiter: int = 300,
                  popsize: int = 20, tol: float = 1e-10, clearance: float = 0.0
                  ) -> GlobalResult:
    """Differential evolution (scipy, seeded) over the space's continuous box.

    The same objective as :func:`grid_search` but over the continuum: every
    non-fixed axis becomes a bounded variable (open bounds are moved inwards by
    1e-9 of the width), fixed axes and links are kept. ``energy`` minimises
    E_t + 1e6 * miss * (1 + E_t), miss = max(|alpha_sing - target| - workspace_tol, 0):
    E_t inside the workspace tolerance, and outside it a penalty that outweighs
    E_t at every scale. Defaults: seed 0, 300 generations of 20 designs per free
    axis, scipy's relative tolerance 1e-10. An independent check of the grid: it
    does not see the grid points.
    """
    springs = Springs() if springs is None else springs
    if objective not in ("alpha_sing", "energy", "usable_range"):
        raise ValueError("global search supports alpha_sing, energy and usable_range, "
                         f"got {objective!r}")
    clearance = float(clearance)
    _check(objective, target, 0.0, 1, springs, clearance)
    free = [a for a in space.axes if not a.is_fixed]
    fixed = {a.name: a.lower for a in space.axes if a.is_fixed}
    if not free:
        raise ValueError("global search needs at least one free axis")
    bounds = []
    for a in free:
        eps = 1e-9 * (a.upper - a.lower)
        bounds.append((a.lower + (eps if a.open_lower else 0.0),
                       a.upper - (eps if a.open_upper else 0.0)))

    def params_of(x: FloatArray) -> dict[str, FloatArray]:
        n = x.shape[1]
        vals = {a.name: x[i] for i, a in enumerate(free)}
        vals.update({k: np.full(n, v) for k, v in fixed.items()})
        return space.evaluate(vals)

    evaluations = [0]

    def cost(x: FloatArray) -> FloatArray:
        x = np.atleast_2d(np.asarray(x, dtype=np.float64).T).T  # (S,) or (S, N) -> (S, N)
        evaluations[0] += x.shape[1]
        params = params_of(x)
        arrays = tuple(params[p] for p in PARAMETERS)
        a = alpha_sing(*arrays)
        if objective == "alpha_sing":
            return np.asarray(-a)
        if objective == "usable_range":
            h1, h2, h3, l1, l2 = arrays
            return np.asarray(-usable_range(h1, h2, h3, l1, l2, clearance, alpha_sing=a))
        assert target is not None
        et = total_energy_for(arrays, a, springs)
        miss = np.maximum(np.abs(a - target) - workspace_tol, 0.0)
        return np.asarray(et + 1e6 * miss * (1.0 + et))

    res = sopt.differential_evolution(cost, bounds, seed=seed, maxiter=maxiter,
                                      popsize=popsize, tol=tol, polish=False,
                                      vectorized=True, updating="deferred")
    x = np.asarray(res.x, dtype=np.float64)[:, None]
    params = params_of(x)
    best = {a.name: float(x[i, 0]) for i, a in enumerate(free)}
    best.update(fixed)
    best.update({p: float(params[p][0]) for p in PARAMETERS})
    a_best = float(alpha_sing(*(best[p] for p in PARAMETERS)))
    best["alpha_sing"] = a_best
    value = a_best
    if objective == "usable_range":
        h1, h2, h3, l1, l2 = (best[p] for p in PARAMETERS)
        value = float(usable_range(h1, h2, h3, l1, l2, clearance, alpha_sing=a_best))
        best["usable_range"] = value
    ok, reason = True, ""
    if objective == "energy":
        assert target is not None
        value = float(total_energy_for(tuple(np.array([best[p]]) for p in PARAMETERS),
                                         np.array([a_best]), springs)[0])
        best["total_energy"] = value
        if abs(a_best - target) > workspace_tol:
            ok, reason = False, "no design found within the workspace tolerance of the target"
    if not res.success and ok:
        ok, reason = False, str(res.message)
    return GlobalResult(ok, reason, objective, value, best, evaluations[0], seed, clearance)


__all__ = [
    "ANGLE_OBJECTIVES",
    "DEFAULT_TIE_BREAK",
    "DEFAULT_TOL",
    "OBJECTIVES",
    "GlobalResult",
    "GridResult",
    "ProgressCallback",
    "global_search",
    "grid_search",
]
