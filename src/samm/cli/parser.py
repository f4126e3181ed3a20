"""The argument parser of ``samm``: the top-level parser, the arguments commands share, and
:func:`build_parser`.

The top-level parser knows each command by name, summary and the module of :mod:`samm.cli`
that builds and runs it (:data:`COMMANDS`); the module is imported, and its commands' parsers
built (its ``add_parsers(sub)``), only when one of its commands is parsed. So ``samm --help``,
``samm --version``, ``samm preset ...`` and a command line with an unknown command import no
kernel, no Numba and no NumPy; a command imports what it runs.

Every help text that lists mechanisms reads the mechanism registry, so it lists them all.
"""

from __future__ import annotations

import argparse
import importlib
import re
import sys
from collections.abc import Iterator, Mapping


class UsageError(Exception):
    """A bad command line; printed as one line, exit status 2."""


# The commands, in the order of 'samm --help': name -> (its module in samm.cli, its summary).
COMMANDS: dict[str, tuple[str, str]] = {
    "ik": ("kinematics", "inverse kinematics: actuator values of a pose"),
    "fk": ("kinematics", "forward kinematics: every pose of given actuator values"),
    "jacobian": ("kinematics", "Jacobian, det J and the manipulability ω at a pose"),
    "force": ("kinematics", "force capability at a pose from the actuator limits"),
    "conditioning": ("kinematics", "the best characteristic length of a 3-DOF design"),
    "haptics": ("haptics", "haptic figures at a pose: resolution, apparent mass"),
    "compare": ("compare", "two or more studies' designs side by side"),
    "evaluate": ("design", "map one design and characterize its workspaces"),
    "aspects": ("design", "singularity-free regions of one design and its cusp check"),
    "map": ("design", "draw a fixed-phi manipulability map"),
    "optimize": ("study", "run a whole study: sweep, select, rank"),
    "explore": ("study", "browse a finished run in a local web app"),
    "report": ("study", "write the HTML report of a finished study"),
    "export": ("exports", "export one design of a finished run: design sheet and drawing"),
    "datasheet": ("exports", "the device datasheet of one design of a finished run"),
    "preset": ("presets", "list the built-in presets or print one as a study file"),
    "certify": ("certify", "prove a run's design singularity-free between the grid points"),
}

# What argparse takes for a value rather than an option: a word starting with "-" then a digit,
# or "-." then a digit (-2, -2., -.5, -9.8e-05, -2E+1; argparse's own pattern knows only -N and
# -N.N, so `--pose -9.8e-05 5 30` failed). A malformed one (-1e) is then a value, refused by
# the option's own check with its name ("argument --pose: invalid float value: '-1e'").
_NEGATIVE_NUMBER = re.compile(r"^-\.?\d")


class Parser(argparse.ArgumentParser):
    """An argument parser that takes negative numbers (-9.8e-05) as values and reports a bad
    command line as one line (:class:`UsageError`)."""

    def __init__(self, *args, **kwargs):
        super().__init__(*args, **kwargs)
        # set before any option is added, so argparse's _has_negative_number_optionals stays
        # empty (no option looks like a number) and every such word is a value
        self._negative_number_matcher = _NEGATIVE_NUMBER

    def error(self, message: str):  # one line instead of argparse's usage block
        raise UsageError(f"{self.prog}: error: {message} (see '{self.prog} --help')")


STUDY_HELP = """\
The mechanism comes from a study file (STUDY, TOML; its [mechanism] table) or a built-in preset
(--preset NAME); with neither, the default preset harris2010 is used. Repeated
--set section.key=VALUE overrides any value (VALUE in TOML syntax, e.g.
--set workspace.h_step=0.3 --set workspace.phi_max=45). Lengths are in the study's unit
(its top-level unit: in, mm, cm or m; --set unit=mm), angles in degrees."""


# ----------------------------------------------------------------- the registry, in words
def mechanism_types() -> tuple[str, ...]:
    """The registered mechanism types, in registry order (their classes are not imported)."""
    from .. import mechanisms

    return mechanisms.MECHANISM_TYPES


def per_mechanism(text_of) -> str:
    """``"rpr3, rrr3: X Y PHI; serial2r: X Y"``: ``text_of(cls)`` of each registered mechanism
    class, the mechanisms of one text named together, in registry order."""
    from ..mechanisms import registered_mechanisms

    groups: dict[str, list[str]] = {}
    for kind, cls in registered_mechanisms().items():
        groups.setdefault(text_of(cls), []).append(kind)
    return "; ".join(f"{', '.join(kinds)}: {text}" for text, kinds in groups.items())


def pose_coordinates(cls) -> str:
    """A mechanism's pose coordinates as ``X Y PHI``."""
    return " ".join(c.name.upper() for c in cls.pose)


def actuator_names(cls) -> str:
    """A mechanism's actuators as ``d1 d2 d3`` (``q1 q2 (deg)`` for revolute ones)."""
    names = " ".join(a.name for a in cls.actuators)
    return f"{names} (deg)" if all(a.kind == "revolute" for a in cls.actuators) else names


def wrench_components(cls) -> str:
    """A mechanism's handle wrench as ``FX FY M``."""
    return " ".join(c.name.upper() for c in cls.wrench)


# ------------------------------------------------------------------------ shared arguments
def add_study_args(p: argparse.ArgumentParser) -> None:
    """STUDY, ``--preset``, ``--set`` and ``--json``."""
    g = p.add_argument_group("study")
    g.add_argument("study", nargs="?", metavar="STUDY", help="a study file (TOML)")
    g.add_argument("--preset", metavar="NAME", help="a built-in preset (see 'samm preset list')")
    g.add_argument(
        "--set", dest="overrides", action="append", default=[], metavar="SECTION.KEY=VALUE",
        help="override one value of the study (repeatable; VALUE in TOML syntax)",
    )
    p.add_argument("--json", action="store_true", help="print machine-readable JSON")


def add_pose_arg(p: argparse.ArgumentParser, required: bool = True) -> None:
    """``--pose``, one value per pose coordinate of the mechanism."""
    p.add_argument(
        "--pose", nargs="+", metavar="C", required=required,
        help="handle pose, one value per pose coordinate of the mechanism, angles in degrees"
             f" ({per_mechanism(pose_coordinates)})",
    )


def add_allow_large(p: argparse.ArgumentParser) -> None:
    """``--allow-large``: lift the memory limit."""
    p.add_argument("--allow-large", action="store_true",
                   help="lift the memory limit: without it, a map, design space or sweep"
                        " estimated to need more than 2 GiB (or SAMM_MEMORY_LIMIT) is refused"
                        " before anything is allocated, with the estimate and the key to"
                        " change (SAMM_ALLOW_LARGE=1 does the same)")


def study_command(sub, name: str, description: str) -> argparse.ArgumentParser:
    """A command of one study: its description followed by how the study is given."""
    return sub.add_parser(
        name, description=f"{description}\n\n{STUDY_HELP}",
        formatter_class=argparse.RawDescriptionHelpFormatter,
    )


def version() -> str:
    """samm's installed version ('unknown' in a source tree without metadata)."""
    from importlib.metadata import PackageNotFoundError
    from importlib.metadata import version as installed

    try:
        return installed("samm")
    except PackageNotFoundError:  # running from a source tree
        return "unknown"


class _Version(argparse.Action):
    """``--version``: print ``samm VERSION`` and exit (the installed metadata is read then,
    not when the parser is built: reading it costs more than building the parser)."""

    def __init__(self, option_strings, dest=argparse.SUPPRESS, default=argparse.SUPPRESS,
                 help="show program's version number and exit"):
        super().__init__(option_strings=option_strings, dest=dest, default=default, nargs=0,
                         help=help)

    def __call__(self, parser, namespace, values, option_string=None):
        parser._print_message(f"samm {version()}\n", sys.stdout)
        parser.exit()


def _description() -> str:
    return (
        "samm: optimal kinematic design of haptic interfaces by singularity avoidance and\n"
        "manipulability maximization (Harris 2010). Mechanisms (a study's mechanism.type):\n"
        f"{', '.join(mechanism_types())}.\n\n"
        "  a whole study:  optimize (sweep, select, rank, report), report, explore\n"
        "  one design:     evaluate (workspaces), map (ω at one angle), aspects\n"
        "  to build one:   export (design sheet, dimensioned SVG/DXF drawing), datasheet\n"
        "  to trust one:   certify (singularity-free between the grid points, proved)\n"
        "  kinematics:     ik, fk (every assembly mode), jacobian (and statics), force,\n"
        "                  conditioning (the best characteristic length)\n"
        "  side by side:   compare (two or more studies' designs)\n"
        "  study files:    preset list | preset show NAME"
    )


class _CommandParsers(Mapping):
    """The commands' parsers by name (the ``choices`` of :class:`Commands`): every command of
    :data:`COMMANDS` is in it; looking one up imports its module and builds its parsers."""

    def __init__(self, action: Commands):
        self._action = action
        self._built: dict[str, argparse.ArgumentParser] = {}

    def __contains__(self, name: object) -> bool:
        return name in COMMANDS or name in self._built

    def __iter__(self) -> Iterator[str]:
        return iter([*COMMANDS, *(n for n in self._built if n not in COMMANDS)])

    def __len__(self) -> int:
        return len(set(COMMANDS) | set(self._built))

    def __getitem__(self, name: str) -> argparse.ArgumentParser:
        if name not in self._built and name in COMMANDS:
            module = importlib.import_module(f"{__package__}.{COMMANDS[name][0]}")
            module.add_parsers(self._action)
        return self._built[name]


class Commands(argparse._SubParsersAction):
    """``samm``'s commands (see the module's docstring): listed in the help from
    :data:`COMMANDS` without importing them, each built by its module's ``add_parsers`` when
    it is parsed (or when every parser is read, e.g. by docs/gen_cli.py)."""

    def __init__(self, *args, **kwargs):
        super().__init__(*args, **kwargs)
        self._name_parser_map = self.choices = _CommandParsers(self)
        for name, (_, summary) in COMMANDS.items():
            self._choices_actions.append(self._ChoicesPseudoAction(name, (), summary))

    def add_parser(self, name: str, **kwargs) -> argparse.ArgumentParser:
        """Build command ``name``'s parser (its summary is the one of :data:`COMMANDS`)."""
        if name not in COMMANDS:
            raise ValueError(f"samm command {name!r} is not in samm.cli.parser.COMMANDS")
        if "help" in kwargs:
            raise ValueError(f"samm command {name!r}: its summary belongs in COMMANDS")
        kwargs.setdefault("prog", f"{self._prog_prefix} {name}")
        parser = self._parser_class(**kwargs)
        self._name_parser_map._built[name] = parser
        return parser


def build_parser() -> argparse.ArgumentParser:
    """The argument parser of ``samm`` and its commands (the defaults are the library's); a
    command's module is imported when the command is parsed (:class:`Commands`)."""
    parser = Parser(prog="samm", description=_description(),
                    formatter_class=argparse.RawDescriptionHelpFormatter,
                    epilog="Run 'samm COMMAND --help' for a command's options.")
    parser.add_argument("--version", action=_Version)
    parser.add_subparsers(dest="command", metavar="COMMAND", parser_class=Parser,
                          action=Commands)
    return parser
