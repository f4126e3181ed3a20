"""Several studies side by side: each study's design, mapped with the dexterity layers at one
characteristic length, its largest workspace reported beside the others' (``samm compare``).

Each study is evaluated at its own design (its ``[mechanism]`` table, the design ``samm map``
and ``samm evaluate`` use) with its own ``[workspace]`` settings (orientation range, threshold
T), at its ``workspace.final_h_step`` or one shared step, with the ``conditioning`` and
``dexterity`` layers (method.md §2.9). The characteristic length L of those layers is one
shared ``length`` when given, otherwise each study's ``workspace.characteristic_length`` and,
without it, its mechanism's default (:func:`samm.analysis.dexterity.default_characteristic_length`;
the rms distance from the handle to the plate joints, the same for the three planar 3-DOF
mechanisms on one plate). The studies must share one length unit.

Per study it reports the largest workspace's area, the worst 1/kappa over it
(``conditioning_min``) and the global conditioning index of Gosselin & Angeles (1991), the
mean 1/kappa over its poses (``dexterity_mean``), with the threshold T that bounded it. det J
has its own dimension per mechanism (a length for the 3-RPR and 3-PRR, a length² for the 3-RRR),
so T is each study's; area and the dexterity figures compare across mechanisms.

Examples
--------
>>> from samm.study import load_study
>>> a = load_study(preset="serial2r-demo", overrides=["workspace.final_h_step=0.3"])
>>> b = load_study(preset="serial2r-demo", overrides=["mechanism.a2=1.5",
...                                                   "workspace.final_h_step=0.3"])
>>> cmp = compare([a, b])
>>> [r["study"] for r in cmp.rows()], cmp.unit
(['serial2r-demo', 'serial2r-demo'], 'in')
"""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Iterable, Sequence
from dataclasses import dataclass
from pathlib import Path

from .._units import tidy_degrees
from ..errors import ConfigError
from ..study import Study, load_study, preset_names
from ..workspaces.characteristics import Units
from .dexterity import default_characteristic_length
from .evaluation import Evaluation, evaluate

__all__ = ["COLUMNS", "ComparedStudy", "Comparison", "compare", "resolve_study"]

DEXTERITY_LAYERS = ("conditioning", "dexterity")

# The table's columns: (key, header); the units go into the headers where they apply.
COLUMNS = (("study", "study"), ("mechanism", "mechanism"), ("design", "design"),
           ("area", "area"), ("conditioning_min", "worst 1/κ"),
           ("dexterity_mean", "GCI"), ("threshold", "T"),
           ("characteristic_length", "L"), ("step", "step"))


def resolve_study(spec: str, overrides: Iterable[str] = ()) -> Study:
    """The study a command-line argument names: a study file (an existing path, or a name
    ending in ``.toml``), else a built-in preset.

    Raises
    ------
    ConfigError
        Naming ``spec`` when it is neither an existing file nor a preset, or the study's own
        first problem.
    """
    path = Path(spec)
    if path.exists() or spec.lower().endswith(".toml") or "/" in spec:
        return load_study(path, overrides=overrides)
    if spec not in preset_names():
        raise ConfigError("study", spec, "neither a study file nor a preset (presets: "
                          f"{', '.join(preset_names())})")
    return load_study(preset=spec, overrides=overrides)


@dataclass(frozen=True, eq=False)
class ComparedStudy:
    """One study of a comparison: its evaluation and the length L its dexterity layers used.

    Attributes
    ----------
    study : Study
    evaluation : Evaluation
        The study's design mapped with the ``conditioning`` and ``dexterity`` layers.
    characteristic_length : float or None
        L, in the study's unit (None for a mechanism whose Jacobian has one unit).
    """

    study: Study
    evaluation: Evaluation
    characteristic_length: float | None

    def row(self) -> dict[str, object]:
        """The table row: the largest workspace's figures (None where there is none)."""
        ev, study = self.evaluation, self.study
        units = Units.of_study(study)
        has = len(ev.workspaces) > 0
        lc = ev.layer_characteristics
        m = ev.map
        return {
            "study": study.name,
            "mechanism": study.mechanism.type,
            "design": study.mechanism.describe(study.unit),
            "area": float(ev.workspaces.area[0]) if has else None,
            "area_unit": units.area,
            "conditioning_min": float(lc["conditioning_min"][0]) if has else None,
            "dexterity_mean": float(lc["dexterity_mean"][0]) if has else None,
            "threshold": float(ev.settings.threshold),
            "threshold_unit": units.det_j,
            "characteristic_length": self.characteristic_length,
            "step": float(m.step),
            "phi_min": round(tidy_degrees(float(m.phis[0])), 9),
            "phi_max": round(tidy_degrees(float(m.phis[-1])), 9),
            "phi_samples": int(m.phis.size),
            "workspaces": len(ev.workspaces),
        }


@dataclass(frozen=True, eq=False)
class Comparison:
    """Studies compared side by side (:func:`compare`), in the order given."""

    unit: str
    studies: tuple[ComparedStudy, ...]

    def rows(self) -> list[dict[str, object]]:
        """One row per study (:meth:`ComparedStudy.row`)."""
        return [s.row() for s in self.studies]

    def notes(self) -> list[str]:
        """What makes the rows less comparable: different orientation ranges, steps or L."""
        rows = self.rows()
        out = []
        for key, what in (("step", "handle steps"), ("characteristic_length",
                                                     "characteristic lengths L")):
            values = {r[key] for r in rows if r[key] is not None}
            if len(values) > 1:
                out.append(f"the {what} differ: "
                           + ", ".join(f"{r['study']} {r[key]:g}" for r in rows
                                       if r[key] is not None))
        ranges = {(r["phi_min"], r["phi_max"], r["phi_samples"]) for r in rows}
        if len(ranges) > 1:
            out.append("the orientation ranges differ: " + ", ".join(
                f"{r['study']} {r['phi_min']:g}..{r['phi_max']:g} deg" for r in rows))
        return out

    def to_dict(self) -> dict[str, object]:
        """JSON-ready: the unit, the rows (with each design's table) and the notes."""
        rows = self.rows()
        for r, s in zip(rows, self.studies, strict=True):
            r["design_table"] = s.study.mechanism.to_table()
        return {"unit": self.unit, "studies": rows, "notes": self.notes()}

    def csv_text(self) -> str:
        """The table as CSV (one row per study; units in the headers)."""
        import csv
        import io

        keys = ("study", "mechanism", "design", "area", "conditioning_min", "dexterity_mean",
                "threshold", "threshold_unit", "characteristic_length", "step", "phi_min",
                "phi_max", "phi_samples", "workspaces")
        heads = {"area": f"area ({self.unit}²)", "characteristic_length":
                 f"characteristic_length ({self.unit})", "step": f"step ({self.unit})",
                 "phi_min": "phi_min (deg)", "phi_max": "phi_max (deg)"}
        buf = io.StringIO()
        w = csv.writer(buf, lineterminator="\n")
        w.writerow([heads.get(k, k) for k in keys])
        for r in self.rows():
            w.writerow(["" if r[k] is None else repr(r[k]) if isinstance(r[k], float) else r[k]
                        for k in keys])
        return buf.getvalue()


def _length_of(study: Study, length: float | None) -> float | None:
    try:
        default = default_characteristic_length(study.mechanism)
    except ValueError:  # one unit in the Jacobian: no L
        return None
    if length is not None:
        return float(length)
    own = study.workspace.characteristic_length
    return default if own is None else float(own)


def compare(studies: Sequence[Study], *, length: float | None = None,
            step: float | None = None) -> Comparison:
    """Evaluate each study's design with the dexterity layers and set them side by side.

    Parameters
    ----------
    studies : sequence of Study
        Two or more studies in one length unit.
    length : float, optional
        The characteristic length L for every study (its unit); default each study's
        ``workspace.characteristic_length``, else its mechanism's default.
    step : float, optional
        The handle grid step for every study; default each study's
        ``workspace.final_h_step``.

    Returns
    -------
    Comparison

    Raises
    ------
    ConfigError
        Fewer than two studies (``studies``), studies in different units (``unit``, naming
        each study's), a ``length`` or ``step`` that is not a positive finite number, or a map
        beyond the memory limit (see :func:`samm.analysis.evaluation.evaluate`). Raised before any
        design is mapped, except the memory limit of a later study.
    """
    studies = tuple(studies)
    if len(studies) < 2:
        raise ConfigError("studies", [s.name for s in studies],
                          "a comparison needs two or more studies")
    units = {s.unit for s in studies}
    if len(units) > 1:
        raise ConfigError("unit", [s.unit for s in studies],
                          "the studies' units differ ("
                          + ", ".join(f"{s.name}: {s.unit}" for s in studies)
                          + "); compare studies written in one unit")
    for key, value in (("length", length), ("step", step)):
        if value is not None and not (isinstance(value, int | float) and math.isfinite(value)
                                      and value > 0):
            raise ConfigError(key, value, "must be a positive finite number")
    lengths = [_length_of(s, length) for s in studies]
    out = []
    for s, L in zip(studies, lengths, strict=True):
        # the mechanism's default L is left to the layers (None), as samm evaluate leaves it
        given = length if length is not None else s.workspace.characteristic_length
        settings = dataclasses.replace(s.workspace, layers=DEXTERITY_LAYERS,
                                       characteristic_length=None if L is None else given)
        at = s.workspace.final_h_step if step is None else step
        out.append(ComparedStudy(s, evaluate(s.mechanism, settings, step=at), L))
    return Comparison(units.pop(), tuple(out))
