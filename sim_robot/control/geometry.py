"""The triangular tracking model's geometry (paper eq. 14, Fig. 9): range ↔ control distance.

The robot rides the median guardrail; the leader drives along the far side at lateral
distance D. The control distance x is median-rail chainage from the robot to the point
abeam the leader. On a straight road the UWB range is y = sqrt(x² + D²) (eq. 14), so the
*nonlinear compensation* inverts it exactly, x = sqrt(y² − D²), instead of linearising.

On a circular curve (radius R = 1/|κ| at the median rail) the leader runs on a parallel arc
of radius ρR, where ρ = 1 − κ·l is the **arc-length ratio** of the leader's path to the
median rail (l = the leader's signed lateral offset, + left; the leader is on the right,
l = −D, so ρ = 1 + κD). The range is then the chord
y² = D² + 4ρR² sin²(x / 2R), which this module inverts: that is the *curve compensation*
(the paper's B₀B′ leg). The curvature at the robot is assumed to hold up to the point abeam
the leader.

Where the route survey says the curvature changes between the robot and the leader (a
curve entry or exit), that assumption is wrong by tens of centimetres: the range is then
predicted along the surveyed path instead (:func:`ranges_along_path`, the rail and the
lane integrated from the survey's curvature) and inverted by interpolation
(:func:`control_distance_on_path`).
"""

from __future__ import annotations

import math

import numpy as np

__all__ = [
    "arc_length_ratio",
    "control_distance_from_range",
    "control_distance_on_path",
    "range_from_control_distance",
    "ranges_along_path",
]

_STRAIGHT_CURVATURE_1PM = 1e-7


def arc_length_ratio(
    curvature_1pm: float, lateral_distance_m: float, leader_side: int = -1
) -> float:
    """ρ: metres of the leader's path per metre of median rail (1 on a straight road).

    ``leader_side`` is −1 when the leader is to the robot's right (driving on the right,
    robot on the median), +1 when to its left.
    """
    return 1.0 - curvature_1pm * leader_side * lateral_distance_m


def range_from_control_distance(
    x_m: float, lateral_distance_m: float, curvature_1pm: float = 0.0, leader_side: int = -1
) -> float:
    """The UWB range the triangle model predicts for control distance x (eq. 14)."""
    D = lateral_distance_m
    if abs(curvature_1pm) < _STRAIGHT_CURVATURE_1PM:
        return math.sqrt(x_m * x_m + D * D)
    R = 1.0 / abs(curvature_1pm)
    rho = arc_length_ratio(curvature_1pm, D, leader_side)
    chord = 2.0 * R * math.sqrt(rho) * math.sin(x_m / (2.0 * R))
    return math.sqrt(chord * chord + D * D)


def control_distance_from_range(
    range_m: float, lateral_distance_m: float, curvature_1pm: float = 0.0, leader_side: int = -1
) -> tuple[float, bool]:
    """Invert eq. 14 (with curve compensation): x ≥ 0 from the measured range.

    Returns ``(x, exact)``. ``exact`` is False when the range is shorter than D (noise
    near abeam, x is then taken as 0) or longer than the curve allows; the leader is
    assumed ahead of or abeam the robot, which is how a session starts and runs.
    """
    excess = range_m * range_m - lateral_distance_m * lateral_distance_m
    if excess <= 0.0:
        return 0.0, excess == 0.0
    leg = math.sqrt(excess)
    if abs(curvature_1pm) < _STRAIGHT_CURVATURE_1PM:
        return leg, True
    R = 1.0 / abs(curvature_1pm)
    rho = arc_length_ratio(curvature_1pm, lateral_distance_m, leader_side)
    s = leg / (2.0 * R * math.sqrt(rho))
    if s >= 1.0:
        return math.pi * R, False
    return 2.0 * R * math.asin(s), True


def ranges_along_path(
    curvature_1pm: np.ndarray,
    step_m: float,
    lateral_distance_m: float,
    height_m: float = 0.0,
    leader_side: int = -1,
) -> np.ndarray:
    """The range for a leader abeam x = 0, step, 2·step, … ahead, on the surveyed path.

    ``curvature_1pm[j]`` is the median rail's curvature at x = j·step ahead of the robot.
    The rail is integrated from it (heading, then position; trapezoidal), the lane point
    abeam each x lies ``lateral_distance_m`` to the leader's side of it, and ``height_m``
    is the antennas' height difference.
    """
    k = np.asarray(curvature_1pm, float)
    psi = np.concatenate([[0.0], np.cumsum(0.5 * (k[1:] + k[:-1]) * step_m)])
    cos, sin = np.cos(psi), np.sin(psi)
    px = np.concatenate([[0.0], np.cumsum(0.5 * (cos[1:] + cos[:-1]) * step_m)])
    py = np.concatenate([[0.0], np.cumsum(0.5 * (sin[1:] + sin[:-1]) * step_m)])
    D = lateral_distance_m
    lx, ly = px - leader_side * D * sin, py + leader_side * D * cos
    return np.sqrt(lx * lx + ly * ly + height_m * height_m)


def control_distance_on_path(
    range_m: float, ranges: np.ndarray, step_m: float
) -> tuple[float, bool]:
    """Invert :func:`ranges_along_path`: x for the measured range, and whether it was
    within the path's increasing part (else the nearest end is returned)."""
    rising = np.flatnonzero(np.diff(ranges) <= 0.0)
    n = int(rising[0]) + 1 if rising.size else len(ranges)
    r = ranges[:n]
    x = float(np.interp(range_m, r, np.arange(n) * step_m))
    return x, bool(r[0] <= range_m <= r[-1])
