"""The README the converter writes next to each object: how it was made, so it can be redone."""

from __future__ import annotations

from importlib.metadata import version
from pathlib import Path

from asset_convert.atomic import write_text

TOOLS = ("trimesh", "coacd", "mujoco")


def write_readme(path: Path, entry: dict) -> None:
    """Record source, tool versions and the conversion steps of one object."""
    collision = entry["options"]["collision"]
    lines = [
        f"# {entry['name']}",
        "",
        f"Made by `asset-convert` from {entry['source']} `{entry['origin'] or entry['id']}`.",
        "",
        "Steps: load (units checked, metres), rotate about z to align the footprint with x/y, move",
        "the origin to the centre of mass, CoACD convex decomposition "
        f"(threshold {collision['threshold']}, at most {collision['max_parts']} parts, "
        f"resolution {collision['resolution']}), uniform-density inertia for mass "
        f"{entry['mass']:.4g} kg, trimesh stable poses kept where MuJoCo settling agrees.",
        "",
        f"Parts: {entry['parts']}; dimensions (m): "
        + " x ".join(f"{d:.4f}" for d in entry["dimensions"]),
        "",
        "Tools: " + ", ".join(f"{tool} {version(tool)}" for tool in TOOLS),
        "",
    ]
    write_text(path, "\n".join(lines))
