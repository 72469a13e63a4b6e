"""The MuJoCo export: the model loads, its forces are the statics' -dPi/dalpha, it settles.

Tests that need MuJoCo skip with a reason when it is not installed
(``pip install tenstack[mujoco]``); the writer and the command are tested
without it.
"""

import numpy as np
import pytest

from tenstack import statics
from tenstack.cli import main
from tenstack.io.designfile import stack_from_table
from tenstack.io.mjcf import (
    ACTUATORS,
    BASE_BODY,
    CABLES,
    TIP_SITE,
    hinges,
    plate_body,
    springs,
    to_mjcf,
)
from tenstack.kinematics.chain import cable_lengths, world_points
from tenstack.model.segment import Segment, rho
from tenstack.model.springs import Springs
from tenstack.model.stack import Stack, segment_names

README = Segment(0.2, 1, 0.2, 1, 0.8)
GOOD = ["--h1", "0.2", "--h2", "1", "--h3", "0.2", "--l1", "1", "--l2", "0.8"]
#: Base first, each l1 the l2 below; zero-length links (h3 of A, h1 of B) and
#: springs of their own per segment.
LISTED = [
    {"h1": 0.3, "h2": 1.0, "h3": 0.0, "l1": 1.2, "l2": 0.9, "k1": 2.0, "k2": 0.5},
    {"h1": 0.0, "h2": 0.8, "h3": 0.2, "l1": 0.9, "l2": 0.7, "free_length": 0.3},
    {"h1": 0.1, "h2": 0.5, "h3": 0.1, "l1": 0.7, "l2": 0.7, "k2": 3.0},
    {"h1": 0.2, "h2": 0.6, "h3": 0.3, "l1": 0.7, "l2": 0.4, "free_length_ratio": 0.7},
]


def _listed(n=4):
    return stack_from_table(README, Springs(), {"segment": LISTED[:n]})


STACKS = {
    "readme-1": Stack.regular(README, 1),
    "readme-3": Stack.regular(README, 3),
    "taper-2": Stack.regular(Segment(1, 1, 1, 1, 0.5), 2,
                             Springs(k1=2.0, k2=0.5, free_length_ratio=0.6)),
    "listed-4": _listed(),
}


@pytest.fixture
def mujoco():
    return pytest.importorskip("mujoco", reason="MuJoCo is not installed: pip install "
                               "tenstack[mujoco]")


def _with(stack, clearance=None, spring_law=None):
    """``stack`` with another clearance and/or spring law (the model's own fields)."""
    springs = stack.springs if spring_law is None else tuple(
        sp.replaced(law=spring_law) for sp in stack.springs)
    return Stack(stack.segments, springs,
                 stack.clearance if clearance is None else clearance)


def _load(mujoco, stack, clearance=None, spring_law=None):
    m = mujoco.MjModel.from_xml_string(to_mjcf(_with(stack, clearance, spring_law)))
    return m, mujoco.MjData(m)


def _pose(mujoco, m, d, stack, alphas, tensions=(0.0, 0.0)):
    """Both hinges of segment i at alpha_i, at rest, cable tensions as controls."""
    for name, a in zip(segment_names(stack.n), alphas, strict=True):
        for h in hinges(name):
            d.qpos[m.jnt_qposadr[m.joint(h).id]] = a
    d.qvel[:] = 0
    d.ctrl[:] = tensions
    mujoco.mj_forward(m, d)


def _tip_qfrc(mujoco, m, d, force, moment, target):
    """Add the generalized force of the tip load, applied at the tip site, to ``target``."""
    tip = m.site(TIP_SITE).id
    mujoco.mj_applyFT(m, d, np.array([force[0], force[1], 0.0]), np.array([0.0, 0.0, moment]),
                      d.site_xpos[tip], m.site_bodyid[tip], target)


def _per_segment(m, stack, qfrc):
    """One alpha per segment: the generalized force on alpha_i sums its two hinges."""
    return np.array([sum(qfrc[m.jnt_dofadr[m.joint(h).id]] for h in hinges(name))
                     for name in segment_names(stack.n)])


def _random_poses(stack, rng, count):
    """Poses within the joint range, no cable piece shorter than 5 % of its home length."""
    out = []
    while len(out) < count:
        a = rng.uniform(-2.6, 2.6, stack.n)
        pieces = [rho(*s.params, a[i], loop) / s.home_length
                  for i, s in enumerate(stack.segments) for loop in (1, 2)]
        if min(pieces) > 0.05:
            out.append(a)
    return out


# ------------------------------------------------------------------ the model loads

@pytest.mark.parametrize("law", ["linear", "tension-only"])
@pytest.mark.parametrize("clearance", [0.0, 0.05])
@pytest.mark.parametrize("n", [1, 2, 3, 4])
def test_model_loads_for_regular_and_listed_stacks(mujoco, n, clearance, law):
    for stack in (Stack.regular(README, n), _listed(n)):
        m, _ = _load(mujoco, stack, clearance=clearance, spring_law=law)
        assert (m.nq, m.nv, m.nu, m.neq) == (2 * n, 2 * n, 2, n)
        assert m.ntendon == 2 * n + 2 and m.nexclude == 2 * n
        assert np.allclose(m.opt.gravity, 0)
        assert np.allclose(m.jnt_range, [-np.pi, np.pi])
        assert m.actuator_ctrlrange[:, 0].tolist() == [0.0, 0.0]
        assert [m.actuator(a).name for a in ACTUATORS] == list(ACTUATORS)
        assert np.all(m.body_mass[1:] > 0) and np.all(m.body_inertia[1:] > 0)
        l0 = stack.free_lengths()
        for i, name in enumerate(segment_names(n)):
            for t, k in zip(springs(name), (stack.springs[i].k1, stack.springs[i].k2),
                            strict=True):
                tid = m.tendon(t).id
                assert m.tendon_stiffness[tid] == k
                lo, hi = m.tendon_lengthspring[tid]
                assert hi == l0[i] and lo == (l0[i] if law == "linear" else 0.0)


def test_clearance_geoms_and_exclusions(mujoco):
    stack = Stack.regular(README, 3)
    m, d = _load(mujoco, stack, clearance=0.1)
    assert np.all(m.geom_contype == 1) and np.all(m.geom_conaffinity == 1)
    assert np.allclose(m.geom_size[:, 0], 0.05) and np.all(m.geom_condim == 1)
    # exactly the bodies joined at a hinge are excluded
    joined = {frozenset((int(m.jnt_bodyid[j]), int(m.body_parentid[m.jnt_bodyid[j]])))
              for j in range(m.njnt)}
    excluded = {frozenset((int(s) >> 16, int(s) & 0xFFFF)) for s in m.exclude_signature}
    assert excluded == joined
    _pose(mujoco, m, d, stack, [0.0, 0.0, 0.0])
    assert d.ncon == 0
    # folded: segment A's plate swings through the base plate
    _pose(mujoco, m, d, stack, [2.4, 0.0, 0.0])
    assert d.ncon > 0
    m0, d0 = _load(mujoco, stack, clearance=0.0)
    assert np.all(m0.geom_contype == 0) and np.all(m0.geom_conaffinity == 0)
    _pose(mujoco, m0, d0, stack, [2.4, 0.0, 0.0])
    assert d0.ncon == 0


# ------------------------------------------------------ geometry and lengths, to 1e-12

@pytest.mark.parametrize("key", sorted(STACKS))
def test_points_and_lengths_are_the_stack_geometry(mujoco, key):
    stack = STACKS[key]
    m, d = _load(mujoco, stack)
    names = segment_names(stack.n)
    for a in _random_poses(stack, np.random.default_rng(7), 20):
        _pose(mujoco, m, d, stack, a)
        pts = world_points(stack, a)
        for i, name in enumerate(names):
            for point in ("d0", "d1", "d2"):
                site = d.site_xpos[m.site(f"{name}_{point}").id]
                np.testing.assert_allclose(site, [*pts[i][point], 0.0], atol=1e-12)
            for point, body in (("b0", f"{name}_spine"), ("c0", plate_body(name))):
                np.testing.assert_allclose(d.xpos[m.body(body).id], [*pts[i][point], 0.0],
                                           atol=1e-12)
            for loop, t in enumerate(springs(name), start=1):
                assert d.ten_length[m.tendon(t).id] == pytest.approx(
                    float(rho(*stack.segments[i].params, a[i], loop)), abs=1e-12)
        lengths = [d.ten_length[m.tendon(c).id] for c in CABLES]
        np.testing.assert_allclose(lengths, cable_lengths(stack, a), atol=1e-12)
        np.testing.assert_allclose(d.site_xpos[m.site(TIP_SITE).id][:2], pts[-1]["d0"],
                                   atol=1e-12)


# --------------------------------------------- generalized forces = -dPi/dalpha, 1e-8

def _mujoco_forces(mujoco, m, d, stack, a, tau, force, moment):
    _pose(mujoco, m, d, stack, a, tau)
    qfrc = d.qfrc_passive + d.qfrc_actuator
    _tip_qfrc(mujoco, m, d, force, moment, qfrc)
    return _per_segment(m, stack, qfrc)


@pytest.mark.parametrize("key", sorted(STACKS))
def test_generalized_forces_are_minus_grad_pi(mujoco, key):
    stack = STACKS[key]
    m, d = _load(mujoco, stack)
    rng = np.random.default_rng(11)
    for a in _random_poses(stack, rng, 25):
        tau, force, moment = rng.uniform(0, 1, 2), rng.normal(size=2), float(rng.normal())
        got = _mujoco_forces(mujoco, m, d, stack, a, tau, force, moment)
        _, grad, _ = statics.potential(stack, a, tau, force, moment)
        np.testing.assert_allclose(got, -grad, atol=1e-8, rtol=0)
        # each part on its own: the signs of springs, cables and the load
        _pose(mujoco, m, d, stack, a, tau)
        _, g_springs, _ = statics.potential(stack, a)
        np.testing.assert_allclose(_per_segment(m, stack, d.qfrc_passive), -g_springs,
                                   atol=1e-8, rtol=0)
        _, g_cables, _ = statics.potential(stack, a, tau)
        np.testing.assert_allclose(_per_segment(m, stack, d.qfrc_actuator),
                                   -(g_cables - g_springs), atol=1e-8, rtol=0)


@pytest.mark.parametrize("key", sorted(STACKS))
def test_tension_only_springs_go_slack_below_l0(mujoco, key):
    """Tension-only = the linear law with the springs shorter than l0 removed."""
    stack = STACKS[key]
    m, d = _load(mujoco, stack, spring_law="tension-only")
    rng = np.random.default_rng(5)
    l0 = stack.free_lengths()
    slack_seen = 0
    for a in _random_poses(stack, rng, 25):
        taut = []
        for i, (seg, sp) in enumerate(zip(stack.segments, stack.springs, strict=True)):
            r1, r2 = (float(rho(*seg.params, a[i], loop)) for loop in (1, 2))
            slack_seen += (r1 < l0[i]) + (r2 < l0[i])
            taut.append(Springs(sp.k1 if r1 >= l0[i] else 0.0, sp.k2 if r2 >= l0[i] else 0.0,
                                free_length=float(l0[i])))
        tau, force, moment = rng.uniform(0, 1, 2), rng.normal(size=2), float(rng.normal())
        got = _mujoco_forces(mujoco, m, d, stack, a, tau, force, moment)
        _, grad, _ = statics.potential(Stack(stack.segments, tuple(taut)), a, tau, force,
                                       moment)
        np.testing.assert_allclose(got, -grad, atol=1e-8, rtol=0)
    assert slack_seen > 0  # the dead band was exercised


# ------------------------------------------------------ a damped simulation settles

def test_simulation_settles_on_the_statics_equilibrium(mujoco):
    """The README's example: commands and tip load ramped from home over 1 s, then held."""
    stack = Stack.regular(README, 3)
    tau, force = np.array([0.6, 0.2]), np.array([0.0, -0.1])
    eq = statics.equilibrium(stack, tensions=tau, tip_force=force)
    assert eq.success and eq.stable
    assert np.all(np.abs(eq.alphas) < statics.model(stack).alpha_sing)
    m, d = _load(mujoco, stack)
    ramp, hold = 1.0, 4.0
    for _ in range(round((ramp + hold) / m.opt.timestep)):
        s = min(d.time / ramp, 1.0)
        mujoco.mj_step1(m, d)  # positions of this step: the tip site is where it is now
        d.ctrl[:] = s * tau
        d.qfrc_applied[:] = 0
        _tip_qfrc(mujoco, m, d, s * force, 0.0, d.qfrc_applied)
        mujoco.mj_step2(m, d)
    q = d.qpos[[m.jnt_qposadr[m.joint(h).id] for name in segment_names(3)
                for h in hinges(name)]].reshape(3, 2)
    np.testing.assert_allclose(q, np.repeat(eq.alphas[:, None], 2, axis=1), atol=1e-3, rtol=0)
    assert np.abs(d.qvel).max() < 1e-3
    # and it is not at home: the check can fail
    assert np.abs(eq.alphas).min() > 0.1


#: Contact cases with c > 0: a segment on its stop (C's eyelet d1 on B's plate), and that
#: stop with an inter-segment touch (the base plate's end a1 on C's plate).
CONTACT_CASES = {
    "stop": (Stack.regular(README, 3, clearance=0.1), (2.0, 0.0), ["Stop"]),
    "stop-and-touch": (Stack.regular(Segment(0.3, 1, 0.4, 1, 0.7), 3, clearance=0.05),
                       (1.5, 0.0), ["Stop", "Touch"]),
}
#: MuJoCo's contacts are soft: a constraint force with reference acceleration
#: -b v - k r (r the penetration) from solref = (time constant, damping ratio) and
#: the impedance solimp. MuJoCo's default (0.02 s; 0.9..0.95) lets these bodies sink
#: ~1e-3 into each other and the pose is off by up to 5e-3 rad; the time constant
#: 2 x timestep (the stiffest MuJoCo accepts, as the writer's hinge coupling) with
#: impedance 0.99..0.999 sinks ~1e-6 and settles within 5e-5 rad, what the soft
#: hinge coupling leaves.
CONTACT_SOLREF_STEPS = 2
CONTACT_SOLIMP = (0.99, 0.999, 0.001, 0.5, 2.0)


@pytest.mark.parametrize("case", sorted(CONTACT_CASES))
def test_simulation_settles_on_the_contact_equilibrium(mujoco, case):
    """Ramped from home into contact: MuJoCo's capsules (radius c/2) touch where the
    statics' bodies are c apart; it settles on the KKT equilibrium with its contacts."""
    stack, tau, kinds = CONTACT_CASES[case]
    eq = statics.equilibrium(stack, tensions=tau)
    assert eq.success and eq.stable and eq.feasible and not eq.snaps
    assert sorted(type(c).__name__ for c in eq.constraints) == kinds
    assert all(c.force > 0.1 for c in eq.contacts)
    m, d = _load(mujoco, stack)
    m.geom_solref[:] = (CONTACT_SOLREF_STEPS * m.opt.timestep, 1.0)
    m.geom_solimp[:] = CONTACT_SOLIMP
    ramp, hold = 1.0, 4.0
    for _ in range(round((ramp + hold) / m.opt.timestep)):
        d.ctrl[:] = min(d.time / ramp, 1.0) * np.asarray(tau)
        mujoco.mj_step(m, d)
    q = d.qpos[[m.jnt_qposadr[m.joint(h).id] for name in segment_names(3)
                for h in hinges(name)]].reshape(3, 2)
    # measured: within 5.0e-5 rad (stop) and 3.3e-5 rad (stop and touch)
    np.testing.assert_allclose(q, np.repeat(eq.alphas[:, None], 2, axis=1), atol=1e-3, rtol=0)
    assert np.abs(d.qvel).max() < 1e-5
    # the same bodies touch, pressed with the same forces, barely sinking in
    force = np.zeros(6)
    touching = {}
    for i in range(d.ncon):
        con = d.contact[i]
        mujoco.mj_contactForce(m, d, i, force)
        pair = frozenset(m.body(m.geom_bodyid[g]).name for g in (con.geom1, con.geom2))
        touching[pair] = float(force[0])
        assert abs(con.dist) < 1e-5
    ours = {frozenset(b.replace(" ", "_") for b in c.bodies): c.force for c in eq.contacts}
    assert set(touching) == set(ours)
    for pair, f in ours.items():
        assert touching[pair] == pytest.approx(f, rel=1e-2)


# --------------------------------------------------------------- the text and the CLI

def test_text_is_deterministic_and_validated():
    stack = STACKS["listed-4"]
    text = to_mjcf(_with(stack, 0.05, "tension-only"))
    assert text == to_mjcf(_with(stack, 0.05, "tension-only"))
    assert text != to_mjcf(_with(stack, 0.05))
    assert text.startswith("<mujoco model=\"tenstack\">") and "-0.0 " not in text
    for kw, msg in (({"clearance": -0.1}, "clearance"), ({"clearance": float("nan")},
                    "clearance"), ({"spring_law": "quadratic"}, "spring law")):
        with pytest.raises(ValueError, match=msg):
            _with(stack, **kw)
    for kw, msg in (({"mass": 0.0}, "mass"), ({"timestep": -1.0}, "timestep"),
                    ({"damping": float("inf")}, "damping")):
        with pytest.raises(ValueError, match=msg):
            to_mjcf(stack, **kw)


def test_zero_length_links_are_spheres():
    text = to_mjcf(STACKS["listed-4"])
    assert '<geom name="A_h3" type="sphere"' in text and '<geom name="B_h1" type="sphere"' in text
    assert '<geom name="A_h2" fromto=' in text


def run(args, capsys):
    code = main(args)
    out, err = capsys.readouterr()
    return code, out, err


def test_cli_writes_the_model(tmp_path, capsys):
    out = tmp_path / "sub" / "stack.xml"
    code, stdout, err = run(["export", "mjcf", *GOOD, "--segments", "2", "--clearance",
                             "0.05", "--spring-law", "tension-only", "--out", str(out)], capsys)
    assert code == 0 and err == "" and str(out) in stdout
    assert out.read_text() == to_mjcf(_with(Stack.regular(README, 2), 0.05, "tension-only"))


def test_cli_reads_a_design_file_with_listed_segments(tmp_path, capsys):
    lines = ["[segment]", "h1 = 0.2", "h2 = 1.0", "h3 = 0.2", "l1 = 1.0", "l2 = 0.8", ""]
    for t in LISTED:
        lines += ["[[stack.segment]]", *(f"{k} = {v}" for k, v in t.items()), ""]
    design = tmp_path / "d.toml"
    design.write_text("\n".join(lines))
    out = tmp_path / "s.xml"
    code, _, err = run(["export", "mjcf", "--design", str(design), "--out", str(out)], capsys)
    assert code == 0 and err == ""
    assert out.read_text() == to_mjcf(_listed())
    assert f'<body name="{BASE_BODY}"' in out.read_text()


@pytest.mark.parametrize("bad", [["--clearance", "-1"], ["--spring-law", "cubic"],
                                 ["--h1", "-1"], ["--segments", "0"], ["--clearance", "x"]])
def test_cli_bad_input_is_one_line_and_no_file(tmp_path, capsys, bad):
    out = tmp_path / "stack.xml"
    args = [*GOOD, *bad]
    code, stdout, err = run(["export", "mjcf", *args, "--out", str(out)], capsys)
    assert code == 2 and stdout == ""
    assert err.startswith("tenstack: error:") and err.count("\n") == 1
    assert not out.exists()


def test_cli_needs_out(capsys):
    code, _, err = run(["export", "mjcf", *GOOD], capsys)
    assert code == 2 and "--out" in err
