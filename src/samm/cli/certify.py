"""``samm certify``: prove by interval arithmetic that a run's design keeps its workspace's
conditions between the grid points (method.md §3.5)."""

from __future__ import annotations

from ._common import UsageError, emit
from .exports import add_run_design

__all__ = ["add_parsers", "certificate_text"]


def add_parsers(sub) -> None:
    """Add ``certify`` to ``sub``."""
    from ..certify import REGIONS, supported
    from ..certify.search import DEFAULT_MAX_BOXES, DEFAULT_MAX_DEPTH

    p = sub.add_parser(
        "certify",
        description="Certify the workspace the run directory DIR of 'samm optimize' chose for"
                    " one design (re-mapped at the final step, as the datasheet's): over the"
                    " continuous region between its grid points (the squares whose four corners"
                    " are all workspace points; --region cells: the squares of the final step"
                    " centred at its grid points, the area's convention, which reach half a step"
                    " past the outermost points and so usually break a limit there)"
                    " x the orientation range, prove by interval arithmetic and"
                    " branch-and-bound that the manipulability ω keeps the workspace's sign with"
                    " |ω| >= T, that every actuator stays within its limits and (where the"
                    " mechanism has one) the type-2 margin holds. The answer: certified; a"
                    " counterexample (a pose, checked by the mechanism's own point evaluation,"
                    " and the box it breaks); or undecided, with the volume fraction of boxes"
                    " left at the limits. Mechanisms: " + ", ".join(supported()) + ".")
    add_run_design(p)
    p.add_argument("--region", choices=REGIONS, default="inner",
                   help="the region certified (default inner: between the grid points)")
    p.add_argument("--max-depth", type=int, default=DEFAULT_MAX_DEPTH, metavar="N",
                   help=f"bisections of one cell at most (default {DEFAULT_MAX_DEPTH})")
    p.add_argument("--max-boxes", type=int, default=DEFAULT_MAX_BOXES, metavar="N",
                   help=f"boxes evaluated at most (default {DEFAULT_MAX_BOXES})")
    p.add_argument("--json", action="store_true",
                   help="print the certificate as JSON: status, counterexample,"
                        " undecided_fraction, boxes, seconds")
    p.set_defaults(run=_run_certify)


def certificate_text(cert: dict, unit: str = "") -> str:
    """One certificate in words (the counterexample's pose and box on lines of their own)."""
    status = cert["status"]
    head = f"{status} ({cert['boxes']} boxes, {cert['seconds']:.2f} s"
    if status == "undecided":
        head += f"; {cert['undecided_fraction']:.3g} of the region undecided"
    lines = [head + ")"]
    c = cert["counterexample"]
    if c is not None:
        def pose(p):
            return ", ".join(f"{k} = {v:.6g}{'°' if k == 'phi' else ''}" for k, v in p.items())

        lines.append(f"  pose {pose(c['pose'])}: violates {', '.join(c['violates']) or '-'}"
                     f" (usable {str(c['usable']).lower()}, ω = {c['manipulability']:.6g})")
        lines.append(f"  in the box from {pose(c['box']['lo'])} to {pose(c['box']['hi'])}"
                     + (f" ({unit})" if unit else ""))
    return "\n".join(lines)


def _run_certify(args) -> int:
    from ..certify import certify_design
    from ..errors import NotAvailableError
    from ..exports import ExportError
    from .exports import _run_dir

    for flag, value, least in (("--max-depth", args.max_depth, 0),
                               ("--max-boxes", args.max_boxes, 1)):
        if value < least:
            raise UsageError(f"samm certify: error: {flag} {value}: must be at least {least}")
    run_dir = _run_dir(args)
    try:
        cert = certify_design(run_dir, args.design, region=args.region,
                              max_depth=args.max_depth, max_boxes=args.max_boxes)
    except (ExportError, NotAvailableError) as exc:  # a damaged run: SammError, exit 1
        raise UsageError(f"samm certify: error: {exc}") from None
    emit(args, cert, f"design {args.design} ({args.region}): {certificate_text(cert)}")
    return 0
