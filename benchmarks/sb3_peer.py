"""Stable-Baselines3's SAC at the ``cpu`` preset's settings: the benchmarks' like-for-like peer."""

from __future__ import annotations

from typing import Any

from resprect_agent.config import PRESETS

CPU = PRESETS["cpu"]


def sb3_sac_kwargs(**extra: Any) -> dict[str, Any]:
    """Keyword arguments of ``stable_baselines3.SAC("MlpPolicy", env, ...)`` matching the preset
    (learning rate, buffer, batch, tau, gamma, 10 updates every 10 steps, alpha from 0.01 with
    target entropy -15, 2x256 networks), on the CPU, seed 0; ``extra`` adds or overrides."""
    return {
        "learning_rate": CPU.learning_rate,
        "buffer_size": CPU.buffer_size,
        "learning_starts": CPU.learning_starts,
        "batch_size": CPU.batch_size,
        "tau": CPU.tau,
        "gamma": CPU.gamma,
        "train_freq": CPU.train_freq,
        "gradient_steps": CPU.gradient_steps,
        "ent_coef": f"auto_{CPU.ent_coef_init}",
        "target_entropy": CPU.target_entropy,
        "policy_kwargs": {"net_arch": list(CPU.hidden_sizes)},
        "device": "cpu",
        "seed": 0,
        **extra,
    }
