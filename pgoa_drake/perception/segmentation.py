"""Grouping of sonar returns into obstacles (Sec 3.4, Eq 7-8).

Adjacent beams that both return, and whose hit points lie closer together than the
grouping distance d_b, belong to one obstacle. A beam without a return (range 0) or a
jump in distance ends the obstacle, so two objects seen in adjacent beams at different
ranges (one partly hidden behind the other) come out as two.
"""

from __future__ import annotations

import numpy as np


def grouping_distance(sonar_range: float, fov: float, n_beams: int, lambda_t: float) -> float:
    """Eq 8: d_b = lambda_t * l_e * phi_s / (n - 1) [m].

    l_e * phi_s / (n - 1) is the arc between adjacent beams at the full range; the
    screening factor lambda_t (the paper allows [1, 4]) tolerates oblique surfaces,
    whose hit points are spread further apart. With a single beam nothing is adjacent
    and d_b is inf.
    """
    if n_beams < 2:
        return float("inf")
    return lambda_t * sonar_range * fov / (n_beams - 1)


def segment_beams(points: np.ndarray, d_b: float) -> list[tuple[int, int]]:
    """Eq 7: group beams into obstacles; returns inclusive (first_beam, last_beam) pairs.

    ``points`` is (n_beams, 2), NaN where a beam has no return (as
    :func:`pgoa_drake.sensing.sonar.beam_points` gives). Beams i-1 and i are linked when both
    return and ||S_i - S_{i-1}|| < d_b (strict, as Eq 7). Segments are contiguous beam
    runs, in beam order (left to right); a lone returning beam is a segment of one.
    """
    valid = ~np.isnan(points[:, 0])
    # NaN rows give NaN gaps (quietly), and NaN < d_b is False: a missing return never links.
    steps = points[1:] - points[:-1]
    linked = np.hypot(steps[:, 0], steps[:, 1]) < d_b
    starts = np.flatnonzero(valid & ~np.concatenate(([False], linked)))
    stops = np.flatnonzero(valid & ~np.concatenate((linked, [False])))
    return list(zip(starts.tolist(), stops.tolist()))
