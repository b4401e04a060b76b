"""The paper's YCB-Video objects: mass (kg), resting footprint x depth x height (m), and the
graspable configuration they are placed in; docs/task.md section 2."""

from __future__ import annotations

from dataclasses import dataclass


def short_name(object_id: str) -> str:
    """Strip a YCB number prefix (`035_power_drill` -> `power_drill`); other names unchanged."""
    head, sep, tail = object_id.partition("_")
    return tail if sep and head.isdigit() and tail else object_id


@dataclass(frozen=True)
class YcbObject:
    """One row of the table: the full id, its mass, its resting dimensions, and `graspable_up`:
    the object-frame axis that stands vertical in its graspable configuration, its first
    resting pose (z: as modelled; the flat pudding box and drill stand up, docs/task.md)."""

    object_id: str
    mass: float
    dimensions: tuple[float, float, float]
    graspable_up: str = "z"

    @property
    def short_name(self) -> str:
        """The id without its number prefix (`021_bleach_cleanser` -> `bleach_cleanser`)."""
        return short_name(self.object_id)


YCB_VIDEO: tuple[YcbObject, ...] = (
    YcbObject("004_sugar_box", 0.514, (0.093, 0.048, 0.176)),
    YcbObject("005_tomato_soup_can", 0.349, (0.0675, 0.0675, 0.102)),
    YcbObject("006_mustard_bottle", 0.603, (0.096, 0.058, 0.191)),
    YcbObject("008_pudding_box", 0.187, (0.113, 0.090, 0.039), "y"),  # on a long narrow face
    YcbObject("010_potted_meat_can", 0.370, (0.102, 0.057, 0.084)),
    YcbObject("021_bleach_cleanser", 1.131, (0.102, 0.068, 0.251)),
    YcbObject("035_power_drill", 0.895, (0.187, 0.184, 0.057), "x"),  # on its battery base
)

BY_ID = {obj.object_id: obj for obj in YCB_VIDEO}
BY_SHORT_NAME = {obj.short_name: obj for obj in YCB_VIDEO}


def lookup(name_or_id: str) -> YcbObject | None:
    """The row for a full id or a short name, or None when it is not a paper object."""
    return BY_ID.get(name_or_id) or BY_SHORT_NAME.get(short_name(name_or_id))
