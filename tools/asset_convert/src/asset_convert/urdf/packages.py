"""Resolution of URDF mesh URIs (`package://`, `file://`, relative paths) to files on disk."""

from __future__ import annotations

from collections.abc import Mapping
from pathlib import Path
from urllib.parse import unquote, urlparse

from asset_convert.errors import AssetConvertError

PACKAGE_SCHEME = "package://"


def icub_models_share() -> Path | None:
    """The `share` folder of the installed `icub-models` package (holds `iCub/`), if installed."""
    try:
        import icub_models
    except ImportError:
        return None
    return Path(icub_models.get_models_path()).resolve().parent.parent


class PackageResolver:
    """Finds the folder of each ROS package named in a URDF and the files inside it."""

    def __init__(self, urdf_path: Path, package_dirs: Mapping[str, str | Path] | None = None):
        """Search `package_dirs` first, then folders up from the URDF, then icub-models' share."""
        self.urdf_dir = urdf_path.resolve().parent
        self.explicit = {name: Path(folder) for name, folder in (package_dirs or {}).items()}
        self.roots = [*self.urdf_dir.parents]
        share = icub_models_share()
        if share is not None:
            self.roots.append(share)
        self.used: dict[str, Path] = {}

    def package_dir(self, name: str) -> Path | None:
        """The folder of package `name`: given, an ancestor of that name, or `<root>/<name>`."""
        if name in self.explicit:
            return self.explicit[name]
        for folder in [self.urdf_dir, *self.roots]:
            if folder.name == name:
                return folder
            if (folder / name).is_dir():
                return folder / name
        return None

    def resolve(self, uri: str) -> Path:
        """The existing file a mesh URI names; raises naming the URI and the fix when none."""
        if uri.startswith(PACKAGE_SCHEME):
            name, _, rest = uri[len(PACKAGE_SCHEME) :].partition("/")
            folder = self.package_dir(name)
            path = folder / unquote(rest) if folder is not None else None
            if path is not None and path.is_file():
                self.used[name] = folder
                return path
            where = f"package folder {folder}" if folder is not None else "no folder found"
            raise AssetConvertError(
                f"mesh not found: {uri} ({where}); pass --package {name}=DIR "
                f"(package_dirs={{{name!r}: DIR}}) with the folder holding the package"
            )
        parsed = urlparse(uri)
        path = Path(unquote(parsed.path)) if parsed.scheme == "file" else Path(uri)
        path = path if path.is_absolute() else self.urdf_dir / path
        if not path.is_file():
            raise AssetConvertError(
                f"mesh not found: {uri} (looked at {path}); fix the path in the URDF"
            )
        return path
