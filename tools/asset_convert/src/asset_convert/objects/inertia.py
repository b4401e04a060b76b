"""Mass properties of a solid of known mass, from the closed meshes that make it up."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import trimesh


@dataclass(frozen=True)
class MassProperties:
    """Total mass (kg), centre of mass (m) and inertia tensor about the centre of mass (kg m^2)."""

    mass: float
    com: np.ndarray
    inertia: np.ndarray


def mass_properties(solids: list[trimesh.Trimesh], mass: float) -> MassProperties:
    """Uniform-density mass properties of the union of closed `solids` (overlaps counted twice)."""
    volumes = np.array([abs(s.volume) for s in solids])
    density = mass / volumes.sum()
    centres = np.array([s.center_mass for s in solids])
    com = (volumes[:, None] * centres).sum(axis=0) / volumes.sum()
    inertia = np.zeros((3, 3))
    for solid, volume, centre in zip(solids, volumes, centres, strict=True):
        part_mass = density * volume
        # trimesh gives the tensor at unit density about the part's own centre of mass
        own = np.asarray(solid.moment_inertia) * density * np.sign(solid.volume)
        d = centre - com
        inertia += own + part_mass * (d @ d * np.eye(3) - np.outer(d, d))
    return MassProperties(mass=mass, com=com, inertia=inertia)
