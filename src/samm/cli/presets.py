"""``preset`` (list | show): the built-in presets, named or printed as a study file.

It imports only :mod:`samm.study.presets` (and, for ``show --unit``, the study loader), so it
starts in the time Python does.
"""

from __future__ import annotations

import sys

from .._units import LENGTH_UNITS
from .parser import Parser


def add_parsers(sub) -> None:
    """Add ``preset`` (``list``, ``show NAME``) to ``sub``."""
    p = sub.add_parser("preset", description="Built-in presets: 'samm preset list' names them;"
                       " 'samm preset show NAME' prints one as a study file to start from.")
    psub = p.add_subparsers(dest="preset_command", metavar="ACTION", parser_class=Parser)
    psub.add_parser("list", help="name the built-in presets").set_defaults(run=_run_preset_list)
    ps = psub.add_parser("show", help="print a preset as a study file")
    ps.add_argument("name", metavar="NAME", help="preset name")
    ps.add_argument("--unit", choices=LENGTH_UNITS, metavar="UNIT",
                    help="print the preset converted to the length unit UNIT (in, mm, cm, m):"
                         " every length, area, threshold, design range and margin scaled"
                         " exactly (samm.study.convert_study); the preset's comments are left"
                         " out, as they state the old unit")
    ps.set_defaults(run=_run_preset_show)


def _run_preset_list(args) -> int:
    from ..study.presets import preset_names

    print("\n".join(preset_names()))
    return 0


def _run_preset_show(args) -> int:
    from ..study.presets import preset_text

    text = preset_text(args.name)
    if args.unit is not None:
        from ..study import load_study, study_to_toml

        study = load_study(preset=args.name)
        if args.unit != study.unit:
            text = (f"# The preset {args.name}, converted by samm from {study.unit} to"
                    f" {args.unit}: every length, area,\n# threshold, design range and margin"
                    " scaled exactly (samm.study.convert_study). Lengths in"
                    f" {args.unit}.\n" + study_to_toml(study.to_unit(args.unit)))
    sys.stdout.write(text)
    return 0
