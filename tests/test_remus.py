"""The REMUS-class 3-DOF model (vehicle.remus): scaling, its steady turn, the autopilot, the plant."""

from __future__ import annotations

import dataclasses as dc
import math

import numpy as np
import pytest

from pgoa_drake.cli import main
from pgoa_drake.config import AuvConfig, RemusModel
from pgoa_drake.experiments.scenario import load_scenario
from pgoa_drake.experiments.simulation import run_episode
from pgoa_drake.systems.auv_plant import AuvPlant
from pgoa_drake.vehicle import remus

AUV = dc.replace(AuvConfig(), model=RemusModel())
MODEL = AUV.model
DYN = remus.RemusDynamics.of(AUV, MODEL)


def test_froude_scaling_multiplies_a_kg_m_k_coefficient_by_the_length_ratio_to_3_plus_k():
    same = remus.scaled_coefficients(MODEL, MODEL.reference_length)
    assert same["y_uv"] == pytest.approx(-28.6) and same["n_rdot"] == pytest.approx(-4.88)
    double = remus.scaled_coefficients(MODEL, 2.0 * MODEL.reference_length)
    assert double["x_uu"] == pytest.approx(-1.62 * 4.0)        # kg/m: 2^2
    assert double["y_vdot"] == pytest.approx(-35.5 * 8.0)      # kg: 2^3
    assert double["n_ur"] == pytest.approx(-2.0 * 16.0)        # kg m: 2^4
    assert double["izz"] == pytest.approx(3.45 * 32.0)         # kg m^2: 2^5


def _steady_turn_of_the_source(delta: float, u: float) -> tuple[float, float]:
    """(v, r) where Prestero's sway and yaw equations (written out here from the thesis, at
    1.33 m) balance at surge u and fin delta: Newton's method from a small turn the fin's way."""
    m = 30.48
    def forces(v, r):
        y = -1310.0 * v * abs(v) + 0.632 * r * abs(r) - 28.6 * u * v + (5.22 - m) * u * r + 9.64 * u * u * delta
        n = -3.18 * v * abs(v) - 94.0 * r * abs(r) - 24.0 * u * v - 2.0 * u * r - 6.15 * u * u * delta
        return np.array([y, n])
    x = np.array([0.01, -0.1 * math.copysign(1.0, delta)])
    for _ in range(50):
        f = forces(*x)
        jac = np.column_stack([(forces(*(x + h)) - f) / 1e-7 for h in np.eye(2) * 1e-7])
        x = x - np.linalg.solve(jac, f)
    return float(x[0]), float(x[1])


def test_the_steady_turn_at_full_fin_is_the_sources_and_4_75_lengths_in_radius():
    """Fin held at max_fin_deg: the model's steady turn is where the source's equations
    balance (Froude scaling: the radius in lengths is the 1.33 m vehicle's), 4.75 lengths in
    radius, inside the paper's R_turn = 5 l_o; a narrower fin limit that cannot turn on
    R_turn is refused."""
    v_src, r_src = _steady_turn_of_the_source(math.radians(MODEL.max_fin_deg), 1.5)
    source_lengths = math.hypot(1.5, v_src) / abs(r_src) / MODEL.reference_length
    radius = remus.full_fin_turn_radius(DYN)
    assert radius / AUV.length == pytest.approx(source_lengths, rel=1e-4)
    assert radius / AUV.length == pytest.approx(4.75, abs=0.01)
    assert remus.unflyable_reason(AUV, MODEL) is None
    assert "turns on 29.6 m, wider than auv.min_turn_radius (25 m)" in remus.unflyable_reason(
        AUV, dc.replace(MODEL, max_fin_deg=6.0))


def test_the_hull_alone_is_unstable_and_the_autopilot_makes_it_stable():
    """Prestero's coefficients give a directionally unstable hull (the Munk moment N_uv):
    without the autopilot's feedback a linear eigenvalue is positive; with it all are negative."""
    assert remus.unflyable_reason(AUV, MODEL) is None
    open_loop = dc.replace(MODEL, rate_gain=0.0, rate_integral_gain=0.0)
    assert "real part 0.176" in remus.unflyable_reason(AUV, open_loop)
    assert np.linalg.eigvals(DYN.linear_sway_yaw(2.0)).real.max() < 0.0


def _run(r_cmd: float, seconds: float, u: float = 2.0, state=None) -> np.ndarray:
    s = np.array([0.0, 0.0, 0.0, u, 0.0, 0.0, 0.0, 0.0]) if state is None else np.asarray(state, float)
    out = []
    for _ in range(int(round(seconds / AUV.dt))):
        s = remus.step(s, r_cmd, u, DYN)
        out.append(s)
    return np.array(out)


def test_a_rate_step_settles_within_3_s_with_under_10_percent_overshoot():
    r_cmd = 0.5 * 2.0 / AUV.min_turn_radius
    r = _run(r_cmd, 60.0)[:, 5]
    t = AUV.dt * np.arange(1, len(r) + 1)
    assert t[np.argmax(r >= 0.9 * r_cmd)] <= 3.0
    assert r.max() <= 1.1 * r_cmd
    assert r[-1] == pytest.approx(r_cmd, rel=1e-4)


@pytest.mark.parametrize("speed", [AUV.cruise_speed, AUV.avoidance_speed])
def test_the_models_heading_gain_settles_heading_steps_with_little_overshoot(speed):
    """RemusModel.heading_gain (1.0, the kinematic vehicle's): the fin's short lag leaves at
    most 2.2 deg of overshoot on heading steps of 10-90 deg, and no sustained swing."""
    from pgoa_drake.vehicle.heading_loop import step_response

    for step_deg in (10.0, 30.0, 90.0):
        r = step_response(AUV, AUV.model.heading_gain, speed, step_deg)
        assert r.overshoot_deg <= 2.5 and r.swing_deg <= 0.1, step_deg


@pytest.mark.parametrize("u", [1.0, 2.0, 3.5])
def test_the_planners_full_rate_turn_on_r_turn_is_flown_inside_the_fin_limit(u):
    """A full turn at the bound the planners use (u / R_turn) is flown on R_turn, the fin short of
    its limit (the fin saturation is chosen so: RemusModel.max_fin_deg)."""
    late = _run(10.0, 120.0, u)[-300:]
    # The turn costs surge speed (X_vr v r), and the bound is that of the speed flown.
    assert late[:, 3] == pytest.approx(u, rel=0.05)
    assert late[:, 5] == pytest.approx(late[:, 3] / AUV.min_turn_radius, rel=1e-3)
    assert np.abs(np.degrees(late[:, 6])).max() < MODEL.max_fin_deg
    x, y = late[:, 0], late[:, 1]
    (a, b, c), *_ = np.linalg.lstsq(np.column_stack([2 * x, 2 * y, np.ones_like(x)]), x * x + y * y, rcond=None)
    assert math.sqrt(c + a * a + b * b) == pytest.approx(AUV.min_turn_radius, rel=0.03)


def test_the_autopilot_holds_a_straight_course_from_a_disturbance():
    s = _run(0.0, 120.0, state=[0.0, 0.0, 0.0, 2.0, 0.05, 0.02, 0.0, 0.0])[-1]
    assert abs(s[5]) < 1e-6 and abs(s[4]) < 1e-6


def test_plant_through_context_steps_as_the_model():
    """(Its drift with a uniform current is tested with the other models, test_currents.py.)"""
    plant = AuvPlant(AUV, initial_state=(1.0, 2.0, 0.0, 2.0), in_current=True)
    ctx = plant.CreateDefaultContext()
    plant.GetInputPort("heading_rate_cmd").FixValue(ctx, [0.05])
    plant.GetInputPort("speed_cmd").FixValue(ctx, [2.0])
    plant.GetInputPort("water_velocity").FixValue(ctx, [0.0, 0.0])
    for _ in range(10):
        ctx.SetDiscreteState(plant.EvalUniquePeriodicDiscreteUpdate(ctx))
    expected = _run(0.05, 1.0, state=[1.0, 2.0, 0.0, 2.0, 0.0, 0.0, 0.0, 0.0])[-1]
    np.testing.assert_allclose(plant.GetOutputPort("state").Eval(ctx), expected[:4])
    np.testing.assert_allclose(plant.GetOutputPort("steering").Eval(ctx), expected[4:])


def test_an_unstable_remus_model_is_refused_in_one_line(tmp_path, capsys):
    path = tmp_path / "s.yaml"
    path.write_text("mission:\n  - {position: [500.0, 0.0]}\n"
                    "auv: {model: !RemusModel {rate_gain: 0, rate_integral_gain: 0}}\n")
    assert main(["run", str(path)]) == 2
    err = capsys.readouterr().err.strip()
    assert err.startswith(f"error: {path}: auv.model: the autopilot does not make it stable")
    assert "\n" not in err


@pytest.mark.parametrize("name", ["paper_simple_convex", "paper_dense_convex", "paper_vortex"])
def test_the_paper_scenarios_are_reached_on_the_remus_plant(name):
    """PGOA plans with the kinematic bound u / R_turn; the REMUS-class vehicle's sway and lag
    must not cost it D_s - 1 m."""
    scenario = load_scenario(f"scenarios/{name}.yaml")
    ep = run_episode(dc.replace(scenario, auv=dc.replace(scenario.auv, model=RemusModel())))
    assert ep.outcome == "reached"
    assert ep.metrics["min_clearance_m"] >= scenario.auv.safety_distance - 1.0
    assert ep.log["steering"].shape[1] == len(remus.EXTRA_FIELDS)
    assert np.abs(np.degrees(ep.log["steering"][:, 2])).max() <= MODEL.max_fin_deg + 1e-9
