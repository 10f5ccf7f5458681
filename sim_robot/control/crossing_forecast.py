"""The joint crossings ahead, as the LTV-MPC must see them.

A crossing takes the speed away from the tracking controller for a few seconds: the MRAC
slows to the joint speed, holds, and accelerates to the end speed (section 3.2). The
leader meanwhile drives on, so every crossing opens the control distance by roughly
(leader speed − crossing speed) × crossing time — about 0.3–1.2 m on a splice every 4 m.
Tracking that only reacts to it overshoots at every joint.

The splices are not a surprise: they stand one panel apart along the rail from the last
one crossed (:class:`~sim_robot.control.joint_watch.JointWatch` knows where). This module
places the next crossings on the MPC's horizon by rolling the last plan forward in
position, and gives each horizon step its model term: on a step inside a predicted
crossing the robot's input has no authority (β = 0 in eq. 15) and the robot moves at the
crossing's own mean speed, which enters the disturbance as known motion
(d − v_crossing). The MPC then closes the gap *before* a joint so that the crossing's
loss brings the distance back to the target instead of past it.

Before a post has placed the splices, the next crossing may come at any step; the band is
then lowered everywhere by what a crossing would need (:meth:`CrossingForecast.unplaced`).

How long a crossing takes and how far it carries the robot depend on the robot, the joint
speeds and the steps; both are learnt from the crossings completed (an exponential
average), starting from the config's prior.

A crossing runs open loop: what the leader does meanwhile (its speed wanders about the
plan), and whether the step is felt at all, shows only afterwards, as the control
distance rising more or less than the plan said (σ ≈ 0.11 m a crossing on ``demo``). The
band is therefore lowered by ``margin_m`` over the predicted crossing windows and the
hand-back after them: constraint tightening, so that the unlucky crossings, not the
average one, stay near the band, while the open stretches between joints keep the band
where it is (a lower target everywhere would cost the steady-state error there too).
"""

from __future__ import annotations

from collections.abc import Callable

import numpy as np

__all__ = ["CrossingForecast", "HorizonModel"]


class HorizonModel:
    """β and the known robot motion per horizon step (m/s); the crossings are the steps
    with β = 0."""

    __slots__ = ("band_margin_m", "beta", "known_motion_mps")

    def __init__(self, n: int) -> None:
        self.beta = -np.ones(n)
        self.known_motion_mps = np.zeros(n)
        self.band_margin_m = np.zeros(n)
        """How far below its usual place the MPC's band lies at each step (m)."""


HAND_BACK_STEPS = 2
"""Steps after a predicted crossing that keep its margin: the peak of the control distance
comes 0.2–0.4 s after the hand-back, while the speed loop climbs past the leader's speed."""


class CrossingForecast:
    """Predicted crossing windows over the horizon, with a learnt crossing duration and length."""

    def __init__(
        self,
        *,
        N: int,
        dt: float,
        panel_length_m: float,
        post_lead_m: float,
        prior_duration_s: float,
        prior_distance_m: float,
        learning_rate: float,
        margin_m: float = 0.0,
    ) -> None:
        if not prior_duration_s > 0 or not prior_distance_m > 0:
            raise ValueError(
                f"prior crossing: expected duration > 0 s and distance > 0 m, got "
                f"{prior_duration_s}, {prior_distance_m}"
            )
        self.N, self.dt, self.panel_length_m = N, dt, panel_length_m
        self.post_lead_m = post_lead_m
        """The farthest before a joint a crossing starts (at the post signal)."""
        self.duration_s, self.distance_m = prior_duration_s, prior_distance_m
        self.learning_rate = learning_rate
        self.learnt = 0
        self.margin_m = margin_m
        """How far below the band a predicted crossing and its hand-back are planned."""
        self._model = HorizonModel(N)

    @property
    def speed_mps(self) -> float:
        """The robot's mean speed over a crossing."""
        return self.distance_m / self.duration_s

    def learn(self, duration_s: float, distance_m: float) -> None:
        """A crossing completed: fold its duration and travel into the estimate."""
        if not (duration_s > 0 and distance_m > 0):
            return  # a crossing that ended where it began (a stop) says nothing about joints
        a = self.learning_rate
        self.duration_s += a * (duration_s - self.duration_s)
        self.distance_m += a * (distance_m - self.distance_m)
        self.learnt += 1

    def unplaced(self, leader_mps: np.ndarray) -> HorizonModel:
        """Before any post has placed the splices (a session's first panel), a crossing may
        start at any step, and the first one used to start unforeseen, as high as the
        tracking happened to be. Every step keeps the input's authority, and the band lies
        lower by the margin plus what one crossing loses against the leader's speed there
        (``leader_mps``, per step): where the forecast would put a crossing's start. Same
        buffer as :meth:`model`."""
        m = self._model
        m.beta.fill(-1.0)
        m.known_motion_mps.fill(0.0)
        np.subtract(leader_mps, self.speed_mps, out=m.band_margin_m)
        np.maximum(m.band_margin_m, 0.0, out=m.band_margin_m)
        m.band_margin_m *= self.duration_s
        m.band_margin_m += self.margin_m
        return m

    def model(
        self,
        next_joint_m: float,
        odometry_m: float,
        plan_u: np.ndarray,
        approach_m: Callable[[float], float],
    ) -> HorizonModel:
        """Roll ``plan_u`` (the speeds planned for the horizon's steps) forward from
        ``odometry_m``; a step that comes within ``approach_m(its speed)`` of a joint
        (``next_joint_m``, then every panel) starts a crossing of the learnt duration,
        during which the robot moves at the crossing speed instead of the plan's and the
        band is lowered by :attr:`margin_m` (to the hand-back's end). The result is one
        buffer, rewritten by every call: use it before the next."""
        m, dt = self._model, self.dt
        m.beta.fill(-1.0)
        m.known_motion_mps.fill(0.0)
        m.band_margin_m.fill(0.0)
        v_c, steps = self.speed_mps, max(1, round(self.duration_s / dt))
        p, joint, k = odometry_m, next_joint_m, 0
        while k < self.N:
            speed = max(float(plan_u[k]), 0.0)
            # approach_m is at most the post lead: only steps that near a joint ask it
            near = p >= joint - self.post_lead_m - 1e-9
            if near and p >= joint - approach_m(speed) - 1e-9:  # reached (to rounding)
                end = min(self.N, k + steps)
                m.beta[k:end] = 0.0
                m.known_motion_mps[k:end] = v_c
                m.band_margin_m[k : end + HAND_BACK_STEPS] = self.margin_m
                p += v_c * dt * (end - k)
                joint += self.panel_length_m
                k = end
                continue
            p += speed * dt
            k += 1
        return m
