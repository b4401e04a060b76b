"""python -m resprect_agent.grid: bad grid files, a grid on local Ray stopped and resumed, a
failing trial, a trial's torch threads; compare's paper-shaped report."""

from __future__ import annotations

import csv
import json
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest
from resprect_agent.grid.__main__ import main

HERE = Path(__file__).parent
TINY_SET = """
[set]
hidden_sizes = [32, 32]
batch_size = 32
buffer_size = 5000
train_freq = 5
gradient_steps = 2
eval_episodes = 1
eval_only_episodes = 2
total_timesteps = 600
eval_every = 200
checkpoint_every = 100
"""  # the training CLI tests' tiny runs (agent_envs.TINY), a few checkpoints each


def grid_file(tmp_path: Path, name: str, body: str) -> Path:
    """A grid file on the offline DictPendulum env, its folder ``tmp_path/name``."""
    path = tmp_path / f"{name}.toml"
    head = f'env = "agent_envs:DictPendulum-v0"\nout = "{tmp_path / name}"\n'
    path.write_text(head + body)
    return path


def start_grid(path: Path) -> subprocess.Popen:
    """The grid command on a local Ray of 2 CPUs, as a user starts it."""
    env = {**os.environ, "PYTHONPATH": os.pathsep.join([str(HERE), *sys.path])}
    env["OMP_NUM_THREADS"] = "1"
    return subprocess.Popen(
        [sys.executable, "-m", "resprect_agent.grid", str(path), "--num-cpus", "2"],
        env=env,
        stdout=subprocess.PIPE,
        stderr=subprocess.STDOUT,
        text=True,
    )


def events(out: Path) -> list[dict]:
    """The grid's record of trial events, both runs of it."""
    path = out / "events.jsonl"
    return [json.loads(line) for line in path.read_text().splitlines()] if path.is_file() else []


def metrics(run: Path) -> list[dict[str, str]]:
    """A run's metrics.csv less its wall_time column."""
    with (run / "metrics.csv").open() as f:
        return [{k: v for k, v in row.items() if k != "wall_time"} for row in csv.DictReader(f)]


@pytest.mark.parametrize(
    ("body", "named"),
    [
        ('methods = ["sac", "nosuch"]\n', "unknown method 'nosuch'"),
        ('methods = ["sac"]\nseed = [0]\n', "unknown key 'seed'"),
        ('methods = ["sac"]\n[set]\nlearning_rat = 0.1\n', "'learning_rat'"),
        ('methods = ["sac"]\n[resources]\ncpus = 0\n', "resources.cpus"),
        ('methods = ["sac"]\n[resources]\ngpus = "one"\n', "resources.gpus"),
        ('methods = ["sac"]\n[resources]\nmemory = 4\n', "unknown key 'memory'"),
        ('methods = ["sac"]\n[resources]\ncpus = 1\n[set]\ntorch_threads = 2\n', "torch_threads"),
        ('methods = ["resprect"]\nbase = "nosuch_base"\n', "base 'nosuch_base'"),
        ('methods = ["sac"]\nreference = "gpayn"\n', "reference 'gpayn'"),
        ('methods = ["sac"]\n[method_set.gpayn]\ngamma = 0.9\n', "'gpayn' is not one of the"),
        ('methods = ["sac"]\n[method_set.sac]\nlearning_rat = 0.1\n', "'learning_rat'"),
        ('methods = ["sac"]\n[method_set]\nsac = 3\n', "[method_set.sac]: must be a table"),
    ],
)
def test_bad_grid_file_is_one_line_naming_the_key(tmp_path, capsys, body, named) -> None:
    path = grid_file(tmp_path, "bad", body)
    assert main([str(path)]) == 2
    err = capsys.readouterr().err.strip()
    assert err.startswith("error: ") and str(path) in err and named in err and "\n" not in err
    assert not (tmp_path / "bad").exists()  # nothing started


def test_method_set_changes_only_that_methods_trials(tmp_path) -> None:
    from resprect_agent.grid.spec import load_grid
    from resprect_agent.grid.trials import expand

    body = 'methods = ["sac", "gpayn"]\nseeds = [0, 1]\n[set]\ngamma = 0.9\ntotal_timesteps = 600\n'
    body += "[method_set.gpayn]\ntotal_timesteps = 1800\n"
    trials = expand(load_grid(grid_file(tmp_path, "g", body)))
    steps = {(t.method, t.seed): t.values["total_timesteps"] for t in trials}
    assert steps == {("sac", 0): 600, ("sac", 1): 600, ("gpayn", 0): 1800, ("gpayn", 1): 1800}
    assert all(t.values["gamma"] == 0.9 for t in trials)  # [set] still applies to both
    # every method's seed 0 starts before any seed 1: a grid stopped early compares them all
    assert [(t.seed, t.method) for t in trials] == [
        (0, "sac"),
        (0, "gpayn"),
        (1, "sac"),
        (1, "gpayn"),
    ]


def test_an_evaluation_only_method_runs_on_the_first_seed_alone(tmp_path) -> None:
    from resprect_agent.grid.spec import load_grid
    from resprect_agent.grid.trials import expand

    body = 'methods = ["sac", "pretrained", "demonstrations"]\nseeds = [3, 1]\n'
    body += 'base = "procedural"\n'
    trials = expand(load_grid(grid_file(tmp_path, "g", body)))
    assert [(t.seed, t.method) for t in trials] == [
        (3, "sac"),
        (3, "pretrained"),
        (3, "demonstrations"),
        (1, "sac"),
    ]


def test_unknown_object_is_one_line(tmp_path, capsys) -> None:
    path = tmp_path / "bad.toml"
    path.write_text(f'methods = ["sac"]\nobjects = ["mustard_botle"]\nout = "{tmp_path / "o"}"\n')
    assert main([str(path)]) == 2
    err = capsys.readouterr().err.strip()
    assert "objects" in err and "unknown object 'mustard_botle'" in err and "\n" not in err


def test_without_ray_says_how_to_get_it(tmp_path, capsys, monkeypatch) -> None:
    import importlib.util

    real = importlib.util.find_spec
    monkeypatch.setattr(importlib.util, "find_spec", lambda n: None if n == "ray" else real(n))
    assert main([str(grid_file(tmp_path, "g", 'methods = ["sac"]\n'))]) == 2
    err = capsys.readouterr().err.strip()
    assert "pip install" in err and ".[grid]" in err and "\n" not in err


GRID = (
    'methods = ["sac", "resprect", "finetune"]\nobjects = ["light"]\nbase = "b"\n'
    + 'reference = "sac"\n'
    + TINY_SET
    + '[bases.b]\nmethod = "sac"\nobj = "heavy"\n'
)  # 4 trials: the base b (on the heavy pendulum), then on the light one sac, and resprect and
# finetune after b


def test_grid_stopped_and_resumed_equals_an_uninterrupted_grid(tmp_path) -> None:
    pytest.importorskip("ray", reason="the grid runs on Ray: pip install -e '.[grid]'")
    whole = start_grid(grid_file(tmp_path, "whole", GRID))
    output = whole.communicate(timeout=600)[0]
    assert whole.returncode == 0, output
    record = events(tmp_path / "whole")
    names = {e["trial"] for e in record}
    assert len(names) == 4
    order = [(e["event"], e["trial"]) for e in record]
    for method in ("resprect", "finetune"):  # a dependency: it starts once its base is done
        start = order.index(("start", f"{method}-light-superquadrics-cpu-0"))
        assert order.index(("done", "b")) < start
    assert "trial" in output and "steps" in output  # the summary table

    out = tmp_path / "stopped"
    path = grid_file(tmp_path, "stopped", GRID)
    grid = start_grid(path)
    deadline = time.monotonic() + 300
    while time.monotonic() < deadline:  # stop once a trial has checkpointed but not finished
        seen = events(out)
        done = {e["trial"] for e in seen if e["event"] == "done"}
        if any(e["event"] == "checkpoint" and e["trial"] not in done for e in seen):
            break
        time.sleep(0.1)
    grid.send_signal(signal.SIGTERM)
    output = grid.communicate(timeout=120)[0]
    assert grid.returncode == 130, output
    assert "run the same command again to resume" in output
    first = len(events(out))

    again = start_grid(path)
    output = again.communicate(timeout=600)[0]
    assert again.returncode == 0, output
    record = events(out)
    resumed = [e for e in record[first:] if e["event"] == "start" and e["state"] == "resume"]
    assert resumed, output  # at least one trial went on from its checkpoint
    for name in names:  # every trial finished exactly once, as in the uninterrupted grid
        assert sum(e["event"] == "done" and e["trial"] == name for e in record) == 1, name
        assert metrics(out / "runs" / name) == metrics(tmp_path / "whole" / "runs" / name), name
    report = out / "report"
    assert (report / "success_rate.png").read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    assert b"<svg" in (report / "success_rate.svg").read_bytes()[:1000]
    with (report / "curves.csv").open() as f:
        curves = list(csv.DictReader(f))
    assert {(r["object"], r["method"]) for r in curves} == {
        ("light", m) for m in ("sac", "resprect", "finetune")
    }
    assert "speed-up vs sac" in (report / "steps_to_level.csv").read_text()


def test_failing_trial_is_reported_and_the_others_finish(tmp_path) -> None:
    pytest.importorskip("ray", reason="the grid runs on Ray: pip install -e '.[grid]'")
    body = 'methods = ["sac"]\nobjects = ["light", "nosuch", "heavy"]\n' + TINY_SET
    body = body.replace("total_timesteps = 600", "total_timesteps = 200")
    grid = start_grid(grid_file(tmp_path, "g", body))
    output = grid.communicate(timeout=600)[0]
    assert grid.returncode == 1, output
    log = tmp_path / "g" / "logs" / "sac-nosuch-superquadrics-cpu-0.log"
    assert f"log: {log}" in output and "KeyError" in log.read_text()
    status = {e["trial"]: e["event"] for e in events(tmp_path / "g")}
    assert status == {
        "sac-light-superquadrics-cpu-0": "done",
        "sac-nosuch-superquadrics-cpu-0": "failed",
        "sac-heavy-superquadrics-cpu-0": "done",
    }


def fake_run(root: Path, method: str, seed: int, planner: str, success: list[float]) -> Path:
    """A run folder as the training CLI writes it, evaluations every 1000 steps (at step 0 for
    an evaluation-only method's one row)."""
    out = root / f"{method}-{planner}-{seed}"
    out.mkdir()
    config = {"method": method, "seed": seed, "env": {"obj": "mug"}, "grasp_planner": planner}
    (out / "config.json").write_text(json.dumps(config))
    steps = [0] if method == "pretrained" else [1000 * (i + 1) for i in range(len(success))]
    lines = ["timesteps,success_rate,mean_return,episode_length,wall_time,train_success_rate"]
    lines += [f"{t},{s},{s},100.0,1.0,{s}" for t, s in zip(steps, success, strict=True)]
    (out / "metrics.csv").write_text("\n".join(lines) + "\n")
    return out


def test_report_has_a_panel_per_planner_and_the_speed_up(tmp_path, capsys) -> None:
    from resprect_agent.compare import main as compare

    runs = [
        fake_run(tmp_path, "gpayn", 0, "superquadrics", [0.0, 0.2, 0.6]),
        fake_run(tmp_path, "gpayn", 1, "superquadrics", [0.0, 0.4, 0.4]),  # mean 0.5 at 3000
        fake_run(tmp_path, "resprect", 0, "superquadrics", [0.6, 0.8, 1.0]),  # 0.5 at 1000
        fake_run(tmp_path, "resprect", 0, "vgn", [0.2, 0.2, 0.2]),
        fake_run(tmp_path, "pretrained", 0, "vgn", [0.7]),
    ]
    report = tmp_path / "report"
    args = [*map(str, runs), "--out", str(tmp_path / "c.png"), "--report", str(report)]
    assert compare([*args, "--reach", "0.3"]) == 0
    with (report / "steps_to_level.csv").open() as f:
        table = [row[2:] for row in csv.reader(f)][1:]  # method, runs, final, reaches, speed-up
    assert table == [  # then the step reaching gpayn's final (0.5, at 3000) and the speed-up
        ["gpayn", "2", "0.500", "2000", "1.00x", "3000", "1.00x"],
        ["resprect", "1", "1.000", "1000", "2.00x", "1000", "3.00x"],
        ["resprect", "1", "0.200", "never", "-", "-", "-"],  # the vgn panel has no gpayn
        ["pretrained", "1", "0.700", "fixed", "-", "fixed", "-"],
    ]
    with (report / "curves.csv").open() as f:
        curves = list(csv.DictReader(f))
    gpayn = [
        (r["timesteps"], *(round(float(r[k]), 9) for k in ("mean", "min", "max")))
        for r in curves
        if r["method"] == "gpayn"
    ]
    assert gpayn == [("1000", 0.0, 0.0, 0.0), ("2000", 0.3, 0.2, 0.4), ("3000", 0.5, 0.4, 0.6)]
    assert {r["planner"] for r in curves} == {"superquadrics", "vgn"}
    assert (report / "success_rate.png").read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    assert b"<svg" in (report / "success_rate.svg").read_bytes()[:1000]
    assert "speed-up vs gpayn" in capsys.readouterr().out


@pytest.mark.parametrize("cpus", [1, 2])
def test_a_trial_runs_torch_at_its_cpu_share(tmp_path, monkeypatch, cpus) -> None:
    import torch
    from resprect_agent.grid.trials import Trial
    from resprect_agent.grid.worker import run_trial

    monkeypatch.setenv("OMP_NUM_THREADS", "16")  # what the trial sets it to counts, not this
    values = {"hidden_sizes": [1024, 1024], "batch_size": 32, "buffer_size": 1000,
              "gradient_steps": 1, "total_timesteps": 100, "eval_every": 100,
              "checkpoint_every": 100, "eval_episodes": 1}  # fmt: skip
    trial = Trial("t", "sac", None, "superquadrics", "cpu", 0, values, tmp_path / "t",
                  "agent_envs:DictPendulum-v0", None)  # fmt: skip
    sent: list[dict] = []
    threads = torch.get_num_threads()
    try:
        outcome = run_trial(trial, cpus, tmp_path / "t.log", sent.append)
        used = torch.get_num_threads()
    finally:
        torch.set_num_threads(threads)
    assert outcome.status == "done" and outcome.steps == 100, (tmp_path / "t.log").read_text()
    assert used == min(cpus, len(os.sched_getaffinity(0)))  # wide networks: the CPU share
    assert [e["event"] for e in sent] == ["start", "checkpoint"]
    assert sent[1]["steps"] == 100
