"""When an ICubGrasp-v0 episode ends: success, a moved or fallen object, IK failure.

A moved object is one 3 cm below its start height; for MSO objects (the authors' rule for the
scanned set, whose heights say little of a topple) also one tilted 85 degrees or more.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

TERMINATIONS = ("success", "object_fell", "object_moved", "ik_failure")
IK_TOLERANCE = 0.03  # m: an IK solution farther than this from its target is a failure
IK_FAILURE_MODES = ("terminate", "hold")  # an out-of-reach target ends the episode, or is refused
MSO_TILT_LIMIT = float(np.deg2rad(85.0))  # rad: the topple rule of MSO objects


@dataclass(frozen=True)
class TerminationRule:
    """Thresholds of the episode end; heights are of the object's body origin in metres."""

    table_height: float
    lift_height: float = 0.10  # success: this far above the initial height
    drop_height: float = 0.03  # moved (toppled): this far below the initial height
    tilt_limit: float = (
        math.inf
    )  # moved (toppled): tilted this much from its start (MSO_TILT_LIMIT)
    ik_tolerance: float = IK_TOLERANCE

    def reason(
        self, height: float, initial_height: float, tilt: float, ik_error: float
    ) -> str | None:
        """The name of the termination that holds now (first of TERMINATIONS), or None."""
        if height >= initial_height + self.lift_height:
            return "success"
        if height < self.table_height:
            return "object_fell"
        if height < initial_height - self.drop_height or tilt >= self.tilt_limit:
            return "object_moved"
        if ik_error > self.ik_tolerance:
            return "ik_failure"
        return None


def rule_for(source: str, table_height: float) -> TerminationRule:
    """The rule of an object of this library source: the tilt limit applies to MSO objects only."""
    tilt_limit = MSO_TILT_LIMIT if source == "mso" else math.inf
    return TerminationRule(table_height=table_height, tilt_limit=tilt_limit)


def up_in_body(initial_xmat: np.ndarray) -> np.ndarray:
    """The world's up direction in the object's frame at the start (the third row of its xmat)."""
    return initial_xmat.reshape(3, 3)[2].copy()


def tilt_angle(up_body: np.ndarray, xmat: np.ndarray) -> float:
    """Angle (rad) between the object's start-up direction `up_body` (body frame) and up now."""
    up_z = float(np.dot(xmat.reshape(9)[6:9], up_body))  # z of the body direction in the world
    return math.acos(min(1.0, max(-1.0, up_z)))
