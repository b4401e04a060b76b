"""The training loop shared by every method: collect, train on schedule, evaluate, log, save."""

from __future__ import annotations

import time
from collections import deque
from collections.abc import Callable
from typing import Any

import gymnasium as gym
from tqdm import tqdm

from resprect_agent.config import Config
from resprect_agent.core.buffer import ReplayBuffer
from resprect_agent.core.evaluate import EvalResult, end_shares, episode_end
from resprect_agent.core.flatten import ObsFlattener
from resprect_agent.core.metrics import MetricsLog
from resprect_agent.core.sac import SAC


class Trainer:
    """Steps one env with the agent, stores transitions, runs SAC updates every ``train_freq``."""

    def __init__(
        self,
        agent: SAC,
        env: gym.Env,
        buffer: ReplayBuffer,
        flatten: ObsFlattener,
        config: Config,
        critic_burn_in: int = 0,
    ) -> None:
        self.agent, self.env, self.buffer, self.flatten, self.config = (
            agent,
            env,
            buffer,
            flatten,
            config,
        )
        self.critic_burn_in = critic_burn_in  # env steps of critic-only updates at the start
        self.step = 0
        self.episodes = 0
        self.successes: deque[float] = deque(maxlen=config.train_success_window)
        self.returns: deque[float] = deque(maxlen=config.train_success_window)
        self.ends: deque[str] = deque(maxlen=config.train_success_window)  # episode_end()
        self.losses: dict[str, Any] = {}
        self.best: tuple[float, float] | None = None  # (success rate, mean return): `improves`
        self.best_step = 0
        self.obs: Any = None
        self._episode_return = 0.0

    def reset(self, seed: int | None = None) -> None:
        """Start a new episode (seeded on the first call of a run)."""
        self.obs, _ = self.env.reset(seed=seed)
        self._episode_return = 0.0

    def collect(self, steps: int) -> None:
        """Run ``steps`` env steps, training on the schedule of the config."""
        cfg = self.config
        for _ in range(steps):
            if self.obs is None:
                self.reset()
            flat = self.flatten(self.obs)
            if self.step < cfg.learning_starts:
                action = self.env.action_space.sample()
            else:
                action = self.agent.act(flat)
            next_obs, reward, terminated, truncated, info = self.env.step(action)
            self.buffer.add(flat, action, reward, self.flatten(next_obs), terminated)
            self._episode_return += float(reward)
            self.obs = next_obs
            if terminated or truncated:
                self.episodes += 1
                self.successes.append(float(info.get("is_success", False)))
                self.returns.append(self._episode_return)
                self.ends.append(episode_end(terminated, info))
                self.obs = None
            self.step += 1
            if self.step >= cfg.learning_starts and self.step % cfg.train_freq == 0:
                self.losses = self._train(cfg.gradient_steps)

    def _train(self, gradient_steps: int) -> dict[str, Any]:
        """SAC updates, or during ``critic_burn_in`` critic updates alone (the actor fixed)."""
        if self.step > self.critic_burn_in:
            return self.agent.train(self.buffer, gradient_steps)
        for _ in range(gradient_steps):
            critic_loss = self.agent.evaluate_policy(self.agent.minibatch(self.buffer))
        return {"critic_loss": critic_loss}

    def improves(self, result: EvalResult) -> bool:
        """Whether ``result`` beats every earlier evaluation of the run (success rate, then mean
        return: SB3's best model, with ties kept at the earlier step); it becomes the best."""
        key = (result.success_rate, result.mean_return)
        if self.best is not None and key <= self.best:
            return False
        self.best, self.best_step = key, self.step
        return True

    @property
    def between_episodes(self) -> bool:
        """True when the last step ended an episode: the next step starts a new one."""
        return self.obs is None

    def train_success(self) -> float:
        """Success rate of the last ``train_success_window`` training episodes (nan before any)."""
        return sum(self.successes) / len(self.successes) if self.successes else float("nan")

    def state_dict(self) -> dict[str, Any]:
        """Counters and recent episode statistics.

        The env's own state is not kept: a run resumes exactly from a checkpoint written
        between episodes; from one written mid-episode, that episode starts over.
        """
        return {
            "step": self.step,
            "episodes": self.episodes,
            "successes": list(self.successes),
            "returns": list(self.returns),
            "ends": list(self.ends),
            "best": None if self.best is None else list(self.best),
            "best_step": self.best_step,
        }

    def load_state_dict(self, state: dict[str, Any]) -> None:
        """Restore what ``state_dict`` returned."""
        self.step, self.episodes = state["step"], state["episodes"]
        self.successes.extend(state["successes"])
        self.returns.extend(state["returns"])
        self.ends.extend(state.get("ends", ()))  # absent from checkpoints before it was kept
        self.take_best(state)

    def take_best(self, state: dict[str, Any]) -> None:
        """The best evaluation recorded in ``state`` (a ``state_dict``; none in checkpoints
        written before it was kept)."""
        best = state.get("best")
        self.best = None if best is None else (float(best[0]), float(best[1]))
        self.best_step = int(state.get("best_step", 0))


def run_training(
    trainer: Trainer,
    evaluate: Callable[[], EvalResult],
    log: MetricsLog,
    save: Callable[[float], None],
    wall_offset: float = 0.0,
    progress: bool = True,
    save_best: Callable[[float], None] | None = None,
) -> None:
    """Train to ``total_timesteps``: evaluate at step 0 of a fresh run (the policy the run
    starts from: a base's, so that ``best.pt`` is never one the evaluations rank below it) and
    every ``eval_every``, log, checkpoint every ``checkpoint_every`` and at the end;
    ``save(wall_time)`` writes the checkpoint, ``save_best(wall_time)`` the policy of each
    evaluation that `Trainer.improves` on the best.

    A periodic checkpoint waits for the episode running at its due step to end (at most
    ``checkpoint_every`` steps more), so that a killed run resumes exactly where it was.
    """
    cfg = trainer.config
    start, start_step = time.perf_counter(), trainer.step

    def evaluation() -> None:
        result, elapsed = evaluate(), time.perf_counter() - start
        log.evaluation(trainer.step, result, wall_offset + elapsed, trainer.train_success())
        if trainer.improves(result) and save_best is not None:
            save_best(wall_offset + elapsed)

    if trainer.step == 0:
        evaluation()
    due = _next_multiple(trainer.step, cfg.checkpoint_every)
    bar = tqdm(total=cfg.total_timesteps, initial=trainer.step, unit="step", disable=not progress)
    while trainer.step < cfg.total_timesteps:
        trainer.collect(1)
        step, elapsed = trainer.step, time.perf_counter() - start
        fps = (step - start_step) / max(elapsed, 1e-9)
        last = step == cfg.total_timesteps
        if step % cfg.log_every == 0 or last:
            log.scalars(step, "losses", {k: float(v) for k, v in trainer.losses.items()})
            charts = {"fps": fps, "train_success_rate": trainer.train_success()}
            if trainer.returns:
                charts["episodic_return"] = trainer.returns[-1]
            log.scalars(step, "charts", charts)
            log.ends(step, "charts/train", end_shares(trainer.ends))
        if step % cfg.eval_every == 0 or last:
            evaluation()
        if last or (
            step >= due and (trainer.between_episodes or step >= due + cfg.checkpoint_every)
        ):
            save(wall_offset + elapsed)
            due = _next_multiple(step, cfg.checkpoint_every)
        if step % 100 == 0 or last:
            bar.set_postfix(
                fps=f"{fps:.0f}", success=f"{trainer.train_success():.2f}", refresh=False
            )
            bar.update(step - bar.n)
    bar.close()


def _next_multiple(step: int, every: int) -> int:
    """The first multiple of ``every`` after ``step``."""
    return (step // every + 1) * every
