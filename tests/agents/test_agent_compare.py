"""python -m resprect_agent.compare: runs grouped by method and object, mean curves, the table."""

from __future__ import annotations

import json
from pathlib import Path

import pytest
from agent_envs import base_checkpoint  # noqa: F401 (fixture)
from resprect_agent.compare import main


def fake_run(root: Path, method: str, seed: int, success: list[float], obj: str = "mug") -> Path:
    """A run folder as the training CLI writes it, evaluations every 1000 steps."""
    out = root / f"{method}-{obj}-{seed}"
    out.mkdir()
    config = {"method": method, "seed": seed, "env": {"id": "ICubGrasp-v0", "obj": obj}}
    (out / "config.json").write_text(json.dumps(config))
    lines = ["timesteps,success_rate,mean_return,episode_length,wall_time,train_success_rate"]
    lines += [f"{1000 * (i + 1)},{s},{10 * s},100.0,1.0,{s}" for i, s in enumerate(success)]
    (out / "metrics.csv").write_text("\n".join(lines) + "\n")
    return out


def test_groups_by_method_and_reports_final_values_and_speed(tmp_path, capsys) -> None:
    runs = [
        fake_run(tmp_path, "resprect", 0, [0.2, 0.6, 0.8]),
        fake_run(tmp_path, "resprect", 1, [0.4, 0.4, 1.0]),
        fake_run(tmp_path, "gpayn", 0, [0.0, 0.2, 0.4, 0.6]),  # a longer run: cut to the shared
        fake_run(tmp_path, "gpayn", 1, [0.0, 0.0, 0.2]),
    ]
    out = tmp_path / "cmp.png"
    assert main([*map(str, runs), "--out", str(out), "--reach", "0.5"]) == 0
    assert out.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    lines = capsys.readouterr().out.splitlines()
    resprect, gpayn = lines[1].split(), lines[2].split()
    # resprect: final mean (0.8 + 1.0) / 2, std 0.141; mean 0.5 first reached at step 2000
    assert resprect == ["resprect", "2", "3000", "0.900", "+-", "0.141", "2000"]
    assert gpayn == ["gpayn", "2", "3000", "0.300", "+-", "0.141", "never"]


def test_labels_name_the_object_when_runs_cover_several(tmp_path, capsys) -> None:
    runs = [fake_run(tmp_path, "sac", 0, [0.5], "mug"), fake_run(tmp_path, "sac", 0, [1.0], "box")]
    args = [*map(str, runs), "--out", str(tmp_path / "c.png"), "--metric", "mean_return"]
    assert main(args) == 0
    text = capsys.readouterr().out
    assert "sac (mug)" in text and "sac (box)" in text and "final mean_return" in text


def test_a_real_run_folder_and_bad_folders(tmp_path, base_checkpoint, capsys) -> None:  # noqa: F811
    real = base_checkpoint.parent.parent
    assert main([str(real), "--out", str(tmp_path / "r.png")]) == 0
    assert capsys.readouterr().out.splitlines()[1].split()[:3] == ["sac", "1", "300"]
    empty = tmp_path / "empty"
    empty.mkdir()
    assert main([str(empty)]) == 2
    err = capsys.readouterr().err
    assert err == f"error: {empty}: no config.json; give folders written by resprect_agent.train\n"


def test_evaluation_only_runs_join_as_a_level(tmp_path, capsys) -> None:
    demo = tmp_path / "demonstrations-mug-0"
    demo.mkdir()
    config = {"method": "demonstrations", "env": {"obj": "mug"}}
    (demo / "config.json").write_text(json.dumps(config))
    lines = ["timesteps,success_rate,mean_return,episode_length,wall_time,train_success_rate"]
    (demo / "metrics.csv").write_text("\n".join([*lines, "0,0.7,7.0,600.0,0.0,nan"]) + "\n")
    runs = [str(fake_run(tmp_path, "sac", 0, [0.1, 0.9])), str(demo)]
    assert main([*runs, "--out", str(tmp_path / "c.png")]) == 0
    table = capsys.readouterr().out.splitlines()
    assert table[2].split() == ["demonstrations", "1", "0", "0.700", "+-", "0.000", "0"]
    assert (tmp_path / "c.png").stat().st_size > 1000


def test_a_method_at_the_level_from_its_start_is_an_infinite_speed_up(tmp_path) -> None:
    def from_step_0(run: Path) -> Path:  # the training CLI's step-0 evaluation, before the rest
        csv = (run / "metrics.csv").read_text().splitlines()
        first = csv[1].split(",")
        (run / "metrics.csv").write_text("\n".join([csv[0], ",".join(["0", *first[1:]]), *csv[1:]]))
        return run

    runs = [
        from_step_0(fake_run(tmp_path, "gpayn", 0, [0.0, 0.0, 0.5, 0.5])),  # 0.5 at 3000
        from_step_0(fake_run(tmp_path, "resprect", 0, [0.6, 0.4, 0.6, 0.6])),  # 0.6 at step 0
    ]
    report = tmp_path / "report"
    args = [*map(str, runs), "--out", str(tmp_path / "c.png"), "--report", str(report)]
    assert main([*args, "--reach", "0.5"]) == 0
    rows = [
        line.split(",")[2:] for line in (report / "steps_to_level.csv").read_text().splitlines()
    ]
    assert rows[1:] == [
        ["gpayn", "1", "0.500", "3000", "1.00x", "3000", "1.00x"],
        ["resprect", "1", "0.600", "0", "inf", "0", "inf"],
    ]


def test_corrupt_run_files_and_a_bad_level_are_one_line_errors(tmp_path, capsys) -> None:
    run = fake_run(tmp_path, "sac", 0, [0.5])
    (run / "metrics.csv").write_text("timesteps,success_rate\nabc,0.5\n")
    assert main([str(run)]) == 2
    err = capsys.readouterr().err
    assert err.startswith(f"error: {run}/metrics.csv is not a metrics table")
    assert err.count("\n") == 1
    (run / "config.json").write_text("{not json")
    assert main([str(run)]) == 2
    err = capsys.readouterr().err
    assert err.startswith(f"error: {run}/config.json is not a run's config")
    assert err.count("\n") == 1
    good = fake_run(tmp_path, "sac", 1, [0.5])
    with pytest.raises(SystemExit) as exit_:
        main([str(good), "--reach", "nan"])
    assert exit_.value.code == 2 and "--reach is nan" in capsys.readouterr().err
    out = tmp_path / "new" / "folder" / "c.png"
    assert main([str(good), "--out", str(out)]) == 0 and out.is_file()
