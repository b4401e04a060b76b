"""The object library the env uses: list objects, resolve a name to its MJCF and metadata."""

from icub_grasp_env.objects.asset import ObjectAsset
from icub_grasp_env.objects.library import list_objects, object_sets, resolve

__all__ = ["ObjectAsset", "list_objects", "object_sets", "resolve"]
