"""LOS guidance (Eq 43-46) for geometries whose answer is known by hand."""

import dataclasses as dc
import math

import numpy as np
import pytest

from pgoa_drake.guidance import los as guidance

from pgoa_drake.guidance import vector as guidance_vector
from pgoa_drake.config import AuvConfig, LosConfig
from pgoa_drake.systems.los_guidance import LosGuidance


def test_on_the_path_heads_along_it():
    assert guidance.los_point_heading((30.0, 0.0), (0.0, 0.0), (100.0, 0.0), 20.0) == pytest.approx(0.0)


def test_left_of_the_path_steers_right_by_asin():
    # 10 m left of an eastward path, Delta = 20 m: alpha = asin(0.5) = 30 deg -> psi_d = -30 deg.
    psi = guidance.los_point_heading((50.0, 10.0), (0.0, 0.0), (100.0, 0.0), 20.0)
    assert psi == pytest.approx(-math.pi / 6)


def test_far_from_the_path_heads_perpendicular_to_it():
    psi = guidance.los_point_heading((50.0, -40.0), (0.0, 0.0), (100.0, 0.0), 20.0)
    assert psi == pytest.approx(math.pi / 2)              # eps < -Delta: alpha = -pi/2


def test_degenerate_path_points_at_the_goal():
    psi = guidance.los_point_heading((0.0, 0.0), (5.0, 5.0), (5.0, 5.0), 20.0)
    assert psi == pytest.approx(math.pi / 4)


def test_arc_on_the_circle_is_tangent_in_the_turn_direction():
    # Centre at the origin, R = 50, AUV due east of it: CCW heads north, CW heads south.
    assert guidance.los_arc_heading((50.0, 0.0), (0.0, 0.0), 50.0, +1, 20.0) == pytest.approx(math.pi / 2)
    assert guidance.los_arc_heading((50.0, 0.0), (0.0, 0.0), 50.0, -1, 20.0) == pytest.approx(3 * math.pi / 2)


def test_arc_far_outside_heads_for_the_centre_and_far_inside_away():
    assert guidance.los_arc_heading((200.0, 0.0), (0.0, 0.0), 50.0, +1, 20.0) == pytest.approx(math.pi)
    assert guidance.los_arc_heading((10.0, 0.0), (0.0, 0.0), 50.0, +1, 20.0) == pytest.approx(0.0)


def test_arc_half_delta_outside_blends():
    # eps = +10 = Delta / 2: alpha = acos(0.5) = 60 deg; beta = pi; CCW -> psi_d = 120 deg.
    psi = guidance.los_arc_heading((60.0, 0.0), (0.0, 0.0), 50.0, +1, 20.0)
    assert psi == pytest.approx(math.radians(120))


def test_commands_clamped_and_feed_forward_on_arc():
    auv, los = AuvConfig(), LosConfig(heading_gain=1.0)
    state = np.array([50.0, 0.0, math.pi / 2, 2.0])       # on the circle, heading tangent (CCW)
    g = guidance_vector.arc((0.0, 0.0), 50.0, +1, (0.0, 50.0), 2.0)
    rate, speed = guidance.guidance_commands(state, g, auv, los)
    assert rate == pytest.approx(2.0 / 50.0)               # pure feed-forward u / R
    assert speed == 2.0
    g = guidance_vector.heading(math.pi, 3.5)               # 90 deg error: saturates at u / R_turn
    rate, _ = guidance.guidance_commands(np.array([0, 0, math.pi / 2, 3.5]), g, auv, los)
    assert rate == pytest.approx(3.5 / 25.0)


def test_non_finite_guidance_holds_heading_at_cruise():
    g = guidance_vector.point((np.nan, 0.0), (0.0, 0.0), 3.0)
    assert guidance.guidance_commands(np.array([0, 0, 1.0, 3.0]), g, AuvConfig(), LosConfig()) == (0.0, 3.5)


def test_negative_speed_in_guidance_is_not_passed_on():
    g = guidance_vector.heading(0.0, -2.0)
    assert guidance.guidance_commands(np.array([0, 0, 0.0, 3.0]), g, AuvConfig(), LosConfig())[1] == 0.0


def test_los_guidance_system_through_context():
    system = LosGuidance(AuvConfig(), LosConfig())
    ctx = system.CreateDefaultContext()
    system.GetInputPort("state").FixValue(ctx, [50.0, 10.0, 0.0, 3.5])
    system.GetInputPort("guidance").FixValue(ctx, guidance_vector.point((100.0, 0.0), (0.0, 0.0), 3.5))
    rate = system.GetOutputPort("heading_rate_cmd").Eval(ctx)[0]
    assert rate == pytest.approx(-3.5 / 25.0)               # -30 deg error saturates right turn
    assert system.GetOutputPort("speed_cmd").Eval(ctx)[0] == 3.5


def test_the_heading_gain_is_the_vehicle_models_unless_the_guidance_sets_one():
    """LosConfig.heading_gain None (the default) takes the model's: 1.0 kinematic, 0.3
    Nomoto (tests/test_nomoto.py says why); a number set in the guidance wins."""
    from pgoa_drake.config import NomotoModel

    error = 0.1                                              # rad, small: no saturation
    for auv, los, gain in ((AuvConfig(), LosConfig(), 1.0),
                           (dc.replace(AuvConfig(), model=NomotoModel()), LosConfig(), 0.3),
                           (dc.replace(AuvConfig(), model=NomotoModel()), LosConfig(heading_gain=0.8), 0.8)):
        system = LosGuidance(auv, los)
        ctx = system.CreateDefaultContext()
        system.GetInputPort("state").FixValue(ctx, [0.0, 0.0, 0.0, 3.5])
        system.GetInputPort("guidance").FixValue(ctx, guidance_vector.heading(error, 3.5))
        assert system.GetOutputPort("heading_rate_cmd").Eval(ctx)[0] == pytest.approx(gain * error)


def test_los_speed_needs_only_the_guidance_input():
    """speed_cmd is read off the guidance vector: it evaluates with no state given, and
    does not change when the state does."""
    system = LosGuidance(AuvConfig(), LosConfig())
    ctx = system.CreateDefaultContext()
    system.GetInputPort("guidance").FixValue(ctx, guidance_vector.heading(0.5, 2.0))
    assert system.GetOutputPort("speed_cmd").Eval(ctx)[0] == 2.0
    with pytest.raises(RuntimeError, match="state"):
        system.GetOutputPort("heading_rate_cmd").Eval(ctx)   # the heading law needs the state
    system.GetInputPort("state").FixValue(ctx, [0.0, 0.0, 0.0, 3.5])
    assert system.GetOutputPort("heading_rate_cmd").Eval(ctx)[0] > 0.0    # turn left to 0.5 rad
    assert system.GetOutputPort("speed_cmd").Eval(ctx)[0] == 2.0


# -- integral LOS (beyond the paper) ---------------------------------------------------

def test_ilos_heading_and_integral_rate_by_hand():
    # 3 m left of the x axis, Delta 20, sigma 1, y_int 2: psi_d = -atan(5 / 20).
    psi = guidance.ilos_point_heading((50.0, 3.0), (0.0, 0.0), (100.0, 0.0), 20.0, 1.0, 2.0)
    assert psi == pytest.approx(-math.atan(5.0 / 20.0))
    assert guidance.ilos_integral_rate(3.0, 2.0, 20.0, 1.0) == pytest.approx(20.0 * 3.0 / (25.0 + 400.0))
    # With no integral it is the tangent form of the paper's LOS: the same sign and zero.
    assert guidance.ilos_point_heading((50.0, 0.0), (0.0, 0.0), (100.0, 0.0), 20.0, 1.0, 0.0) == pytest.approx(0.0)


def _track_in_cross_current(law: str, seconds: float = 400.0):
    """Follow the x axis at 2 m/s in a 0.3 m/s current to +y; the cross-track error over time."""
    from pydrake.systems.analysis import Simulator
    from pydrake.systems.framework import DiagramBuilder
    from pydrake.systems.primitives import ConstantVectorSource, LogVectorOutput

    from pgoa_drake.systems.auv_plant import AuvPlant

    auv = AuvConfig()
    builder = DiagramBuilder()
    plant = builder.AddSystem(AuvPlant(auv, (0.0, 0.0, 0.0, 2.0), in_current=True))
    los = builder.AddSystem(LosGuidance(auv, LosConfig(law=law)))
    g = builder.AddSystem(ConstantVectorSource(guidance_vector.point([5000.0, 0.0], [0.0, 0.0], 2.0)))
    water = builder.AddSystem(ConstantVectorSource([0.0, 0.3]))
    builder.Connect(plant.GetOutputPort("state"), los.GetInputPort("state"))
    builder.Connect(g.get_output_port(), los.GetInputPort("guidance"))
    builder.Connect(los.GetOutputPort("heading_rate_cmd"), plant.GetInputPort("heading_rate_cmd"))
    builder.Connect(los.GetOutputPort("speed_cmd"), plant.GetInputPort("speed_cmd"))
    builder.Connect(water.get_output_port(), plant.GetInputPort("water_velocity"))
    log = LogVectorOutput(plant.GetOutputPort("state"), builder, auv.dt)
    diagram = builder.Build()
    sim = Simulator(diagram)
    sim.AdvanceTo(seconds)
    data = log.FindLog(sim.get_context())
    return data.sample_times(), data.data()[1]


def test_ilos_converges_onto_the_path_where_los_keeps_an_offset():
    """Plain LOS settles where asin(eps / Delta) cancels the drift: u sin(alpha) = 0.3, so
    eps = Delta x 0.15 = 3 m to the left, for ever. Integral LOS brings it under 0.2 m."""
    t, y_los = _track_in_cross_current("los")
    _, y_ilos = _track_in_cross_current("ilos")
    late = t > 300.0
    assert np.abs(y_los[late] - 20.0 * 0.3 / 2.0).max() < 0.1
    assert np.abs(y_ilos[late]).max() < 0.2


def test_ilos_integral_resets_on_a_new_segment():
    los = LosGuidance(AuvConfig(), LosConfig(law="ilos"))
    ctx = los.CreateDefaultContext()
    los.GetInputPort("state").FixValue(ctx, [50.0, 3.0, 0.0, 2.0])
    los.GetInputPort("guidance").FixValue(ctx, guidance_vector.point([100.0, 0.0], [0.0, 0.0], 2.0))
    for _ in range(3):
        ctx.SetDiscreteState(los.EvalUniquePeriodicDiscreteUpdate(ctx))
    assert los.integral(ctx) == pytest.approx(3 * 0.1 * 20.0 * 3.0 / 409.0, rel=0.02)
    los.GetInputPort("guidance").FixValue(ctx, guidance_vector.point([100.0, 50.0], [0.0, 0.0], 2.0))
    ctx.SetDiscreteState(los.EvalUniquePeriodicDiscreteUpdate(ctx))
    track = guidance.cross_track((50.0, 3.0), (0.0, 0.0), (100.0, 50.0))
    assert los.integral(ctx) == pytest.approx(0.1 * guidance.ilos_integral_rate(track[1], 0.0, 20.0, 1.0))
