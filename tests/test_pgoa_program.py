"""The predictive model, the cost (Eq 22-29) and the program (Eq 28, Sec 4.3.2)."""

import dataclasses as dc
import math

import numpy as np
import pytest

from pgoa_drake.planners.pgoa import prediction, program
from pgoa_drake.planners.pgoa.prediction import CostWeights

WALL = np.column_stack([np.full(41, 60.0), np.linspace(-40.0, 40.0, 41)])   # x = 60, |y| <= 40


def test_rollout_straight_and_constant_turn_by_hand():
    ro = prediction.rollout(np.zeros(3), (1.0, 2.0), 0.0, 2.0, 3.0)
    assert ro.points == pytest.approx(np.array([[7, 2], [13, 2], [19, 2]]))
    # A constant turn with the midpoint heading lands exactly on the circle of radius u / r.
    r, u, h = 0.1, 2.0, 1.0
    ro = prediction.rollout(np.full(5, r), (0.0, 0.0), 0.0, u, h)
    R = u / r
    # Each chord of angle r h has length 2 R sin(r h / 2); ours is u h = R r h: off by O((r h)^2).
    centre = np.array([0.0, R])
    assert np.hypot(*(ro.points - centre).T) == pytest.approx(np.full(5, R), rel=2e-3)
    assert ro.heading_end == pytest.approx(0.5)


def test_weights_by_hand():
    w = CostWeights(safety_distance=25.0, safety_margin=15.0, l_s=60.0, l_d=40.0, mu=0.2)
    s, ds = prediction.safety_term(np.array([30.0, 50.0]), w)
    assert s == pytest.approx([10.0 / 25.0, 0.0]) and ds == pytest.approx([-1 / 25.0, 0.0])
    a, _ = prediction.area_term(np.array([10.0, 50.0, 200.0]), w)
    assert a == pytest.approx([1.0, 0.5, 0.0], abs=0.02)              # EOA, SOA, non-avoidance


@pytest.mark.parametrize("seed", [0, 1, 2])
def test_gradients_match_finite_differences(seed):
    rng = np.random.default_rng(seed)
    r = rng.uniform(-0.08, 0.08, 10)
    obs = rng.uniform(0, 60, (50, 2))
    args = (np.array([0.0, 0.0]), 0.3, 2.0, 3.0, np.array([60.0, 20.0]), obs, CostWeights())
    (J, g), (d, jac) = prediction.cost_constraint_and_gradients(r, *args)
    eps = 1e-6
    num_g = [(prediction.cost_and_gradient(r + e, *args)[0] - prediction.cost_and_gradient(r - e, *args)[0]) / (2 * eps)
             for e in np.eye(10) * eps]
    assert g == pytest.approx(num_g, rel=1e-5, abs=1e-5)
    num_jac = np.array([(prediction.distance_constraint(r + e, *args[:4], obs)[0]
                         - prediction.distance_constraint(r - e, *args[:4], obs)[0]) / (2 * eps)
                        for e in np.eye(10) * eps]).T
    assert jac == pytest.approx(num_jac, abs=1e-6)


def test_fast_contractions_match_the_full_jacobian():
    rng = np.random.default_rng(5)
    r, g = rng.uniform(-0.1, 0.1, 8), rng.normal(size=(8, 2))
    ro = prediction.rollout(r, (3.0, -1.0), 0.7, 2.0, 3.0)
    full = prediction.point_jacobian(ro, 3.0)
    assert prediction.contract_points(g, ro, 3.0) == pytest.approx(np.einsum("kd,kjd->j", g, full))
    assert prediction.row_jacobian(g, ro, 3.0) == pytest.approx(np.einsum("kd,kjd->kj", g, full))


def wall_input(**kw):
    base = dict(position=np.array([0.0, 0.0]), psi=0.0, speed=2.0, step_s=3.0,
                goal=np.array([80.0, 60.0]), obstacles=WALL, rate_bound=0.08,
                weights=CostWeights(), min_distance=25.0)
    base.update(kw)
    return program.ProgramInput(**base)


@pytest.mark.parametrize("solver", program.SOLVERS)
def test_solution_satisfies_every_constraint_and_improves_the_guess(solver):
    p = wall_input()
    guess = np.full(10, 0.04)
    res = program.solve(p, [guess], solver=solver)
    assert res.success and res.status == 0
    assert res.cost <= res.initial_cost == pytest.approx(program.evaluate(guess, p)[0])
    assert np.all(np.abs(res.rates) <= p.rate_bound + 1e-9)                       # (a)
    d, _ = prediction.distance_constraint(res.rates, p.position, p.psi, p.speed, p.step_s, WALL)
    assert d.min() >= p.min_distance - 1e-3                                        # (b)


def test_first_turn_bound_enforces_the_turning_radius_constraint():
    p = wall_input(first_turn=2.0 / 40.0, first_turn_side=-1)   # R <= 40 m to the right
    res = program.solve(p, [np.zeros(10), np.full(10, -0.08)])
    assert res.rates[0] <= -2.0 / 40.0 + 1e-9                                      # (c)


def test_unknown_solver_is_a_clear_error():
    with pytest.raises(ValueError, match="unknown solver 'cplex'"):
        program.solve(wall_input(), [np.zeros(10)], solver="cplex")


def test_manoeuvres_by_hand():
    m = program.manoeuvres(4, 0.1, (1, 3))
    expected = [[0, 0, 0, 0], [0.1] * 4, [-0.1] * 4, [0.1, 0, 0, 0], [-0.1, 0, 0, 0],
                [0.1, 0.1, 0.1, 0], [-0.1, -0.1, -0.1, 0]]
    assert np.allclose(np.array(m), np.array(expected))


def test_rates_towards_by_hand():
    # Dead ahead: straight. 90 deg to the left, 3 s steps at 0.08 rad/s: the first steps turn
    # at the bound (0.24 rad a step) until the heading error is under one step's turn.
    assert prediction.rates_towards((100.0, 0.0), (0.0, 0.0), 0.0, 2.0, 3.0, 5, 0.08) == pytest.approx(np.zeros(5))
    r = prediction.rates_towards((0.0, 1000.0), (0.0, 0.0), 0.0, 2.0, 3.0, 10, 0.08)
    assert r[:6] == pytest.approx(np.full(6, 0.08))
    ro = prediction.rollout(r, (0.0, 0.0), 0.0, 2.0, 3.0)
    to_goal = math.atan2(1000.0 - ro.points[-1, 1], 0.0 - ro.points[-1, 0])
    assert abs(ro.heading_end - to_goal) < 0.02                        # it ends up heading for the goal


def test_the_start_is_the_cheapest_guess_that_keeps_the_distance_else_the_clearest():
    # A channel |y| < 72 with a post dead ahead: straight hits the post, the hard turns keep
    # 28.5 m. Asking for 25 m, the start is a hard turn (the cheapest feasible); asking for
    # 30 m, none is feasible and the start is the clearest (again a hard turn, not straight).
    xs = np.linspace(-50.0, 300.0, 176)
    obs = np.vstack([np.column_stack([xs, np.full_like(xs, 72.0)]), np.column_stack([xs, np.full_like(xs, -72.0)]),
                     [[60.0, 0.0]]])
    guesses = [np.zeros(10), np.full(10, 0.08), np.full(10, -0.08)]
    for need in (25.0, 30.0):
        p = program.ProgramInput(position=np.array([0.0, 0.0]), psi=0.0, speed=2.0, step_s=3.0,
                                 goal=np.array([300.0, 0.0]), obstacles=obs, rate_bound=0.08, weights=CostWeights(),
                                 min_distance=need)
        assert program.clearance(guesses[0], p) < 1.0 and program.clearance(guesses[1], p) == pytest.approx(28.5, abs=0.1)
        res = program.solve(p, guesses, max_iterations=20)
        assert res.initial_cost == pytest.approx(program.evaluate(guesses[1], p)[0])


def test_batch_costs_and_clearances_match_one_at_a_time():
    rng = np.random.default_rng(4)
    rates = rng.uniform(-0.08, 0.08, (6, 10))
    obs = rng.uniform(0, 80, (40, 2))
    args = (np.array([0.0, 0.0]), 0.3, 2.0, 3.0)
    costs, clear = prediction.costs_and_clearances(rates, *args, np.array([60.0, 20.0]), obs, CostWeights())
    for k, r in enumerate(rates):
        assert costs[k] == pytest.approx(prediction.cost_and_gradient(r, *args, np.array([60.0, 20.0]), obs,
                                                                       CostWeights())[0])
        assert clear[k] == pytest.approx(prediction.distance_constraint(r, *args, obs)[0].min())
    empty, inf = prediction.costs_and_clearances(rates, *args, np.array([60.0, 20.0]), np.zeros((0, 2)), CostWeights())
    assert np.all(np.isinf(inf)) and np.all(np.isfinite(empty))


def test_escape_clearance_by_hand():
    # Straight for 30 s at 2 m/s from the origin: the end (60, 0), heading +x; the left
    # circle is centred (60, 25), the right one (60, -25). A point at (60, 60) is 35 - 25 =
    # 10 m from the left circle and 85 - 25 = 60 m from the right one: the room to turn is
    # the larger, 60 m.
    rates = np.zeros((1, 10))
    d = prediction.escape_clearances(rates, (0.0, 0.0), 0.0, 2.0, 3.0, 25.0, np.array([[60.0, 60.0]]),
                                     n_points=360)
    assert d[0] == pytest.approx(60.0, abs=0.05)
    assert np.isinf(prediction.escape_clearances(rates, (0.0, 0.0), 0.0, 2.0, 3.0, 25.0, np.zeros((0, 2))))[0]


@pytest.mark.parametrize("seed", [0, 1, 2, 3])
def test_the_fused_evaluation_matches_its_parts(seed):
    rng = np.random.default_rng(seed)
    r = rng.uniform(-0.08, 0.08, 10)
    obs = rng.uniform(0, 60, (50, 2)) if seed else np.zeros((0, 2))
    pos, psi0, u, h, goal, w = np.array([3.0, -2.0]), 0.3, 2.0, 3.0, np.array([60.0, 20.0]), CostWeights()
    (J, grad), (d, jac) = prediction.cost_constraint_and_gradients(r, pos, psi0, u, h, goal, obs, w)
    ro = prediction.rollout(r, pos, psi0, u, h)
    dn, dgrad = prediction.nearest_distances(ro.points, obs)
    assert d == pytest.approx(dn)
    if len(obs):
        assert jac == pytest.approx(prediction.row_jacobian(dgrad, ro, h))
    costs, _ = prediction.costs_and_clearances(r[None], pos, psi0, u, h, goal, obs, w)
    assert J == pytest.approx(costs[0])
    eps = 1e-6
    fd = [(prediction.cost_constraint_and_gradients(r + eps * e, pos, psi0, u, h, goal, obs, w)[0][0] - J) / eps
          for e in np.eye(10)]
    assert grad == pytest.approx(np.array(fd), rel=1e-3, abs=1e-5)


def test_turning_circle_clearances_by_hand():
    # At the origin heading +y: the left circle is centred (-25, 0), the right (25, 0). A
    # point at (-60, 0) is 35 - 25 = 10 m from the left circle and 85 - 25 = 60 m from the right.
    d = prediction.turning_circle_clearances([[0.0, 0.0]], [0.5 * np.pi], 25.0, np.array([[-60.0, 0.0]]),
                                             n_points=360)
    assert d[0] == pytest.approx([10.0, 60.0], abs=0.05)
    assert np.isinf(prediction.turning_circle_clearances([[0.0, 0.0]], [0.0], 25.0, np.zeros((0, 2)))).all()


def test_longest_clear_prefers_the_plan_that_keeps_the_distance_longest():
    d = np.array([[30.0, 26.0, 10.0, 40.0],     # keeps 25 m for 2 steps
                  [24.0, 50.0, 50.0, 50.0],     # for none, however wide later
                  [30.0, 28.0, 27.0, 12.0],     # for 3
                  [30.0, 29.0, 26.0, 20.0]])    # for 3 too, and comes less close: this one
    assert prediction.longest_clear(d, 25.0) == 3
    assert prediction.longest_clear(d[:3], 25.0) == 2
    assert prediction.longest_clear(np.full((2, 3), 30.0) + [[0.0], [1.0]], 25.0) == 1   # all clear: the wider


# -- the current (beyond the paper) ------------------------------------------------------

def test_a_current_carries_the_predicted_points_by_hand():
    """Straight ahead at 2 m/s, 3 s steps, water at (0, 0.5) m/s: p_k = (6 k, 1.5 k)."""
    ro = prediction.rollout(np.zeros(4), (0.0, 0.0), 0.0, 2.0, 3.0, drift=(0.0, 0.5))
    np.testing.assert_allclose(ro.points, [[6.0 * k, 1.5 * k] for k in range(1, 5)])
    psi, batch = prediction.batch_rollout(np.zeros((2, 4)), (0.0, 0.0), 0.0, 2.0, 3.0, drift=(0.0, 0.5))
    np.testing.assert_allclose(batch[1], ro.points)


def test_ground_speed_along_a_held_course_by_hand():
    """2 m/s through water moving north at 1 m/s. East: crab into the 1 m/s cross flow,
    sqrt(4 - 1) over ground; north: 2 + 1; south: 2 - 1. v(c) = sqrt(4 - cos^2 c) + sin c,
    so dv/dc = cos c sin c / sqrt(4 - cos^2 c) + cos c: 1 going east, -1 going west, 0 north."""
    v, dv = prediction.ground_speed(np.array([0.0, math.pi / 2, math.pi, -math.pi / 2]), 2.0, (0.0, 1.0))
    np.testing.assert_allclose(v, [math.sqrt(3.0), 3.0, math.sqrt(3.0), 1.0])
    np.testing.assert_allclose(dv, [1.0, 0.0, -1.0, 0.0], atol=1e-12)
    # A cross flow no heading can hold is taken at 0.995 u.
    v, dv = prediction.ground_speed(np.array([0.0]), 2.0, (0.0, 3.0))
    assert v[0] == pytest.approx(0.2) and dv[0] == pytest.approx(3.0)


def test_a_held_course_keeps_the_line_where_the_drift_carries_the_points_off_it():
    """Straight east at 2 m/s, 3 s steps, water at (0, 0.5) m/s: held, the points stay on the
    x axis, sqrt(4 - 0.25) * 3 m apart; carried, they drift 1.5 m north a step."""
    water = prediction.HeldCourse(np.array([0.0, 0.5]))
    ro = prediction.rollout(np.zeros(4), (0.0, 0.0), 0.0, 2.0, 3.0, drift=water)
    np.testing.assert_allclose(ro.points, [[3.0 * math.sqrt(3.75) * k, 0.0] for k in range(1, 5)], atol=1e-12)
    _, batch = prediction.batch_rollout(np.zeros((2, 4)), (0.0, 0.0), 0.0, 2.0, 3.0, drift=water)
    np.testing.assert_allclose(batch[1], ro.points)
    # In still water the held course is the paper's prediction.
    r = np.array([0.05, -0.02, 0.08, 0.0])
    np.testing.assert_allclose(prediction.rollout(r, (1.0, 2.0), 0.4, 2.0, 3.0, prediction.HeldCourse(np.zeros(2))).points,
                               prediction.rollout(r, (1.0, 2.0), 0.4, 2.0, 3.0).points)


def test_the_jacobian_of_a_held_course_matches_finite_differences():
    rng = np.random.default_rng(4)
    r, water = rng.uniform(-0.08, 0.08, 8), prediction.HeldCourse(np.array([0.3, -0.4]))
    ro = prediction.rollout(r, (3.0, -1.0), 0.7, 2.0, 3.0, water)
    eps = 1e-6
    fd = np.stack([(prediction.rollout(r + e, (3.0, -1.0), 0.7, 2.0, 3.0, water).points
                    - prediction.rollout(r - e, (3.0, -1.0), 0.7, 2.0, 3.0, water).points) / (2 * eps)
                   for e in np.eye(8) * eps], axis=1)                                    # (k, j, xy)
    full = prediction.point_jacobian(ro, 3.0)
    np.testing.assert_allclose(full, fd, atol=1e-6)
    g = rng.normal(size=(8, 2))
    assert prediction.contract_points(g, ro, 3.0) == pytest.approx(np.einsum("kd,kjd->j", g, full))


@pytest.mark.parametrize("seed", [0, 1])
@pytest.mark.parametrize("held", [False, True], ids=["drift", "held_course"])
def test_gradients_with_a_current_match_finite_differences_and_the_slow_path(seed, held):
    rng = np.random.default_rng(seed)
    r = rng.uniform(-0.08, 0.08, 10)
    obs = rng.uniform(0, 60, (50, 2))
    drift = prediction.HeldCourse(np.array([0.3, -0.4])) if held else np.array([0.3, -0.4])
    args = (np.array([0.0, 0.0]), 0.3, 2.0, 3.0, np.array([60.0, 20.0]), obs, CostWeights())
    (J, g), (d, jac) = prediction.cost_constraint_and_gradients(r, *args, drift)
    eps = 1e-6
    num_g = [(prediction.cost_and_gradient(r + e, *args, drift)[0]
              - prediction.cost_and_gradient(r - e, *args, drift)[0]) / (2 * eps) for e in np.eye(10) * eps]
    assert g == pytest.approx(num_g, rel=1e-5, abs=1e-5)
    slow, slow_jac = prediction.distance_constraint(r, *args[:4], obs, drift)
    assert d == pytest.approx(slow) and jac == pytest.approx(slow_jac)
    assert not np.allclose(d, prediction.cost_constraint_and_gradients(r, *args)[1][0])   # the current matters
    costs, clear = prediction.costs_and_clearances(r[None], *args, drift)
    assert costs[0] == pytest.approx(J) and clear[0] == pytest.approx(d.min())


def test_a_result_equal_to_its_start_but_a_ulp_dearer_is_kept(monkeypatch):
    """The solver may hand back its feasible start, unconverged; recomputed, its cost can
    come out one rounding step above the start's. That is no worse (status 1), not a
    failure that sends the planner to its fallbacks. (The recomputed cost is forced to the
    start's plus one ulp here.)"""
    p = program.ProgramInput(position=np.zeros(2), psi=0.0, speed=2.0, step_s=3.0, goal=np.array([100.0, 0.0]),
                             obstacles=np.array([[60.0, 40.0]]), rate_bound=0.08, weights=CostWeights(),
                             min_distance=25.0)
    start = np.zeros(10)
    cost = float(prediction.costs_and_clearances(start[None], p.position, p.psi, p.speed, p.step_s, p.goal,
                                                 p.obstacles, p.weights)[0][0])
    monkeypatch.setattr(program, "evaluate", lambda r, q: (np.nextafter(cost, np.inf), None))
    result = program.solve(p, [start], max_iterations=1)
    assert not result.success and result.cost > cost
    assert result.status == 1


def test_turn_lag_by_hand_and_against_the_ode():
    """tau = h: a = e^-1, beta = 1 - e^-1; rbar_0 = r_0 + beta (rho_0 - r_0), and rho_1 =
    a rho_0 + (1 - a) r_0 enters rbar_1. Both against the lag ODE integrated finely."""
    a = math.exp(-1.0)
    beta = 1.0 - a
    lag = prediction.TurnLag.of(3.0, 3.0, 2, 0.05)
    assert lag.matrix == pytest.approx(np.array([[1 - beta, 0.0], [beta * (1 - a), 1 - beta]]))
    assert lag.offset == pytest.approx([beta * 0.05, beta * a * 0.05])
    commands = np.array([-0.08, 0.02, 0.06, 0.0])
    lag = prediction.TurnLag.of(2.0, 3.0, 4, 0.05)
    rho, dt, mean = 0.05, 1e-4, []
    for r in commands:                          # d rho / dt = (r - rho) / tau, each step's mean
        total = 0.0
        for _ in range(int(round(3.0 / dt))):
            rho += dt * (r - rho) / 2.0
            total += rho * dt
        mean.append(total / 3.0)
    assert lag.flown(commands) == pytest.approx(mean, abs=1e-5)
    assert lag.flown(np.array([commands, commands])) == pytest.approx(np.array([mean, mean]), abs=1e-5)
    assert np.array_equal(prediction.flown_rates(commands, None), commands)     # no lag: the paper's rates


def test_the_program_through_a_turn_lag_has_the_gradients_of_its_flown_rates():
    rng = np.random.default_rng(4)
    r = rng.uniform(-0.08, 0.08, 10)
    obs = rng.uniform(0, 60, (50, 2))
    p = program.ProgramInput(position=np.zeros(2), psi=0.3, speed=2.0, step_s=3.0, goal=np.array([60.0, 20.0]),
                             obstacles=obs, rate_bound=0.08, weights=CostWeights(), min_distance=5.0,
                             lag=prediction.TurnLag.of(2.5, 3.0, 10, -0.06))
    (J, g), (d, jac) = program.cost_and_constraint(r, p)
    eps = 1e-6
    num_g = [(program.evaluate(r + e, p)[0] - program.evaluate(r - e, p)[0]) / (2 * eps) for e in np.eye(10) * eps]
    assert g == pytest.approx(num_g, rel=1e-5, abs=1e-5)
    num_jac = np.array([(program.cost_and_constraint(r + e, p)[1][0] - program.cost_and_constraint(r - e, p)[1][0])
                        / (2 * eps) for e in np.eye(10) * eps]).T
    assert jac == pytest.approx(num_jac, abs=1e-6)
    # The lag only delays the turn: the flown plan is the prediction's, and it turns less at first.
    assert J == pytest.approx(prediction.cost_and_gradient(p.lag.flown(r), np.zeros(2), 0.3, 2.0, 3.0, p.goal, obs,
                                                           p.weights)[0])
    turn = np.full(10, 0.08)
    flown = p.lag.flown(turn)
    assert flown[0] < 0.0 < flown[1] < flown[2] < 0.08      # still turning the other way over step 0


@pytest.mark.parametrize("seed", [0, 1, 2])
def test_clearance_is_the_least_of_the_constraints_distances(seed):
    # clearance() measures the predicted points without the Jacobian: the same distances,
    # bit for bit, as the constraint's, with a current and with movers (closer than the posts).
    rng = np.random.default_rng(seed)
    r = rng.uniform(-0.08, 0.08, 10)
    obs = rng.uniform(0, 60, (50, 2))
    movers = np.concatenate([rng.uniform(0, 60, (2, 10, 2)), np.full((2, 10, 1), 5.0)], axis=2)
    for drift, mv in ((None, None), (np.array([0.2, -0.3]), None), (None, movers)):
        p = program.ProgramInput(position=np.array([0.0, 0.0]), psi=0.3, speed=2.0, step_s=3.0,
                                 goal=np.array([60.0, 20.0]), obstacles=obs, rate_bound=0.08, weights=CostWeights(),
                                 min_distance=25.0, drift=drift, movers=mv)
        d, _ = prediction.distance_constraint(r, p.position, p.psi, p.speed, p.step_s, obs, drift, mv)
        assert program.clearance(r, p) == float(d.min())
    assert program.clearance(r, dc.replace(p, obstacles=np.zeros((0, 2)), movers=None)) == math.inf
