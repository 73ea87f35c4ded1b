"""Configuration dataclasses shared by the algorithms and the systems.

These hold only numbers; they import nothing from Drake so the pure algorithm modules
can use them. Scenario-level structure (obstacles, mission, planner choice) lives in
:mod:`pgoa_drake.experiments.scenario`.
"""


import dataclasses as dc
import math
from typing import ClassVar, Union

from pgoa_drake import limits as lim


@dc.dataclass
class KinematicModel:
    """Eq 1-3: the heading rate follows its command at once (the paper's vehicle)."""

    heading_gain: float = 1.0
    """Gain of the guidance's heading controller on this vehicle, unless
    ``LosConfig.heading_gain`` is set [1/s]. The rate follows its command at once, so the
    heading loop is first order and stable at any gain: 1.0 turns a 10 deg error into a
    10 deg/s command (the code's gain since its start, which every kinematic result uses)."""

    turn_lag_s: float = 0.0
    """The turn lag a planner's prediction assumes on this vehicle, unless the planner sets
    one (``PgoaPlannerConfig.turn_lag_s``) [s]: none, the rate follows its command."""

    BOUNDS: ClassVar[dict] = {"heading_gain": lim.positive(100.0, "1/s"), "turn_lag_s": lim.at_least(0.0, 600.0, "s")}


@dc.dataclass
class NomotoModel:
    """First-order Nomoto steering, T dr/dt + r = K delta, with a rate-limited, saturated
    rudder and an autopilot that turns the heading-rate command into a rudder command
    (beyond the paper; :mod:`pgoa_drake.vehicle.nomoto`). Fitted to Sec 4.2: the rudder goes
    from 0 to 35 deg in 3.5 s, and full rudder turns on ``AuvConfig.min_turn_radius``
    (5 l_o) at any speed, so K = u / (R_turn delta_max). Nomoto's constants scale with
    speed: T = T' l_o / u. The paper's third figure, a 1-1.5 m deviation from the ideal arc,
    fits no T': with a full turn commanded at 2 m/s, the distance to the ideal arc's point at
    the end of the rudder's travel grows with T' only from 0.66 m (T' = 0) to 0.91 m
    (T' = 2), bounded by the ideal arc's own 0.97 m offset from the line (docs/paper_map.md,
    Sec 4.2)."""

    time_constant_prime: float = 0.7
    """T' = T u / l_o [-] (0.7: T = 1.75 s at 2 m/s for a 5 m vehicle; a choice, not a fit)."""
    max_rudder_deg: float = 35.0
    """Rudder saturation [deg] (Sec 4.2)."""
    rudder_rate_deg_s: float = 10.0
    """Rudder rate limit [deg/s] (Sec 4.2: 0 to 35 deg in about 3.5 s)."""
    rate_gain: float = 2.0
    """Autopilot gain on the heading-rate error [-]: delta_cmd = (r_cmd + g (r_cmd - r)) / K,
    so the rate answers with time constant T / (1 + g) while the rudder is not saturated."""
    heading_gain: float = 0.3
    """Gain of the guidance's heading controller on this vehicle, unless
    ``LosConfig.heading_gain`` is set [1/s]. Any heading error above a few degrees saturates
    the rudder, and the rudder takes 7 s from one stop to the other, so the rate lags its
    command by seconds. At the kinematic vehicle's 1.0 the heading loop then limit-cycles:
    held on a fixed heading at 2 m/s it swings by 16.8 deg for ever, and in episodes it
    reversed a full-rate command 46-85 times where the kinematic vehicle did 0-5. 0.3 is the
    largest of 1.0, 0.7, 0.5, 0.4 and 0.3 with which heading steps of 10, 30 and 90 deg, at
    the cruise and at the avoidance speed, settle without overshoot (0.4 overshoots by up to
    2.9 deg; ``tests/test_nomoto.py``)."""
    turn_lag_s: float = 3.0
    """The turn lag a planner's prediction assumes on this vehicle, unless the planner sets
    one (``PgoaPlannerConfig.turn_lag_s``) [s]. The rudder takes 7 s from one stop to the
    other, so a reversed turn is flown seconds late. Of 1.5 and 3 s, tried on Nomoto tuning
    seeds 1-20 of simple, dense and vortex in still water, 3 s kept D_s on all 60 (worst
    25.4 m, against 19.0 m with none and 23.6 m with 1.5 s; docs/results.md)."""

    BOUNDS: ClassVar[dict] = {"time_constant_prime": lim.positive(100.0), "max_rudder_deg": lim.positive(90.0, "deg"),
                              "rudder_rate_deg_s": lim.positive(1000.0, "deg/s"), "rate_gain": lim.at_least(0.0, 100.0),
                              "heading_gain": lim.positive(100.0, "1/s"), "turn_lag_s": lim.at_least(0.0, 600.0, "s")}


@dc.dataclass
class RemusModel:
    """A REMUS-class 3-DOF (surge, sway, yaw) manoeuvring model (beyond the paper;
    :mod:`pgoa_drake.vehicle.remus`). The hydrodynamic coefficients are those of T. Prestero,
    *Verification of a Six-Degree of Freedom Simulation Model for the REMUS Autonomous
    Underwater Vehicle*, MS thesis, MIT/WHOI 2001 (its combined nonlinear coefficients, for a
    vehicle of ``reference_length`` = 1.33 m, centre of gravity on the centre of buoyancy
    in the horizontal plane), Froude-scaled to ``AuvConfig.length``: a coefficient in
    kg m^k is multiplied by (l_o / reference_length)^(3 + k), speeds by the square root of that
    ratio. A heading-rate autopilot (PI on the rate error, per unit of l_o / u) sets the fin,
    which saturates and moves at a limited rate; a speed loop sets the thrust. The model is
    checked when the scenario loads: the autopilot must make its linearised sway-yaw loop
    stable (Prestero's hull alone is not: its Munk moment N_uv makes the linear model
    diverge, and only the cross-flow drag bounds the turn it drifts into), and its full-fin
    turn must be no wider than ``AuvConfig.min_turn_radius``, the turn the planners plan with."""

    reference_length: float = 1.33
    """Length of the vehicle the coefficients are for [m] (Prestero's REMUS)."""
    mass: float = 30.48
    """m [kg]."""
    izz: float = 3.45
    """I_zz [kg m^2]."""
    x_uu: float = -1.62
    """X_u|u|, axial drag [kg/m]."""
    x_udot: float = -0.93
    """X_u., surge added mass [kg]."""
    x_vr: float = 35.5
    """X_vr, added-mass cross term [kg/rad]."""
    x_rr: float = -1.93
    """X_rr, added-mass cross term [kg m/rad]."""
    y_vdot: float = -35.5
    """Y_v., sway added mass [kg]."""
    y_rdot: float = 1.93
    """Y_r., [kg m/rad]."""
    n_vdot: float = 1.93
    """N_v., [kg m]."""
    n_rdot: float = -4.88
    """N_r., yaw added inertia [kg m^2/rad]."""
    y_vv: float = -1310.0
    """Y_v|v|, cross-flow drag [kg/m]."""
    y_rr: float = 0.632
    """Y_r|r|, cross-flow drag [kg m/rad^2]."""
    n_vv: float = -3.18
    """N_v|v|, cross-flow drag [kg]."""
    n_rr: float = -94.0
    """N_r|r|, cross-flow drag [kg m^2/rad^2]."""
    y_uv: float = -28.6
    """Y_uv, body and fin lift [kg/m]."""
    y_ur: float = 5.22
    """Y_ur, added-mass cross term and fin lift [kg/rad]."""
    n_uv: float = -24.0
    """N_uv, body and fin lift and Munk moment [kg]."""
    n_ur: float = -2.0
    """N_ur, added-mass cross term and fin lift [kg m/rad]."""
    y_uu_fin: float = 9.64
    """Y_uu delta_r, fin lift [kg/(m rad)]."""
    n_uu_fin: float = -6.15
    """N_uu delta_r, fin moment [kg/rad]."""
    max_fin_deg: float = 12.0
    """Fin saturation [deg]. A choice, not from the source: with these coefficients the
    steady turn at full fin is then 4.75 lengths in radius, just inside the paper's R_turn =
    5 l_o (Sec 4.1), and the planners' full-rate turn on R_turn takes about 10 deg of fin."""
    fin_rate_deg_s: float = 20.0
    """Fin rate limit [deg/s] (a choice)."""
    rate_gain: float = 4.0
    """Autopilot proportional gain [rad of fin per unit of r l_o / u]."""
    rate_integral_gain: float = 4.0
    """Autopilot integral gain [rad of fin per unit of r l_o / u, per l_o / u of time]."""
    speed_time_constant_s: float = 2.0
    """The speed loop asks for the acceleration (u_cmd - u) / this, within
    AuvConfig.max_acceleration [s]."""
    heading_gain: float = 1.0
    """Gain of the guidance's heading controller on this vehicle, unless
    ``LosConfig.heading_gain`` is set [1/s]. The fin's lag is short (0.5 s for the 10 deg of a
    full-rate turn), and at 1.0 heading steps of 10-90 deg settle with at most 2.2 deg of
    overshoot and no sustained swing (``tests/test_remus.py``)."""
    turn_lag_s: float = 0.0
    """The turn lag a planner's prediction assumes on this vehicle, unless the planner sets
    one (``PgoaPlannerConfig.turn_lag_s``) [s]: none (not tuned; the fin's lag is a sixth of
    the program's step)."""

    BOUNDS: ClassVar[dict] = {
        "reference_length": lim.positive(1000.0, "m"), "mass": lim.positive(1e9, "kg"),
        "izz": lim.positive(1e12, "kg m^2"),
        **{name: lim.at_least(-1e9, 1e9) for name in (
            "x_udot", "x_vr", "x_rr", "y_vdot", "y_rdot", "n_vdot", "n_rdot", "y_rr", "n_vv",
            "y_uv", "y_ur", "n_uv", "n_ur", "y_uu_fin", "n_uu_fin")},
        # Drags: a positive one would feed the motion it opposes.
        **{name: lim.at_least(-1e9, 0.0) for name in ("x_uu", "y_vv", "n_rr")},
        "max_fin_deg": lim.positive(90.0, "deg"), "fin_rate_deg_s": lim.positive(1000.0, "deg/s"),
        "rate_gain": lim.at_least(0.0, 1000.0), "rate_integral_gain": lim.at_least(0.0, 1000.0),
        "speed_time_constant_s": lim.positive(1000.0, "s"), "heading_gain": lim.positive(100.0, "1/s"),
        "turn_lag_s": lim.at_least(0.0, 600.0, "s")}


VehicleModel = Union[KinematicModel, NomotoModel, RemusModel]
"""``auv.model``: untagged or !KinematicModel the paper's kinematics, !NomotoModel the
steering dynamics, !RemusModel the REMUS-class 3-DOF manoeuvring model."""


@dc.dataclass
class AuvConfig:
    """Vehicle parameters (Eq 1-3, Sec 4.1, Sec 5)."""

    length: float = 5.0
    """AUV length l_o [m]; the collision disc has radius length / 2."""
    cruise_speed: float = 3.5
    """Speed with nothing to avoid [m/s] (Sec 5)."""
    avoidance_speed: float = 2.0
    """Speed while avoiding [m/s] (Sec 5)."""
    min_turn_radius: float = 25.0
    """R_turn [m]: the heading rate is clamped to +-u / R_turn (Sec 4.1: about 5 l_o)."""
    max_turn_rate_deg: float = 35.0
    """Absolute heading-rate limit [deg/s] (Sec 4.3.2a)."""
    max_acceleration: float = 0.5
    """|du/dt| limit [m/s^2]; speed commands are followed at this rate."""
    max_speed: float = 5.0
    """Speed commands are clamped to [0, max_speed] [m/s]."""
    dt: float = 0.1
    """Plant update period [s] (Sec 5)."""
    safety_distance: float = 25.0
    """D_s [m] (Sec 4.3.2b: 5-6 l_o)."""
    model: VehicleModel = dc.field(default_factory=KinematicModel)
    """How the vehicle answers its heading-rate command (:data:`VehicleModel`)."""

    BOUNDS: ClassVar[dict] = {
        "length": lim.positive(100.0, "m"), "cruise_speed": lim.SPEED, "avoidance_speed": lim.SPEED,
        "min_turn_radius": lim.positive(10_000.0, "m"), "max_turn_rate_deg": lim.positive(3600.0, "deg/s"),
        "max_acceleration": lim.positive(100.0, "m/s^2"), "max_speed": lim.SPEED,
        "dt": lim.Range(lim.MIN_DT, lim.MAX_DT, "s"),
        "safety_distance": lim.positive(1000.0, "m"), "model": lim.Nested()}
    """Field bounds (:mod:`pgoa_drake.limits`); the speeds are also at most max_speed."""

    def max_heading_rate(self, speed: float) -> float:
        """The heading-rate bound at `speed`: min(u / R_turn, max_turn_rate) [rad/s]."""
        return min(abs(speed) / self.min_turn_radius, math.radians(self.max_turn_rate_deg))


@dc.dataclass
class SonarConfig:
    """Forward-looking sonar (Eq 4-6, Sec 2.3, 3.3).

    Beam convention, used everywhere in this package: beam 0 is the leftmost beam, at
    +fov/2 counter-clockwise from the heading; beam n-1 is the rightmost, at -fov/2.
    Beams 0 .. n/2-1 are the "left half" (the paper's beams 1-40), n/2 .. n-1 the
    "right half" (41-80). See :func:`pgoa_drake.sensing.sonar.beam_offsets`.
    """

    n_beams: int = 80
    fov_deg: float = 120.0
    range: float = 80.0
    """Detection range l_e [m]. The SeaBat 6012 of Sec 2.3 reaches 150 m."""
    noise_std_per_m: float = 0.01
    """Range noise: standard deviation = noise_std_per_m * true distance (Eq 6)."""
    ping_period: float = 0.1
    """Sample-and-hold period of the scan [s]."""
    # Sensor faults, beyond the paper; all off by default (pgoa_drake.sensing.sonar applies them in
    # the order bias, noise, dropout, clutter, ping loss).
    noise_std_abs: float = 0.0
    """Absolute range noise [m]: a second, independent Gaussian draw of this standard
    deviation added to the Eq 6 one, so std = sqrt(noise_std_abs^2 + (noise_std_per_m d)^2)."""
    dropout_prob: float = 0.0
    """Probability [0-1] that a beam with a return returns nothing, each beam and ping."""
    ping_loss_prob: float = 0.0
    """Probability [0-1] that a whole ping is lost (every beam 0)."""
    clutter_rate: float = 0.0
    """Probability [0-1], each beam and ping, of a spurious return uniform in (0, range] [m];
    it replaces a farther true return and fills a beam without one."""
    range_bias: float = 0.0
    """Constant [m] added to every true return; one pushed beyond `range` is lost."""

    SEABAT_6012_RANGE = 150.0

    BOUNDS: ClassVar[dict] = {
        "n_beams": lim.count(lim.MIN_BEAMS, lim.MAX_BEAMS), "fov_deg": lim.positive(360.0, "deg"),
        "range": lim.positive(2000.0, "m"), "noise_std_per_m": lim.at_least(0.0, 1.0),
        "ping_period": lim.PERIOD, "noise_std_abs": lim.at_least(0.0, 100.0, "m"),
        "dropout_prob": lim.FRACTION, "ping_loss_prob": lim.FRACTION, "clutter_rate": lim.FRACTION,
        "range_bias": lim.at_least(-100.0, 100.0, "m")}
    """Field bounds (:mod:`pgoa_drake.limits`); perception also needs fov_deg < 180."""

    @property
    def fov(self) -> float:
        """Fan width [rad]."""
        return math.radians(self.fov_deg)


@dc.dataclass
class NavigationConfig:
    """The navigation solution the planner, the perception, the mission and the guidance see
    (INS/DVL dead reckoning; beyond the paper, which assumes the true pose). Collisions and
    clearance are always judged on the true pose. Both errors are off by default."""

    drift_fraction: float = 0.0
    """Position error per metre travelled [-]: the estimate's velocity carries a relative
    error of this size in a direction drawn once per episode from the seed, so the error is
    drift_fraction x distance travelled (a DVL scale and misalignment error; 0.005 = 0.5 %)."""
    heading_noise_std_deg: float = 0.0
    """Standard deviation of white noise on the heading estimate, drawn every plant step [deg]."""

    BOUNDS: ClassVar[dict] = {"drift_fraction": lim.at_least(0.0, 0.5),
                              "heading_noise_std_deg": lim.at_least(0.0, 30.0, "deg")}
    """Field bounds (:mod:`pgoa_drake.limits`)."""

    @property
    def faulty(self) -> bool:
        """Whether the estimate differs from the truth at all."""
        return self.drift_fraction > 0.0 or self.heading_noise_std_deg > 0.0


@dc.dataclass
class LosConfig:
    """Line-of-sight guidance (Eq 43-46) and heading controller."""

    lookahead: float = 20.0
    """Delta [m] of Eq 44 and 46."""
    heading_gain: float | None = None
    """Proportional gain from heading error [rad] to heading-rate command [rad/s] [1/s];
    None (the default): the vehicle model's own ``heading_gain`` (1.0 for the paper's
    kinematic vehicle, 0.3 for the Nomoto one, whose rudder lag makes 1.0 limit-cycle)."""
    law: str = "los"
    """'los': the paper's line of sight (Eq 43-44); 'ilos': integral LOS, which removes the
    cross-track offset a current leaves (beyond the paper; ``guidance.los.ilos_point_heading``)."""
    integral_gain: float = 1.0
    """sigma of integral LOS [-]: weight of the cross-track integral against the error."""

    BOUNDS: ClassVar[dict] = {"lookahead": lim.DISTANCE, "heading_gain": lim.Maybe(lim.positive(100.0, "1/s")),
                              "law": lim.OneOf(("los", "ilos")), "integral_gain": lim.at_least(0.0, 100.0)}


CHI2_2DOF_99 = 9.2103
"""The 99 % point of the chi-square distribution with 2 degrees of freedom."""


@dc.dataclass
class TrackerConfig:
    """Thresholds of the obstacle tracker (:func:`pgoa_drake.tracking.tracker.step`; issue 14,
    beyond the paper)."""

    accel_std: float = 0.1
    """Process noise: the standard deviation of a track's unmodelled acceleration [m/s^2]
    (a vessel holding course and speed; a turning one needs more)."""
    measurement_std: float = 2.0
    """Least standard deviation of a detection's centroid in x and y [m]; a detection's own
    is the larger of this and extent_std_fraction of its extent."""
    extent_std_fraction: float = 0.25
    """A whole (unclipped) detection's centroid has a standard deviation of this fraction
    of its extent: the middle of the face the sonar sees moves along a hull as the aspect
    changes (a clipped one's is its whole extent)."""
    gate: float = CHI2_2DOF_99
    """A detection may update a track only within this squared Mahalanobis distance."""
    gate_min_m: float = 10.0
    """...or within this distance of the track's predicted centre [m], whatever its
    covariance (a new track's is large, a long-lived one's may be too small)."""
    initial_speed_std: float = 3.0
    """Velocity standard deviation of a new track [m/s] (about the fastest vessel)."""
    confirm_hits: int = 3
    """Updates before a tentative track is classified."""
    max_coast_s: float = 5.0
    """A track not updated for this long is dropped [s] (it survives shorter occlusions)."""
    tentative_coast_s: float = 0.5
    """A tentative track not updated for this long is dropped [s]."""
    moving_coast_s: float = 20.0
    """A MOVING track predicted inside the sonar's view for this long in all since it was
    last seen, and not seen, is dropped [s] (it survives occlusions; longer, the vessel is
    not where it is predicted). Time predicted outside the view does not count."""
    unseen_coast_s: float = 60.0
    """A MOVING track is dropped this long after it was last seen, wherever it is predicted
    [s]: a vessel beside or behind the AUV (outside the fan, or its near side beyond the
    range) cannot be seen, and is still predicted, at its growing uncertainty."""
    max_position_std: float = 30.0
    """A MOVING track not seen is dropped once its position's standard deviation exceeds this
    [m] (the larger axis's): its prediction no longer says where the vessel is, and the
    planner would keep clear of a disc of several D_s round it for as long as it coasts (a
    fragment of a hull, MOVING after a few updates with its velocity known to +-1.7 m/s,
    grew to 100 m in a minute and turned the AUV away from its target)."""
    min_speed: float = 0.3
    """Speeds below this never count as moving [m/s]."""
    moving_test: float = CHI2_2DOF_99
    """An update votes 'moving' when v^T P_v^-1 v exceeds this (and the speed min_speed)."""
    moving_votes: int = 5
    """A track is MOVING once its moving votes exceed its static ones by this many; it
    stays MOVING until they no longer exceed them."""
    max_moving_extent: float = 70.0
    """A track whose extent (largest distance of a return from its centroid) exceeds this
    is STATIC [m]: vessels are 5-60 m."""
    edge_beams: int = 1
    """A detection whose first or last beam is within this many beams of the fan's edge
    is clipped."""
    range_fraction: float = 0.95
    """A detection with a return beyond this fraction of the sonar range is clipped."""
    anchor_ends: bool = True
    """A detection clipped at one end only updates its track through its other end, held at
    a fixed offset from the track's centre (:func:`~pgoa_drake.tracking.tracker.step`;
    false: through the middle of what it shows, at the standard deviation of its whole
    extent). A hull coming into range or out of the fan shows more or less of itself from
    ping to ping, so the middle of what shows slides along it, steadily, one way; its
    unclipped end is a fixed point of the hull."""
    merge_distance: float = 8.0
    """Perceived obstacles whose returns come within this of each other are one detection
    [m]: a vessel's bow and side split where the range jumps."""
    free_lags_s: list[float] = dc.field(default_factory=lambda: [1.0, 2.0, 4.0, 8.0])
    """How long ago the pings are that a return is checked against for free space [s]: a
    vessel at 0.5 m/s clears free_margin after about 6 s, one at 2 m/s after 1.5 s."""
    free_margin: float = 3.0
    """A return is in free space only where the earlier beams reached this much beyond it [m]
    (about 4 sigma of the range noise at 80 m, and the heading noise's sideways error)."""
    free_points: int = 2
    """Returns in free space that make an update vote moving."""

    BOUNDS: ClassVar[dict] = {
        "accel_std": lim.positive(100.0, "m/s^2"), "measurement_std": lim.DISTANCE,
        "extent_std_fraction": lim.positive(1.0), "gate": lim.positive(1e6),
        "gate_min_m": lim.MARGIN, "initial_speed_std": lim.SPEED, "confirm_hits": lim.count(1, 1000),
        "max_coast_s": lim.HOLD, "tentative_coast_s": lim.HOLD, "moving_coast_s": lim.HOLD, "unseen_coast_s": lim.HOLD,
        "max_position_std": lim.DISTANCE, "min_speed": lim.at_least(0.0, lim.MAX_SPEED, "m/s"),
        "moving_test": lim.positive(1e6), "moving_votes": lim.count(1, 1000), "max_moving_extent": lim.DISTANCE,
        "edge_beams": lim.count(0, lim.MAX_BEAMS), "range_fraction": lim.positive(1.0), "anchor_ends": lim.Flag(),
        "merge_distance": lim.MARGIN, "free_lags_s": lim.Items(lim.positive(lim.MAX_TIME, "s"), 1, 16, "lags"),
        "free_margin": lim.MARGIN, "free_points": lim.count(1, lim.MAX_BEAMS)}


@dc.dataclass
class PerceptionConfig:
    """Parameters of the perception stage (Eq 8, 12, 27, 29, 35).

    The detection range l_e is the sonar's (``SonarConfig.range``).
    """

    lambda_t: float = 2.0
    """Screening factor of the grouping distance d_b (Eq 8; the paper allows [1, 4])."""
    l_s: float = 60.0
    """Outer edge of the safe-avoidance zone SOA [m] (Eq 27, 35); beyond it, up to l_e,
    is the non-avoidance zone."""
    l_d: float = 40.0
    """Outer edge of the emergency-avoidance zone EOA [m] (Eq 27, 35)."""
    safety_distance: float = 25.0
    """D_s [m] (Sec 4.3.2b); use the vehicle's ``AuvConfig.safety_distance``."""
    n_boundary: int = 80
    """Points sampled on each obstacle's Bezier boundary (Sec 3.4: 80)."""
    mu: float = 0.2
    """Slope [1/m] of the tanh relaxation of the zone weight (Eq 29)."""
    confirm_pings: int = 3
    """A return is an obstacle only once seen in this many consecutive pings with returns
    (:mod:`pgoa_drake.perception.confirmation`; beyond the paper, against sonar clutter).
    1 keeps every return at once, the paper's behaviour; each extra ping delays a new
    obstacle by one ``ping_period``."""
    confirm_distance: float = 6.0
    """How far [m] a return may lie from the previous ping's returns and still confirm, at
    zero range (range noise, the AUV's motion over a ping)."""
    confirm_range_fraction: float = 0.03
    """Added to ``confirm_distance`` per metre of range [m/m] (heading error and beam
    spacing grow with range: 0.03 is 1.7 deg)."""
    confirm_beams: int = 2
    """A return confirms only from the previous ping's returns within this many beams of
    its own (the AUV turns at most about half a beam per ping)."""

    BOUNDS: ClassVar[dict] = {
        "lambda_t": lim.positive(100.0), "l_s": lim.DISTANCE, "l_d": lim.DISTANCE,
        "safety_distance": lim.positive(1000.0, "m"), "n_boundary": lim.count(2, 1000),
        "mu": lim.positive(100.0, "1/m"), "confirm_pings": lim.count(1, 10),
        "confirm_distance": lim.MARGIN, "confirm_range_fraction": lim.at_least(0.0, 1.0),
        "confirm_beams": lim.count(0, 1000)}
    """Field bounds (:mod:`pgoa_drake.limits`); :meth:`check` orders the distances."""

    def check(self, sonar: SonarConfig) -> None:
        """ValueError unless 0 < D_s < l_d < l_s <= l_e and the other fields are sane."""
        if not 0.0 < self.safety_distance < self.l_d < self.l_s <= sonar.range:
            raise ValueError(
                f"need 0 < safety_distance < l_d < l_s <= sonar range, got "
                f"{self.safety_distance}, {self.l_d}, {self.l_s}, {sonar.range}")
        if self.lambda_t <= 0.0 or self.mu <= 0.0 or self.n_boundary < 2:
            raise ValueError("need lambda_t > 0, mu > 0 and n_boundary >= 2")
        if not 0.0 < sonar.fov < math.pi:
            # The facing-chain construction (boundary.py) needs a fan under 180 deg.
            raise ValueError(f"sonar fov_deg must be in (0, 180), got {sonar.fov_deg}")
