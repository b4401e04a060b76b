"""The MuJoCo model of a planned URDF tree, built with mujoco.MjSpec."""

from __future__ import annotations

import mujoco
import numpy as np
import yourdfpy

from asset_convert.errors import AssetConvertError
from asset_convert.urdf.inertia import (
    FALLBACK_MASS,
    MIN_MASS,
    checked_link_inertial,
    merge_inertials,
    repair_inertia,
    sphere_inertial,
)
from asset_convert.urdf.meshes import MeshLibrary
from asset_convert.urdf.tree import BodyPlan, LinkPlacement, TreePlan

FRAME_SITE_SIZE = 0.005  # m: drawn size of the sites kept for fixed frames


def _pos_quat(pose: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Position and wxyz quaternion of a 4x4 transform."""
    quat = np.zeros(4)
    mujoco.mju_mat2Quat(quat, np.ascontiguousarray(pose[:3, :3]).ravel())
    return pose[:3, 3].copy(), quat


def _float(value: object) -> float:
    """A URDF attribute as float (yourdfpy keeps some as strings); 0 when absent."""
    return 0.0 if value is None else float(value)


class SpecBuilder:
    """Turns a TreePlan and its meshes into an MjSpec, collecting conversion warnings."""

    def __init__(self, robot: yourdfpy.Robot, meshes: MeshLibrary):
        """Geoms take their meshes from `meshes` and their colours from the robot's materials."""
        self.robot = robot
        self.meshes = meshes
        self.colors = {m.name: m.color.rgba for m in robot.materials if m.color is not None}
        self.warnings: list[str] = []
        self.spec = mujoco.MjSpec()
        self.spec.modelname = robot.name or "robot"
        self.spec.compiler.degree = False
        self.spec.compiler.autolimits = True
        self.spec.compiler.inertiafromgeom = mujoco.mjtInertiaFromGeom.mjINERTIAFROMGEOM_FALSE
        self.spec.compiler.meshdir = "assets"
        self.visual = self.spec.add_default("visual", self.spec.default)
        self.visual.geom.contype = 0
        self.visual.geom.conaffinity = 0
        self.visual.geom.group = 2
        self.collision = self.spec.add_default("collision", self.spec.default)
        self.collision.geom.group = 3
        self.frame = self.spec.add_default("frame", self.spec.default)
        self.frame.site.group = 4
        self.frame.site.size = [FRAME_SITE_SIZE, 0, 0]

    def build(self, plan: TreePlan, *, fixed_root: bool, sites: bool) -> mujoco.MjSpec:
        """The complete spec: mesh assets, bodies with joints, inertials, geoms, sites, mimics."""
        for asset in self.meshes.assets.values():
            if asset.mesh is not None:
                mesh = self.spec.add_mesh(name=asset.name, file=f"{asset.name}.stl")
                if asset.flat:
                    mesh.inertia = mujoco.mjtMeshInertia.mjMESH_INERTIA_SHELL
        bodies = {}
        for plan_body in plan.bodies:
            parent = self.spec.worldbody if plan_body.parent is None else bodies[plan_body.parent]
            pos, quat = _pos_quat(plan_body.pose)
            body = parent.add_body(name=plan_body.name, pos=pos, quat=quat)
            bodies[plan_body.name] = body
            moving = plan_body.joint is not None or not fixed_root
            if plan_body.joint is not None:
                self._add_joint(body, plan_body.joint)
            elif not fixed_root:
                body.add_freejoint(name=f"{plan_body.name}_freejoint")
            self._set_inertial(body, plan_body, moving)
            for placement in plan_body.links:
                self._add_geoms(body, placement)
                if (
                    sites
                    and placement.merged
                    and not (placement.link.visuals or placement.link.collisions)
                ):
                    pos, quat = _pos_quat(placement.pose)
                    body.add_site(default=self.frame, name=placement.link.name, pos=pos, quat=quat)
        self._add_mimics(plan)
        return self.spec

    def _add_joint(self, body: mujoco.MjsBody, joint: yourdfpy.Joint) -> None:
        """A hinge or slide joint at the body origin with the URDF axis, limits and dynamics."""
        axis = np.asarray(joint.axis if joint.axis is not None else [1.0, 0.0, 0.0], dtype=float)
        norm = np.linalg.norm(axis)
        if norm == 0.0:
            raise AssetConvertError(f"joint {joint.name!r} has a zero axis; fix the URDF")
        kind = (
            mujoco.mjtJoint.mjJNT_SLIDE
            if joint.type == "prismatic"
            else mujoco.mjtJoint.mjJNT_HINGE
        )
        added = body.add_joint(name=joint.name, type=kind, axis=axis / norm)
        if joint.dynamics is not None:
            added.damping = [_float(joint.dynamics.damping), 0.0, 0.0]
            added.frictionloss = _float(joint.dynamics.friction)
        limit = joint.limit
        if joint.type != "continuous":
            if limit is None or limit.lower is None or limit.upper is None:
                self.warnings.append(f"joint {joint.name!r}: no limits in the URDF; left unlimited")
            else:
                added.limited = mujoco.mjtLimited.mjLIMITED_TRUE
                added.range = [float(limit.lower), float(limit.upper)]

    def _set_inertial(self, body: mujoco.MjsBody, plan_body: BodyPlan, moving: bool) -> None:
        """The merged, repaired inertial of the body's links; a fallback on a massless mover."""
        parts = []
        for placement in plan_body.links:
            inertial = placement.link.inertial
            if inertial is None or inertial.mass is None:
                continue
            origin = np.eye(4) if inertial.origin is None else np.asarray(inertial.origin)
            part, warnings = checked_link_inertial(
                float(inertial.mass), origin, inertial.inertia, placement.link.name
            )
            self.warnings.extend(warnings)
            if part is not None:
                parts.append(part.transformed(placement.pose))
        merged = merge_inertials(parts)
        if merged is not None:
            merged, warnings = repair_inertia(merged, plan_body.name)
            self.warnings.extend(warnings)
        elif moving:
            merged = sphere_inertial(FALLBACK_MASS)
            self.warnings.append(
                f"link {plan_body.name!r}: moving body without mass (< {MIN_MASS:g} kg); "
                f"given {FALLBACK_MASS:g} kg"
            )
        if merged is None:
            return
        inertia = merged.inertia
        body.explicitinertial = True
        body.mass = merged.mass
        body.ipos = merged.com
        body.fullinertia = [
            inertia[0, 0],
            inertia[1, 1],
            inertia[2, 2],
            inertia[0, 1],
            inertia[0, 2],
            inertia[1, 2],
        ]

    def _add_geoms(self, body: mujoco.MjsBody, placement: LinkPlacement) -> None:
        """Visual geoms `<link>_visual[_N]` and collision geoms `<link>_collision_N`."""
        link = placement.link
        for i, visual in enumerate(link.visuals):
            name = f"{link.name}_visual" if len(link.visuals) == 1 else f"{link.name}_visual_{i}"
            geom = self._add_geom(body, placement, visual, name, self.visual, collision=False)
            if geom is not None:
                rgba = self._rgba(visual.material)
                if rgba is not None:
                    geom.rgba = rgba
        for i, collision in enumerate(link.collisions):
            self._add_geom(
                body,
                placement,
                collision,
                f"{link.name}_collision_{i}",
                self.collision,
                collision=True,
            )

    def _add_geom(
        self,
        body: mujoco.MjsBody,
        placement: LinkPlacement,
        element: yourdfpy.Visual | yourdfpy.Collision,
        name: str,
        default: mujoco.MjsDefault,
        *,
        collision: bool,
    ) -> mujoco.MjsGeom | None:
        """One geom for a URDF visual/collision element (None when its mesh cannot be used)."""
        geometry = element.geometry
        origin = np.eye(4) if element.origin is None else np.asarray(element.origin)
        pos, quat = _pos_quat(placement.pose @ origin)
        kw = dict(default=default, name=name, pos=pos, quat=quat)
        if geometry.mesh is not None:
            asset = self.meshes.add(geometry.mesh.filename, geometry.mesh.scale)
            if asset.mesh is None or (collision and asset.flat):
                if asset.mesh is not None:
                    self.warnings.append(f"geom {name!r}: mesh {asset.name} is flat; no collision")
                return None
            return body.add_geom(type=mujoco.mjtGeom.mjGEOM_MESH, meshname=asset.name, **kw)
        if geometry.box is not None:
            size = np.asarray(geometry.box.size, dtype=float) / 2.0
            return body.add_geom(type=mujoco.mjtGeom.mjGEOM_BOX, size=size, **kw)
        if geometry.cylinder is not None:
            size = [geometry.cylinder.radius, geometry.cylinder.length / 2.0, 0.0]
            return body.add_geom(type=mujoco.mjtGeom.mjGEOM_CYLINDER, size=size, **kw)
        if geometry.sphere is not None:
            size = [geometry.sphere.radius, 0.0, 0.0]
            return body.add_geom(type=mujoco.mjtGeom.mjGEOM_SPHERE, size=size, **kw)
        self.warnings.append(f"geom {name!r}: no geometry in the URDF element; skipped")
        return None

    def _rgba(self, material: yourdfpy.Material | None) -> np.ndarray | None:
        """The colour of a URDF material, given inline or by the name of a robot-level material."""
        if material is None:
            return None
        if material.color is not None:
            return np.asarray(material.color.rgba, dtype=float)
        return self.colors.get(material.name)

    def _add_mimics(self, plan: TreePlan) -> None:
        """A joint equality follower = offset + multiplier * leader per kept URDF mimic joint."""
        kept = {b.joint.name for b in plan.bodies if b.joint is not None}
        for joint in self.robot.joints:
            if joint.mimic is None or joint.name not in kept:
                continue
            if joint.mimic.joint not in kept:
                self.warnings.append(
                    f"joint {joint.name!r}: mimics {joint.mimic.joint!r}, which is not kept; "
                    "coupling dropped"
                )
                continue
            equality = self.spec.add_equality(
                type=mujoco.mjtEq.mjEQ_JOINT,
                name=f"{joint.name}_mimic",
                name1=joint.name,
                name2=joint.mimic.joint,
            )
            equality.data[:2] = [
                _float(joint.mimic.offset),
                1.0 if joint.mimic.multiplier is None else _float(joint.mimic.multiplier),
            ]
