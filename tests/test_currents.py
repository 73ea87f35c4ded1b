"""Ocean current fields (world.currents), the OceanCurrent system and the plant in a current."""

from __future__ import annotations

import dataclasses as dc
import math

import numpy as np
import pytest

from pgoa_drake.config import AuvConfig, KinematicModel, NomotoModel, RemusModel
from pgoa_drake.experiments.scenario import load_scenario, parse_scenario, resolve_scenario
from pgoa_drake.experiments.simulation import build_diagram, run_episode
from pgoa_drake.systems.auv_plant import AuvPlant
from pgoa_drake.systems.ocean_current import OceanCurrent
from pgoa_drake.world.currents import (LAMB_OSEEN_PEAK, EddyCurrent, ShearCurrent, TidalCurrent, UniformCurrent,
                                       peak_speed, water_velocity)

P = np.array([[0.0, 0.0], [100.0, 50.0]])


def test_uniform_is_the_same_everywhere():
    np.testing.assert_allclose(water_velocity([UniformCurrent([0.3, -0.1])], P, 7.0), [[0.3, -0.1]] * 2)


def test_shear_grows_across_the_flow():
    # Flow to +y (90 deg); across it, to its left, is -x: at x = -100 the speed is 0.2 + 1e-3 * 100.
    shear = ShearCurrent(origin=[0.0, 0.0], direction_deg=90.0, speed=0.2, shear_rate=1e-3)
    v = water_velocity([shear], np.array([[0.0, 500.0], [-100.0, 0.0], [100.0, 0.0]]), 0.0)
    np.testing.assert_allclose(v, [[0.0, 0.2], [0.0, 0.3], [0.0, 0.1]], atol=1e-12)
    assert peak_speed([shear], (-1000.0, -1000.0, 1000.0, 1000.0)) == pytest.approx(1.2)


def test_eddy_is_lamb_oseen():
    eddy = EddyCurrent(centre=[10.0, 20.0], circulation=2.0 * math.pi * 100.0, core_radius=50.0)
    # At r = 50 (east of the centre): v_theta = Gamma / (2 pi r) (1 - e^-1) = 2 (1 - e^-1), northwards.
    v = water_velocity([eddy], np.array([[60.0, 20.0]]), 0.0)[0]
    np.testing.assert_allclose(v, [0.0, 2.0 * (1.0 - math.exp(-1.0))], atol=1e-12)
    # Far out, the 1/r field of a point vortex; at the centre, still water.
    far = water_velocity([eddy], np.array([[10.0, 1020.0]]), 0.0)[0]
    np.testing.assert_allclose(far, [-0.1, 0.0], atol=1e-9)
    np.testing.assert_allclose(water_velocity([eddy], np.array([[10.0, 20.0]]), 0.0)[0], [0.0, 0.0])
    # The peak speed is where Lamb-Oseen puts it.
    r = np.linspace(1.0, 200.0, 20000)
    speed = np.hypot(*water_velocity([eddy], np.column_stack([10.0 + r, np.full_like(r, 20.0)]), 0.0).T)
    assert r[speed.argmax()] == pytest.approx(LAMB_OSEEN_PEAK * 50.0, rel=1e-3)
    assert peak_speed([eddy], (0, 0, 1, 1)) == pytest.approx(speed.max(), rel=1e-3)


def test_tide_turns_round_its_ellipse():
    tide = TidalCurrent(amplitude=0.4, direction_deg=0.0, minor_ratio=0.5, period_s=1000.0, phase_deg=0.0)
    np.testing.assert_allclose(water_velocity([tide], P[:1], 0.0)[0], [0.4, 0.0], atol=1e-12)     # flood
    np.testing.assert_allclose(water_velocity([tide], P[:1], 250.0)[0], [0.0, 0.2], atol=1e-12)   # turning CCW
    np.testing.assert_allclose(water_velocity([tide], P[:1], 500.0)[0], [-0.4, 0.0], atol=1e-12)  # ebb


def test_fields_add_up():
    fields = [UniformCurrent([0.1, 0.0]), TidalCurrent(amplitude=0.2, direction_deg=90.0)]
    np.testing.assert_allclose(water_velocity(fields, P, 0.0), [[0.1, 0.2]] * 2, atol=1e-12)
    assert peak_speed(fields, (0, 0, 1, 1)) == pytest.approx(0.3)


def test_ocean_current_system_through_context():
    system = OceanCurrent([TidalCurrent(amplitude=0.4, period_s=1000.0), EddyCurrent([0.0, 0.0], 1000.0, 50.0)])
    context = system.CreateDefaultContext()
    system.GetInputPort("state").FixValue(context, [50.0, 0.0, 1.0, 2.0])
    context.SetTime(500.0)
    expected = water_velocity(system.fields, np.array([50.0, 0.0]), 500.0)
    np.testing.assert_allclose(system.GetOutputPort("water_velocity").Eval(context), expected)


@pytest.mark.parametrize("model", [KinematicModel(), NomotoModel(), RemusModel()], ids=["kinematic", "nomoto", "remus"])
def test_plant_drifts_with_a_uniform_current_against_the_closed_form(model):
    """Zero speed, zero turn: the AUV moves with the water, x(t) = x0 + c t, on every model."""
    cfg = AuvConfig(model=model)
    plant = AuvPlant(cfg, initial_state=(1.0, 2.0, 0.3, 0.0), in_current=True)
    context = plant.CreateDefaultContext()
    plant.GetInputPort("heading_rate_cmd").FixValue(context, [0.0])
    plant.GetInputPort("speed_cmd").FixValue(context, [0.0])
    plant.GetInputPort("water_velocity").FixValue(context, [0.25, -0.5])
    for _ in range(40):
        context.SetDiscreteState(plant.EvalUniquePeriodicDiscreteUpdate(context))
    np.testing.assert_allclose(plant.GetOutputPort("state").Eval(context), [1.0 + 0.25 * 4.0, 2.0 - 0.5 * 4.0, 0.3, 0.0],
                               atol=1e-12)


def test_still_water_adds_no_system():
    scenario = resolve_scenario(load_scenario("scenarios/paper_simple_convex.yaml"))
    built = build_diagram(scenario)
    assert "current" not in built.systems and not built.systems["auv"].HasInputPort("water_velocity")


def test_an_episode_in_a_current_logs_the_water_velocity():
    text = """
start: {position: [500.0, 500.0], psi_deg: 0.0}
mission:
  - {position: [1500.0, 500.0]}
duration: 30.0
current:
  - !UniformCurrent {velocity: [0.0, 0.3]}
  - !EddyCurrent {centre: [600.0, 900.0], circulation: 2000.0, core_radius: 100.0}
"""
    scenario = parse_scenario(text)
    ep = run_episode(scenario)
    assert "water_velocity" in ep.log
    expected = water_velocity(scenario.current, ep.log["state"][:, :2], 0.0)
    np.testing.assert_allclose(ep.log["water_velocity"], expected, atol=1e-9)
    assert ep.log["state"][-1, 1] > 500.0 + 0.5 * 0.3 * 30.0       # carried north by the current


def test_the_current_round_trips_through_yaml():
    from pgoa_drake.experiments.scenario import dump_scenario

    scenario = parse_scenario("start: {position: [180.0, 180.0]}\nmission:\n  - {position: [1800.0, 1800.0]}\n"
                              "current:\n  - !ShearCurrent {direction_deg: 45.0, speed: 0.2, shear_rate: 1.0e-4}\n"
                              "  - !TidalCurrent {amplitude: 0.3}\n")
    assert parse_scenario(dump_scenario(scenario)) == scenario
    assert [type(c) for c in scenario.current] == [ShearCurrent, TidalCurrent]
    assert dc.asdict(scenario.current[1])["period_s"] == pytest.approx(44_712.0)


def test_pgoa_keeps_the_safety_distance_in_the_vortex_centre_in_a_current():
    """The family the held-out current run found (vortex 1017, 1049: 19-20 m): a loop in the
    spiral's centre with the water pushing the AUV at the inner arm. On tuning seed 3 at
    0.5 m/s the still-water prediction passed the arm at 17.1 m; carrying the predicted points
    by the estimated current (the default) keeps D_s - 1 m. Since the astern side's test
    (`route_astern_deg`) the loop no longer comes about on this seed (the still-water
    prediction keeps 36 m), so the contrast is made on the route's side as before it."""
    from pgoa_drake.experiments import bench

    job = bench.make_jobs(["vortex"], ["pgoa"], [3], bench.scenarios_dir(None))[0]
    scenario = bench.conditioned_job_scenario(bench.Conditions({}, 0.5), job)
    assert scenario.planner.predict_current
    episode = run_episode(scenario)
    assert episode.outcome == "reached"
    assert episode.metrics["min_clearance_m"] >= scenario.auv.safety_distance - 1.0
    before = dc.replace(scenario, planner=dc.replace(scenario.planner, route_astern_deg=None))
    predicted = run_episode(before)
    assert predicted.metrics["min_clearance_m"] >= scenario.auv.safety_distance - 1.0
    still_prediction = run_episode(dc.replace(before, planner=dc.replace(before.planner, predict_current=False)))
    assert still_prediction.metrics["min_clearance_m"] < scenario.auv.safety_distance - 1.0
    # Holding the planned course over ground, at the speed the water gives along it, keeps it too.
    held = run_episode(dc.replace(scenario, planner=dc.replace(scenario.planner, current_model="course")))
    assert held.outcome == "reached"
    assert held.metrics["min_clearance_m"] >= scenario.auv.safety_distance - 1.0
