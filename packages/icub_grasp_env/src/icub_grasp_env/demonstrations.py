"""The scripted demonstrations (docs/task.md section 7): approach along the grasp line, close the
hand, lift.

Expressed as env actions (in [-1, 1], 15-D for the iCub), so agents can store them in replay
buffers like any policy's actions, and closed-loop on the cartesian target and the motor
positions, so that a perturbed action (noise injected into the demonstrations) is corrected by
the next:

    policy = DemonstrationPolicy()
    obs, info = env.reset(seed=0)
    policy.reset(env)
    while not done:
        obs, reward, terminated, truncated, info = env.step(policy.act(obs))
"""

from __future__ import annotations

import gymnasium as gym
import numpy as np

from icub_grasp_env.robot.description import ICUB

LIFT_STEP = 0.002  # m per env step
CLOSE_LEAD = 3.0  # the lead of a planner that sets no `demo_close_lead` (the superquadrics')


class DemonstrationPolicy:
    """Approach the planned grasp in `approach_steps` steps, close over `close_steps`, then lift.

    The approach moves the cartesian target from the start (5 cm before the grasp) along the
    grasp line to `approach_past` metres beyond the grasp pose, in equal steps (at most 2 mm
    each). Closing ramps each flexion motor from its start value to the top of its range; a
    motor's target never leads its position by more than `close_lead` steps of the ramp (so a
    finger blocked by the object presses gently, not with the full ramp); left None, it is the
    env's grasp planner's `demo_close_lead` where the planner sets one, else `CLOSE_LEAD` (VGN's
    poses hold the objects higher, off their centres of mass, and take a firmer squeeze:
    `envs/vgn_planner.py`). The spread motors
    (abduction and thumb opposition: `RobotDescription.spread_motors`) hold their start values.
    The lift raises the target 2 mm per step while the flexion motors keep their closed targets.

    Defaults chosen on seeds 0-19 of the built-in sugar box / tomato soup can / mustard bottle
    (lifts out of 20, fresh cache): stopping at the grasp pose left the object's centre 5 cm off
    the palm and it slipped out at the lift (lead 10: 8 / 12 / 10); 1 cm past gave 10 / 17 / 11,
    2 cm past 10 / 18 / 10. A lead of 3 steps then gave 10 / 17 / 13; leads of 25 and 100 (at
    the grasp pose) were worse, 5 / 8 / 10 and 5 / 0 / 5: a harder squeeze pushes the object out
    of the hand. (All with GRASP_OFFSET x = 0.025; its present value is chosen in
    grasp_planners.py.)
    """

    def __init__(
        self,
        approach_steps: int = 50,
        close_steps: int = 500,
        close_lead: float | None = None,
        approach_past: float = 0.02,
    ):
        if approach_steps < 1 or close_steps < 1:
            raise ValueError(
                f"approach_steps and close_steps must be at least 1, got {approach_steps} and "
                f"{close_steps}"
            )
        self.approach_steps = approach_steps
        self.close_steps = close_steps
        self.close_lead = close_lead
        self.approach_past = approach_past
        self._closing = np.array([m.name not in ICUB.spread_motors for m in ICUB.motors])
        self._top = np.array([m.upper for m in ICUB.motors])

    def reset(self, env: gym.Env) -> None:
        """Read this episode's grasp and start from the env (call right after env.reset)."""
        self._task = env.unwrapped
        self._mapping = self._task.action_mapping
        self._start = self._task.cartesian_target
        line = self._task.grasp_pose.position - self._start[:3]
        length = float(np.linalg.norm(line))
        self._approach = line * (1.0 + self.approach_past / length) / self.approach_steps
        self._open: np.ndarray | None = None
        self._step = 0
        planned = getattr(self._task.planner, "demo_close_lead", CLOSE_LEAD)
        self._lead = planned if self.close_lead is None else self.close_lead

    def _waypoint(self, step: int) -> np.ndarray:
        """The cartesian target (position, yaw, pitch, roll) the schedule has after `step`."""
        waypoint = self._start.copy()
        waypoint[:3] += self._approach * min(step + 1, self.approach_steps)
        waypoint[2] += LIFT_STEP * max(0, step + 1 - self.approach_steps - self.close_steps)
        return waypoint

    def act(self, obs: dict[str, np.ndarray]) -> np.ndarray:
        """The next action for the observation `obs`: from the present cartesian target and motor
        positions to the schedule's next ones (so a perturbed step is corrected by the next)."""
        motors = obs["joints"]
        if self._open is None:
            self._open = motors.copy()
        step, self._step = self._step, self._step + 1
        cartesian = self._waypoint(step) - self._task.cartesian_target
        cartesian[3:] = (cartesian[3:] + np.pi) % (2 * np.pi) - np.pi
        if step < self.approach_steps:
            target = self._open
        else:
            closed = min(step - self.approach_steps + 1, self.close_steps) / self.close_steps
            span = self._top - self._open
            ramp = self._open + span * closed
            lead = motors + span * self._lead / self.close_steps
            target = np.where(self._closing, np.minimum(ramp, lead), self._open)
        return self._mapping.normalise(cartesian, target - motors).astype(np.float32)
