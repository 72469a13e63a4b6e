"""Stack statics speed: equilibrium, 1,000-step trajectory, 100 x 100 workspace.

Targets (issue 4): one equilibrium <= 1 ms, a 1,000-step trajectory <= 1 s, a
100 x 100 workspace <= 10 s, in tension and in length control. The baseline,
measured in the same run, is what a scipy user writes: ``scipy.optimize.minimize``
(BFGS, numerical gradients) on Pi built from the public geometry (energy,
cable_lengths), warm started from the previous pose; in length control SLSQP on
E with the cable lengths as inequality constraints (L_j <= c_j). Its workspace
times are extrapolated from a 10 x 10 subset of the grid.

    python benchmarks/bench_stack.py
"""

from __future__ import annotations

import time
from collections.abc import Callable

import numpy as np
from scipy import optimize

from tenstack import statics
from tenstack.analysis.energy import energy
from tenstack.kinematics.chain import cable_lengths
from tenstack.model.segment import Segment
from tenstack.model.stack import Stack

STACK = Stack.regular(Segment(0.2, 1.0, 0.2, 1.0, 0.8), 3)
TENSION = (0.5, 0.1)


def baseline_pi(a: np.ndarray, tau: np.ndarray) -> float:
    e = sum(float(energy(s, sp, x)) for s, sp, x in zip(STACK.segments, STACK.springs, a,
                                                       strict=True))
    return e + float(tau @ cable_lengths(STACK, a))


def baseline_equilibrium(tau: np.ndarray, start: np.ndarray) -> np.ndarray:
    res = optimize.minimize(baseline_pi, start, args=(tau,), method="BFGS",
                            options={"gtol": 1e-9})
    return np.asarray(res.x)


def baseline_length(c: np.ndarray, start: np.ndarray) -> np.ndarray:
    def e(a: np.ndarray) -> float:
        return sum(float(energy(s, sp, x)) for s, sp, x in zip(STACK.segments, STACK.springs, a,
                                                              strict=True))

    cons = [{"type": "ineq", "fun": lambda a, j=j: c[j] - cable_lengths(STACK, a)[j]}
            for j in (0, 1)]
    res = optimize.minimize(e, start, method="SLSQP", constraints=cons,
                            bounds=[(-np.pi, np.pi)] * STACK.n, options={"ftol": 1e-12})
    return np.asarray(res.x)


def best_of(fn: Callable[[], object], repeat: int) -> float:
    times = []
    for _ in range(repeat):
        t = time.perf_counter()
        fn()
        times.append(time.perf_counter() - t)
    return min(times)


def main() -> None:
    tau = np.array(TENSION)
    statics.equilibrium(STACK, tensions=tau)  # compile the kernel, build the model
    rows = []

    ours = best_of(lambda: statics.equilibrium(STACK, tensions=tau), 200)
    base = best_of(lambda: baseline_equilibrium(tau, np.zeros(3)), 5)
    ref = statics.equilibrium(STACK, tensions=tau).alphas
    err = float(np.abs(baseline_equilibrium(tau, np.zeros(3)) - ref).max())
    rows.append(("one equilibrium", ours, 1e-3, base, f"|baseline - ours| = {err:.1e} rad"))

    T = np.linspace(0, 1.5, 1000)
    cmds = np.stack([T, 0.3 * T], axis=1)
    ours = best_of(lambda: statics.trajectory(STACK, cmds), 3)

    def base_traj() -> None:
        a = np.zeros(3)
        for c in cmds:
            a = baseline_equilibrium(c, a)

    base = best_of(base_traj, 1)
    rows.append(("1,000-step trajectory", ours, 1.0, base, "baseline: no snap detection"))

    ours = best_of(lambda: statics.workspace(STACK, "tension", (0, 1.4), (0, 1.4),
                                             (100, 100)), 1)
    tension_ws = ours
    sub = np.stack(np.meshgrid(np.linspace(0, 1.4, 10), np.linspace(0, 1.4, 10)), -1)

    def base_ws() -> None:
        a = np.zeros(3)
        for c in sub.reshape(-1, 2):
            a = baseline_equilibrium(c, a)

    base = best_of(base_ws, 1) * 100  # 100 of 10,000 points, extrapolated
    rows.append(("100 x 100 workspace", ours, 10.0, base, "baseline extrapolated x100"))

    # length control: the grid of the CLI's default ranges (0.6..1.4 x home length)
    home = float(np.sum(statics.model(STACK).home_lengths))
    span = (0.6 * home, 1.4 * home)
    t = time.perf_counter()
    wl = statics.workspace(STACK, "length", span, span, (100, 100))
    ours = time.perf_counter() - t

    def base_wsl() -> None:
        a = np.zeros(3)
        for c1 in np.linspace(*span, 10)[::-1]:  # rows driven from the long (slack) end
            for c2 in np.linspace(*span, 10)[::-1]:
                a = baseline_length(np.array([c1, c2]), a)

    base = best_of(base_wsl, 1) * 100  # 100 of 10,000 points, extrapolated
    rows.append(("100 x 100 length ws", ours, 10.0, base,
                 f"{10_000 / ours:.0f} poses/s, {int(wl.stable.sum())} feasible stable, "
                 f"{int(wl.in_contact.sum())} in contact, {wl.snaps} snaps, "
                 f"{ours / tension_ws:.2f}x the tension one's time; baseline extrapolated "
                 "x100, no stall detection"))

    print(f"{'task':24s} {'tenstack':>12s} {'target':>8s} {'baseline':>12s} {'speed-up':>9s}")
    for name, t, target, b, note in rows:
        flag = "ok" if t <= target else "SLOW"
        print(f"{name:24s} {t * 1e3:9.3f} ms {target:6g} s {b * 1e3:9.1f} ms {b / t:8.0f}x"
              f"  {flag}  ({note})")


if __name__ == "__main__":
    main()
