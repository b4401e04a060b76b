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


@pytest.mark.parametrize(
    ("override", "message"),
    [
        ("hidden_sizes=0", "'hidden_sizes' in --set: (0,) is not allowed; use one or more widths"),
        ("hidden_sizes=256,-1", "(256, -1) is not allowed; use one or more widths, each >= 1"),
        ("learning_rate=nan", "'learning_rate' in --set: nan is not allowed; use a finite number"),
        ("learning_rate=inf", "inf is not allowed; use a finite number in (0, 1]"),
        ("learning_rate=0", "0.0 is not allowed; use a finite number in (0, 1]"),
        ("batch_size=0", "'batch_size' in --set: 0 is not allowed; use an integer >= 1"),
        ("total_timesteps=0", "'total_timesteps' in --set: 0 is not allowed; use an integer >= 1"),
        ("total_timesteps=-1", "-1 is not allowed; use an integer >= 1"),
        ("gamma=1.5", "'gamma' in --set: 1.5 is not allowed; use a finite number in [0, 1]"),
        ("tau=0", "'tau' in --set: 0.0 is not allowed; use a finite number in (0, 1]"),
        ("train_freq=0", "'train_freq' in --set: 0 is not allowed; use an integer >= 1"),
        ("ent_coef_init=-1", "'ent_coef_init' in --set: -1.0 is not allowed"),
        ("target_entropy=nan", "'target_entropy' in --set: nan is not allowed"),
        ("demo_batch_share=1", "'demo_batch_share' in --set: 1.0 is not allowed; use a number in"),
        ("torch_threads=-2", "'torch_threads' in --set: -2 is not allowed; use an integer >= 0"),
        ("device=gpu", "'device' in --set: 'gpu' is not allowed; use cpu, cuda, cuda:N or auto"),
        ("backward=jax", "'backward' in --set: 'jax' is not allowed; use one of manual, autograd"),
        ("ik_failure=stop", "'ik_failure' in --set: 'stop' is not allowed; use one of terminate"),
        ("td_target_max=inf", "'td_target_max' in --set: 'inf' is not allowed; use a finite"),
        ("td_target_max=max", "'max' is not allowed; use a finite number, task or none"),
    ],
)
def test_values_out_of_range_fail_at_load_naming_key_value_and_range(override, message) -> None:
    with pytest.raises(ConfigError) as err:
        load_config("cpu", overrides=[override])
    assert message in str(err.value) and "\n" not in str(err.value)


def test_a_file_value_out_of_range_names_the_file_and_direct_configs_are_checked(tmp_path):
    bad = tmp_path / "bad.toml"
    bad.write_text("batch_size = 0\n")
    with pytest.raises(ConfigError, match=f"'batch_size' in config file {bad}: 0 is not allowed"):
        load_config("paper", bad)
    with pytest.raises(ConfigError, match="'hidden_sizes' in Config: \\(\\) is not allowed"):
        Config(hidden_sizes=())
    assert load_config("cpu", overrides=["target_entropy=none", "device=cuda:1"]).device == "cuda:1"


@pytest.mark.parametrize(
    ("value", "read"), [("150", 150.0), ("task", "task"), ("TASK", "task"), ("none", None)]
)
def test_td_target_max_reads_a_number_task_or_none(value, read) -> None:
    assert load_config("cpu", overrides=[f"td_target_max={value}"]).td_target_max == read


def test_describe_names_the_allowed_values() -> None:
    lines = dict(line.split(" = ", 1) for line in describe().splitlines())
    assert lines["batch_size"].endswith("; allowed: an integer >= 1")
    assert lines["learning_rate"].endswith("; allowed: a finite number in (0, 1]")
    assert "allowed" not in lines["reptile_objects"]  # any string
