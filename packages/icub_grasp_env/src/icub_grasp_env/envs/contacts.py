"""Binary fingertip touch of the object (docs/task.md section 1), from MuJoCo's contact list."""

from __future__ import annotations

from collections.abc import Sequence

import mujoco
import numpy as np


class FingertipTouch:
    """Which fingertips (in the given order; the iCub's: thumb, index, middle, ring, little) touch
    any geom of the object body.

    A geom-pair table maps each contact to the finger it shows touching, or to a spare slot for
    every other pair, so one lookup per contact reads the whole contact list. The table is a
    Python list and the contacts are read as one list: for the few contacts of a step, plain
    Python beats numpy's per-call cost (this runs every env step).
    """

    def __init__(self, model: mujoco.MjModel, tip_geom_ids: Sequence[int], object_body_id: int):
        self.num_fingers = len(tip_geom_ids)
        tips = np.asarray(tip_geom_ids)
        objects = np.flatnonzero(model.geom_bodyid == object_body_id)
        pairs = np.full((model.ngeom, model.ngeom), self.num_fingers, np.intp)
        fingers = np.broadcast_to(np.arange(self.num_fingers)[:, None], (len(tips), len(objects)))
        pairs[tips[:, None], objects[None, :]] = fingers
        pairs[objects[None, :], tips[:, None]] = fingers
        self._finger_of_pair = pairs.reshape(-1).tolist()  # at geom1 * ngeom + geom2
        self._ngeom = model.ngeom

    def flags(self, data: mujoco.MjData) -> list[float]:
        """The touch flags, 0.0 / 1.0 per fingertip, as a list."""
        touch = [0.0] * (self.num_fingers + 1)  # the last slot takes the other contacts
        if data.ncon:
            finger_of_pair, ngeom = self._finger_of_pair, self._ngeom
            for geom1, geom2 in data.contact.geom.tolist():
                touch[finger_of_pair[geom1 * ngeom + geom2]] = 1.0
        del touch[-1]
        return touch

    def __call__(self, data: mujoco.MjData) -> np.ndarray:
        """The touch vector (one entry per fingertip) of 0.0 / 1.0."""
        return np.array(self.flags(data))
