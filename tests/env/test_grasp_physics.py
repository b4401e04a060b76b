"""Grasp physics as outcomes: solid fingertips, bounded squeeze, an arm that collides, a thumb
that meets the fingers, and a heavy object that the bounded hand still lifts."""

from __future__ import annotations

import gymnasium as gym
import mujoco
import numpy as np
import pytest
from icub_grasp_env.demonstrations import DemonstrationPolicy
from icub_grasp_env.envs.reset import reset_robot
from icub_grasp_env.objects.proxies import PROXY_NAMES
from icub_grasp_env.robot import hand_spec

PROXIES = tuple(PROXY_NAMES)  # the seven paper objects
APPROACH_STEPS = 50
SQUEEZE_STEPS = 250
SQUEEZE_SEEDS = {"power_drill": 901}
"""The squeeze's seed where it is not 900: on seed 900 the hand at the planned pose of the drill
(standing on its battery base) closes mostly on air, one fingertip touching it."""


def _hand_object_contacts(task) -> tuple[float, float, int]:
    """Deepest fingertip penetration (m), total hand-object normal force (N), tips touching."""
    model, data, ids = task.model, task.data, task.scene.ids
    force, deepest, tips = np.zeros(6), 0.0, set()
    tip_geoms = set(ids.fingertip_geoms.tolist())
    total = 0.0
    for i in range(data.ncon):
        g1, g2 = data.contact.geom[i]
        b1, b2 = model.geom_bodyid[g1], model.geom_bodyid[g2]
        if (b1 == ids.object_body) == (b2 == ids.object_body) or 0 in (b1, b2):
            continue
        mujoco.mj_contactForce(model, data, i, force)
        total += force[0]
        for geom in (g1, g2):
            if geom in tip_geoms:
                tips.add(geom)
                deepest = max(deepest, -float(data.contact.dist[i]))
    return deepest, total, len(tips)


@pytest.mark.parametrize("obj", PROXIES)
def test_a_full_close_squeeze_keeps_tips_on_the_surface_and_the_force_bounded(obj):
    env = gym.make("ICubGrasp-v0", obj=obj)
    obs, _ = env.reset(seed=SQUEEZE_SEEDS.get(obj, 900))
    policy = DemonstrationPolicy(approach_steps=APPROACH_STEPS, approach_past=0.0)
    policy.reset(env)
    for _ in range(APPROACH_STEPS):  # to the planned grasp pose, the fingers held as they are
        action = policy.act(obs)
        action[6:] = 0.0
        obs, *_ = env.step(action)
    squeeze = np.zeros(15, np.float32)
    squeeze[6:] = 1.0  # every finger motor towards its closed end, as fast as it goes
    deepest = peak = 0.0
    most_tips = 0
    for _ in range(SQUEEZE_STEPS):
        env.step(squeeze)
        tip, total, tips = _hand_object_contacts(env.unwrapped)
        deepest, peak, most_tips = max(deepest, tip), max(peak, total), max(most_tips, tips)
    assert most_tips >= 2, f"the squeeze touched {obj} with {most_tips} fingertips"
    assert deepest < 0.001, f"a fingertip sank {deepest * 1000:.2f} mm into {obj}"
    assert peak < 50.0, f"the squeeze pressed {obj} with {peak:.1f} N"


def _scripted_lifts(obj: str, seeds) -> int:
    """Episodes of the scripted grasp on `obj` that end in a lift."""
    env = gym.make("ICubGrasp-v0", obj=obj)
    lifts = 0
    for seed in seeds:
        obs, _ = env.reset(seed=seed)
        policy = DemonstrationPolicy()
        policy.reset(env)
        for _ in range(800):
            obs, _, terminated, truncated, info = env.step(policy.act(obs))
            if terminated or truncated:
                break
        lifts += info["termination"] == "success"
    env.close()
    return lifts


def test_the_heaviest_paper_object_is_still_lifted_by_the_bounded_hand():
    assert _scripted_lifts("bleach_cleanser", (910, 911, 912)) >= 2  # 1.13 kg


def test_the_standing_pudding_box_is_lifted_by_the_scripted_grasp():
    # lying flat it was lifted in 0 of 50 (the thumb met the box first); 8 of these 10 standing
    assert _scripted_lifts("pudding_box", range(920, 930)) >= 5


def test_the_standing_drill_is_lifted_by_the_scripted_grasp_in_some_seeds():
    # lying it was lifted in 0 of 50 (it pivoted on its base); 4 of these 10 standing
    assert _scripted_lifts("power_drill", range(920, 930)) >= 3


def _thumb_meets(finger: str) -> tuple[int, float]:
    """Contacts and deepest penetration (m) of the thumb with `finger`, both closing fully."""
    model = hand_spec().compile()
    data = mujoco.MjData(model)
    closing = [
        i
        for i in range(model.nu)
        if model.actuator(i).name.startswith("r_thumb") or finger in model.actuator(i).name
    ]
    data.ctrl[closing] = model.actuator_ctrlrange[closing, 1]
    thumb = {i for i in range(model.ngeom) if model.geom(i).name.startswith("thumb")}
    other = {i for i in range(model.ngeom) if model.geom(i).name.startswith(finger)}
    contacts, deepest = 0, 0.0
    for _ in range(600):
        mujoco.mj_step(model, data)
        for i in range(data.ncon):
            pair = set(data.contact.geom[i].tolist())
            if pair & thumb and pair & other:
                contacts += 1
                deepest = max(deepest, -float(data.contact.dist[i]))
    return contacts, deepest


def test_the_thumb_cannot_pass_through_the_index_finger():
    contacts, deepest = _thumb_meets("index")
    assert contacts > 0  # they meet: closing both brings the thumb tip onto the index
    assert deepest < 0.001


def test_the_forearm_cannot_be_driven_into_the_table():
    env = gym.make("ICubGrasp-v0", obj="sugar_box")
    env.reset(seed=0)
    task = env.unwrapped
    model, data, scene = task.model, task.data, task.scene
    reset_robot(scene, data)
    start = scene.ids.object_qpos.start
    data.qpos[start : start + 3] = (0.5, 0.5, 0.1)  # the object on the floor, out of the way
    # the forearm level with the table, the hand turned up: leaning forward, the forearm lands first
    for joint, value in {"r_shoulder_pitch": -0.9, "r_elbow": 1.5, "r_wrist_pitch": -1.2}.items():
        data.qpos[model.joint(joint).qposadr[0]] = value
        data.ctrl[model.actuator(joint).id] = value
    data.qpos[model.joint("torso_pitch").qposadr[0]] = data.ctrl[
        model.actuator("torso_pitch").id
    ] = 0.0
    mujoco.mj_forward(model, data)
    forearm, table = model.geom("r_forearm_collision").id, scene.ids.table_geom
    torso = model.actuator("torso_pitch").id
    deepest, touched = 0.0, False
    for step in range(800):  # the torso servo leans forward towards 1.2 rad over 1.5 s
        data.ctrl[torso] = 1.2 * min(1.0, step / 300)
        mujoco.mj_step(model, data)
        for i in range(data.ncon):
            if set(data.contact.geom[i].tolist()) == {forearm, table}:
                touched = True
                deepest = max(deepest, -float(data.contact.dist[i]))
    assert touched
    assert deepest < 0.002
    assert data.qpos[model.joint("torso_pitch").qposadr[0]] < 1.1  # the table stopped the lean
