"""Full float precision for the MJCF text: MuJoCo's writer keeps 6 digits, FK needs ~15."""

from __future__ import annotations

import xml.etree.ElementTree as ET
from collections.abc import Iterable

import mujoco

FRAME_ATTRIBUTES = ("pos", "quat", "axis", "range", "size")


def _number(value: float) -> str:
    """The shortest text that reads back as exactly `value` ("1" rather than "1.0")."""
    text = repr(float(value))
    return text[:-2] if text.endswith(".0") else text


def _text(values: Iterable[float]) -> str:
    """Space-separated exact representations."""
    return " ".join(_number(v) for v in values)


def precise_xml(spec: mujoco.MjSpec) -> str:
    """`spec.to_xml()` with frames, joint axes/ranges, sizes and inertials at double precision."""
    root = ET.fromstring(spec.to_xml())
    lookup = {"body": spec.body, "geom": spec.geom, "site": spec.site, "joint": spec.joint}
    for element in root.iter():
        name = element.get("name")
        if element.tag not in lookup or name is None:
            continue
        source = lookup[element.tag](name)
        for attribute in FRAME_ATTRIBUTES:
            if attribute in element.attrib:
                count = len(element.get(attribute).split())
                element.set(attribute, _text(list(getattr(source, attribute))[:count]))
        inertial = element.find("inertial") if element.tag == "body" else None
        if inertial is not None:
            inertial.attrib.clear()
            inertial.set("pos", _text(source.ipos))
            inertial.set("mass", _number(source.mass))
            inertial.set("fullinertia", _text(source.fullinertia))
    ET.indent(root)
    return ET.tostring(root, encoding="unicode") + "\n"
