"""The predictive program of PGOA (Eq 28 with the constraints of Sec 4.3.2) as a Drake
``MathematicalProgram``, solved with SNOPT (default) or IPOPT.

Variables: the heading rates r_0 .. r_{N-1} (see :mod:`.prediction`). Constraints:
(a) |r_k| <= min(u / R_min, 35 deg/s) (turn rate and R >= R_min in one bound);
(b) every predicted point keeps the safety distance from the remembered obstacle points
    (relaxed to the current clearance when the AUV is already closer, so the program stays
    feasible and may only open the distance);
(c) R <= R_max on the avoidance side: the first turn is at least as tight as u / R_max.
Cost value and gradient come from one numpy callback, handed to Drake as an AutoDiff
scalar (docs/design.md sec 5); the solver is warm-started and its iterations are capped.

:func:`manoeuvres` are the rate sequences tried as starts and by the emergency fallback:
straight, a constant hard turn either way, and a hard turn for the first k steps then
straight (the turn-away that a constant turn misses when a wall also lies ahead of the
circle).
"""

from __future__ import annotations

import dataclasses as dc
import logging

import numpy as np
from pydrake.autodiffutils import AutoDiffXd, ExtractGradient, ExtractValue, InitializeAutoDiff
from pydrake.solvers import IpoptSolver, MathematicalProgram, SnoptSolver, SolverOptions

from pgoa_drake.planners.pgoa import prediction
from pgoa_drake.planners.pgoa.prediction import CostWeights

SOLVERS = ("snopt", "ipopt")


class _CappedIterationsFilter(logging.Filter):
    """Drop drake's warning for every IPOPT solve stopped by our iteration cap: the cap is
    deliberate and each such solve is counted in planner_diagnostics (status 1 or 2)."""

    def filter(self, record: logging.LogRecord) -> bool:
        return "IPOPT terminated after exceeding the maximum iteration limit" not in record.getMessage()


_DRAKE_LOG = logging.getLogger("drake")
if not any(isinstance(f, _CappedIterationsFilter) for f in _DRAKE_LOG.filters):
    _DRAKE_LOG.addFilter(_CappedIterationsFilter())


@dc.dataclass(frozen=True)
class ProgramInput:
    """Everything one solve needs."""

    position: np.ndarray
    psi: float
    speed: float
    step_s: float
    goal: np.ndarray
    obstacles: np.ndarray
    rate_bound: float
    weights: CostWeights
    min_distance: float
    """Constraint (b): predicted points keep at least this from every obstacle point."""
    first_turn: float = 0.0
    """Constraint (c): side * r_0 >= first_turn (0 = none); side is sign(first_turn_side)."""
    first_turn_side: int = 0
    drift: np.ndarray | None = None
    """The estimated water velocity [m/s] the predicted points are carried by (None: still water)."""
    movers: np.ndarray | None = None
    """(T, N, 3) each tracked moving obstacle's predicted centre and radius at each step's
    time (:mod:`prediction`; None: none)."""
    lag: prediction.TurnLag | None = None
    """The vehicle's turn lag the prediction flies the commanded rates through (None: the
    paper's Eq 3, the commanded rate at once)."""

    @property
    def has_obstacles(self) -> bool:
        return bool(len(self.obstacles)) or (self.movers is not None and bool(len(self.movers)))

    def flown(self, rates: np.ndarray) -> np.ndarray:
        """The rates the prediction flies for the commanded `rates` ((N,) or (G, N))."""
        return prediction.flown_rates(rates, self.lag)


@dc.dataclass(frozen=True)
class ProgramResult:
    rates: np.ndarray
    cost: float
    initial_cost: float
    success: bool
    status: int
    """0 success; 1 not converged (iteration limit) but feasible and no worse than the
    initial guess; 2 failure (infeasible, non-finite, or a throwing solver)."""
    solver: str
    min_distance: float = np.inf
    """Smallest predicted distance to an obstacle point at the returned rates."""


def _with_autodiff(fun):
    """Wrap fun(values) -> (value, gradient) as a Drake cost taking float or AutoDiff arrays."""
    def cost(x):
        if x.dtype == object:
            values = ExtractValue(x)[:, 0]
            value, grad = fun(values)
            return AutoDiffXd(value, grad @ ExtractGradient(x))
        return fun(x)[0]
    return cost


def _constraint_with_autodiff(fun):
    def constraint(x):
        if x.dtype == object:
            values = ExtractValue(x)[:, 0]
            value, jac = fun(values)
            return InitializeAutoDiff(value, jac @ ExtractGradient(x))[:, 0]
        return fun(x)[0]
    return constraint


def evaluate(rates: np.ndarray, p: ProgramInput) -> tuple[float, np.ndarray]:
    """Eq 28 at `rates`: (J, dJ/dr)."""
    return cost_and_constraint(rates, p)[0]


def cost_and_constraint(rates: np.ndarray, p: ProgramInput):
    """((J, dJ/dr), (d, dd/dr)) at the commanded `rates`: the prediction's, through the
    turn lag if `p` has one (:class:`~.prediction.TurnLag`: each gradient row times M)."""
    (cost, grad), (d, jac) = prediction.cost_constraint_and_gradients(
        p.flown(rates), p.position, p.psi, p.speed, p.step_s, p.goal, p.obstacles, p.weights, p.drift, p.movers)
    if p.lag is None:
        return (cost, grad), (d, jac)
    return (cost, grad @ p.lag.matrix), (d, jac @ p.lag.matrix)


class _LastCall:
    """Remembers the last (rates -> result) of a function: the solver asks for the cost and
    the constraints at the same iterate, and each needs the same rollout and distances."""

    def __init__(self, fun):
        self.fun, self.key, self.value = fun, None, None

    def __call__(self, rates):
        key = rates.tobytes()
        if key != self.key:
            self.key, self.value = key, self.fun(rates)
        return self.value


def bounds(p: ProgramInput, n: int) -> tuple[np.ndarray, np.ndarray]:
    """Constraints (a) and (c) as variable bounds."""
    lo, hi = np.full(n, -p.rate_bound), np.full(n, p.rate_bound)
    turn = min(p.first_turn, p.rate_bound)
    if p.first_turn_side > 0 and turn > 0:
        lo[0] = turn
    elif p.first_turn_side < 0 and turn > 0:
        hi[0] = -turn
    return lo, hi


def solve(p: ProgramInput, initial_guesses: list[np.ndarray], *, solver: str = "snopt",
          max_iterations: int = 50) -> ProgramResult:
    """Solve Eq 28 from the best of `initial_guesses` (each clipped to the bounds): the
    cheapest of those that keep the safety distance, or, if none does, the one that comes
    least close.

    A non-converged iterate is kept (status 1) if it is feasible and either no dearer than
    a feasible start or the start was infeasible; otherwise the solve failed (status 2).
    """
    n = len(initial_guesses[0])
    lo, hi = bounds(p, n)
    guesses = [np.clip(np.asarray(g, float), lo, hi) for g in initial_guesses]
    costs, clear = prediction.costs_and_clearances(p.flown(np.array(guesses)), p.position, p.psi, p.speed, p.step_s,
                                                   p.goal, p.obstacles, p.weights, p.drift, p.movers)
    ok = clear >= p.min_distance - FEASIBILITY_TOLERANCE
    k = int(np.flatnonzero(ok)[np.argmin(costs[ok])]) if ok.any() else int(np.argmax(clear))
    x0, initial_cost, start_feasible = guesses[k], float(costs[k]), bool(ok[k])

    prog = MathematicalProgram()
    r = prog.NewContinuousVariables(n, "r")
    prog.AddBoundingBoxConstraint(lo, hi, r)
    both = _LastCall(lambda v: cost_and_constraint(v, p))
    prog.AddCost(_with_autodiff(lambda v: both(v)[0]), r)
    if p.has_obstacles:
        prog.AddConstraint(_constraint_with_autodiff(lambda v: both(v)[1]), np.full(n, p.min_distance),
                           np.full(n, np.inf), r)
    prog.SetInitialGuess(r, x0)

    options = SolverOptions()
    if solver == "snopt":
        impl = SnoptSolver()
        options.SetOption(impl.solver_id(), "Major iterations limit", int(max_iterations))
        options.SetOption(impl.solver_id(), "Major optimality tolerance", 1e-2)
        options.SetOption(impl.solver_id(), "Major feasibility tolerance", 1e-5)
    elif solver == "ipopt":
        impl = IpoptSolver()
        options.SetOption(impl.solver_id(), "max_iter", int(max_iterations))
        options.SetOption(impl.solver_id(), "tol", 1e-2)
        options.SetOption(impl.solver_id(), "print_level", 0)
        options.SetOption(impl.solver_id(), "max_wall_time", 0.2)
    else:
        raise ValueError(f"unknown solver '{solver}' (expected one of {', '.join(SOLVERS)})")
    result = impl.Solve(prog, x0, options)
    rates = np.asarray(result.GetSolution(r), float)
    if not np.all(np.isfinite(rates)):
        return ProgramResult(x0, initial_cost, initial_cost, False, 2, solver, clearance(x0, p))
    rates = np.clip(rates, lo, hi)
    cost = evaluate(rates, p)[0]
    d_min = clearance(rates, p)
    success = bool(result.is_success())
    feasible = d_min >= p.min_distance - FEASIBILITY_TOLERANCE
    if success and feasible:
        return ProgramResult(rates, float(cost), initial_cost, True, 0, solver, d_min)
    # "No worse" up to rounding: the solver may hand back its start, recomputed a ulp dearer.
    no_worse = cost <= initial_cost + COST_TOLERANCE * max(1.0, abs(initial_cost))
    if feasible and (no_worse or not start_feasible):
        return ProgramResult(rates, float(cost), initial_cost, False, 1, solver, d_min)
    return ProgramResult(rates, float(cost), initial_cost, False, 2, solver, d_min)


def manoeuvres(n: int, bound: float, turn_steps=(1, 2, 3, 5)) -> list[np.ndarray]:
    """Straight, hard left and right for the whole horizon, then :func:`turns_then_straight`:
    (n,) rate sequences."""
    return [np.zeros(n), np.full(n, bound), np.full(n, -bound)] + turns_then_straight(n, bound, turn_steps)


def turns_then_straight(n: int, bound: float, turn_steps=(1, 2, 3, 5)) -> list[np.ndarray]:
    """Hard left, then hard right, for the first k steps of each k in `turn_steps` (0 < k <
    n), then straight: (n,) rate sequences."""
    out = []
    for k in turn_steps:
        if 0 < k < n:
            for sign in (1.0, -1.0):
                rates = np.zeros(n)
                rates[:k] = sign * bound
                out.append(rates)
    return out


FEASIBILITY_TOLERANCE = 0.5
"""[m] a predicted point this much inside the safety distance still counts as feasible."""
COST_TOLERANCE = 1e-9
"""A result's cost counts as no worse than its start's up to this share of it (rounding)."""


def clearance(rates: np.ndarray, p: ProgramInput) -> float:
    """Smallest distance from the predicted points at `rates` to an obstacle point."""
    if not p.has_obstacles:
        return np.inf
    # The constraint's distances, without the Jacobian distance_constraint would build.
    _, d = prediction.predicted_distances(p.flown(rates), p.position, p.psi, p.speed, p.step_s, p.obstacles,
                                          p.drift, p.movers)
    return float(d.min())
