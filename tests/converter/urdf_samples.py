"""Tiny URDF robots written on the fly for the `asset_convert.urdf` tests."""

from __future__ import annotations

from pathlib import Path

import trimesh

PACKAGE = "sample_pkg"
MESH_URI = f"package://{PACKAGE}/meshes/shell.stl"
GOOD_INERTIA = 'ixx="0.002" ixy="0" ixz="0" iyy="0.002" iyz="0" izz="0.001"'
BAD_INERTIA = 'ixx="0.001" ixy="0" ixz="0" iyy="0.001" iyz="0" izz="0.005"'  # 1 + 1 < 5

ARM = """<?xml version="1.0"?>
<robot name="sample_arm">
  <material name="blue"><color rgba="0 0 1 1"/></material>
  <link name="base">
    <inertial><mass value="2"/><inertia {good}/></inertial>
    <visual><geometry><box size="0.2 0.2 0.1"/></geometry><material name="blue"/></visual>
    <collision><geometry><box size="0.2 0.2 0.1"/></geometry></collision>
  </link>
  <joint name="shoulder" type="revolute">
    <parent link="base"/><child link="upper"/>
    <origin xyz="0 0 0.1" rpy="0 0 0.3"/><axis xyz="0 0 1"/>
    <limit lower="-1.5" upper="1.2" effort="10" velocity="2"/>
    <dynamics damping="0.3" friction="0.1"/>
  </joint>
  <link name="upper">
    <inertial><origin xyz="0.1 0 0" rpy="0.1 0.2 0.3"/><mass value="1"/><inertia {good}/></inertial>
    <visual><origin xyz="0.1 0 0"/><geometry><mesh filename="{mesh}" scale="0.001 0.001 0.001"/>
    </geometry></visual>
    <collision><origin xyz="0.1 0 0"/><geometry><mesh filename="{mesh}" scale="0.001 0.001 0.001"/>
    </geometry></collision>
  </link>
  <joint name="elbow" type="revolute">
    <parent link="upper"/><child link="fore"/>
    <origin xyz="0.25 0.01 0" rpy="0.2 0 0"/><axis xyz="0 1 1"/>
    <limit lower="-0.5" upper="2.0" effort="10" velocity="2"/>
  </joint>
  <link name="fore">
    <inertial><origin xyz="0.1 0 0"/><mass value="0.5"/><inertia {fore_inertia}/></inertial>
    <visual><geometry><mesh filename="{mesh}" scale="0.002 0.001 0.001"/></geometry></visual>
  </link>
  <joint name="tool_joint" type="fixed">
    <parent link="fore"/><child link="tool_frame"/>
    <origin xyz="0.2 0.0 0.03" rpy="0.1 0.2 0.3"/>
  </joint>
  <link name="tool_frame"/>
  <joint name="wrist" type="continuous">
    <parent link="fore"/><child link="hand"/>
    <origin xyz="0.22 0 0" rpy="0 0.4 0"/><axis xyz="1 0 0"/>
  </joint>
  <link name="hand">
    <inertial><mass value="0.2"/><inertia {good}/></inertial>
    <collision><geometry><sphere radius="0.03"/></geometry></collision>
    <collision><origin xyz="0.03 0 0"/><geometry><cylinder radius="0.01" length="0.04"/></geometry>
    </collision>
  </link>
  <joint name="slide" type="prismatic">
    <parent link="hand"/><child link="finger"/>
    <origin xyz="0.05 0 0"/><axis xyz="0 1 0"/>
    <limit lower="0" upper="0.04" effort="1" velocity="1"/>
  </joint>
  <link name="finger">
    <inertial><mass value="0.05"/><inertia {good}/></inertial>
  </link>
  <joint name="slide_mirror" type="prismatic">
    <parent link="hand"/><child link="finger_mirror"/>
    <origin xyz="0.05 0 0"/><axis xyz="0 1 0"/>
    <limit lower="-0.04" upper="0" effort="1" velocity="1"/>
    <mimic joint="slide" multiplier="-1" offset="0"/>
  </joint>
  <link name="finger_mirror">
    <inertial><mass value="0.05"/><inertia {good}/></inertial>
  </link>
  <joint name="finger_tip_joint" type="fixed">
    <parent link="finger"/><child link="finger_tip"/><origin xyz="0.02 0.01 0" rpy="0 0 0.5"/>
  </joint>
  <link name="finger_tip"/>
</robot>
"""


def write_mesh(path: Path) -> Path:
    """An icosphere of radius 30 (mm units; the URDF scales by 0.001) with 1280 faces."""
    path.parent.mkdir(parents=True, exist_ok=True)
    trimesh.creation.icosphere(subdivisions=3, radius=30.0).export(path)
    return path


def write_arm(
    root: Path, *, bad_inertia: bool = False, mesh_uri: str = MESH_URI, with_mesh: bool = True
) -> Path:
    """Write `root/sample_pkg/urdf/arm.urdf` (and its mesh); returns the URDF path."""
    package = root / PACKAGE
    if with_mesh:
        write_mesh(package / "meshes" / "shell.stl")
    urdf = package / "urdf" / "arm.urdf"
    urdf.parent.mkdir(parents=True, exist_ok=True)
    fore = BAD_INERTIA if bad_inertia else GOOD_INERTIA
    urdf.write_text(ARM.format(good=GOOD_INERTIA, fore_inertia=fore, mesh=mesh_uri))
    return urdf
