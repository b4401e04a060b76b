"""`asset-convert`: one command, a sub-command per source kind (urdf, ycb, mso, mesh)."""

from __future__ import annotations

import argparse
import importlib
import sys

from asset_convert.errors import AssetConvertError

# sub-command name -> module exposing `add_arguments(parser)` and `run(args) -> int`
SUBCOMMANDS = {
    "urdf": "asset_convert.urdf.command",
    "ycb": "asset_convert.objects.commands.ycb",
    "mso": "asset_convert.objects.commands.mso",
    "mesh": "asset_convert.objects.commands.mesh",
}


def build_parser() -> argparse.ArgumentParser:
    """The top-level parser with one sub-parser per sub-command."""
    parser = argparse.ArgumentParser(
        prog="asset-convert",
        description="Convert URDF robots and YCB / MSO / mesh objects into MuJoCo MJCF.",
    )
    sub = parser.add_subparsers(dest="command", required=True, metavar="COMMAND")
    for name, module_name in SUBCOMMANDS.items():
        module = importlib.import_module(module_name)
        doc = (module.__doc__ or "").strip().splitlines()[0] if module.__doc__ else name
        sp = sub.add_parser(name, help=doc, description=module.__doc__)
        module.add_arguments(sp)
        sp.set_defaults(_run=module.run)
    return parser


def main(argv: list[str] | None = None) -> int:
    """Entry point: parse, run, and turn converter errors into one-line messages (exit 2)."""
    args = build_parser().parse_args(argv)
    try:
        return int(args._run(args) or 0)
    except AssetConvertError as exc:
        print(f"asset-convert {args.command}: error: {exc}", file=sys.stderr)
        return 2


if __name__ == "__main__":
    sys.exit(main())
