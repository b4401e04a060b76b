"""Binary fingertip touch of the object (SPEC 2), from MuJoCo's contact list and precomputed ids."""

from __future__ import annotations

from collections.abc import Sequence

import mujoco
import numpy as np


class FingertipTouch:
    """Which fingertips (thumb, index, middle, ring, little) touch any geom of the object body.

    A geom-pair table maps each contact to the finger it shows touching, or to a spare slot for
    every other pair, so one lookup per step reads the whole contact list.
    """

    def __init__(self, model: mujoco.MjModel, tip_geom_ids: Sequence[int], object_body_id: int):
        self.num_fingers = len(tip_geom_ids)
        tips = np.asarray(tip_geom_ids)
        objects = np.flatnonzero(model.geom_bodyid == object_body_id)
        pairs = np.full((model.ngeom, model.ngeom), self.num_fingers, np.intp)
        fingers = np.broadcast_to(np.arange(self.num_fingers)[:, None], (len(tips), len(objects)))
        pairs[tips[:, None], objects[None, :]] = fingers
        pairs[objects[None, :], tips[:, None]] = fingers
        self._finger_of_pair = pairs.reshape(-1)  # at geom1 * ngeom + geom2
        self._pair_key = np.array([model.ngeom, 1], dtype=np.int32)

    def __call__(self, data: mujoco.MjData) -> np.ndarray:
        """The touch vector (5,) of 0.0 / 1.0."""
        touch = np.zeros(self.num_fingers + 1)  # the last slot takes the other contacts
        if data.ncon:
            touch[self._finger_of_pair[data.contact.geom @ self._pair_key]] = 1.0
        return touch[: self.num_fingers]
