"""The training and evaluation CLIs on offline envs: outputs, every method, resume, bad input."""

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
import torch
from agent_envs import DICT_PENDULUM, TINY, base_checkpoint, train_run  # noqa: F401 (fixture)
from resprect_agent import evaluate as evaluate_cli
from resprect_agent.core.checkpoint import load_checkpoint
from resprect_agent.core.metrics import COLUMNS, END_COLUMNS
from tensorboard.backend.event_processing.event_accumulator import EventAccumulator

HERE = Path(__file__).parent


def rows(out: Path) -> list[dict[str, float]]:
    with (out / "metrics.csv").open() as f:
        return [{k: float(v) for k, v in row.items()} for row in csv.DictReader(f)]


def csv_without_wall_time(out: Path) -> list[list[str]]:
    """metrics.csv as written, less the wall_time column (the one that differs between runs)."""
    with (out / "metrics.csv").open() as f:
        table = list(csv.reader(f))
    drop = table[0].index("wall_time")
    return [row[:drop] + row[drop + 1 :] for row in table]


def assert_run_outputs(out: Path, steps: int) -> None:
    """metrics.csv, TensorBoard tags, the plot, config and checkpoint are all there."""
    table = rows(out)
    assert list(table[0]) == [*COLUMNS, *END_COLUMNS] and table[-1]["timesteps"] == steps
    for row in table:  # every evaluation episode ended one of the named ways
        assert sum(row[column] for column in END_COLUMNS) == pytest.approx(1.0)
    tb = EventAccumulator(str(out / "tensorboard"))
    tb.Reload()
    tags = tb.Tags()["scalars"]
    for group in ("charts/", "losses/", "eval/"):
        assert any(t.startswith(group) for t in tags), (group, tags)
    assert "eval/success_rate" in tags and "losses/critic_loss" in tags
    assert (out / "success_rate.png").read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    assert json.loads((out / "config.json").read_text())["total_timesteps"] == steps


@pytest.mark.slow
@pytest.mark.parametrize("seed", [0, 1])
def test_sac_learns_pendulum(tmp_path, seed) -> None:
    """Mean return of the last 10 evaluation episodes above -300 within 20k env steps."""
    from resprect_agent.train import main

    steps, out = 10_000, tmp_path / "run"
    args = ["--method", "sac", "--env", "Pendulum-v1", "--preset", "pendulum", "--device", "cpu"]
    args += ["--set", f"eval_every={steps}", "--set", "torch_threads=1", "--no-progress"]
    assert (
        main([*args, "--total-timesteps", str(steps), "--seed", str(seed), "--out", str(out)]) == 0
    )
    final = rows(out)[-1]
    assert final["timesteps"] == steps and final["mean_return"] > -300


def test_sac_run_writes_every_output(tmp_path) -> None:
    assert train_run(tmp_path, "sac", "--set", "log_every=50", steps=200) == 0
    assert_run_outputs(tmp_path, 200)
    tb = EventAccumulator(str(tmp_path / "tensorboard"))
    tb.Reload()
    shares = [event.value for event in tb.Scalars("losses/action_share")]
    assert shares and all(0.0 <= share <= 1.0 for share in shares)
    assert load_checkpoint(tmp_path / "checkpoints" / "last.pt").step == 200


@pytest.mark.parametrize("method", ["residual", "resprect", "finetune", "pretrained", "reptile"])
def test_every_method_runs_end_to_end(tmp_path, method, base_checkpoint) -> None:  # noqa: F811
    extra = ["--base", str(base_checkpoint), "--set", "hidden_sizes=32,32"]
    if method == "reptile":
        extra = ["--set", "reptile_objects=light,heavy", "--set", "reptile_inner_steps=30"]
        extra += ["--set", "reptile_meta_iterations=4", "--obj", "heavy"]
    assert train_run(tmp_path, method, *extra, steps=100) == 0
    table = rows(tmp_path)
    if method == "pretrained":
        assert len(table) == 1 and table[0]["timesteps"] == 0
        assert (tmp_path / "success_rate.png").is_file()
    else:
        assert_run_outputs(tmp_path, 100)


@pytest.mark.parametrize("method", ["residual", "resprect"])
def test_a_residual_run_starts_with_an_evaluation_of_its_base(
    tmp_path,
    method,
    base_checkpoint,  # noqa: F811
) -> None:
    """Step 0 evaluates the residual at mean 0: the base's own evaluation, which best.pt starts
    from, so best.pt is never a policy its evaluations rank below the base."""
    common = ["--base", str(base_checkpoint), "--set", "hidden_sizes=32,32"]
    common += ["--set", "eval_episodes=2", "--set", "eval_only_episodes=2"]
    assert train_run(tmp_path / "base", "pretrained", *common, steps=100) == 0
    assert train_run(tmp_path / method, method, *common, "--set", "eval_every=50", steps=100) == 0
    base, run = rows(tmp_path / "base")[0], rows(tmp_path / method)
    assert [row["timesteps"] for row in run] == [0, 50, 100]
    for key in ("success_rate", "mean_return", "episode_length"):
        assert run[0][key] == pytest.approx(base[key]), key
    best = load_checkpoint(tmp_path / method / "checkpoints" / "best.pt")
    assert best.step in (0, 50, 100)
    assert tuple(best.trainer["best"]) >= (base["success_rate"], base["mean_return"])


@pytest.fixture(scope="module")
def evaluated_run(tmp_path_factory: pytest.TempPathFactory) -> tuple[Path, str]:
    """A 200-step SAC run evaluated every 50 steps, and what it printed."""
    import contextlib
    import io

    out, printed = tmp_path_factory.mktemp("evaluated"), io.StringIO()
    evals = ["--set", "eval_every=50", "--set", "eval_episodes=2", "--seed", "3"]
    with contextlib.redirect_stdout(printed):
        assert train_run(out, "sac", *evals) == 0
    return out, printed.getvalue()


def test_best_pt_is_the_policy_of_the_first_best_evaluation(evaluated_run) -> None:
    tmp_path, printed = evaluated_run
    table = rows(tmp_path)
    assert [row["timesteps"] for row in table] == [0, 50, 100, 150, 200]
    keys = [(row["success_rate"], row["mean_return"]) for row in table]
    assert len(set(keys)) > 1  # the evaluations differ, so the choice is tested
    chosen = table[keys.index(max(keys))]  # index: the earliest of equals
    best = load_checkpoint(tmp_path / "checkpoints" / "best.pt")
    assert best.step == chosen["timesteps"] and best.buffer is None
    assert best.trainer["best"] == pytest.approx([chosen["success_rate"], chosen["mean_return"]])
    last = load_checkpoint(tmp_path / "checkpoints" / "last.pt")
    assert last.trainer["best_step"] == chosen["timesteps"]
    assert 0 < chosen["timesteps"] < 200  # seed 3's best: neither the first policy nor the last
    assert any(not torch.equal(best.actor[k], last.actor[k]) for k in best.actor)
    assert f"at step {int(chosen['timesteps'])} (" in printed


def test_trainer_improves_on_success_then_return_keeping_the_earlier_of_equals() -> None:
    from resprect_agent.config import Config
    from resprect_agent.core.evaluate import EvalResult
    from resprect_agent.core.loop import Trainer

    trainer = Trainer(None, None, None, None, Config())  # improves() reads none of them
    verdicts = []
    for step, success, mean_return in [(1, 0.5, 10.0), (2, 0.5, 10.0), (3, 0.5, 12.0),
                                       (4, 0.4, 90.0), (5, 0.6, -5.0), (6, 0.6, -5.0)]:  # fmt: skip
        trainer.step = step
        verdicts.append(trainer.improves(EvalResult(success, mean_return, 1.0, (mean_return,))))
    assert verdicts == [True, False, True, False, True, False]
    assert trainer.best == (0.6, -5.0) and trainer.best_step == 5


def test_a_resumed_run_takes_the_best_pt_written_after_its_checkpoint(evaluated_run, capsys):
    from resprect_agent.config import Config
    from resprect_agent.core.loop import Trainer
    from resprect_agent.train import resume_best

    path = evaluated_run[0] / "checkpoints" / "best.pt"
    written = load_checkpoint(path).trainer
    for step, taken in [(0, True), (200, False)]:  # killed before / after best.pt was written
        trainer = Trainer(None, None, None, None, Config())
        trainer.step, trainer.best = step, (0.0, -1e9)
        resume_best(trainer, {"best": [0.0, -1e9]}, path)
        assert (trainer.best_step == written["best_step"]) is taken
        assert (trainer.best == tuple(written["best"])) is taken
    capsys.readouterr()
    resume_best(Trainer(None, None, None, None, Config()), {}, path)  # a checkpoint before best.pt
    assert "covers the evaluations from step 0 on" in capsys.readouterr().err


def test_same_seed_same_result_bit_for_bit(tmp_path) -> None:
    outs = [tmp_path / "a", tmp_path / "b"]
    for out in outs:
        assert train_run(out, "sac", "--seed", "3", steps=150) == 0
    a, b = (load_checkpoint(o / "checkpoints" / "last.pt") for o in outs)
    for k in a.actor:
        torch.testing.assert_close(a.actor[k], b.actor[k], rtol=0, atol=0)
    assert csv_without_wall_time(outs[0]) == csv_without_wall_time(outs[1])


def test_sigkill_mid_run_then_resume_is_the_uninterrupted_run(tmp_path) -> None:
    out, steps = tmp_path / "run", 1500
    common = ["--method", "sac", "--env", DICT_PENDULUM, "--total-timesteps", str(steps), *TINY]
    common += ["--set", "checkpoint_every=130", "--set", "eval_every=250"]
    args = [*common, "--out", str(out)]
    env = {
        **os.environ,
        "PYTHONPATH": os.pathsep.join([str(HERE), os.environ.get("PYTHONPATH", "")]),
    }
    proc = subprocess.Popen([sys.executable, "-m", "resprect_agent.train", *args], env=env)
    last = out / "checkpoints" / "last.pt"
    deadline = time.monotonic() + 120
    try:
        while time.monotonic() < deadline and proc.poll() is None:
            if last.is_file() and load_checkpoint(last).step >= 300:
                break
            time.sleep(0.05)
        assert proc.poll() is None, "the run ended before it could be killed"
        proc.send_signal(signal.SIGKILL)
        proc.wait()
    finally:
        proc.kill()
    killed_at = load_checkpoint(last).step  # a complete file
    assert 300 <= killed_at < steps
    assert killed_at % 100 == 0  # each due checkpoint waits for the 100-step episode to end
    config_before = (out / "config.json").read_text()
    from resprect_agent.train import main

    assert main([*args, "--resume", "--no-progress"]) == 0
    final = load_checkpoint(last)
    assert final.step == steps
    assert (out / "config.json").read_text() == config_before
    written = json.loads(config_before)
    assert final.config == {k: written[k] for k in final.config}
    stamps = [r["timesteps"] for r in rows(out)]
    assert stamps == sorted(set(stamps)) and stamps[-1] == steps
    assert sorted(p.name for p in last.parent.iterdir()) == ["best.pt", "last.pt", "previous.pt"]

    # the same run never killed: the same networks, optimiser state and metrics, bit for bit
    straight = tmp_path / "straight"
    assert main([*common, "--out", str(straight), "--no-progress"]) == 0
    reference = load_checkpoint(straight / "checkpoints" / "last.pt")
    for part in ("actor", "critic", "critic_target"):
        for k, v in getattr(reference, part).items():
            mine = getattr(final, part)[k]
            torch.testing.assert_close(mine, v, rtol=0, atol=0, msg=f"{part}.{k}")
    assert csv_without_wall_time(out) == csv_without_wall_time(straight)
    assert final.trainer["best"] == reference.trainer["best"]
    assert final.trainer["best_step"] == reference.trainer["best_step"]
    best, best_straight = (load_checkpoint(o / "checkpoints" / "best.pt") for o in (out, straight))
    for k, v in best_straight.actor.items():
        torch.testing.assert_close(best.actor[k], v, rtol=0, atol=0, msg=f"best actor.{k}")


def test_evaluate_cli_on_a_resprect_checkpoint(tmp_path, base_checkpoint, capsys) -> None:  # noqa: F811
    extra = ["--base", str(base_checkpoint), "--set", "hidden_sizes=32,32"]
    assert train_run(tmp_path, "resprect", *extra, steps=50) == 0
    ckpt = tmp_path / "checkpoints" / "last.pt"
    assert evaluate_cli.main(["--checkpoint", str(ckpt), "--episodes", "2"]) == 0
    assert "over 2 episodes" in capsys.readouterr().out
    again = evaluate_cli.evaluate_checkpoint(ckpt, None, 2, 10_000)
    first = evaluate_cli.evaluate_checkpoint(ckpt, None, 2, 10_000)
    assert again.returns == first.returns


@pytest.fixture(scope="module")
def box_base(tmp_path_factory) -> Path:
    """A checkpoint of plain Pendulum-v1 (Box observation): a wrong base for DictPendulum."""
    out = tmp_path_factory.mktemp("box")
    assert train_run(out, "sac", env="Pendulum-v1", steps=20) == 0
    return out / "checkpoints" / "last.pt"


def bad_inputs(tmp_path: Path, base: Path, box: Path) -> dict[str, tuple[list[str], str]]:
    corrupt = tmp_path / "corrupt.pt"
    corrupt.write_bytes(base.read_bytes()[:1000])
    bad_cfg = tmp_path / "bad.toml"
    bad_cfg.write_text("learning_rat = 1.0\n")
    return {
        "unknown method": (["--method", "td3"], "unknown method 'td3'; choose one of: sac, gpayn"),
        "unknown key": (["--method", "sac", "--set", "gama=1"], "unknown config key 'gama'"),
        "unknown key in file": (
            ["--method", "sac", "--config", str(bad_cfg)],
            f"unknown config key 'learning_rat' in config file {bad_cfg}",
        ),
        "default base on another env": (
            ["--method", "resprect"],
            "base checkpoint: observation space {'cartesian': [6], 'center_in_hand'",
        ),
        "corrupt base": (
            ["--method", "resprect", "--base", str(corrupt)],
            f"checkpoint {corrupt} is corrupt or truncated",
        ),
        "mismatched base": (
            ["--method", "residual", "--base", str(box)],
            "base checkpoint: observation space {'': [3]} does not match the env's",
        ),
        "unknown env": (["--method", "sac", "--env", "Nope-v0"], "cannot make env 'Nope-v0'"),
        "resume without checkpoint": (["--method", "sac", "--resume"], "does not exist"),
    }


@pytest.mark.parametrize(
    "case",
    [
        "unknown method",
        "unknown key",
        "unknown key in file",
        "default base on another env",
        "corrupt base",
        "mismatched base",
        "unknown env",
        "resume without checkpoint",
    ],
)
def test_bad_input_exits_2_with_one_line(tmp_path, case, base_checkpoint, box_base, capsys) -> None:  # noqa: F811
    args, message = bad_inputs(tmp_path, base_checkpoint, box_base)[case]
    from resprect_agent.train import main

    code = main(["--env", DICT_PENDULUM, "--out", str(tmp_path / "o"), *TINY, *args])
    err = capsys.readouterr().err
    assert code == 2 and message in err, err
    assert err.count("\n") == 1


def test_evaluate_cli_rejects_a_corrupt_checkpoint(tmp_path, capsys) -> None:
    bad = tmp_path / "x.pt"
    bad.write_bytes(b"\x00" * 64)
    assert evaluate_cli.main(["--checkpoint", str(bad)]) == 2
    assert f"checkpoint {bad} is corrupt" in capsys.readouterr().err


@pytest.mark.parametrize("method", ["resprect", "finetune"])
def test_resume_continues_a_warm_started_run(tmp_path, method, base_checkpoint) -> None:  # noqa: F811
    extra = ["--base", str(base_checkpoint), "--set", "hidden_sizes=32,32"]
    burn_in = ["--set", "critic_burn_in=30"]
    assert train_run(tmp_path, method, *extra, *burn_in, steps=60) == 0
    resume = ["--resume", "--total-timesteps", "120"]
    assert train_run(tmp_path, method, *extra, *resume, steps=60) == 0
    final = load_checkpoint(tmp_path / "checkpoints" / "last.pt")
    assert final.step == 120
    # train_freq 5, gradient_steps 2, the first 30 steps critic-only: the counter went on
    assert final.updates == (120 - 30) // 5 * 2
    assert [r["timesteps"] for r in rows(tmp_path)] == [0, 60, 120]  # step 0: fresh runs only


def test_a_used_output_folder_is_refused_unless_resumed_or_overwritten(tmp_path, capsys) -> None:
    assert train_run(tmp_path, "sac", steps=50) == 0
    capsys.readouterr()
    assert train_run(tmp_path, "sac", steps=30) == 2
    err = capsys.readouterr().err
    assert err == (
        f"error: {tmp_path} already holds a run; add --resume to continue it, --overwrite to "
        "replace it, or give another --out\n"
    )
    assert rows(tmp_path)[-1]["timesteps"] == 50  # untouched
    assert train_run(tmp_path, "sac", "--overwrite", steps=30) == 0
    assert [r["timesteps"] for r in rows(tmp_path)] == [0, 30]
    assert load_checkpoint(tmp_path).step == 30  # a run folder loads
    assert train_run(tmp_path, "sac", "--resume", steps=60) == 0
    assert "resuming" in capsys.readouterr().out


def test_a_failed_start_writes_no_folder(tmp_path, capsys) -> None:
    out = tmp_path / "never"
    from resprect_agent.train import main

    args = ["--method", "sac", "--env", "NoSuchEnv-v9", "--out", str(out), *TINY]
    assert main(args) == 2
    assert "cannot make env 'NoSuchEnv-v9'" in capsys.readouterr().err
    assert not out.exists()


def test_flags_a_method_ignores_get_a_note(tmp_path, base_checkpoint, capsys) -> None:  # noqa: F811
    assert train_run(tmp_path / "s", "sac", "--base", str(base_checkpoint), steps=20) == 0
    assert "note: method sac ignores --base\n" in capsys.readouterr().err
    extra = ["--base", str(base_checkpoint), "--set", "hidden_sizes=32,32"]
    assert train_run(tmp_path / "p", "pretrained", *extra, steps=20) == 0
    assert "note: method pretrained ignores --total-timesteps\n" in capsys.readouterr().err


@pytest.mark.parametrize(
    ("flags", "message"),
    [
        (["--total-timesteps", "0"], "'total_timesteps' in command line: 0 is not allowed; use an"),
        (["--total-timesteps", "-1"], "'total_timesteps' in command line: -1 is not allowed"),
        (["--set", "hidden_sizes=0"], "'hidden_sizes' in --set: (0,) is not allowed; use one or"),
        (["--set", "learning_rate=nan"], "'learning_rate' in --set: nan is not allowed; use a fin"),
        (["--set", "batch_size=0"], "'batch_size' in --set: 0 is not allowed; use an integer >="),
    ],
)
def test_a_value_out_of_range_exits_2_with_one_line_and_no_folder(tmp_path, flags, message, capsys):
    from resprect_agent.train import main

    out = tmp_path / "run"
    args = ["--method", "sac", "--env", DICT_PENDULUM, "--out", str(out), *TINY]
    code = main([*args, "--total-timesteps", "50", *flags])  # the last --total-timesteps wins
    err = capsys.readouterr().err
    assert code == 2 and message in err and err.count("\n") == 1, err
    assert not out.exists()
    assert main([*args, "--total-timesteps", "50"]) == 0  # nothing left behind blocks the rerun


@pytest.mark.parametrize("method", ["resprect", "finetune"])
def test_a_base_that_does_not_fit_exits_2_with_one_line_and_no_folder(
    tmp_path,
    base_checkpoint,  # noqa: F811
    method,
    capsys,
):
    from resprect_agent.train import main

    out = tmp_path / "run"
    args = ["--method", method, "--env", DICT_PENDULUM, "--out", str(out), *TINY]
    args += ["--base", str(base_checkpoint), "--set", "hidden_sizes=32,32"]
    args += ["--total-timesteps", "50"]
    code = main([*args, "--set", "critic_layer_norm=true"])
    err = capsys.readouterr().err
    assert code == 2 and "critic_layer_norm=False, the config has True" in err, err
    assert err.count("\n") == 1 and not out.exists()
    assert main(args) == 0  # nothing left behind blocks the rerun


@pytest.mark.skipif(torch.cuda.is_available(), reason="needs a machine without a CUDA GPU")
def test_a_cuda_device_without_a_gpu_exits_2_before_any_folder(tmp_path, capsys) -> None:
    out = tmp_path / "run"
    assert train_run(out, "sac", "--device", "cuda", steps=20) == 2
    err = capsys.readouterr().err
    assert "device 'cuda': torch sees 0 CUDA GPU(s) here" in err and err.count("\n") == 1
    assert not out.exists()


def test_resume_falls_back_to_the_previous_checkpoint_when_last_is_truncated(tmp_path, capsys):
    every = ["--set", "checkpoint_every=100"]  # 100-step episodes: checkpoints at 100, 200, 300
    assert train_run(tmp_path, "sac", *every, steps=300) == 0
    last = tmp_path / "checkpoints" / "last.pt"
    previous = tmp_path / "checkpoints" / "previous.pt"
    assert load_checkpoint(previous).step == 200
    last.write_bytes(last.read_bytes()[: last.stat().st_size // 2])
    capsys.readouterr()
    assert train_run(tmp_path, "sac", *every, "--resume", "--total-timesteps", "400") == 0
    captured = capsys.readouterr()
    warning = [line for line in captured.err.splitlines() if line.startswith("warning:")]
    assert len(warning) == 1, captured.err
    assert warning[0].startswith(f"warning: checkpoint {last} is corrupt or truncated (")
    assert warning[0].endswith(
        "; resuming from previous.pt, the checkpoint before it (renamed last.pt)"
    )
    assert f"resuming {tmp_path} at step 200 of 400" in captured.out
    assert load_checkpoint(last).step == 400
    assert [r["timesteps"] for r in rows(tmp_path)] == [0, 300, 400]  # the 300 row was redone
    assert load_checkpoint(previous).step == 300


def test_without_a_preset_a_cpu_only_machine_gets_the_cpu_preset(tmp_path, monkeypatch, capsys):
    from resprect_agent import train

    monkeypatch.setattr(torch.cuda, "is_available", lambda: False)
    out = tmp_path / "run"
    args = ["--method", "sac", "--env", DICT_PENDULUM, "--out", str(out), "--no-progress"]
    args += ["--total-timesteps", "40", "--set", "hidden_sizes=32,32", "--set", "eval_episodes=1"]
    assert train.main(args) == 0
    first = capsys.readouterr().out.splitlines()[0]
    assert first.startswith("preset cpu (no --preset given: no CUDA GPU here; --preset paper")
    assert "40 env steps, no wall-time estimate" in first  # no rate measured for 2x32
    config = json.loads((out / "config.json").read_text())
    assert (config["eval_every"], config["checkpoint_every"]) == (5_000, 5_000)  # the cpu preset
    assert train.default_preset() == "cpu"
    monkeypatch.setattr(torch.cuda, "is_available", lambda: True)
    assert train.default_preset() == "paper"


def test_the_first_line_estimates_the_wall_time_from_the_measured_rates() -> None:
    from resprect_agent.config import PRESETS
    from resprect_agent.train import plan_line

    cpu = torch.device("cpu")
    line = plan_line("cpu", PRESETS["cpu"], cpu, "none")
    assert line.startswith("preset cpu: 100,000 env steps, about 26 min at ~64 env steps/s, an")
    assert "an estimate" in line and "\n" not in line
    assert "about 47 h at ~6 env steps/s" in plan_line("paper", PRESETS["paper"], cpu, "none")
    assert "no wall-time estimate" in plan_line("paper", PRESETS["paper"], cpu, "mae")


def test_a_gpayn_run_announces_its_demonstrations_and_pre_training(tmp_path, capsys) -> None:
    from resprect_agent.train import main

    sets = ["--set", "gpayn_demo_transitions=30", "--set", "gpayn_pretrain_steps=5"]
    args = ["--method", "gpayn", "--obj", "tomato_soup_can", "--out", str(tmp_path / "g")]
    assert main([*args, "--total-timesteps", "20", *TINY, "--set", "eval_every=20", *sets]) == 0
    first = capsys.readouterr().out.splitlines()[0]
    assert first.endswith(
        "; first 30 demonstration steps and 2 x 5 pre-training updates (7 min at the cpu "
        "preset on a loaded 2-core CPU)"
    )


def test_the_default_torch_threads_follow_the_rule(tmp_path, monkeypatch) -> None:
    from resprect_agent.core.sac import resolve_threads

    monkeypatch.delenv("OMP_NUM_THREADS", raising=False)
    cpu, cuda, wide, small = torch.device("cpu"), torch.device("cuda"), (2048, 2048), (256, 256)
    assert resolve_threads(3, wide, cpu, cores=2) == 3  # asked for: kept
    assert resolve_threads(0, wide, cuda, cores=16) == 1
    assert resolve_threads(0, small, cpu, cores=16) == 1  # small networks: one thread
    assert resolve_threads(0, (1024, 64), cpu, cores=16) == 16  # wide ones: the usable cores
    monkeypatch.setenv("OMP_NUM_THREADS", "1")  # the user's cap holds
    assert resolve_threads(0, wide, cpu, cores=16) == 1
    assert 1 <= resolve_threads(0, wide, cpu) <= (os.cpu_count() or 1)  # this machine's figures
    # a run with torch_threads=0 (the default) sets the rule's count
    torch.set_num_threads(2)
    assert train_run(tmp_path, "sac", "--set", "torch_threads=0", steps=20) == 0
    assert torch.get_num_threads() == resolve_threads(0, (32, 32), cpu) == 1


def test_the_shipped_base_loads_by_name_and_is_the_default(tmp_path, capsys) -> None:
    from resprect_agent.bases import SHIPPED, base_path
    from resprect_agent.core.checkpoint import load_checkpoint
    from resprect_agent.train import main

    path = base_path("procedural")
    assert path == SHIPPED["procedural"] and path.stat().st_size < 20 * 2**20
    shipped = load_checkpoint(path)
    assert shipped.env_spec["obj"] == "procedural" and shipped.buffer is None
    assert "center_in_hand" in shipped.spaces.obs
    assert base_path(tmp_path) == tmp_path  # any other value is a path
    out = tmp_path / "pre"
    args = ["--method", "pretrained", "--obj", "tomato_soup_can", "--preset", "cpu", "--out"]
    args += [str(out), "--max-episode-steps", "60", "--set", "eval_only_episodes=1"]
    assert main(args) == 0
    assert "no --base given: the shipped base 'procedural'" in capsys.readouterr().out
    assert (out / "metrics.csv").read_text().count("\n") == 2
    # evaluate and TrainedPolicy.load take the name too
    argv = ["--checkpoint", "procedural", "--obj", "tomato_soup_can", "--episodes", "1"]
    assert evaluate_cli.main([*argv, "--max-episode-steps", "60"]) == 0
    assert "success rate" in capsys.readouterr().out
