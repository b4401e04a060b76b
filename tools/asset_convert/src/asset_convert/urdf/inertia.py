"""Rigid-body inertials: repair of non-physical URDF values and merging of welded links."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

MIN_MASS = 1e-6  # kg: below this a link counts as massless
FALLBACK_MASS = 1e-3  # kg: given to a moving body that carries no mass at all
FALLBACK_DENSITY = 1000.0  # kg/m^3: sizes the sphere whose inertia replaces a zero inertia
MIN_RATIO = 1e-3  # smallest principal moment allowed, relative to the largest


@dataclass(frozen=True)
class Inertial:
    """Mass, centre of mass and inertia tensor about the centre of mass, in one frame."""

    mass: float
    com: np.ndarray  # (3,)
    inertia: np.ndarray  # (3, 3), symmetric

    def transformed(self, pose: np.ndarray) -> Inertial:
        """The same inertial expressed in the frame where `pose` (4x4) places the current frame."""
        rot = pose[:3, :3]
        return Inertial(self.mass, rot @ self.com + pose[:3, 3], rot @ self.inertia @ rot.T)


def sphere_inertial(mass: float) -> Inertial:
    """A solid sphere of `mass` at the origin, with the radius that FALLBACK_DENSITY gives it."""
    radius = (3.0 * mass / (4.0 * np.pi * FALLBACK_DENSITY)) ** (1.0 / 3.0)
    return Inertial(mass, np.zeros(3), np.eye(3) * 0.4 * mass * radius**2)


def repair_inertia(inertial: Inertial, name: str) -> tuple[Inertial, list[str]]:
    """Make the inertia positive definite and satisfy the triangle inequality; say what changed."""
    inertia = 0.5 * (inertial.inertia + inertial.inertia.T)
    moments, axes = np.linalg.eigh(inertia)
    if moments.max() <= 0.0:
        sphere = sphere_inertial(inertial.mass)
        fixed = Inertial(inertial.mass, inertial.com, sphere.inertia)
        return fixed, [f"link {name!r}: zero inertia; replaced by a solid sphere's of its mass"]
    warnings = []
    floor = MIN_RATIO * moments.max()
    if moments.min() < floor:
        moments = np.maximum(moments, floor)
        warnings.append(f"link {name!r}: inertia not positive definite; principal moments raised")
    order = np.argsort(moments)
    small, large = moments[order[:2]].sum(), moments[order[2]]
    if small < large * (1.0 - 1e-9):
        moments[order[:2]] *= large / small * (1.0 + 1e-6)
        warnings.append(
            f"link {name!r}: inertia violates the triangle inequality; smaller moments raised"
        )
    if not warnings:
        return Inertial(inertial.mass, inertial.com, inertia), []
    return Inertial(inertial.mass, inertial.com, axes @ np.diag(moments) @ axes.T), warnings


def checked_link_inertial(
    mass: float, origin: np.ndarray, inertia: np.ndarray, name: str
) -> tuple[Inertial | None, list[str]]:
    """A URDF link's inertial in the link frame (None if massless), repaired where non-physical."""
    inertia = np.asarray(inertia, dtype=float)
    if mass < MIN_MASS:
        if mass < 0.0 or np.abs(inertia).max() > 0.0:
            return None, [f"link {name!r}: mass {mass:g} kg is not positive; treated as massless"]
        return None, []
    local = Inertial(float(mass), np.zeros(3), inertia)
    repaired, warnings = repair_inertia(local, name)
    return repaired.transformed(origin), warnings


def merge_inertials(parts: list[Inertial]) -> Inertial | None:
    """The combined inertial of rigidly joined parts (all in one frame), None when all massless."""
    if not parts:
        return None
    mass = sum(p.mass for p in parts)
    com = sum(p.mass * p.com for p in parts) / mass
    inertia = np.zeros((3, 3))
    for p in parts:
        d = p.com - com
        inertia += p.inertia + p.mass * (d @ d * np.eye(3) - np.outer(d, d))
    return Inertial(mass, com, inertia)
