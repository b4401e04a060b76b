"""``ppo``: rsl_rl's PPO from scratch (rsl-rl-lib, the ``ppo`` extra), run by its
``OnPolicyRunner`` on a vector env of the run's env through ``rsl_vecenv.RslVecEnv``.

It writes the run folder of the SAC methods: config.json, metrics.csv with the same columns,
TensorBoard, success_rate.png and checkpoints. rsl_rl's runner gets no log folder (it writes no
files): each ``learn(1)`` is one rollout and update, after which ``train_ppo`` evaluates, logs and
checkpoints on the config's schedule, at the first rollout end at or past each due step. A
resumed run continues from its checkpoint's networks, optimiser, adapted learning rate,
observation normaliser, counters and random generators; the episodes that were running start
over, from reset seeds ``seed + step`` (a vector env's episodes never all end together).
"""

from __future__ import annotations

import dataclasses
import importlib.util
import time
from collections.abc import Callable
from pathlib import Path
from typing import Any

import gymnasium as gym
import numpy as np
import torch
from tqdm import tqdm

from resprect_agent.config import Config
from resprect_agent.core.checkpoint import (
    LAST,
    PPO_METHOD,
    PREVIOUS,
    PPOCheckpoint,
    Run,
    rng_states,
    set_rng_states,
)
from resprect_agent.core.evaluate import end_shares, evaluate
from resprect_agent.core.metrics import MetricsLog
from resprect_agent.env_factory import EnvSpec, make_env
from resprect_agent.errors import ConfigError
from resprect_agent.methods.base import Context, Method


class PPOMethod(Method):
    """rsl_rl's PPO from scratch; ``train_ppo`` runs it (``Method``'s SAC parts go unused)."""

    name = PPO_METHOD

    def check_installed(self) -> None:
        """rsl-rl-lib (the ``ppo`` extra) must import."""
        if (
            importlib.util.find_spec("rsl_rl") is None
            or importlib.util.find_spec("tensordict") is None
        ):
            raise ConfigError("method ppo needs rsl-rl-lib: pip install -e '.[ppo]'")


def runner_config(config: Config, privileged: bool) -> dict[str, Any]:
    """``OnPolicyRunner``'s train_cfg from the config's ``ppo_*`` keys, ``hidden_sizes`` and
    ``gamma`` (ELU activations and the adaptive learning rate, rsl_rl's defaults)."""
    model = {
        "class_name": "MLPModel",
        "hidden_dims": list(config.hidden_sizes),
        "activation": "elu",
        "obs_normalization": config.ppo_obs_normalization,
    }
    return {
        "num_steps_per_env": config.ppo_steps_per_env,
        "obs_groups": {
            "actor": ["policy"],
            "critic": ["policy", "privileged"] if privileged else ["policy"],
        },
        "algorithm": {
            "class_name": "PPO",
            "num_learning_epochs": config.ppo_epochs,
            "num_mini_batches": config.ppo_mini_batches,
            "clip_param": config.ppo_clip,
            "gamma": config.gamma,
            "lam": config.ppo_lam,
            "value_loss_coef": config.ppo_value_loss_coef,
            "entropy_coef": config.ppo_entropy_coef,
            "learning_rate": config.ppo_learning_rate,
            "max_grad_norm": config.ppo_max_grad_norm,
            "schedule": "adaptive",
            "desired_kl": config.ppo_desired_kl,
        },
        "actor": {
            **model,
            "distribution_cfg": {
                "class_name": "GaussianDistribution",
                "init_std": config.ppo_init_std,
            },
        },
        "critic": model,
    }


class RunnerLog:
    """Stands in for rsl_rl's ``Logger`` (the runner's logging hook): keeps the last update's
    losses, learning rate and action std for this run's TensorBoard; writes no files."""

    writer = None  # the runner saves its own model files only where its logger has a writer

    def __init__(self) -> None:
        self.losses: dict[str, float] = {}

    def init_logging_writer(self) -> None:
        """Nothing to open."""

    def process_env_step(self, *step: Any) -> None:
        """Episode statistics come from ``RslVecEnv.recent`` instead."""

    def stop_logging_writer(self) -> None:
        """Nothing to close (rsl-rl-lib 5.5.2 calls it after every ``learn``)."""

    def abort_logging_writer(self) -> None:
        """Nothing to close (5.5.2, when ``learn`` raises)."""

    def log(self, *, loss_dict: dict, learning_rate: float, action_std: torch.Tensor, **_) -> None:
        """Keep what the update reported."""
        self.losses = {
            **{k: float(v) for k, v in loss_dict.items()},
            "learning_rate": float(learning_rate),
            "action_std": action_std.detach().mean().item(),
        }


def make_vector_env(spec: EnvSpec, config: Config, device: str) -> gym.vector.VectorEnv:
    """``ppo_num_envs`` envs of ``spec`` that reset themselves in the step that ends an episode;
    async workers are spawned, not forked (EGL hangs in a child forked after rendering)."""
    fns = [lambda: make_env(spec, None, device)] * config.ppo_num_envs
    mode = gym.vector.AutoresetMode.SAME_STEP
    if config.ppo_vectorization == "async":
        return gym.vector.AsyncVectorEnv(fns, context="spawn", autoreset_mode=mode)
    return gym.vector.SyncVectorEnv(fns, autoreset_mode=mode)


def _crossed(step: int, stride: int, every: int) -> bool:
    """Whether the last ``stride`` steps up to ``step`` passed a multiple of ``every``."""
    return step // every > (step - stride) // every


def train_ppo(
    out: Path,
    ctx: Context,
    spec: EnvSpec,
    eval_env: gym.Env,
    log: MetricsLog,
    run: Run,
    resumed: PPOCheckpoint | None,
    on_checkpoint: Callable[[int, float], None] | None = None,
) -> None:
    """Train to ``total_timesteps`` in whole rollouts: evaluate every ``eval_every`` env steps,
    log every ``log_every``, checkpoint every ``checkpoint_every`` and at the end."""
    from rsl_rl.runners import OnPolicyRunner  # the ppo extra (PPOMethod.check_installed)

    from resprect_agent.rsl_vecenv import EpisodeEnd, RslVecEnv

    cfg, device = ctx.config, ctx.device
    privileged = cfg.ppo_privileged_critic and spec.id.startswith("ICubGrasp")
    train_spec = dataclasses.replace(spec, privileged=privileged)  # eval_env: never the pose
    step = resumed.step if resumed else 0
    vec = RslVecEnv(
        make_vector_env(train_spec, cfg, str(device)),
        ctx.seed + step,
        cfg.train_success_window,
        device,
        eval_env.spec.max_episode_steps or 0,  # 0: the env sets no limit
    )
    runner = OnPolicyRunner(vec, runner_config(cfg, privileged), log_dir=None, device=str(device))
    runner.logger = RunnerLog()
    stride = vec.num_envs * cfg.ppo_steps_per_env
    wall = 0.0
    if resumed is not None:
        runner.alg.load(resumed.ppo, None, strict=True)
        wall, vec.episodes = resumed.wall_time, resumed.episodes
        vec.recent.extend(EpisodeEnd(*episode) for episode in resumed.recent)
        set_rng_states(resumed.rng, None)
        print(f"resuming {out} at step {step} of {cfg.total_timesteps}")
    else:
        rollouts = -(-cfg.total_timesteps // stride)
        print(
            f"ppo: {rollouts:,} rollouts of {vec.num_envs} envs x {cfg.ppo_steps_per_env} "
            f"steps ({stride:,} env steps each, {cfg.ppo_vectorization} vector env)",
            flush=True,
        )
    actor = runner.alg.get_policy()

    def policy(obs: Any) -> np.ndarray:
        """The actor's mean action, clipped to the action space."""
        with torch.inference_mode():
            return vec.clip(actor(vec.groups(obs, 1, device, ("policy",))))[0]

    def train_success() -> float:
        """Success rate of the recent training episodes (nan before any)."""
        return float(np.mean([e.success for e in vec.recent])) if vec.recent else float("nan")

    def save(wall_time: float) -> None:
        """Write the checkpoint of the run as it stands (rsl_rl's ``alg.save()`` under ppo)."""
        checkpoint = PPOCheckpoint(
            **run.kwargs(),
            ppo=runner.alg.save(),
            step=step,
            episodes=vec.episodes,
            recent=[list(e) for e in vec.recent],
            wall_time=wall_time,
            rng=rng_states(None),
        )
        checkpoint.save(out / LAST, out / PREVIOUS)
        if on_checkpoint is not None:
            on_checkpoint(step, wall_time)

    start, start_step = time.perf_counter(), step
    bar = tqdm(total=cfg.total_timesteps, initial=step, unit="step", disable=not ctx.progress)
    try:
        while step < cfg.total_timesteps:
            runner.learn(1)
            step += stride
            elapsed = time.perf_counter() - start
            fps = (step - start_step) / max(elapsed, 1e-9)
            last = step >= cfg.total_timesteps
            if _crossed(step, stride, cfg.log_every) or last:
                log.scalars(step, "losses", runner.logger.losses)
                charts = {"fps": fps, "train_success_rate": train_success()}
                if vec.recent:
                    charts["episodic_return"] = vec.recent[-1].ret
                log.scalars(step, "charts", charts)
                log.ends(step, "charts/train", end_shares(e.end for e in vec.recent))
            if _crossed(step, stride, cfg.eval_every) or last:
                result = evaluate(eval_env, policy, cfg.eval_episodes, cfg.eval_seed)
                log.evaluation(step, result, wall + elapsed, train_success())
            if _crossed(step, stride, cfg.checkpoint_every) or last:
                save(wall + elapsed)
            bar.set_postfix(fps=f"{fps:.0f}", success=f"{train_success():.2f}", refresh=False)
            bar.update(min(step, cfg.total_timesteps) - bar.n)
    finally:
        bar.close()
        vec.close()
