"""Configs: the paper preset is docs/task.md section 8; typed overrides; unknown keys fail."""

from __future__ import annotations

import dataclasses
import json

import pytest
from resprect_agent.config import PRESETS, Config, describe, from_dict, load_config, to_dict
from resprect_agent.errors import ConfigError


def test_paper_preset_is_the_spec_table() -> None:
    c = PRESETS["paper"]
    assert (c.learning_rate, c.gamma, c.buffer_size) == (3e-4, 0.99, 10**6)
    assert c.hidden_sizes == (2048, 2048)
    assert (c.batch_size, c.target_entropy, c.tau) == (256, -15.0, 0.005)
    assert (c.gradient_steps, c.train_freq, c.learning_starts, c.ent_coef_init) == (10, 10, 0, 0.01)
    assert c.total_timesteps == 10**6


def test_cpu_preset_has_smaller_networks() -> None:
    assert PRESETS["cpu"].hidden_sizes == (256, 256)
    assert PRESETS["cpu"].learning_rate == PRESETS["paper"].learning_rate


def test_every_field_has_a_description() -> None:
    lines = describe().splitlines()
    assert len(lines) == len(dataclasses.fields(Config))
    assert all(line.split(": ", 1)[1] for line in lines)


def test_overrides_are_typed_and_presets_stay_untouched() -> None:
    c = load_config(
        "cpu", overrides=["hidden_sizes=64,32", "bf16=true", "target_entropy=none", "gamma=0.9"]
    )
    assert c.hidden_sizes == (64, 32) and c.bf16 is True
    assert c.target_entropy is None and c.gamma == 0.9
    assert PRESETS["cpu"].hidden_sizes == (256, 256) and PRESETS["cpu"].gamma == 0.99
    with pytest.raises(dataclasses.FrozenInstanceError):
        c.gamma = 0.5  # type: ignore[misc]


def test_files_then_overrides(tmp_path) -> None:
    toml = tmp_path / "c.toml"
    toml.write_text("batch_size = 64\nhidden_sizes = [16, 16]\n")
    assert load_config("cpu", toml, ["batch_size=8"]).batch_size == 8
    assert load_config("cpu", toml).hidden_sizes == (16, 16)
    js = tmp_path / "c.json"
    js.write_text(json.dumps({"tau": 0.01}))
    assert load_config("paper", js).tau == 0.01


@pytest.mark.parametrize(
    ("kwargs", "message"),
    [
        ({"overrides": ["batch_sise=3"]}, "unknown config key 'batch_sise' in --set"),
        ({"overrides": ["batch_size"]}, "expected key=value"),
        ({"overrides": ["batch_size=big"]}, "cannot read 'big'"),
        ({"overrides": ["bf16=maybe"]}, "cannot read 'maybe'"),
        ({"preset": "huge"}, "unknown preset 'huge'"),
    ],
)
def test_bad_values_give_one_line_errors(kwargs, message) -> None:
    with pytest.raises(ConfigError, match=message) as err:
        load_config(**kwargs)
    assert "\n" not in str(err.value)


def test_unknown_key_in_a_file_names_the_file(tmp_path) -> None:
    bad = tmp_path / "bad.json"
    bad.write_text('{"lr": 1}')
    with pytest.raises(ConfigError, match=f"unknown config key 'lr' in config file {bad}"):
        load_config("paper", bad)


def test_round_trip_through_plain_values() -> None:
    c = load_config("cpu", overrides=["hidden_sizes=8,8,8"])
    assert from_dict(json.loads(json.dumps(to_dict(c))), "test") == c
