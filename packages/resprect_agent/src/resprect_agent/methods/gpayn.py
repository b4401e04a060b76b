"""``gpayn``: SAC whose replay buffer starts with transitions of the scripted demonstrations."""

from __future__ import annotations

import numpy as np
from tqdm import tqdm

from resprect_agent.config import Config
from resprect_agent.core.buffer import ReplayBuffer
from resprect_agent.core.demo_mix import DemonstrationMix
from resprect_agent.core.loop import Trainer
from resprect_agent.errors import ConfigError, EnvSetupError
from resprect_agent.methods.base import Context, Method


def demonstration_policy(config: Config):
    """The env package's scripted grasping pipeline (imported lazily: only two methods use it)."""
    try:
        from icub_grasp_env.demonstrations import DemonstrationPolicy
    except ImportError as err:
        raise EnvSetupError(f"scripted demonstrations are unavailable ({err})") from None
    return DemonstrationPolicy(close_steps=config.demo_close_steps)


class GPAYNMethod(Method):
    """SAC with ``gpayn_demo_transitions`` demonstration transitions prefilled in the buffer.

    With ``demo_batch_share`` > 0 the demonstrations get a buffer of their own and that share of
    every minibatch, and ``bc_weight`` adds a behaviour-cloning term on them (deviations from the
    paper, see the ``cpu`` preset).
    """

    name = "gpayn"

    def make_buffer(self, ctx: Context, obs_dim: int, act_dim: int) -> ReplayBuffer:
        """The replay buffer, or with ``demo_batch_share`` the online + demonstration pair."""
        cfg = ctx.config
        online = super().make_buffer(ctx, obs_dim, act_dim)
        if not cfg.demo_batch_share:
            if cfg.bc_weight:
                raise ConfigError(
                    "bc_weight needs demonstration rows in each batch: set demo_batch_share "
                    "(for example 0.5) or bc_weight=0"
                )
            return online
        # twice the transitions: room for all of them even if every one ended an episode
        demos = ReplayBuffer(2 * cfg.gpayn_demo_transitions, obs_dim, act_dim, ctx.device)
        return DemonstrationMix(online, demos, cfg.demo_batch_share)

    def before_training(self, trainer: Trainer, ctx: Context) -> None:
        """Roll out the demonstrations into the trainer's buffer (not counted as env steps; with
        ``demo_noise`` their actions perturbed, which the closed-loop demonstrator corrects),
        then clone them into the actor for ``gpayn_pretrain_steps`` gradient steps and train the
        critics on that cloned policy (the actor fixed) for as many.

        SAC trained offline on the demonstrations alone diverged here (mean Q 458 to 1.4e6 after
        10k steps on the mustard proxy, against returns near 100: the actor follows the critics
        out of the data); with untrained critics, the first 5k online steps undid the cloned
        policy (mustard proxy: 7 of 10 evaluation lifts after cloning, 0 of 5 at 5k steps).
        """
        policy, env, flatten = demonstration_policy(ctx.config), trainer.env, trainer.flatten
        buffer, cfg = trainer.buffer, ctx.config

        def steps(n: int, what: str, unit: str) -> tqdm:
            return tqdm(range(n), what, unit=unit, disable=not ctx.progress or not n)

        add = buffer.add_demonstration if isinstance(buffer, DemonstrationMix) else buffer.add
        obs, _ = env.reset(seed=ctx.seed + 1_000_000)
        policy.reset(env)
        noise = np.random.default_rng(ctx.seed + 1_000_000)
        low, high = env.action_space.low, env.action_space.high
        for _ in steps(cfg.gpayn_demo_transitions, "demonstrations", "step"):
            action = policy.act(obs)
            if cfg.demo_noise:  # the executed action is stored: the critics see what happened
                action = action + cfg.demo_noise * noise.standard_normal(action.shape)
                action = np.clip(action, low, high).astype(np.float32)
            next_obs, reward, terminated, truncated, _ = env.step(action)
            add(flatten(obs), action, reward, flatten(next_obs), terminated)
            obs = next_obs
            if terminated or truncated:
                obs, _ = env.reset()
                policy.reset(env)
        agent = trainer.agent
        for _ in steps(cfg.gpayn_pretrain_steps, "cloning", "update"):
            agent.clone(buffer.sample(cfg.batch_size))
        for _ in steps(cfg.gpayn_pretrain_steps, "critic pre-training", "update"):
            agent.evaluate_policy(agent.minibatch(buffer))
