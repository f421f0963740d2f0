"""The numerical minimum-time optimum: geometry, verification, agreement with the exact
static optimum, moving and several intruders, and no-solution cases."""

from __future__ import annotations

import math
import sys

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from uavoid.errors import InputError, NoSolutionError, UavoidError
from uavoid.io.scenario_file import load_scenario
from uavoid.motion.base import Static, Straight
from uavoid.optimal.numerical import (
    NumericalPath,
    NumericalSettings,
    coarse_nodes,
    resolve_nodes,
    resolve_subpoints,
    run_multistart,
    sample_path,
    simulate_controls,
    solve_numerical,
    verify_path,
)
from uavoid.scenario import Intruder, Scenario
from uavoid.units import FT

V = 337 * FT
RP = 6000 * FT
GOAL = np.array([0.0, 60760 * FT])
STRAIGHT_TIME = 60760 / 337

FAST = NumericalSettings(nodes=60, max_starts=3, separation_margin_m=1.0)
"""Small problems for tests where accuracy is not the point (a wide margin needs fewer
constraint points per interval)."""


def scenario(intruders=(), *, max_turn_rate=0.1, max_time=600.0, name="test", key=None):
    """The paper's ownship, goal and Rp with the given intruders."""
    return Scenario(
        name=name,
        description="",
        display_units="ft",
        dt=0.1,
        max_time=max_time,
        position=np.zeros(2),
        heading=math.pi / 2,
        speed=V,
        max_turn_rate=max_turn_rate,
        goal=GOAL,
        goal_tolerance=100 * FT,
        safety_radius=RP,
        intruders=tuple(intruders),
        content={"name": name, "key": key},
    )


def best(report):
    assert report.best is not None, [o.status for o in report.outcomes]
    return report.outcomes[report.best]


# --------------------------------------------------------------------------- no CasADi needed


@settings(max_examples=40, deadline=None)
@given(
    u=st.lists(st.floats(-0.2, 0.2), min_size=1, max_size=6),
    h=st.floats(0.1, 5.0),
    psi0=st.floats(-math.pi, math.pi),
)
def test_exact_arcs_match_fine_integration(u, h, psi0):
    """Chained chord-form arcs equal a fine RK4 integration of the kinematics."""
    uu = np.array(u)
    t = np.arange(uu.size + 1) * h
    path = simulate_controls([10.0, -5.0], psi0, 50.0, t, uu)
    x, y, psi = 10.0, -5.0, psi0
    steps = 400
    for uk in uu:
        dt = h / steps
        for _ in range(steps):
            k1 = (math.cos(psi), math.sin(psi))
            k2 = (math.cos(psi + 0.5 * dt * uk), math.sin(psi + 0.5 * dt * uk))
            k4 = (math.cos(psi + dt * uk), math.sin(psi + dt * uk))
            x += 50.0 * dt * (k1[0] + 4 * k2[0] + k4[0]) / 6
            y += 50.0 * dt * (k1[1] + 4 * k2[1] + k4[1]) / 6
            psi += dt * uk
    assert path.x[-1] == pytest.approx(x, abs=1e-6)
    assert path.y[-1] == pytest.approx(y, abs=1e-6)
    assert path.psi[-1] == pytest.approx(psi, abs=1e-12)
    # sampling the path at the node times gives the nodes back
    _, pos = sample_path(path, 50.0, h)
    assert np.allclose(pos[-1], [path.x[-1], path.y[-1]], atol=1e-9)


def test_verify_path_measures_separation_and_goal():
    s = scenario([Intruder("o", Static([[0.0, GOAL[1] / 2]]))])
    t = np.linspace(0.0, STRAIGHT_TIME, 11)
    straight = simulate_controls(s.position, s.heading, V, t, np.zeros(10))
    ver = verify_path(s, straight)
    assert ver.goal_error_m == pytest.approx(0.0, abs=1e-6)
    assert ver.min_separation_m == pytest.approx(0.0, abs=V * 0.01)  # flies through its centre
    assert ver.time_of_min_s == pytest.approx(STRAIGHT_TIME / 2, abs=0.02)
    assert not ver.ok
    empty = scenario()
    assert verify_path(empty, straight).ok
    short = NumericalPath(t[:-1], straight.x[:-1], straight.y[:-1], straight.psi[:-1], np.zeros(9))
    assert not verify_path(empty, short).ok  # ends short of the goal


def test_node_and_subpoint_counts():
    s = scenario([Intruder("a", Straight([GOAL], -math.pi / 2, V))])
    n = resolve_nodes(s, NumericalSettings())
    assert n == math.ceil(1.25 * STRAIGHT_TIME / 1.0)
    assert resolve_nodes(s, NumericalSettings(nodes=77)) == 77
    assert resolve_nodes(s, NumericalSettings(node_spacing_s=0.01)) == 400  # capped
    m = resolve_subpoints(s, NumericalSettings(), n)
    # the dip between constraint points, (v_rel h / M)^2 / (8 Rp), stays within the margin
    h = 1.25 * STRAIGHT_TIME / n
    assert (2 * V * h / m) ** 2 / (8 * RP) <= 0.05
    assert resolve_subpoints(scenario(), NumericalSettings(subpoints=3), n) == 3


def test_coarse_mesh_only_when_it_is_coarse():
    s = scenario([Intruder("a", Straight([GOAL], -math.pi / 2, V))])
    n = resolve_nodes(s, NumericalSettings())
    assert coarse_nodes(s, NumericalSettings(), n) == math.ceil(1.25 * STRAIGHT_TIME / 3.0)
    assert coarse_nodes(s, NumericalSettings(coarse_node_spacing_s=None), n) is None
    # a fixed small N: the coarse mesh would not have half as many intervals, one stage
    assert coarse_nodes(s, FAST, resolve_nodes(s, FAST)) is None


@pytest.mark.parametrize(
    ("name", "value"),
    [
        ("nodes", 0),
        ("nodes", 10_001),
        ("max_nodes", 10_001),
        ("subpoints", 0),
        ("node_spacing_s", -1.0),
        ("separation_tolerance_m", 0.0),
        ("lateral_offsets", ()),
        ("max_iter", -1),
        ("coarse_node_spacing_s", 0.0),
        ("coarse_subpoints", 0),
        ("coarse_max_iter", 0),
        ("coarse_tol", -1e-6),
        ("refine_best", 0),
        ("refine_window", -0.1),
        ("refine_mu_init", 0.0),
        ("refine_max_iter", 0),
    ],
)
def test_settings_are_validated(name, value):
    with pytest.raises(InputError, match=name):
        NumericalSettings(**{name: value})


def test_missing_casadi_says_how_to_install(monkeypatch):
    monkeypatch.setitem(sys.modules, "casadi", None)
    with pytest.raises(UavoidError, match=r"install uavoid\[optimal\]"):
        run_multistart(scenario(), FAST)


def test_unreachable_goal_is_no_solution_before_solving():
    with pytest.raises(NoSolutionError, match="max_time"):
        solve_numerical(scenario(max_time=100.0), FAST)


# --------------------------------------------------------------------------- with CasADi


@pytest.fixture
def casadi():
    """Skip without the optimal extra."""
    return pytest.importorskip("casadi")


@pytest.mark.optimal
def test_no_intruders_is_the_dubins_straight_line(casadi):
    report = solve_numerical(scenario(), NumericalSettings(nodes=40))
    out = best(report)
    assert out.time_s == pytest.approx(STRAIGHT_TIME, rel=1e-9)
    assert report.verification.goal_error_m < 0.01


def _exact_time(s):
    exact_static = pytest.importorskip("uavoid.optimal.exact_static")
    c = s.intruders[0].motion.position0[0]
    return exact_static.exact_static_optimum(
        s.position, s.heading, s.speed, s.max_turn_rate, s.goal, c, s.safety_radius
    ).time_s


@pytest.mark.optimal
@pytest.mark.parametrize(
    "case",
    [
        "paper-static-single",
        "offset obstacle, initial turn",
        "C < V/Rp (enclosing max-rate arc)",
    ],
)
def test_agrees_with_the_exact_static_optimum(casadi, case):
    """Numerical and exact minimum times agree within 0.01 %."""
    if case == "paper-static-single":
        s = load_scenario("paper-static-single")
    elif case.startswith("offset"):
        s = scenario([Intruder("o", Static([[-3000.0, 9000.0]]))], key=case)
        s = Scenario(**{**s.__dict__, "heading": 0.3})  # not pointing at the goal
    else:
        s = scenario([Intruder("o", Static([[300.0, GOAL[1] / 2]]))], max_turn_rate=0.04, key=case)
        assert s.max_turn_rate < V / RP
    exact = _exact_time(s)
    report = solve_numerical(s, NumericalSettings(nodes=120, max_starts=3))
    out = best(report)
    assert abs(out.time_s / exact - 1.0) < 1e-4, (out.time_s, exact)
    assert report.verification.min_separation_m >= RP - 0.1


@pytest.mark.optimal
def test_head_on_straight_intruder(casadi):
    s = load_scenario("paper-head-on")
    report = solve_numerical(s, FAST)
    out = best(report)
    assert out.verified and out.converged
    assert report.verification.min_separation_m >= s.safety_radius - 0.1
    assert report.verification.goal_error_m <= 0.01
    assert out.time_s > STRAIGHT_TIME + 1.0
    # the path's own controls never exceed the limit
    assert np.all(np.abs(report.path.u) <= s.max_turn_rate * (1 + 1e-9))
    # re-verifying independently, at a finer step, agrees
    again = verify_path(s, report.path, dt=0.002)
    assert again.min_separation_m == pytest.approx(report.verification.min_separation_m, abs=0.01)


@pytest.mark.optimal
@pytest.mark.parametrize("case", ["paper-turning", "paper-cosine"])
def test_turning_intruders(casadi, case):
    """Constant turn (closed form) and cosine turn (sampled B-spline in the NLP)."""
    s = load_scenario(case)
    report = solve_numerical(s, FAST)
    out = best(report)
    assert report.verification.min_separation_m >= s.safety_radius - 0.1
    assert out.time_s > STRAIGHT_TIME
    assert report.outcomes[0].label == "straight"
    assert all(o.solve_time_s > 0 and o.iterations > 0 for o in report.outcomes)


@pytest.mark.optimal
def test_several_intruders(casadi):
    s = scenario(
        [
            Intruder("a", Static([[-500.0, 5000.0]])),
            Intruder("b", Static([[800.0, 12000.0]])),
            Intruder("c", Straight([[-9000.0, 9000.0]], 0.0, V)),
        ],
        key="several",
    )
    report = solve_numerical(s, NumericalSettings(nodes=60, max_starts=4, separation_margin_m=1.0))
    out = best(report)
    assert len(report.outcomes) == 4  # capped
    assert out.time_s > STRAIGHT_TIME + 1.0
    t, pos = sample_path(report.path, V, 0.01)
    q = s.traffic.position(t[:, None])
    sep = np.hypot(*(q - pos[:, None, :]).transpose(2, 0, 1))
    assert sep.min() >= RP - 0.1
    assert sep.min() < RP + 2.0  # it passes close to at least one, tightly
    # the best is the fastest verified start
    times = [o.time_s for o in report.outcomes if o.verified]
    assert out.time_s == min(times)


@pytest.mark.optimal
def test_no_solution_is_raised_not_returned(casadi):
    """The goal cannot be reached round the obstacle within max_time."""
    s = scenario([Intruder("o", Static([[0.0, GOAL[1] / 2]]))], max_time=181.0, key="late")
    tight = NumericalSettings(
        nodes=20, max_starts=1, max_iter=60, refine_rounds=0, separation_margin_m=1.0
    )
    report = run_multistart(s, tight)
    assert report.best is None and report.path is None
    assert not any(o.verified for o in report.outcomes)
    with pytest.raises(NoSolutionError, match="none verified"):
        solve_numerical(s, tight)


@pytest.mark.optimal
@pytest.mark.slow
@pytest.mark.parametrize("case", ["paper-crossing", "paper-static-multi"])
def test_coarse_to_fine_agrees_with_every_start_on_the_full_mesh(casadi, case):
    """The two-stage default finds the single-stage optimum (or a faster verified one)."""
    s = load_scenario(case)
    two = solve_numerical(s)
    one = solve_numerical(s, NumericalSettings(coarse_node_spacing_s=None))
    t2, t1 = best(two).time_s, best(one).time_s
    assert t2 <= t1 * (1 + 1e-4), (t2, t1)
    stages = [o.stage for o in two.outcomes]
    assert stages.count("coarse") == len(one.outcomes)  # every start, on the coarse mesh
    assert 1 <= stages.count("refined") and best(two).stage == "refined"
    assert not any(o.verified for o in two.outcomes if o.stage == "coarse")
    assert all(o.nodes == two.nodes for o in two.outcomes if o.stage != "coarse")
    assert all(o.stage == "full" for o in one.outcomes)
    assert two.verification.min_separation_m >= s.safety_radius - 0.1
