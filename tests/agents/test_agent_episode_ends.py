"""How episodes ended, as evaluation and training report it: ICubGrasp-v0's named terminations,
the step limit, and the unnamed terminations of other envs."""

from __future__ import annotations

import gymnasium as gym
import icub_grasp_env  # noqa: F401 (registers ICubGrasp-v0)
import numpy as np
import pytest
from resprect_agent.core.evaluate import (
    TERMINATED,
    TIME_LIMIT,
    end_shares,
    episode_end,
    evaluate,
)


def test_an_episode_end_is_the_env_termination_else_terminated_or_the_time_limit():
    assert episode_end(True, {"termination": "ik_failure"}) == "ik_failure"
    assert episode_end(True, {}) == TERMINATED
    assert episode_end(True, {"termination": None}) == TERMINATED
    assert episode_end(False, {"termination": None}) == TIME_LIMIT


def test_end_shares_count_each_end():
    shares = end_shares(["success", "ik_failure", "success", TIME_LIMIT])
    assert shares == {"ik_failure": 0.25, "success": 0.5, TIME_LIMIT: 0.25}
    assert end_shares([]) == {}


def test_evaluation_reports_how_icub_grasp_episodes_ended():
    env = gym.make("ICubGrasp-v0", obj="tomato_soup_can", max_episode_steps=20)
    away = np.zeros(15, np.float32)
    away[1:3] = 1.0  # the hand target leaves the arm's reach: an IK failure, or the step limit
    result = evaluate(env, lambda obs: away, episodes=2, seed=700)
    env.close()
    assert sum(result.ends.values()) == pytest.approx(1.0)
    assert set(result.ends) <= {"ik_failure", TIME_LIMIT}
    still = gym.make("ICubGrasp-v0", obj="tomato_soup_can", max_episode_steps=5)
    result = evaluate(still, lambda obs: np.zeros(15, np.float32), episodes=2, seed=700)
    still.close()
    assert result.ends == {TIME_LIMIT: 1.0}  # nothing moves: every episode hits the limit
