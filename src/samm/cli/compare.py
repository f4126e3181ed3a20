"""``samm compare``: two or more studies' designs side by side."""

from __future__ import annotations

import argparse
import math

from ..errors import ConfigError
from ._common import UsageError, emit
from .parser import add_allow_large


def add_parsers(sub) -> None:
    """Add ``compare`` to ``sub``."""
    p = sub.add_parser(
        "compare",
        formatter_class=argparse.RawDescriptionHelpFormatter,
        description="Compare the designs of two or more studies (method.md §2.9-2.10): each"
                    " STUDY, a study file or a preset name (and each --preset NAME, after them), is"
                    " evaluated at its own design (the one 'samm map' draws); a finished run's"
                    " directory (samm optimize --out DIR) at its best-ranked design (rank 1), with"
                    " the run's study settings: 'samm compare RUN_A RUN_B' sets the optima of two"
                    " studies side by side. Each is mapped with its own orientation range and"
                    " threshold T, at --step (default: its workspace.final_h_step), with the"
                    " conditioning, dexterity and force layers, the first two at one"
                    " characteristic length L (--length; default each study's"
                    " workspace.characteristic_length, else its mechanism's default, the rms"
                    " distance from the handle to the plate joints). Prints one row per study: the"
                    " largest workspace's area, its compactness and mean manipulability, the"
                    " worst 1/kappa over it, the global conditioning index (GCI, mean 1/kappa;"
                    " Gosselin & Angeles 1991), the worst isotropic force (the actuators within"
                    " the study's [actuators] limits, else workspace.actuator_limit, else 1), T"
                    " and L; notes where the studies' steps, L or orientation ranges differ. The"
                    " studies must share one length unit. --out DIR writes DIR/compare.html (one"
                    " self-contained page, the designs' det J maps side by side) and"
                    " DIR/compare.csv, nothing else."
                    " --set overrides apply to every study."
                    "\n\nLengths are in the studies' unit (their top-level unit), angles in"
                    " degrees; VALUE of --set in TOML syntax (e.g. --set workspace.phi_min=-14.9).")
    p.add_argument("studies", nargs="*", metavar="STUDY",
                   help="a study file (TOML), a preset name, or a finished run's directory")
    p.add_argument("--preset", dest="presets", action="append", default=[], metavar="NAME",
                   help="a built-in preset (repeatable; see 'samm preset list')")
    p.add_argument("--set", dest="overrides", action="append", default=[],
                   metavar="SECTION.KEY=VALUE",
                   help="override one value of every study (repeatable; VALUE in TOML syntax)")
    p.add_argument("--length", type=float, metavar="L",
                   help="the characteristic length L of every study, in their unit")
    p.add_argument("--step", type=float, metavar="S",
                   help="handle grid step of every study (default: each one's"
                        " workspace.final_h_step)")
    p.add_argument("--out", metavar="DIR",
                   help="write DIR/compare.html and DIR/compare.csv (DIR made when missing)")
    p.add_argument("--force", action="store_true",
                   help="with --out, replace a compare.html or compare.csv already there (as"
                        " samm export's --force)")
    p.add_argument("--figures", action=argparse.BooleanOptionalAction, default=True,
                   help="with --out, draw the designs' maps into the page (default: yes;"
                        " needs matplotlib)")
    p.add_argument("--json", action="store_true", help="print machine-readable JSON")
    add_allow_large(p)
    p.set_defaults(run=_run_compare)


def _compare_out(args):
    """--out as a Path, checked before anything is computed (None without --out)."""
    import importlib.util
    from pathlib import Path

    if args.out is None:
        return None
    from ..report.compare import not_a_folder

    out = Path(args.out)
    blocker = not_a_folder(out)
    if blocker is not None:
        what = "exists" if blocker == out else f"{str(blocker)!r} exists"
        raise UsageError(f"samm compare: error: --out {args.out}: {what} and is not a folder")
    there = [n for n in ("compare.html", "compare.csv") if (out / n).exists()]
    if there and not args.force:
        raise UsageError(f"samm compare: error: --out {args.out}: already holds"
                         f" {' and '.join(there)} (--force to replace)")
    if args.figures and importlib.util.find_spec("matplotlib") is None:
        raise UsageError("samm compare: error: --out draws figures with matplotlib (pip install"
                         " 'samm[plot]'), or give --no-figures")
    return out


def _compare_table(cmp) -> list[str]:
    u = cmp.unit

    def num(v, digits=4):
        return "-" if v is None else f"{v:.{digits}g}"

    from ..workspaces.characteristics import by_name

    heads = ("study", "mechanism", f"area ({u}²)", "compactness", by_name("mean").label,
             "worst 1/κ", "GCI", "worst force", "T", f"L ({u})", "design")
    rows = [(r["study"], r["mechanism"],
             "none" if r["area"] is None else num(r["area"]), num(r["compactness"]),
             num(r["mean"]), num(r["conditioning_min"]), num(r["dexterity_mean"]),
             num(r["force_min"]), f"{num(r['threshold'])} {r['threshold_unit']}",
             num(r["characteristic_length"], 6), r["design"]) for r in cmp.rows()]
    widths = [max(len(h), *(len(row[i]) for row in rows)) for i, h in enumerate(heads)]
    right = set(range(2, 10))

    def line(cells):
        return "  ".join(f"{c:>{w}}" if i in right else f"{c:<{w}}"
                         for i, (c, w) in enumerate(zip(cells, widths, strict=True))).rstrip()

    return [line(heads), line(["-" * w for w in widths]), *(line(r) for r in rows)]


def _run_compare(args) -> int:
    from ..analysis.compare import compare, resolve_study

    specs = [*args.studies, *args.presets]
    if len(specs) < 2:
        raise UsageError(f"samm compare: error: give two or more studies (study files or"
                         f" preset names), got {len(specs)}{': ' + specs[0] if specs else ''}"
                         " (see 'samm compare --help')")
    for flag, value in (("--length", args.length), ("--step", args.step)):
        if value is not None and not (math.isfinite(value) and value > 0):
            raise UsageError(f"samm compare: error: {flag} must be positive, got {value:g}")
    out = _compare_out(args)
    studies = []
    for i, spec in enumerate(specs):
        try:
            studies.append(resolve_study(spec, args.overrides) if i < len(args.studies)
                           else _study_of_preset(spec, args.overrides))
        except ConfigError as exc:
            raise UsageError(f"samm compare: error: {spec}: {exc}") from None
    cmp = compare(studies, length=args.length, step=args.step)
    payload = cmp.to_dict()
    lines = [f"{len(studies)} designs side by side (lengths in {cmp.unit}; T in each det J's"
             " unit):", *_compare_table(cmp)]
    lines += [f"note: {n}" for n in cmp.notes()]
    payload["written"] = None
    if out is not None:
        from ..report.compare import write_comparison

        paths = write_comparison(cmp, out, figures=args.figures)
        payload["written"] = [str(p) for p in paths]
        lines.append(f"written: {', '.join(map(str, paths))}")
    emit(args, payload, "\n".join(lines))
    return 0


def _study_of_preset(name: str, overrides):
    from ..study import load_study

    return load_study(preset=name, overrides=overrides)
