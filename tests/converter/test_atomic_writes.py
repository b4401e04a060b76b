"""The one atomic-write helper: unique temporary names, no partial file, no leftovers."""

from __future__ import annotations

import threading
from pathlib import Path

import pytest
from asset_convert.atomic import atomic_file, write_bytes, write_text


def _leftovers(folder: Path) -> list[str]:
    return sorted(p.name for p in folder.iterdir() if p.name.startswith("."))


def test_two_open_writers_of_one_path_use_different_temporary_files(tmp_path: Path) -> None:
    path = tmp_path / "metrics.csv"
    with atomic_file(path) as first, atomic_file(path) as second:
        assert Path(first.name) != Path(second.name)
        assert len(_leftovers(tmp_path)) == 2
        first.write(b"first\n")
        second.write(b"second\n")
    # the outer writer renames last, so its whole contents win; nothing else is left
    assert path.read_bytes() == b"first\n"
    assert _leftovers(tmp_path) == []


def test_concurrent_writers_never_collide_or_leave_temporary_files(tmp_path: Path) -> None:
    path = tmp_path / "success_rate.png"
    payloads = [bytes([i]) * 200_000 for i in range(4)]
    errors: list[BaseException] = []
    seen: set[bytes] = set()
    start = threading.Barrier(len(payloads) + 1)

    def writer(data: bytes) -> None:
        start.wait()
        try:
            for _ in range(25):
                write_bytes(path, data)
        except BaseException as exc:  # pragma: no cover - reported below
            errors.append(exc)

    def reader() -> None:
        start.wait()
        for _ in range(200):
            if path.exists():
                seen.add(path.read_bytes())

    threads = [threading.Thread(target=writer, args=(d,)) for d in payloads]
    threads.append(threading.Thread(target=reader))
    for t in threads:
        t.start()
    for t in threads:
        t.join()
    assert errors == []
    assert path.read_bytes() in payloads
    assert seen <= set(payloads)  # a reader saw whole files only
    assert _leftovers(tmp_path) == []


def test_a_failed_write_keeps_the_old_file_and_removes_its_temporary(tmp_path: Path) -> None:
    path = tmp_path / "config.json"
    write_text(path, "old")
    with pytest.raises(RuntimeError), atomic_file(path) as stream:
        stream.write(b"partial")
        raise RuntimeError("killed while writing")
    assert path.read_text() == "old"
    assert _leftovers(tmp_path) == []


def test_temporary_names_match_the_stale_checkpoint_glob(tmp_path: Path) -> None:
    """`resprect_agent.train` removes `.{name}.*.tmp` left by a run killed while saving."""
    path = tmp_path / "last.pt"
    with atomic_file(path, fsync=True) as stream:
        assert list(tmp_path.glob(f".{path.name}.*.tmp")) == [Path(stream.name)]
        stream.write(b"x")
    assert path.read_bytes() == b"x"
