"""rsl_rl's PPO through the ``RslVecEnv`` adapter: ICubGrasp-v0's run folder and resume, the
adapter's done / time-out semantics against the env's own, and learning on a small env."""

from __future__ import annotations

import csv
import json
from pathlib import Path
from typing import ClassVar

import gymnasium as gym
import numpy as np
import pytest
import torch
from agent_envs import TINY
from resprect_agent.config import PRESETS, with_values
from resprect_agent.core.checkpoint import PPOCheckpoint, load_checkpoint
from resprect_agent.core.evaluate import evaluate
from resprect_agent.core.flatten import ObsFlattener
from resprect_agent.core.metrics import COLUMNS, END_COLUMNS
from resprect_agent.env_factory import EnvSpec, make_env
from resprect_agent.train import main
from tensorboard.backend.event_processing.event_accumulator import EventAccumulator

pytest.importorskip("rsl_rl", reason="rsl-rl-lib is not installed (pip install -e '.[ppo]')")

from resprect_agent.methods.ppo import make_vector_env  # after the skip: needs the extra
from resprect_agent.rsl_vecenv import RslVecEnv

PPO_TINY = [*TINY, "--set", "ppo_vectorization=sync", "--set", "ppo_num_envs=2"]


def rows(out: Path) -> list[dict[str, float]]:
    """metrics.csv as numbers."""
    with (out / "metrics.csv").open() as f:
        return [{k: float(v) for k, v in row.items()} for row in csv.DictReader(f)]


def adam_steps(checkpoint: PPOCheckpoint) -> int:
    """Updates the checkpoint's PPO optimiser has taken."""
    return int(checkpoint.ppo["optimizer_state_dict"]["state"][0]["step"])


def test_ppo_on_icub_writes_the_run_folder_and_resumes(tmp_path, capsys) -> None:
    """3 rollouts of 2 envs x 16 steps, then a resume to 5: the folder of the SAC methods, the
    privileged critic's wider input, and a resumed run that continues the checkpoint's updates."""
    out = tmp_path / "run"
    args = [
        "--method", "ppo", "--obj", "mustard_bottle", "--out", str(out),
        "--max-episode-steps", "20", *PPO_TINY, "--set", "ppo_steps_per_env=16",
        "--set", "eval_every=64", "--set", "checkpoint_every=32",
        "--set", "ppo_privileged_critic=true",
    ]  # fmt: skip
    assert main([*args, "--total-timesteps", "96"]) == 0
    first = rows(out)
    assert [r["timesteps"] for r in first] == [64, 96]
    with (out / "metrics.csv").open() as f:
        assert next(csv.reader(f)) == [*COLUMNS, *END_COLUMNS]
    for row in first:
        assert sum(row[c] for c in END_COLUMNS) == pytest.approx(1.0)
        assert row["episode_length"] == 20 and row["end_time_limit"] == 1.0
    tb = EventAccumulator(str(out / "tensorboard"))
    tb.Reload()
    tags = tb.Tags()["scalars"]
    for tag in ("losses/value", "losses/surrogate", "losses/learning_rate", "eval/success_rate"):
        assert tag in tags, tags
    assert "charts/train_success_rate" in tags and "charts/episodic_return" in tags
    assert (out / "success_rate.png").read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    assert json.loads((out / "config.json").read_text())["method"] == "ppo"

    checkpoint = load_checkpoint(out)
    assert checkpoint.method == "ppo" and checkpoint.step == 96
    assert checkpoint.episodes == 4  # 96 steps of 2 envs, 20-step episodes
    actor, critic = checkpoint.ppo["actor_state_dict"], checkpoint.ppo["critic_state_dict"]
    state_dim = actor["mlp.0.weight"].shape[1]  # the cpu preset's keys, hand frame ones too
    assert state_dim == 6 + 9 + 3 + 5 + 3 + 9 and critic["mlp.0.weight"].shape[1] == state_dim + 7
    per_rollout = PRESETS["cpu"].ppo_epochs * PRESETS["cpu"].ppo_mini_batches
    assert adam_steps(checkpoint) == 3 * per_rollout

    capsys.readouterr()
    assert main([*args, "--resume", "--total-timesteps", "160"]) == 0
    assert f"resuming {out} at step 96 of 160" in capsys.readouterr().out
    resumed = rows(out)
    assert resumed[:2] == first and [r["timesteps"] for r in resumed] == [64, 96, 128, 160]
    checkpoint = load_checkpoint(out)
    assert checkpoint.step == 160  # the episodes restarted at step 96: 1 more each
    assert checkpoint.episodes == 4 + 2
    assert adam_steps(checkpoint) == 5 * per_rollout  # the checkpoint's optimiser went on


def test_adapter_dones_and_time_outs_follow_the_env() -> None:
    """Two ICubGrasp-v0 envs through the adapter against two stepped alone with the same seeds
    and actions: rewards, observations after self-resets, dones (terminated or truncated) and
    time_outs (truncated, not terminated), with one termination and one truncation seen."""
    spec = EnvSpec(obj="mustard_bottle", max_episode_steps=70)
    config = with_values(PRESETS["cpu"], {"ppo_num_envs": 2, "ppo_vectorization": "sync"}, "test")
    vec = RslVecEnv(make_vector_env(spec, config, "cpu"), 0, 10, torch.device("cpu"), 70)
    alone = [make_env(spec) for _ in range(2)]
    flatten = ObsFlattener(alone[0].observation_space)
    obs = [env.reset(seed=i)[0] for i, env in enumerate(alone)]
    rng = np.random.default_rng(0)
    seen = {"terminated": 0, "truncated": 0}
    for _ in range(75):  # env 0 drives the hand out of reach (ik_failure), env 1 hits the limit
        actions = np.stack([np.ones(15), 0.05 * rng.uniform(-1, 1, 15)]).astype(np.float32)
        got, rewards, dones, extras = vec.step(torch.from_numpy(actions))
        for i, env in enumerate(alone):
            obs[i], reward, terminated, truncated, _ = env.step(actions[i])
            if terminated or truncated:
                seen["terminated" if terminated else "truncated"] += 1
                obs[i], _ = env.reset()
            assert rewards[i].item() == pytest.approx(reward, rel=1e-6, abs=1e-6)
            assert dones[i].item() == int(terminated or truncated)
            assert extras["time_outs"][i].item() == int(truncated and not terminated)
            np.testing.assert_allclose(got["policy"][i].numpy(), flatten(obs[i]), atol=1e-6)
    assert seen == {"terminated": 1, "truncated": 1}
    ends = sorted((e.end, e.length) for e in vec.recent)
    assert ends[0][0] == "ik_failure" and ends[0][1] < 70 and ends[1] == ("time_limit", 70)
    assert vec.episode_length_buf.tolist() == [75 - ends[0][1], 5]
    vec.close()


class Reach(gym.Env):
    """Move a point to a target on a line: obs (x, target), x += 0.25 a, reward -|x - target|;
    10 steps (the registered limit). Holding still returns about -5, reaching it about -1.5."""

    metadata: ClassVar[dict] = {"render_modes": []}
    observation_space = gym.spaces.Box(-2.0, 2.0, (2,), np.float32)
    action_space = gym.spaces.Box(-1.0, 1.0, (1,), np.float32)

    def reset(self, *, seed: int | None = None, options: dict | None = None):
        super().reset(seed=seed)
        self.x, self.target = 0.0, float(self.np_random.uniform(-1, 1))
        return np.array([self.x, self.target], np.float32), {}

    def step(self, action: np.ndarray):
        self.x = float(np.clip(self.x + 0.25 * float(action[0]), -2, 2))
        distance = abs(self.x - self.target)
        obs = np.array([self.x, self.target], np.float32)
        return obs, -distance, False, False, {"is_success": distance < 0.1}


gym.register("PPOReach-v0", entry_point=Reach, max_episode_steps=10)


def test_ppo_improves_on_a_small_env(tmp_path) -> None:
    """rsl_rl's PPO through the adapter, 32 rollouts of 8 envs x 32 steps: its evaluation return
    goes from under half the way from holding still's to the best (the greedy policy's, on the
    same evaluation seeds; here 0.29 after the first rollout) to over 85 % of it (here 0.97)."""
    out = tmp_path / "reach"
    args = [
        "--method", "ppo", "--env", "PPOReach-v0", "--out", str(out),
        "--total-timesteps", "8192", *PPO_TINY, "--set", "ppo_num_envs=8",
        "--set", "ppo_steps_per_env=32", "--set", "eval_every=256", "--set", "eval_episodes=20",
        "--set", "ppo_init_std=0.5",
    ]  # fmt: skip
    assert main(args) == 0
    table = rows(out)
    config, env = PRESETS["cpu"], gym.make("PPOReach-v0")
    still = evaluate(env, lambda obs: np.zeros(1), 20, config.eval_seed).mean_return
    best = evaluate(env, lambda obs: np.clip(4 * (obs[1:] - obs[:1]), -1, 1), 20, config.eval_seed)
    way = [(r["mean_return"] - still) / (best.mean_return - still) for r in table]
    assert len(table) == 32 and still < best.mean_return - 1
    assert way[0] < 0.5 and way[-1] > 0.85, way
    ppo = load_checkpoint(out).ppo  # no privileged group: the critic sees what the actor does
    assert ppo["actor_state_dict"]["mlp.0.weight"].shape[1] == 2
    assert ppo["critic_state_dict"]["mlp.0.weight"].shape[1] == 2
