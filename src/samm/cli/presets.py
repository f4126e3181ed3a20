"""``preset`` (list | show): the built-in presets, named or printed as a study file.

It imports only :mod:`samm.study.presets`, so it starts in the time Python does.
"""

from __future__ import annotations

import sys

from .parser import Parser


def add_parsers(sub) -> None:
    """Add ``preset`` (``list``, ``show NAME``) to ``sub``."""
    p = sub.add_parser("preset", description="Built-in presets: 'samm preset list' names them;"
                       " 'samm preset show NAME' prints one as a study file to start from.")
    psub = p.add_subparsers(dest="preset_command", metavar="ACTION", parser_class=Parser)
    psub.add_parser("list", help="name the built-in presets").set_defaults(run=_run_preset_list)
    ps = psub.add_parser("show", help="print a preset as a study file")
    ps.add_argument("name", metavar="NAME", help="preset name")
    ps.set_defaults(run=_run_preset_show)


def _run_preset_list(args) -> int:
    from ..study.presets import preset_names

    print("\n".join(preset_names()))
    return 0


def _run_preset_show(args) -> int:
    from ..study.presets import preset_text

    sys.stdout.write(preset_text(args.name))
    return 0
