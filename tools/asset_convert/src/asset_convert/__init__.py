"""asset_convert: URDF robots and YCB / MSO / mesh objects to MuJoCo MJCF."""

from asset_convert.errors import AssetConvertError

__all__ = ["AssetConvertError"]
