"""Physics, contact-bit and rendering settings shared by the hand, the robot and the scene.

The contact settings are chosen by measured outcome (model README, "Contacts"): with the authors'
pyramidal cone, friction 3.5 and MuJoCo's default solver parameters, fingertips sank 9-10 mm
into objects; the elliptic cone with impratio 10 and the stiffer CONTACT_SOLREF / SOLIMP below
keep them within about 1 mm while the grasp holds by friction.
"""

from __future__ import annotations

import mujoco

TIMESTEP = 0.005
"""Physics step (s); the env runs 5 of them per env step (25 ms, 40 Hz as the authors')."""

SOLVER_ITERATIONS = 20
NOSLIP_ITERATIONS = 3
IMPRATIO = 10.0
"""Friction-to-normal impedance ratio of the elliptic cone: stiff friction, grasps do not creep."""

CONTACT_SOLREF = (0.01, 1.0)
"""Time constant (2 x TIMESTEP, the stable minimum) and damping ratio of hand, object and table
contacts: half MuJoCo's default 0.02, so contacts push back before they sink in."""
CONTACT_SOLIMP = (0.97, 0.995, 0.001)
"""Impedance of those contacts: 0.97 at the surface rising to 0.995 within 1 mm of penetration."""

HAND_CONTYPE, HAND_CONAFFINITY = 1, 0
"""Hand and arm geoms: touch the object (default contype 1) and the table, never each other."""

THUMB_BIT = 4
"""Extra contype bit of the thumb's geoms and conaffinity bit of the other fingers' phalanges:
the thumb collides with the fingers (it cannot pass through them), fingers not with each other."""

STATIC_CONTYPE, STATIC_CONAFFINITY = 2, 1
"""Table and floor: touch the hand and the object (MuJoCo's default bits 1/1), not each other."""

OFFSCREEN_SIZE = (640, 480)
"""Largest offscreen render (width, height): the authors' head-camera resolution."""


def apply_physics_options(spec: mujoco.MjSpec) -> None:
    """Set the solver options, implicit damping and cheap (shadowless) offscreen rendering."""
    spec.option.timestep = TIMESTEP
    spec.option.cone = mujoco.mjtCone.mjCONE_ELLIPTIC
    spec.option.impratio = IMPRATIO
    spec.option.iterations = SOLVER_ITERATIONS
    spec.option.noslip_iterations = NOSLIP_ITERATIONS
    spec.option.integrator = mujoco.mjtIntegrator.mjINT_IMPLICITFAST
    spec.visual.quality.shadowsize = 0
    spec.visual.global_.offwidth, spec.visual.global_.offheight = OFFSCREEN_SIZE


def set_contact_params(geom: mujoco.MjsGeom) -> None:
    """Give a geom the task's contact stiffness (CONTACT_SOLREF, CONTACT_SOLIMP)."""
    geom.solref = list(CONTACT_SOLREF)
    geom.solimp = [*CONTACT_SOLIMP, 0.5, 2.0]
