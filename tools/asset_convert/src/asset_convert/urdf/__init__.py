"""URDF robots to MuJoCo MJCF: `convert_urdf` and the `asset-convert urdf` sub-command."""

from asset_convert.urdf.convert import UrdfConversion, convert_urdf

__all__ = ["UrdfConversion", "convert_urdf"]
