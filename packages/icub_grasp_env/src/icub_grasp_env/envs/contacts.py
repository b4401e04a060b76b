"""Binary fingertip touch of the object (SPEC 2), from MuJoCo's contact list and precomputed ids."""

from __future__ import annotations

from collections.abc import Sequence

import mujoco
import numpy as np


class FingertipTouch:
    """Which fingertips (thumb, index, middle, ring, little) touch any geom of the object body."""

    def __init__(self, model: mujoco.MjModel, tip_geom_ids: Sequence[int], object_body_id: int):
        self.num_fingers = len(tip_geom_ids)
        self._finger_of_geom = np.full(model.ngeom, -1, dtype=np.int64)
        self._finger_of_geom[np.asarray(tip_geom_ids)] = np.arange(self.num_fingers)
        self._is_object_geom = model.geom_bodyid == object_body_id

    def __call__(self, data: mujoco.MjData) -> np.ndarray:
        """The touch vector (5,) of 0.0 / 1.0."""
        touch = np.zeros(self.num_fingers)
        if data.ncon == 0:
            return touch
        geoms = data.contact.geom
        first, second = geoms[:, 0], geoms[:, 1]
        fingers = np.concatenate(
            [
                self._finger_of_geom[first[self._is_object_geom[second]]],
                self._finger_of_geom[second[self._is_object_geom[first]]],
            ]
        )
        touch[fingers[fingers >= 0]] = 1.0
        return touch
