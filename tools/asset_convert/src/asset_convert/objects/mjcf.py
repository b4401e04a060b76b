"""The object MJCF: one body `object` (no joint), textured visual mesh, convex collision meshes."""

from __future__ import annotations

import xml.etree.ElementTree as ET
from pathlib import Path

import numpy as np

from asset_convert.atomic import write_text
from asset_convert.objects.inertia import MassProperties

CONTACT = {"condim": "6", "friction": "0.5"}  # authors' object contacts (docs/task.md section 2)


def _vec(values: np.ndarray) -> str:
    return " ".join(f"{v:.9g}" for v in np.asarray(values, dtype=float).ravel())


def write_object_xml(
    path: Path,
    name: str,
    visual_file: str,
    texture_file: str | None,
    rgba: tuple[float, float, float, float],
    collision_files: list[str],
    part_masses: list[float],
    inertial: MassProperties,
) -> None:
    """Write the object file; asset paths are relative to its folder so MjSpec can attach it."""
    root = ET.Element("mujoco", model=name)
    ET.SubElement(root, "compiler", angle="radian")
    asset = ET.SubElement(root, "asset")
    material = ET.SubElement(asset, "material", name=f"{name}_material", rgba=_vec(rgba))
    if texture_file is not None:
        ET.SubElement(asset, "texture", name=f"{name}_texture", type="2d", file=texture_file)
        material.set("texture", f"{name}_texture")
    ET.SubElement(asset, "mesh", name=f"{name}_visual", file=visual_file)
    for i, file in enumerate(collision_files):
        ET.SubElement(asset, "mesh", name=f"{name}_collision_{i}", file=file)

    body = ET.SubElement(ET.SubElement(root, "worldbody"), "body", name="object")
    i = inertial.inertia
    ET.SubElement(
        body,
        "inertial",
        pos=_vec(inertial.com),
        mass=f"{inertial.mass:.9g}",
        fullinertia=_vec([i[0, 0], i[1, 1], i[2, 2], i[0, 1], i[0, 2], i[1, 2]]),
    )
    ET.SubElement(
        body,
        "geom",
        name="object_visual",
        type="mesh",
        mesh=f"{name}_visual",
        material=f"{name}_material",
        contype="0",
        conaffinity="0",
        group="2",
        mass="0",
    )
    for k, part_mass in enumerate(part_masses):
        ET.SubElement(
            body,
            "geom",
            name=f"object_collision_{k}",
            type="mesh",
            mesh=f"{name}_collision_{k}",
            group="3",
            rgba="0.5 0.5 0.5 0.3",
            mass=f"{part_mass:.9g}",
            **CONTACT,
        )
    ET.indent(root)
    write_text(path, ET.tostring(root, encoding="unicode") + "\n")
