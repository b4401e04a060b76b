"""The scripted demonstrations of SPEC 8: approach along the grasp line, close the hand, lift.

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

    The approach moves the cartesian target from the start (5 cm before the grasp) to the grasp
    pose in equal steps (at most 2 mm each). Closing ramps each flexion motor from its start value
    to the top of its range; a motor's target never leads its position by more than `close_lead`
    steps of the ramp (so a finger blocked by the object presses gently, not with the full
    ramp). Abduction and thumb opposition hold their start values. The lift raises the target
    2 mm per step while the flexion motors keep their closed targets.
    """

    def __init__(self, approach_steps: int = 50, close_steps: int = 500, close_lead: float = 10.0):
        self.approach_steps = approach_steps
        self.close_steps = close_steps
        self.close_lead = close_lead
        self._closing = np.array([m.name not in HELD_MOTORS for m in HAND_MOTORS])
        self._top = np.array([m.upper for m in HAND_MOTORS])

    def reset(self, env: gym.Env) -> None:
        """Read this episode's grasp and start from the env (call right after env.reset)."""
        task = env.unwrapped
        self._mapping = task.action_mapping
        start = task.cartesian_target[:3]
        self._approach = (task.grasp_pose.position - start) / self.approach_steps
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
