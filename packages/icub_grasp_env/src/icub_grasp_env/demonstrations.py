"""The scripted demonstrations (docs/task.md section 7): approach along the grasp line, close the
hand, lift.

Open-loop but expressed as env actions (15-D in [-1, 1]), so agents can store them in replay
buffers like any policy's actions:

    policy = DemonstrationPolicy()
    obs, info = env.reset(seed=0)
    policy.reset(env)
    while not done:
        obs, reward, terminated, truncated, info = env.step(policy.act(obs))
"""

from __future__ import annotations

import gymnasium as gym
import numpy as np

from icub_grasp_env.robot.spec_tables import HAND_MOTORS

HELD_MOTORS = ("r_hand_finger", "r_thumb_oppose")  # abduction and thumb opposition stay put
LIFT_STEP = 0.002  # m per env step


class DemonstrationPolicy:
    """Approach the planned grasp in `approach_steps` steps, close over `close_steps`, then lift.

    The approach moves the cartesian target from the start (5 cm before the grasp) along the
    grasp line to `approach_past` metres beyond the grasp pose, in equal steps (at most 2 mm
    each). Closing ramps each flexion motor from its start value to the top of its range; a
    motor's target never leads its position by more than `close_lead` steps of the ramp (so a
    finger blocked by the object presses gently, not with the full ramp). Abduction and thumb
    opposition hold their start values. The lift raises the target 2 mm per step while the
    flexion motors keep their closed targets.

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
        close_lead: float = 3.0,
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
        self._closing = np.array([m.name not in HELD_MOTORS for m in HAND_MOTORS])
        self._top = np.array([m.upper for m in HAND_MOTORS])

    def reset(self, env: gym.Env) -> None:
        """Read this episode's grasp and start from the env (call right after env.reset)."""
        task = env.unwrapped
        self._mapping = task.action_mapping
        start = task.cartesian_target[:3]
        line = task.grasp_pose.position - start
        length = float(np.linalg.norm(line))
        self._approach = line * (1.0 + self.approach_past / length) / self.approach_steps
        self._open: np.ndarray | None = None
        self._step = 0

    def act(self, obs: dict[str, np.ndarray]) -> np.ndarray:
        """The next action for the observation `obs`."""
        motors = obs["joints"]
        if self._open is None:
            self._open = motors.copy()
        step, self._step = self._step, self._step + 1
        cartesian = np.zeros(6)
        if step < self.approach_steps:
            cartesian[:3] = self._approach
            target = np.where(self._closing, motors, self._open)
        else:
            closed = min(step - self.approach_steps + 1, self.close_steps) / self.close_steps
            span = self._top - self._open
            ramp = self._open + span * closed
            lead = motors + span * self.close_lead / self.close_steps
            target = np.where(self._closing, np.minimum(ramp, lead), self._open)
            if step >= self.approach_steps + self.close_steps:
                cartesian[2] = LIFT_STEP
        return self._mapping.normalise(cartesian, target - motors).astype(np.float32)
