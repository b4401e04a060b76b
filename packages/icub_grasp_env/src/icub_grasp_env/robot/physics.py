"""Physics, contact-bit and rendering settings shared by the hand, the robot and the scene."""

from __future__ import annotations

import mujoco

TIMESTEP = 0.005
"""Physics step (s); the env runs 5 of them per env step (SPEC section 2)."""

SOLVER_ITERATIONS = 20
NOSLIP_ITERATIONS = 3

HAND_CONTYPE, HAND_CONAFFINITY = 1, 0
"""Hand geoms: touch the object (default contype 1) and the table, never each other."""

STATIC_CONTYPE, STATIC_CONAFFINITY = 2, 1
"""Table and floor: touch the hand and the object (MuJoCo's default bits 1/1), not each other."""

OFFSCREEN_SIZE = (640, 480)
"""Largest offscreen render (width, height): the authors' head-camera resolution."""


def apply_physics_options(spec: mujoco.MjSpec) -> None:
    """Set the SPEC solver options, implicit damping and cheap (shadowless) offscreen rendering."""
    spec.option.timestep = TIMESTEP
    spec.option.cone = mujoco.mjtCone.mjCONE_PYRAMIDAL
    spec.option.iterations = SOLVER_ITERATIONS
    spec.option.noslip_iterations = NOSLIP_ITERATIONS
    spec.option.integrator = mujoco.mjtIntegrator.mjINT_IMPLICITFAST
    spec.visual.quality.shadowsize = 0
    spec.visual.global_.offwidth, spec.visual.global_.offheight = OFFSCREEN_SIZE
