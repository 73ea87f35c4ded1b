"""Expected maximum turning radius (Sec 4.1, Figure 7, Eq 13-19).

Geometry: the AUV at A turns on a circle of radius R tangent to its heading at A, with
the centre o on the side of the turn. An obstacle point D_i at range rho_i and bearing
alpha_i (measured from the heading towards the turn side) must stay outside the circle,
at least D_s from it: |o D_i| >= R + D_s. The largest such R is R_i:
|o D_i|^2 = rho^2 - 2 rho R sin(alpha) + R^2 = (R + D_s)^2, so

    R_i = (rho_i^2 - D_s^2) / (2 (rho_i sin alpha_i + D_s)).

Reading of the printed equations, which give the same value:

* Eq 13-14 (triangle A D_i c, c the point of the circle nearest D_i, on the radius o D_i
  at D_s from D_i, beta_i = angle between the heading and the chord A c) give
  sin(beta - alpha) = (D_s / rho) cos(beta), i.e. **tan** beta_i = D_s / rho_i sec
  alpha_i + tan alpha_i: Eq 15's "beta_i =" lacks the arctan.
* Eq 16 (triangle A D_i o, central angle 2 beta) gives
  R_i = rho_i [sin alpha_i + cos alpha_i / tan(2 beta_i)]. Printed Eq 17,
  rho_i [cos alpha_i - sin alpha_i / tan(2 beta_i)], is the same formula with both
  angles measured from the radius A o instead of the heading (alpha -> pi/2 - alpha,
  beta -> pi/2 - beta); with Eq 15's heading-measured angles it is wrong (it would give
  R = rho straight ahead, independent of D_s).
* Eq 15's alpha_i = phi_s (i - 0.5 n + 0.5) / n is replaced by the package's actual
  beam angles, :func:`pgoa_drake.sensing.sonar.beam_offsets` (spacing fov / (n - 1)).

Hand check: rho = 65 straight ahead (alpha = 0), D_s = 25: R = (65^2 - 25^2) / 50 = 72,
and |o D| = |(65, 0) - (0, 72)| = 97 = 72 + 25.
"""

from __future__ import annotations

import numpy as np


def turning_radius(rho: np.ndarray, alpha: np.ndarray, safety_distance: float) -> np.ndarray:
    """Eq 13-17 (module reading): the largest radius R_i of a turn towards the side of
    a point at range ``rho`` and bearing ``alpha`` (from the heading towards the turn
    side, in [0, pi/2)) that passes at least ``safety_distance`` outside it.

    A point at or inside the safety distance allows no radius: R_i = 0 (never negative).
    """
    rho = np.asarray(rho, dtype=float)
    alpha = np.asarray(alpha, dtype=float)
    beta = np.arctan(safety_distance / (rho * np.cos(alpha)) + np.tan(alpha))  # Eq 15
    two_beta = 2.0 * beta  # in (0, pi): sin > 0, so cos / sin is the finite cot
    radius = rho * (np.sin(alpha) + np.cos(alpha) * np.cos(two_beta) / np.sin(two_beta))
    return np.where(rho > safety_distance, np.maximum(radius, 0.0), 0.0)


def beam_turning_radii(ranges: np.ndarray, offsets: np.ndarray,
                       safety_distance: float) -> np.ndarray:
    """Eq 13-17 for a whole scan: R_i of every beam for a turn towards its own side.

    A left-half beam's R_i is for a left turn, a right-half beam's for a right turn
    (alpha_i = |offset_i|). A beam without a return constrains nothing: inf.
    """
    hit = ranges > 0.0
    radii = np.full(len(ranges), np.inf)
    radii[hit] = turning_radius(ranges[hit], np.abs(offsets[hit]), safety_distance)
    return radii


def max_turning_radii(radii: np.ndarray, first_beam: int, last_beam: int) -> tuple[float, float]:
    """Eq 18-19: (R_max passing on the left, R_max passing on the right) of the beams
    [first_beam, last_beam], from :func:`beam_turning_radii` of the scan.

    Passing on the left (turning left, Eq 19) is limited by the returns in the left half
    of the fan, beams 0 .. n/2 - 1 (the paper's 1-40); passing on the right (Eq 18) by
    the right half, n/2 .. n-1 (41-80). R_max is the minimum R_i over those beams; with
    no return there it is inf.
    """
    half = len(radii) // 2
    left = radii[first_beam:min(last_beam + 1, half)]
    right = radii[max(first_beam, half):last_beam + 1]
    return (float(left.min()) if len(left) else np.inf,
            float(right.min()) if len(right) else np.inf)
