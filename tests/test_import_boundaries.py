"""Import direction between the parts, read from the sources: the converter never imports the env,
and the env reaches the converter through `icub_grasp_env/converter.py` only."""

from __future__ import annotations

import ast
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
CONVERTER_SRC = ROOT / "tools" / "asset_convert" / "src" / "asset_convert"
ENV_SRC = ROOT / "packages" / "icub_grasp_env" / "src" / "icub_grasp_env"
ENV_DOOR = ENV_SRC / "converter.py"


def imported_packages(path: Path) -> set[str]:
    """The top-level package of every absolute import in `path`, at any depth (lazy ones too)."""
    packages = set()
    for node in ast.walk(ast.parse(path.read_text(encoding="utf-8"), filename=str(path))):
        if isinstance(node, ast.Import):
            packages.update(alias.name.split(".")[0] for alias in node.names)
        elif isinstance(node, ast.ImportFrom) and node.level == 0 and node.module:
            packages.add(node.module.split(".")[0])
    return packages


def importers(root: Path, package: str) -> list[str]:
    """The files under `root` that import `package`, relative to the repository."""
    return sorted(
        str(path.relative_to(ROOT))
        for path in root.rglob("*.py")
        if package in imported_packages(path)
    )


def test_sources_are_found():
    assert len(list(CONVERTER_SRC.rglob("*.py"))) > 10
    assert len(list(ENV_SRC.rglob("*.py"))) > 10
    assert "asset_convert" in imported_packages(ENV_DOOR)


def test_the_converter_never_imports_the_env():
    assert importers(CONVERTER_SRC, "icub_grasp_env") == []


def test_the_env_imports_the_converter_through_one_module():
    assert importers(ENV_SRC, "asset_convert") == [str(ENV_DOOR.relative_to(ROOT))]


def test_a_new_import_is_seen(tmp_path):
    """The checks see plain, from- and lazy (in-function) imports."""
    path = tmp_path / "sample.py"
    path.write_text(
        "import asset_convert.urdf\n"
        "def f():\n    from icub_grasp_env.paths import cache_dir\n"
        "from . import sibling\n"
    )
    assert imported_packages(path) == {"asset_convert", "icub_grasp_env"}
