"""``gpayn``: SAC whose replay buffer starts with transitions of the scripted demonstrations."""

from __future__ import annotations

from resprect_agent.core.loop import Trainer
from resprect_agent.errors import EnvSetupError
from resprect_agent.methods.base import Context, Method


def demonstration_policy():
    """The env package's scripted grasping pipeline (imported lazily: only two methods use it)."""
    try:
        from icub_grasp_env.demonstrations import DemonstrationPolicy
    except ImportError as err:
        raise EnvSetupError(f"scripted demonstrations are unavailable ({err})") from None
    return DemonstrationPolicy()


class GPAYNMethod(Method):
    """SAC with ``gpayn_demo_transitions`` demonstration transitions prefilled in the buffer."""

    name = "gpayn"

    def before_training(self, trainer: Trainer, ctx: Context) -> None:
        """Roll out the demonstrations into the trainer's buffer (not counted as env steps)."""
        policy, env, flatten = demonstration_policy(), trainer.env, trainer.flatten
        obs, _ = env.reset(seed=ctx.seed + 1_000_000)
        policy.reset(env)
        for _ in range(ctx.config.gpayn_demo_transitions):
            action = policy.act(obs)
            next_obs, reward, terminated, truncated, _ = env.step(action)
            trainer.buffer.add(flatten(obs), action, reward, flatten(next_obs), terminated)
            obs = next_obs
            if terminated or truncated:
                obs, _ = env.reset()
                policy.reset(env)
