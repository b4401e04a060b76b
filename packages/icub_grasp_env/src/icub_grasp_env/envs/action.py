"""The action of ICubGrasp-v0 (docs/task.md section 4): cartesian and hand motor targets, 6 + one
per motor of the robot description (15 for the iCub)."""

from __future__ import annotations

import math
from collections.abc import Sequence

import numpy as np
from gymnasium import spaces
from numba import njit

from icub_grasp_env.errors import InvalidActionError
from icub_grasp_env.robot.description import RobotDescription
from icub_grasp_env.robot.spec_tables import HandMotor

CARTESIAN_DIM = 6
CARTESIAN_NAMES = ("x", "y", "z", "yaw", "pitch", "roll")
POSITION_STEP = 0.002  # m per unit action along x, y, z
ROTATION_STEP = 0.01  # rad per unit action of yaw, pitch, roll
_COMPILED_DTYPES = (np.dtype(np.float32), np.dtype(np.float64))  # others are converted first


def action_space(robot: RobotDescription) -> spaces.Box:
    """The normalised action: the cartesian increment, then one entry per hand motor."""
    return spaces.Box(-1.0, 1.0, shape=(CARTESIAN_DIM + len(robot.motors),), dtype=np.float32)


def action_scales(motors: Sequence[HandMotor]) -> np.ndarray:
    """Physical size of one unit of each action: 3 positions, 3 angles, then each motor's step."""
    steps = [motor.action_step for motor in motors]
    return np.array([POSITION_STEP] * 3 + [ROTATION_STEP] * 3 + steps, dtype=np.float64)


@njit(cache=True)
def _clipped_scale(action: np.ndarray, scales: np.ndarray) -> tuple[np.ndarray, bool]:
    """Each entry clipped to [-1, 1] times its scale, and whether the entries' sum is finite."""
    out, total = np.empty(scales.shape[0]), 0.0
    for i in range(scales.shape[0]):
        a, step = float(action[i]), scales[i]
        total += a
        out[i] = -step if a < -1.0 else (step if a > 1.0 else a * step)
    return out, math.isfinite(total)


class ActionMapping:
    """Turns a normalised action into a cartesian target increment and clipped motor targets."""

    def __init__(self, motors: Sequence[HandMotor], ctrl_low: np.ndarray, ctrl_high: np.ndarray):
        self.scales = action_scales(motors)
        self.ctrl_low = np.asarray(ctrl_low, dtype=np.float64)
        self.ctrl_high = np.asarray(ctrl_high, dtype=np.float64)
        self.dim = self.scales.size
        names = (motor.name for motor in motors)
        self.names = (*CARTESIAN_NAMES, *names)  # what each entry drives, for errors

    def scale(self, action: np.ndarray) -> np.ndarray:
        """The action (as float64) clipped to [-1, 1] times the step sizes (dx..droll, motors).

        A float array of the right shape goes straight to the compiled loop (this runs every
        env step); anything else is converted first. An action of another shape, or with a NaN
        or infinite entry, raises `InvalidActionError` (a ValueError) naming it, before anything
        is changed: a NaN would otherwise reach MuJoCo's controls (and clipping would turn an inf
        into a full step).
        """
        if (
            type(action) is not np.ndarray
            or action.shape != self.scales.shape
            or action.dtype not in _COMPILED_DTYPES
        ):
            action = self._as_array(action)
        scaled, finite = _clipped_scale(action, self.scales)
        if not finite:  # a NaN or inf entry (or finite ones near 1e308)
            self._check_finite(action)
        return scaled

    def _as_array(self, action) -> np.ndarray:
        """The action as a float64 array of the action's shape, or `InvalidActionError`."""
        try:
            array = np.array(action, dtype=np.float64)
        except (TypeError, ValueError):
            raise InvalidActionError(
                f"action of type {type(action).__name__} cannot be read as numbers; expected "
                f"an array of shape ({self.dim},)"
            ) from None
        if array.shape != self.scales.shape:
            batch = " (one env's action; a batch of them goes to a vector env)" * (array.ndim > 1)
            raise InvalidActionError(
                f"action of shape {array.shape}: expected shape ({self.dim},){batch}"
            )
        return array

    def _check_finite(self, action: np.ndarray) -> None:
        """`InvalidActionError` naming the first NaN or infinite entry, if there is one."""
        bad = np.flatnonzero(~np.isfinite(action))
        if bad.size:
            first, more = int(bad[0]), f" (and {bad.size - 1} more)" if bad.size > 1 else ""
            raise InvalidActionError(
                f"action entry {first} ({self.names[first]}) is {action[first]}{more}: every "
                f"entry of the ({self.dim},) action must be finite, in [-1, 1]"
            )

    def finger_targets(self, scaled: np.ndarray, motor_positions: np.ndarray) -> np.ndarray:
        """Motor targets: current motor positions plus the deltas, clipped to the control ranges."""
        targets = motor_positions + scaled[CARTESIAN_DIM:]
        np.maximum(targets, self.ctrl_low, out=targets)
        return np.minimum(targets, self.ctrl_high, out=targets)

    def normalise(self, cartesian_delta: np.ndarray, motor_delta: np.ndarray) -> np.ndarray:
        """The action in [-1, 1] asking for these physical deltas (clipped beyond one step)."""
        physical = np.concatenate([cartesian_delta, motor_delta])
        return np.clip(physical / self.scales, -1.0, 1.0)
