"""When must a crossing start? Fig. 8's post signal, and the two backups the plant needs.

``post_detected``: the ultrasonic post signal. ``post_missed``: a panel length of travel
past where the next signal was due without one (a missed echo, or a missing post, still has
its splice). ``stalled``: the wheels lag the set-point by more than the speed loop ever does,
at near-peak current (the climbing hub spins, the body stands) — the robot is against a step
it was not told about, and the crossing starts with a back-off.
"""

from __future__ import annotations

from sim_robot.control.config import ControlConfig
from sim_robot.control.interfaces import Measurements

__all__ = ["JointWatch"]


class JointWatch:
    def __init__(self, config: ControlConfig) -> None:
        self.config = config
        self._last_post_odo: float | None = None
        self._pushing_s = 0.0

    def cause(self, m: Measurements, last_cmd_mps: float, dt: float) -> str | None:
        """Call every tracking tick; the reason to start a crossing now, or None."""
        sup = self.config.supervisor
        if m.post_detected:
            self._last_post_odo = m.odometry_m
        if not sup.cross_at_posts:
            return None
        if m.post_detected:
            return "post_detected"
        if self._last_post_odo is None:
            self._last_post_odo = m.odometry_m
        if m.odometry_m - self._last_post_odo > sup.panel_length_m + sup.post_miss_margin_m:
            self._last_post_odo += sup.panel_length_m  # where the missed signal belonged
            return "post_missed"
        pushing = (
            last_cmd_mps - m.wheel_speed_mps > sup.stall_speed_gap_mps
            and m.motor_current_a > self.config.mrac.stall_current_a
        )
        self._pushing_s = self._pushing_s + dt if pushing else 0.0
        if self._pushing_s >= sup.stall_detect_s:
            self._pushing_s = 0.0
            return "stalled"
        return None

    def note_post(self, odometry_m: float) -> None:
        """A post signal outside tracking (e.g. during a crossing) still re-anchors."""
        self._last_post_odo = odometry_m
