"""A design's evaluation (its map at a step and its workspaces) stored in a run directory.

The final stage of a run re-maps every kept design at ``workspace.final_h_step``
(:mod:`samm.runs.remap`); it stores each of those evaluations as ``RUN/final/design-ID.npz``
(:func:`save_evaluation`), so that what later reads one design's final map (``samm export``,
``samm datasheet``) loads it (:func:`load_evaluation`, a few milliseconds, no kernel) instead
of mapping the design again (a second or more, most of it loading the compiled kernels).

A stored evaluation is used only when it is the one asked for: the same design geometry (its
``[mechanism]`` table), step, orientation range, threshold and layers; anything else (a file
that is missing, unreadable or of other settings) reads as ``None`` and the caller maps the
design. Its arrays are the computed ones, bit for bit (NumPy's ``.npz``, no pickle).
"""

from __future__ import annotations

import io
import json
import math
from dataclasses import fields
from pathlib import Path

import numpy as np

from ..io.atomic import atomic_write_bytes
from ..io.layout import FINAL

__all__ = ["evaluation_path", "final_evaluation", "load_evaluation", "save_evaluation"]

_FORMAT = 1


def evaluation_path(run_dir, design_id: int) -> Path:
    """Where a run stores design ``design_id``'s final evaluation."""
    return Path(run_dir) / FINAL / f"design-{int(design_id)}.npz"


def _key(mech, settings, step: float) -> dict:
    """What a stored evaluation must match: the geometry and the map's settings."""
    return {"format": _FORMAT, "mechanism": mech.to_table(), "step": float(step),
            "phi_min": float(settings.phi_min), "phi_max": float(settings.phi_max),
            "phi_step": float(settings.phi_step), "threshold": float(settings.threshold),
            "layers": list(settings.layers),
            "layer_options": {k: repr(v) for k, v in sorted(
                (settings.layer_options() if settings.layers else {}).items())}}


def save_evaluation(path, ev, step: float) -> None:
    """Write evaluation ``ev`` (made at ``step``) to ``path`` (atomically)."""
    from ..workspaces import Workspaces

    m = ev.map
    arrays = {"map_values": m.values, "map_xs": m.xs, "map_ys": m.ys, "map_phis": m.phis,
              "labels": ev.labels}
    arrays.update({f"layer:{k}": v for k, v in m.layers.items()})
    arrays.update({f"ws:{f.name}": getattr(ev.workspaces, f.name) for f in fields(Workspaces)})
    arrays.update({f"lc:{k}": v for k, v in ev.layer_characteristics.items()})
    meta = {"key": _key(ev.mechanism, ev.settings, step), "map_step": float(m.step),
            "map_threshold": float(m.threshold), "layers": list(m.layers),
            "layer_characteristics": list(ev.layer_characteristics)}
    arrays["meta"] = np.array(json.dumps(meta))
    buf = io.BytesIO()
    np.savez(buf, **arrays)
    Path(path).parent.mkdir(parents=True, exist_ok=True)
    atomic_write_bytes(path, buf.getvalue())


def final_evaluation(run_dir, design_id: int, mech, settings):
    """Design ``design_id``'s evaluation at the final step (``settings.final_h_step``): the
    one the run stored (:func:`load_evaluation`: the computed arrays, bit for bit, read with no
    kernel loaded), else (a design not kept, a run of an older samm, a file gone or of other
    settings) ``mech`` mapped again."""
    step = settings.final_h_step
    ev = load_evaluation(evaluation_path(run_dir, design_id), mech, settings, step)
    if ev is None:
        from .evaluation import evaluate

        ev = evaluate(mech, settings, step=step)
    return ev


def load_evaluation(path, mech, settings, step: float):
    """The evaluation stored at ``path`` if it is the one of ``mech`` at ``step`` with
    ``settings`` (an :class:`~samm.analysis.evaluation.Evaluation`), else None."""
    try:
        with np.load(path, allow_pickle=False) as data:
            meta = json.loads(str(data["meta"]))
            if meta.get("key") != json.loads(json.dumps(_key(mech, settings, step))):
                return None
            arrays = {k: data[k] for k in data.files}
    except (OSError, ValueError, KeyError, TypeError):
        return None
    from ..maps import ManipulabilityMap
    from ..workspaces import Workspaces
    from .evaluation import Evaluation

    if not math.isfinite(meta["map_step"]):
        return None
    m = ManipulabilityMap(arrays["map_values"], arrays["map_xs"], arrays["map_ys"],
                          meta["map_step"], arrays["map_phis"], meta["map_threshold"],
                          {k: arrays[f"layer:{k}"] for k in meta["layers"]})
    ws = Workspaces(**{f.name: arrays[f"ws:{f.name}"] for f in fields(Workspaces)})
    lc = {k: arrays[f"lc:{k}"] for k in meta["layer_characteristics"]}
    return Evaluation(mech, settings, m, arrays["labels"], ws, lc)
