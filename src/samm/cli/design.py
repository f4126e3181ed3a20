"""The commands of one design's maps: ``evaluate`` (its workspaces), ``aspects`` (its
singularity-free pose regions and the cusp check) and ``map`` (det J, or a layer, at one
angle)."""

from __future__ import annotations

import dataclasses
import math

import numpy as np

from ..errors import ConfigError, NotAvailableError
from ._common import (
    UsageError,
    check_map,
    emit,
    first_run_notice,
    header,
    plot_path,
    step_of,
    study_of,
    units_of,
)
from .parser import add_allow_large, add_study_args, study_command
from .tables import workspace_columns, workspace_table


def add_parsers(sub) -> None:
    """Add ``evaluate``, ``aspects`` and ``map`` to ``sub``."""
    from ..analysis.aspects import DEFAULT_PHI_RANGE_DEGREES, DEFAULT_PHI_STEP_DEGREES
    from ..analysis.cusps import DEFAULT_LENGTHS_PER_LEG

    p = study_command(sub, "evaluate",
                      "Evaluate one design (method.md §2.2-2.4): its manipulability map over"
                      " the handle grid and the orientation range of [workspace], split into"
                      " singularity-free workspaces, each characterized (area, perimeter,"
                      " compactness, mean, std, median, inscribed disc, ...). Largest workspace"
                      " first. For a spatial mechanism (delta): its map over an (x, y, z) grid"
                      " covering the design's reach, split into 6-connected 3-D workspaces"
                      " (volume, compactness, |ω| statistics, inscribed sphere, largest"
                      " inscribed box; workspace.layers = [\"conditioning\"] adds 1/κ; --plot:"
                      " the largest workspace on three planes z = const).")
    add_study_args(p)
    p.add_argument("--step", type=float, metavar="S",
                   help="handle grid step (default: workspace.h_step)")
    p.add_argument("--plot", metavar="FILE", help="draw the map, workspaces and device (PNG, SVG)")
    p.add_argument("--certify", choices=("cells", "inner"), nargs="?", const="inner",
                   metavar="REGION",
                   help="also certify each workspace between the grid points (inner, the"
                        " default) or over its cells, as 'samm certify' does (JSON:"
                        " certificates, one per workspace)")
    add_allow_large(p)
    p.set_defaults(run=_run_evaluate)

    p = study_command(sub, "aspects",
                      "The aspects of one design (method.md §3.2): the connected regions of"
                      " poses (x, y, phi) within the joint limits where the manipulability ω"
                      " (method.md §2.11; its sign is det J's) keeps one sign, on"
                      " a pose grid (the reachable box at --step, phi over --phi-range at"
                      " --phi-step; the whole circle wraps round), counted and characterized"
                      " (cells, volume, bounding box, centroid, phi extent); and the cusp check"
                      " (method.md §3.3): whether the design can change assembly mode without"
                      " crossing a singularity within its leg limits (two FK solutions of one"
                      " det J sign joined by a checked singularity-free path). Largest aspect"
                      " first.")
    add_study_args(p)
    p.add_argument("--step", type=float, metavar="S",
                   help="handle step of the pose grid (default: the reachable box's larger"
                        " side / 40)")
    p.add_argument("--phi-step", type=float, default=DEFAULT_PHI_STEP_DEGREES, metavar="DEG",
                   help=f"orientation step in degrees (default {DEFAULT_PHI_STEP_DEGREES:g})")
    p.add_argument("--phi-range", type=float, nargs=2, default=DEFAULT_PHI_RANGE_DEGREES,
                   metavar=("MIN", "MAX"),
                   help="orientation range in degrees (default"
                        f" {' '.join(f'{v:g}' for v in DEFAULT_PHI_RANGE_DEGREES)}: the whole"
                        " circle)")
    p.add_argument("--lengths-per-leg", type=int, default=DEFAULT_LENGTHS_PER_LEG, metavar="N",
                   help="leg-length samples per leg of the cusp check (default"
                        f" {DEFAULT_LENGTHS_PER_LEG})")
    p.add_argument("--plot", metavar="FILE", help="draw the aspects (PNG, SVG)")
    add_allow_large(p)
    p.set_defaults(run=_run_aspects)

    p = study_command(sub, "map",
                      "Draw the manipulability ω (method.md §2.11; the thesis's det J for the"
                      " 3-RPR) over the handle grid at one plate angle (the thesis's Figures 2-5"
                      " and 2-7): contours of ω, the singular curve ω = 0 and the unreachable"
                      " region.")
    add_study_args(p)
    p.add_argument("--phi", type=float, default=0.0, metavar="DEG",
                   help="plate angle in degrees (default 0)")
    p.add_argument("--step", type=float, metavar="S",
                   help="handle grid step (default: workspace.final_h_step)")
    p.add_argument("--plot", metavar="FILE", help="output figure (PNG, SVG)")
    p.add_argument("--save", metavar="FILE",
                   help="save the map's numbers: FILE.npy, the drawn quantity (ω, or --layer)"
                        " as an array of shape (ny, nx), rows along y from the grid origin the"
                        " JSON gives, NaN where unreachable; FILE.csv, one row per grid point:"
                        " x, y (study unit), ω (and the layer)")
    p.add_argument("--layer", metavar="NAME",
                   help="draw this extra map layer (e.g. conditioning) instead of ω, and"
                        " report its min, max and number of points where it is defined")
    add_allow_large(p)
    p.set_defaults(run=_run_map)


def _run_evaluate(args) -> int:
    from ..analysis.evaluation import evaluate

    study = study_of(args)
    step = step_of(args, study.workspace.h_step)
    if study.mechanism.spatial:
        return _run_evaluate_spatial(args, study, step)
    check_map(study, step, args, "workspace.h_step", n_layers=len(study.workspace.layers))
    plot = plot_path(args)
    first_run_notice(args, "evaluate")
    ev = evaluate(study.mechanism, study.workspace, step=step)
    units = units_of(study)
    payload = {**ev.to_dict(), "unit": study.unit,
               "units": units.column_units(workspace_columns(study.workspace.layers))}
    m = payload["map"]
    lines = [header(study),
             f"map: {m['nx']} x {m['ny']} points at step {m['step']:g} {study.unit},"
             f" {m['phi_samples']} orientations {m['phi_min']:g}..{m['phi_max']:g} deg,"
             f" T = {m['threshold']:g} {units.det_j}; {m['usable_points']} usable points",
             f"{len(payload['workspaces'])} workspace(s), largest first:"]
    lines += workspace_table(payload["workspaces"], units, study.workspace.layers)
    if args.certify is not None:
        from ..certify import certify_workspace
        from .certify import certificate_text

        certs = [certify_workspace(study.mechanism, ev, j, region=args.certify)
                 for j in range(len(ev.workspaces))]
        payload["certificates"] = certs
        lines.append(f"certificates ({args.certify}):")
        lines += [f"  workspace {j + 1}: " + certificate_text(c).replace("\n", "\n  ")
                  for j, c in enumerate(certs)]
    if plot is not None:
        from ..plotting import plot_evaluation

        plot_evaluation(ev, plot, unit=study.unit)
        payload["plot"] = str(plot)
        lines.append(f"figure written to {plot}")
    emit(args, payload, "\n".join(lines))
    return 0


def _run_evaluate_spatial(args, study, step: float) -> int:
    """``samm evaluate`` of a spatial mechanism (the Delta): its (x, y, z) map over the reach
    box and its 3-D workspaces (:func:`samm.analysis.spatial.evaluate_spatial`)."""
    from ..analysis.spatial import evaluate_spatial
    from ..workspaces.spatial.characteristics import SpatialUnits, spatial_table_columns
    from .tables import cell

    if args.certify is not None:
        raise NotAvailableError(f"samm evaluate --certify is not available for mechanism"
                                f" {study.mechanism.type} yet (a spatial mechanism: its"
                                " workspaces are listed and drawn, not certified)")
    plot = plot_path(args)
    first_run_notice(args, "evaluate", study)
    from ..runs.spatial import spatial_layers

    ev = evaluate_spatial(study.mechanism, study.workspace,
                          step=None if args.step is None else step, unit=study.unit,
                          layers=spatial_layers(study))
    units = SpatialUnits.of_study(study)
    rows = ev.workspace_rows()
    payload = {**ev.to_dict(), "unit": study.unit,
               "units": units.column_units(rows[0] if rows else ())}
    m = payload["map"]
    lines = [header(study),
             f"map: {m['nx']} x {m['ny']} x {m['nz']} points at step {m['step']:g}"
             f" {study.unit} over the reach box, T = {m['threshold']:g} {units.det_j};"
             f" {m['usable_points']} usable points",
             f"{len(rows)} workspace(s) (6-connected), largest first:"]
    columns = spatial_table_columns("workspaces", study.workspace.layers)
    heads = [units.header(c.name) for c in columns]
    widths = [max(9, len(h)) for h in heads]
    lines.append(f"  {'#':>3}  " + "  ".join(f"{h:>{w}}"
                                             for h, w in zip(heads, widths, strict=True)))
    for i, row in enumerate(rows, 1):
        cells = ("-" if row.get(c.name) is None else cell(row[c.name], c) for c in columns)
        lines.append(f"  {i:>3}  " + "  ".join(f"{t:>{w}}" for t, w in zip(cells, widths,
                                                                          strict=True)))
    if plot is not None:
        from ..plotting import plot_slices

        if not rows:
            raise UsageError(f"samm evaluate: error: --plot {plot}: the design has no"
                             " workspace to draw")
        import matplotlib.pyplot as plt

        plt.close(plot_slices(ev, workspace=0, path=plot, unit=study.unit))
        payload["plot"] = str(plot)
        lines.append(f"figure written to {plot} (the largest workspace on three planes z)")
    emit(args, payload, "\n".join(lines))
    return 0


def _run_aspects(args) -> int:
    from ..analysis.aspects import aspects, check_options
    from ..analysis.cusps import check_cusp_budget, cusp_check

    study = study_of(args)
    mech = study.mechanism
    step = step_of(args, None)
    flags = {"step": "--step", "phi_step": "--phi-step"}
    try:
        phi_min, phi_max, phi_step = check_options(
            args.phi_step, args.phi_range, args.lengths_per_leg,
            keys=("--phi-step", "--phi-range", "--lengths-per-leg"))
        if mech.offers("cusps"):  # its budget before the aspects' work
            check_cusp_budget(mech, args.lengths_per_leg, "--lengths-per-leg")
    except ConfigError as exc:
        raise UsageError(f"samm aspects: error: {exc}") from None
    plot = plot_path(args)
    try:
        asp = aspects(mech, step=step, phi_min=phi_min, phi_max=phi_max, phi_step=phi_step)
    except ConfigError as exc:
        if exc.key in flags:  # the library's keyword, said as the flag that set it
            exc = ConfigError(flags[exc.key], exc.value if exc.key == "step"
                              else args.phi_step, exc.reason)  # the flag's degrees
        raise UsageError(f"samm aspects: error: {exc}") from None
    except ValueError as exc:
        raise UsageError(f"samm aspects: error: {exc}") from None
    try:
        cusp = cusp_check(mech, n_lengths=args.lengths_per_leg, asp=asp)
        cusp_out = cusp.to_dict()
    except NotAvailableError as exc:
        cusp, cusp_out = None, {"cuspidal": None, "reason": str(exc)}
    rows = asp.rows()
    payload = {"design": mech.to_table(), "unit": study.unit,
               "grid": {"step": asp.step, "nx": int(asp.xs.size), "ny": int(asp.ys.size),
                        "n_phi": int(asp.phis.size),
                        "phi_min": float(np.degrees(asp.phis[0])) if asp.phis.size else None,
                        "phi_step": math.degrees(asp.phi_step), "periodic": asp.periodic,
                        "threshold": asp.threshold},
               "count": len(rows), "aspects": rows, "cusp": cusp_out}
    lines = [header(study),
             f"pose grid: {asp.xs.size} x {asp.ys.size} points at step {asp.step:g}"
             f" {study.unit}, {asp.phis.size} orientations at {math.degrees(asp.phi_step):g}"
             f" deg{' (the whole circle)' if asp.periodic else ''}",
             f"{len(rows)} aspect(s), largest first:"]
    for r in rows:
        lines.append(f"  {r['label']:>3}  det J {'+' if r['sign'] > 0 else '-'}  {r['cells']:>7}"
                     f" cells  x {r['x_min']:.3g}..{r['x_max']:.3g}  y {r['y_min']:.3g}.."
                     f"{r['y_max']:.3g}  phi {r['phi_min']:.4g}..{r['phi_max']:.4g} deg"
                     f"{'  (full turn)' if r['full_turn'] else ''}")
    if cusp is None:
        lines.append(f"cusp check: not available ({cusp_out['reason']})")
    elif cusp.cuspidal:
        lines.append(f"cuspidal within the leg limits: leg lengths"
                     f" {', '.join(f'{v:.4g}' for v in cusp.lengths)} {study.unit} reach two"
                     f" poses of aspect {cusp.aspect}, joined by a singularity-free path"
                     f" ({cusp.candidates} of {cusp.samples} samples had two modes of one det J"
                     " sign)")
    else:
        lines.append(f"not cuspidal at this resolution: {cusp.candidates} of {cusp.samples}"
                     " leg-length samples had two modes of one det J sign, none joined by a"
                     " singularity-free path")
    if plot is not None:
        from ..plotting import plot_aspects

        plot_aspects(asp, plot, unit=study.unit, cusp=cusp)
        payload["plot"] = str(plot)
        lines.append(f"figure written to {plot}")
    emit(args, payload, "\n".join(lines))
    return 0


def _run_map(args) -> int:
    from ..maps import fixed_phi_map
    from ..plotting import plot_fixed_phi_map

    if args.plot is None and args.save is None:
        raise UsageError("samm map: error: the following arguments are required: --plot or"
                         " --save (see 'samm map --help')")
    save = _map_save_path(args)
    study = study_of(args)
    step = step_of(args, study.workspace.final_h_step)
    check_map(study, step, args, "workspace.final_h_step", n_phi=1)
    if not math.isfinite(args.phi):
        raise UsageError("samm map: error: --phi must be finite")
    plot = plot_path(args)
    layer = getattr(args, "layer", None)
    if layer is not None:
        from ..maps.layers import check_mechanism_layers

        try:
            check_mechanism_layers(study.mechanism, [layer], "--layer")
            # the layer's own needs, as a study naming it is checked (the wrench layer's
            # required force or torque: without, it is defined nowhere)
            dataclasses.replace(study.workspace, layers=(layer,))
        except ConfigError as exc:
            raise UsageError(f"samm map: error: --layer {layer}: {exc.reason}") from None
    first_run_notice(args, "fixed_phi_map")
    fmap = fixed_phi_map(study.mechanism, math.radians(args.phi), step=step,
                         layers=() if layer is None else (layer,),
                         layer_options=None if layer is None
                         else study.workspace.layer_options())
    if plot is not None:
        plot_fixed_phi_map(fmap, study.mechanism, plot, unit=study.unit, layer=layer)
    if save is not None:
        _save_map(fmap, save, study, layer)
    v = fmap.values
    reach = np.isfinite(v)
    payload = {"design": study.mechanism.to_table(), "unit": study.unit, "phi": args.phi,
               "step": step,
               "points": int(v.size), "reachable_points": int(reach.sum()),
               "positive_points": int((v > 0).sum()), "negative_points": int((v < 0).sum()),
               "plot": str(plot)}
    payload["plot"] = None if plot is None else str(plot)
    payload["origin"] = list(fmap.origin)
    payload["shape"] = list(v.shape)
    payload["saved"] = None if save is None else str(save)
    written = "; ".join([*([f"figure written to {plot}"] if plot else []),
                         *([f"map saved to {save}"] if save else [])])
    text = (f"ω at phi = {args.phi:g} deg: {payload['reachable_points']} of {v.size} points"
            f" reachable ({payload['positive_points']} positive, {payload['negative_points']}"
            f" negative); {written}")
    if layer is not None:
        lv = fmap.layers[layer]
        defined = np.isfinite(lv)
        payload["layer"] = {"name": layer, "usable_points": int(defined.sum()),
                            "min": float(lv[defined].min()) if defined.any() else None,
                            "max": float(lv[defined].max()) if defined.any() else None}
        lo, hi = payload["layer"]["min"], payload["layer"]["max"]
        text = (f"{layer} at phi = {args.phi:g} deg: defined at {int(defined.sum())} of"
                f" {v.size} points"
                + (f", from {lo:.4g} to {hi:.4g}" if defined.any() else "")
                + f"; {written}")
    emit(args, payload, text)
    return 0


def _map_save_path(args):
    from pathlib import Path

    if args.save is None:
        return None
    path = Path(args.save)
    if path.suffix.lower() not in (".npy", ".csv"):
        raise UsageError(f"samm map: error: --save {args.save}: use a .npy or .csv file name")
    if path.parent and not path.parent.exists():
        raise UsageError(f"samm map: error: --save {args.save}: folder {str(path.parent)!r}"
                         " does not exist")
    return path


def _save_map(fmap, path, study, layer: str | None) -> None:
    """Write the map's numbers to ``path`` (.npy: the drawn array; .csv: a row per point)."""
    import io

    from ..io.atomic import atomic_write_bytes

    drawn = fmap.values if layer is None else fmap.layers[layer]
    if path.suffix.lower() == ".npy":
        buf = io.BytesIO()
        np.save(buf, np.asarray(drawn, dtype=np.float64))
        atomic_write_bytes(path, buf.getvalue())
        return
    unit_j = units_of(study).det_j
    xx, yy = np.meshgrid(fmap.xs, fmap.ys)
    cols = [xx.ravel(), yy.ravel(), np.asarray(fmap.values).ravel()]
    head = [f"x ({study.unit})", f"y ({study.unit})", f"det_j ({unit_j})"]
    if layer is not None:
        cols.append(np.asarray(fmap.layers[layer]).ravel())
        head.append(layer)
    lines = [",".join(head)]
    lines += [",".join("" if not math.isfinite(v) else repr(float(v)) for v in row)
              for row in zip(*cols, strict=True)]
    atomic_write_bytes(path, ("\n".join(lines) + "\n").encode("utf-8"))
