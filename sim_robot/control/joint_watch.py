"""When must a crossing start? Fig. 8's post signal, and the two backups the plant needs.

``post_detected``: the ultrasonic post signal. ``post_missed``: a panel length of travel
past where the next signal was due without one (a missed echo, or a missing post, still has
its splice). ``stalled``: the wheels lag the set-point by more than the speed loop ever does,
at near-peak current (the climbing hub spins, the body stands) — the robot is against a step
it was not told about, and the crossing starts with a back-off.

Reinforced stretches put a post every 2 m, but the splices stay one panel apart. Posts alone
cannot tell which is which, but a crossing that met its step can: the post that started it
stands at a splice. Later posts are placed by odometry against that anchor, modulo the panel
length; one nearer the middle of a panel than ``mid_panel_fraction`` allows is counted and
not crossed, so the robot slows for the joints only. Until a step is felt (a road of 0 mm
splices, a session's first posts) every post is taken for a splice, as in Fig. 8.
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
        self._splice_anchor_odo: float | None = None
        """Odometry of a post where a crossing met its step: a known splice."""
        self._crossing_post_odo: float | None = None
        """Odometry of the post that started the crossing under way, if a post did."""
        self.mid_panel_posts = 0
        self._splice_seen = False

    @property
    def next_splice_m(self) -> float | None:
        """Odometry where the next crossing is due (one panel past the last splice post),
        or None before any post signal has placed the splices or while crossings are off."""
        if not (self._splice_seen and self.config.supervisor.cross_at_posts):
            return None
        return self._last_post_odo + self.config.supervisor.panel_length_m

    def cause(self, m: Measurements, last_cmd_mps: float, dt: float) -> str | None:
        """Call every tracking tick; the reason to start a crossing now, or None."""
        sup = self.config.supervisor
        splice = m.post_detected and self._at_splice(m.odometry_m)
        if splice:
            self._last_post_odo, self._splice_seen = m.odometry_m, True
        elif m.post_detected:
            self.mid_panel_posts += 1
        if not sup.cross_at_posts:
            return None
        self._crossing_post_odo = m.odometry_m if splice else None
        if splice:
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
        if self._at_splice(odometry_m):
            self._last_post_odo, self._splice_seen = odometry_m, True

    def crossing_done(self, outcome: str) -> None:
        """A crossing that met its step (``crossed``) anchors the splice phase at its post."""
        if outcome == "crossed" and self._crossing_post_odo is not None:
            self._splice_anchor_odo = self._crossing_post_odo
        self._crossing_post_odo = None

    def _at_splice(self, odometry_m: float) -> bool:
        """Whether a post here stands at a splice, not mid-panel (see ``mid_panel_fraction``)."""
        if self._splice_anchor_odo is None:
            return True
        sup = self.config.supervisor
        panel = sup.panel_length_m
        phase = (odometry_m - self._splice_anchor_odo) % panel
        off_splice = min(phase, panel - phase)  # 0 at a splice, panel / 2 mid-panel
        return off_splice <= (1.0 - sup.mid_panel_fraction) * panel
