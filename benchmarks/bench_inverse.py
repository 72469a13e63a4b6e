"""Inverse statics speed and accuracy: reach a tip target, follow a tip path.

Baseline, measured in the same run, is what a scipy user writes:
``scipy.optimize.least_squares`` (finite-difference Jacobian, bounds) on
u -> ``statics.equilibrium(u).tip - target``, from tensions (1, 1).
Reported: seconds per target and the landing error |p(u) - target| of each
answer re-checked with ``statics.equilibrium``; for follow, seconds per path point
against one forward ``statics.trajectory`` over the commands it found.

With eyelet friction (mu = 0.1, the 3-segment head of the friction tests): reach
per target against the same least_squares on the from-rest loading map with
friction (finite differences, at most :data:`FRICTION_NFEV` evaluations: each
is a loading from rest, so the baseline's time stays bounded; the report says
how many answers stopped at that cap), both re-checked from rest; and follow
with friction per path point against one forward friction trajectory over the
commands it found. Every timing is also given as targets (or path points) per
second.

    python benchmarks/bench_inverse.py
"""

from __future__ import annotations

import time

import numpy as np
from scipy import optimize

from tenstack import statics
from tenstack.design.candidate import stack_for
from tenstack.model.cables import Cables
from tenstack.model.segment import Segment
from tenstack.model.stack import Stack
from tenstack.statics.follow import follow_path
from tenstack.statics.reach import reach
from tenstack.statics.reach_friction import reach_with_friction
from tenstack.statics.reach_grid import reach_grid

STACK = Stack.regular(Segment(0.2, 1.0, 0.2, 1.0, 0.8), 3)
#: The friction baseline's evaluations per target (a loading from rest each).
FRICTION_NFEV = 60


def per_second(seconds: list[float] | float) -> str:
    """Targets (or points) per second of a mean time per target."""
    mean = float(np.mean(seconds))
    return f"{1.0 / mean:.2f}/s" if mean > 0 else "inf/s"


def land(u: np.ndarray, target: np.ndarray) -> float:
    return float(np.linalg.norm(statics.equilibrium(STACK, tensions=u).tip[:2] - target))


def residual(u: np.ndarray, p: np.ndarray) -> np.ndarray:
    eq = statics.equilibrium(STACK, tensions=u)
    return np.asarray(eq.tip[:2] - p) if eq.success else np.full(2, 1e3)


def main() -> None:
    rng = np.random.default_rng(0)
    targets = []
    while len(targets) < 4:
        eq = statics.equilibrium(STACK, tensions=rng.uniform(0.0, 4.0, 2))
        if eq.stable and eq.feasible:
            targets.append(eq.tip[:2].copy())
    t = time.perf_counter()
    grid = reach_grid(STACK, "tension")
    t_grid = time.perf_counter() - t
    top = float(grid.hi[0])
    ours, base, err_ours, err_base = [], [], [], []
    for p in targets:
        t = time.perf_counter()
        res = reach(STACK, p, grid=grid)
        ours.append(time.perf_counter() - t)
        assert res.best is not None
        err_ours.append(land(np.array(res.best.commands), p))
        t = time.perf_counter()
        ls = optimize.least_squares(residual, np.ones(2), args=(p,), bounds=(0.0, top),
                                    xtol=1e-15, ftol=1e-15, gtol=1e-15)
        base.append(time.perf_counter() - t)
        err_base.append(land(ls.x, p))
    print(f"reach grid (16 x 16, once per stack): {t_grid:.2f} s")
    print(f"reach per target: {np.mean(ours):.2f} s ({per_second(ours)}), landing error max "
          f"{max(err_ours):.1e}")
    print(f"least_squares per target: {np.mean(base):.2f} s ({per_second(base)}), landing "
          f"error max {max(err_base):.1e}")
    print(f"ratio (least_squares / reach): {np.mean(base) / np.mean(ours):.2f}")
    us = np.linspace([0.3, 0.0], [2.0, 0.5], 20)
    path = np.array([statics.equilibrium(STACK, tensions=u).tip[:2] for u in us])
    t = time.perf_counter()
    fol = follow_path(STACK, path, grid=grid)
    t_f = time.perf_counter() - t
    t = time.perf_counter()
    statics.trajectory(STACK, fol.commands)
    t_t = time.perf_counter() - t
    print(f"follow: {t_f / len(path) * 1e3:.0f} ms per path point "
          f"({per_second(t_f / len(path))}; max distance "
          f"{fol.max_distance:.1e}); forward trajectory over its commands "
          f"{t_t / len(path) * 1e3:.1f} ms per point; ratio {t_f / t_t:.1f}")


def friction() -> None:
    stack, cables = stack_for((6.0, 2.0, 5.0, 1.5, 0.9, 0.4, 0.4, 3)), Cables(0.1)

    def tip(u: np.ndarray) -> np.ndarray:
        eq = statics.equilibrium(stack, tensions=u, cables=cables)
        return np.asarray(eq.tip[:2]) if eq.success else np.full(2, 1e3)

    targets = [tip(np.array(u)) for u in ((0.8, 0.0), (1.5, 0.4), (2.0, 1.9))]
    grid = reach_grid(stack, "tension", points=12)
    ours, base, err_ours, err_base = [], [], [], []
    capped = 0
    for p in targets:
        t = time.perf_counter()
        res = reach_with_friction(stack, p, cables, grid=grid)
        ours.append(time.perf_counter() - t)
        assert res.best is not None
        err_ours.append(float(np.linalg.norm(tip(np.array(res.best.commands)) - p)))
        t = time.perf_counter()
        ls = optimize.least_squares(lambda u, p=p: tip(u) - p, np.ones(2),
                                    bounds=(0.0, float(grid.hi[0])), xtol=1e-15, ftol=1e-15,
                                    gtol=1e-15, max_nfev=FRICTION_NFEV)
        base.append(time.perf_counter() - t)
        capped += int(ls.status == 0)  # stopped at max_nfev
        err_base.append(float(np.linalg.norm(tip(ls.x) - p)))
    print(f"friction reach per target: {np.mean(ours):.2f} s ({per_second(ours)}), landing "
          f"error max {max(err_ours):.1e}")
    print(f"friction least_squares per target (at most {FRICTION_NFEV} evaluations; "
          f"{capped} of {len(targets)} stopped there): {np.mean(base):.2f} s "
          f"({per_second(base)}), landing error max {max(err_base):.1e}")
    print(f"ratio (least_squares / reach, friction): {np.mean(base) / np.mean(ours):.2f}")
    us = np.linspace([0.8, 0.0], [2.0, 1.9], 8)
    path = statics.trajectory(stack, us, cables=cables).tips[:, :2]
    t = time.perf_counter()
    fol = follow_path(stack, path, grid=grid, cables=cables)
    t_f = time.perf_counter() - t
    t = time.perf_counter()
    statics.trajectory(stack, fol.commands, cables=cables)
    t_t = time.perf_counter() - t
    print(f"friction follow: {t_f / len(path) * 1e3:.0f} ms per path point "
          f"({per_second(t_f / len(path))}; max distance {fol.max_distance:.1e}); forward "
          f"friction trajectory over its commands {t_t / len(path) * 1e3:.1f} ms per point; "
          f"ratio {t_f / t_t:.1f}")


if __name__ == "__main__":
    main()
    friction()
