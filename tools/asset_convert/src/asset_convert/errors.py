"""Errors of the asset converter: each carries a one-line message naming the problem and the fix."""


class AssetConvertError(Exception):
    """Base of every error raised by asset_convert; the CLI prints it as one line and exits 2."""
