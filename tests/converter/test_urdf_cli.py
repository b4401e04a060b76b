"""`asset-convert urdf` on the command line: options, help, one-line errors with exit code 2."""

from __future__ import annotations

import pytest
from asset_convert.cli import main
from urdf_samples import write_arm


def test_help_lists_every_option(capsys):
    with pytest.raises(SystemExit) as info:
        main(["urdf", "--help"])
    assert info.value.code == 0
    out = capsys.readouterr().out
    for option in ("--out", "--weld", "--drop", "--max-faces", "--package", "--overwrite"):
        assert option in out


def test_cli_prints_one_line_and_exits_2(tmp_path, capsys):
    urdf = write_arm(tmp_path)
    code = main(["urdf", str(urdf), "--out", str(tmp_path / "out"), "--weld", "elbw"])
    err = capsys.readouterr().err
    assert code == 2
    assert err.count("\n") == 1
    assert err.startswith("asset-convert urdf: error: unknown joint 'elbw' to weld")
    assert not (tmp_path / "out").exists()


def test_cli_converts_with_options(tmp_path, capsys):
    urdf = write_arm(tmp_path)
    out = tmp_path / "out"
    args = [
        "urdf",
        str(urdf),
        "--out",
        str(out),
        "--weld",
        "elbow",
        "--drop",
        "slide",
        "--max-faces",
        "500",
    ]
    assert main([*args, "--package", f"sample_pkg={tmp_path / 'sample_pkg'}"]) == 0
    assert f"wrote {out / 'robot.xml'}: 3 joints" in capsys.readouterr().out
    assert "- weld: ['elbow']" in (out / "README.md").read_text()
