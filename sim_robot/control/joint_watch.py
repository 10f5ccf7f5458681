"""When must a crossing start? Fig. 8's post signal, and the two backups the plant needs.

``post_detected``: the ultrasonic post signal, which comes the detector's lead
(``mrac.post_lead_m``) before the splice. The post is placed at the odometry the detector
latched at the echo (``Measurements.post_odometry_m``), not at the sample's: a sample
comes up to a tracking tick after the echo, and joints placed from the sample stood on
average 0.05 m, at 0.9 m/s up to 0.13 m, short of where they were expected on ``demo``.
With ``supervisor.approach_start = "just_in_time"`` (the default) the crossing starts
once the splice is only the MRAC's approach distance ahead
(:meth:`~sim_robot.control.mrac.MracConfig.approach_distance_m`: enough to settle at the
joint speed); until then tracking keeps the speed. Crawling the
whole lead at the joint speed cost about 1 s per joint, during which the leader drives on
and the tracker has no authority. ``"at_post"`` starts at the signal, as Fig. 8 draws it.
Tracking ticks every 0.2 s, and a start checked only then would come up to a tick's travel
early (at 0.9 m/s 0.18 m, 0.6 s more at the joint speed); so once the approach point is
within a tracking tick's reach the watch asks for the crossing's fine tick
(:attr:`approach_imminent`) and the start comes within a fine tick of it.

``post_missed``: a panel length of travel past where the next signal was due without one
(a missed echo, or a missing post, still has its splice). ``stalled``: the wheels lag the
set-point by more than the speed loop ever does, at near-peak current (the climbing hub
spins, the body stands) — the robot is against a step it was not told about, and the
crossing starts with a back-off.

Reinforced stretches put a post every 2 m, but the splices stay one panel apart. Posts alone
cannot tell which is which, but a crossing that met its step can: the step is a splice, and
the anchor is put one post lead before where it was felt. Later posts are placed by odometry
against that anchor, modulo the panel
length; one nearer the middle of a panel than ``mid_panel_fraction`` allows is counted and
not crossed, so the robot slows for the joints only. Odometry drifts (wheel slip on grades:
0.35 % was seen), so every post taken for a splice pulls the anchor half-way to itself: the
phase follows the splices even where no step is felt for hundreds of metres, instead of
drifting until the real splice posts fall outside the tolerance and the crossings happen
beside the joints. Until a step is felt (a road of 0 mm
splices, a session's first posts) every post is taken for a splice, as in Fig. 8.
"""

from __future__ import annotations

from sim_robot.control.config import ControlConfig
from sim_robot.control.interfaces import Measurements

__all__ = ["JointWatch", "post_odometry_m"]

_PHASE_GAIN = 0.5
"""How far each post taken for a splice pulls the splice phase towards itself: half-way, so
a false echo just inside the tolerance moves it by at most half the tolerance."""


def post_odometry_m(m: Measurements) -> float | None:
    """Where the post of this sample's echo stands, in odometry: the detector's latch, or
    the sample's own odometry when it has none; None without an echo."""
    if not m.post_detected:
        return None
    return m.odometry_m if m.post_odometry_m is None else m.post_odometry_m


class JointWatch:
    def __init__(self, config: ControlConfig) -> None:
        self.config = config
        self._last_post_odo: float | None = None
        self._pushing_s = 0.0
        self._splice_anchor_odo: float | None = None
        """Odometry of a post where a crossing met its step: a known splice."""
        self.mid_panel_posts = 0
        self._splice_seen = False
        self._due_joint_m: float | None = None
        """Odometry of the joint of a splice signalled and not yet approached."""
        self.joint_ahead_m: float | None = None
        """With the cause just returned: how far ahead of the front axle the joint is
        expected (None: at the post lead, or unknown)."""
        self.approach_imminent = False
        """After :meth:`cause`: a signalled joint's approach is due within one tracking
        tick, so the stack should tick at the MRAC's step until it starts."""

    @property
    def next_joint_m(self) -> float | None:
        """Odometry of the next splice step: the one signalled and not yet approached, else
        one panel past the last splice post (plus the post lead); None before any post
        signal has placed the splices or while crossings are off."""
        if not (self._splice_seen and self.config.supervisor.cross_at_posts):
            return None
        if self._due_joint_m is not None:
            return self._due_joint_m
        lead = self.config.mrac.post_lead_m
        return self._last_post_odo + self.config.supervisor.panel_length_m + lead

    def approach_distance_m(self, speed_mps: float) -> float:
        """How far before the joint a crossing at ``speed_mps`` starts."""
        mrac = self.config.mrac
        if self.config.supervisor.approach_start == "at_post":
            return mrac.post_lead_m
        return min(mrac.approach_distance_m(speed_mps), mrac.post_lead_m)

    def cause(self, m: Measurements, last_cmd_mps: float, dt: float) -> str | None:
        """Call every tracking tick; the reason to start a crossing now, or None."""
        sup = self.config.supervisor
        post = post_odometry_m(m)
        splice = post is not None and self._at_splice(post)
        if splice:
            self._splice_post(post)
        elif post is not None:
            self.mid_panel_posts += 1
        if not sup.cross_at_posts:
            return None
        self.joint_ahead_m = None
        self.approach_imminent = False
        if splice:
            self._due_joint_m = post + self.config.mrac.post_lead_m
        joint = self._due_joint_m
        if joint is not None and joint < m.odometry_m - self.config.mrac.wheelbase_m:
            joint = self._due_joint_m = None  # both axles are past it: crossed meanwhile
        if joint is not None:
            # the slack to where the approach must start, against the travel before the next
            # fine tick (start now) or the next tracking tick (tick finely until then), at the
            # faster of the wheel speed and the set-point
            v = max(m.wheel_speed_mps, last_cmd_mps, 0.0)
            slack = joint - m.odometry_m - self.approach_distance_m(v)
            if slack <= v * self.config.mrac.dt:
                self._due_joint_m = None
                self.joint_ahead_m = joint - m.odometry_m
                return "post_detected"
            self.approach_imminent = slack <= v * self.config.mpc.dt
        if self._last_post_odo is None:
            self._last_post_odo = m.odometry_m
        if m.odometry_m - self._last_post_odo > sup.panel_length_m + sup.post_miss_margin_m:
            self._last_post_odo += sup.panel_length_m  # where the missed signal belonged
            self.joint_ahead_m = self._last_post_odo + self.config.mrac.post_lead_m - m.odometry_m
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
        """A post signal outside tracking (e.g. during a crossing) still re-anchors, and a
        splice post still announces its joint once the splice phase is known: a false echo
        can start a crossing just short of a real splice, whose own signal then comes during
        that crossing (seen on ``highway-20km``: the robot later stood against the
        unannounced step and stalled). Before the phase is known every post counts as a
        splice, and a reinforced stretch's mid-panel posts would each add a crossing."""
        if self._at_splice(odometry_m):
            self._splice_post(odometry_m)
            if self._splice_anchor_odo is not None and self.config.supervisor.cross_at_posts:
                self._due_joint_m = odometry_m + self.config.mrac.post_lead_m

    def crossing_started(self) -> None:
        """A crossing started for another cause (a missed post, a stall) takes the joint
        signalled, if any, with it."""
        self._due_joint_m = None

    def crossing_done(self, outcome: str, step_odometry_m: float | None = None) -> None:
        """A crossing that met its step (``crossed``, with ``step_odometry_m`` where the
        front axle felt it) anchors the splice phase one post lead before the step. Not at
        the post that started it: a stall against the step spins the wheels, and the
        odometry runs on while the robot stands (a phase 1.7 m off after one on
        ``highway-20km``); the step is felt after that, in the odometry as it is."""
        if outcome == "crossed" and step_odometry_m is not None:
            self._splice_anchor_odo = step_odometry_m - self.config.mrac.post_lead_m

    def _splice_post(self, odometry_m: float) -> None:
        """A post taken for a splice: the last one seen, and the phase pulled towards it."""
        self._last_post_odo, self._splice_seen = odometry_m, True
        if self._splice_anchor_odo is not None:
            panel = self.config.supervisor.panel_length_m
            off = (odometry_m - self._splice_anchor_odo + 0.5 * panel) % panel - 0.5 * panel
            self._splice_anchor_odo += _PHASE_GAIN * off

    def _at_splice(self, odometry_m: float) -> bool:
        """Whether a post here stands at a splice, not mid-panel (see ``mid_panel_fraction``)."""
        if self._splice_anchor_odo is None:
            return True
        sup = self.config.supervisor
        panel = sup.panel_length_m
        phase = (odometry_m - self._splice_anchor_odo) % panel
        off_splice = min(phase, panel - phase)  # 0 at a splice, panel / 2 mid-panel
        return off_splice <= (1.0 - sup.mid_panel_fraction) * panel
