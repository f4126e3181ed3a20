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

A finished run (the directory of ``samm optimize --out DIR``) stands for its study with its
best-ranked design (rank 1 of its ``smart`` table) in place of the study file's design
(:func:`run_best_study`): ``samm compare RUN_A RUN_B RUN_C`` sets each family's optimum side
by side, each with its run's own workspace settings.

Per study it reports the largest workspace's area, its compactness (method.md §2.4) and mean
|ω| (``mean``), the worst 1/kappa over it (``conditioning_min``), the global conditioning
index of Gosselin & Angeles (1991), the mean 1/kappa over its poses (``dexterity_mean``), and
the worst isotropic force over it (``force_min``: the largest force available in every
direction with zero moment, the actuators within the study's limits, ``[actuators]`` or
``workspace.actuator_limit``, 1 when neither is given), with the threshold T that bounded it.
ω has its own meaning per mechanism (a length for each planar 3-DOF mechanism, but the det J
of a different 3-RPR), so T and the mean |ω| are each study's; area, compactness, the dexterity
figures and the force (with limits of one kind) compare across mechanisms.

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

import numpy as np

from .._units import tidy_degrees
from ..errors import ConfigError
from ..study import Study, load_study, preset_names
from ..workspaces.characteristics import Units, by_name
from .dexterity import default_characteristic_length
from .evaluation import Evaluation, evaluate

__all__ = ["COLUMNS", "ComparedStudy", "Comparison", "compare", "resolve_study",
           "run_best_study"]

DEXTERITY_LAYERS = ("conditioning", "dexterity", "force")

# The table's columns: (key, header); the units go into the headers where they apply.
COLUMNS = (("study", "study"), ("mechanism", "mechanism"), ("design", "design"),
           ("area", "area"), ("compactness", "compactness"), ("mean", by_name("mean").label),
           ("conditioning_min", "worst 1/κ"), ("dexterity_mean", "GCI"),
           ("force_min", "worst force"), ("threshold", "T"),
           ("characteristic_length", "L"), ("step", "step"))


def resolve_study(spec: str, overrides: Iterable[str] = ()) -> Study:
    """The study a command-line argument names: a finished run's directory (its study with its
    best-ranked design, :func:`run_best_study`), a study file (an existing path, or a name
    ending in ``.toml``), else a built-in preset.

    Raises
    ------
    ConfigError
        Naming ``spec`` when it is neither a run directory, an existing file nor a preset, or
        the study's own first problem.
    RunDirectoryError
        A directory that is not a finished run.
    """
    path = Path(spec)
    if path.is_dir():
        return run_best_study(path, overrides)
    if path.exists() or spec.lower().endswith(".toml") or "/" in spec:
        return load_study(path, overrides=overrides)
    if spec not in preset_names():
        raise ConfigError("study", spec, "neither a study file nor a preset (presets: "
                          f"{', '.join(preset_names())})")
    return load_study(preset=spec, overrides=overrides)


def run_best_study(run_dir, overrides: Iterable[str] = ()) -> Study:
    """The study of finished run ``run_dir`` with its best-ranked design as its mechanism.

    The design is rank 1 of the run's ``smart`` table (the run's own ranking, its study's
    objectives: a design whose workspace vanished at the final step, or with ``[build]`` one
    whose links come closer there than the link width, ranks after every other; the name says
    so when no other is left), rebuilt from the run's design space by its design id; the
    study's other settings are the run's (``overrides`` applied to them, as ``--set`` does).
    Its name reads ``NAME (run DIR, rank 1: design ID)``.

    Raises
    ------
    RunDirectoryError
        ``run_dir`` is not a finished run, its study does not load, or its ranking is empty.
    ConfigError
        An override's problem.
    """
    import copy

    from ..designs import design_space
    from ..io.errors import RunDirectoryError
    from ..io.run import FinishedRun
    from ..study import study_from_tables
    from ..study.load import apply_override

    run = FinishedRun(run_dir)
    study = run.study(study_from_tables)
    run.require_planar(study, "samm compare")
    smart = run.smart_table()
    ranks = np.asarray(smart["rank"])
    if ranks.size == 0:
        raise RunDirectoryError(run.path, "ranks no design (its selection kept none); nothing"
                                          " to compare")
    best = int(np.argmin(ranks))  # a buildable, still usable design ranks before any other
    design_id = int(np.asarray(smart["design_id"])[best])
    caveat = ""
    if "buildable_at_final" in smart and not bool(np.asarray(smart["buildable_at_final"])[best]):
        caveat = ", unbuildable at the final step: no kept design is buildable"
    elif not np.isfinite(float(np.asarray(smart["final_area"])[best])):
        caveat = ", its workspace vanished at the final step"
    if study.search.strategy == "grid":
        space = design_space(study)
    else:  # a search's designs are its candidates' rows, by design id
        from ..runs import run_design_space

        space = run_design_space(study, run.table(
            "candidates", ["design_id", *study.search.variables]))
    mech = space.mechanism(design_id)
    tables = copy.deepcopy(dict(run.study_tables))
    tables["mechanism"] = mech.to_table()
    tables.setdefault("name", study.name)
    for override in overrides:
        apply_override(tables, override)
    tables.pop("design", None)  # the design is chosen: no space to validate it against
    tables.pop("selection", None)
    chosen = study_from_tables(tables, default_name=study.name)
    return dataclasses.replace(chosen, name=f"{study.name} (run {run.path.name}, rank 1:"
                                            f" design {design_id}{caveat})")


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
            "compactness": float(ev.workspaces.compactness[0]) if has else None,
            "mean": float(ev.workspaces.mean[0]) if has else None,
            "conditioning_min": float(lc["conditioning_min"][0]) if has else None,
            "dexterity_mean": float(lc["dexterity_mean"][0]) if has else None,
            "force_min": float(lc["force_min"][0]) if has else None,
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
            values = [r[key] for r in rows if r[key] is not None]
            # equal to rounding (one plate's rms joint distance computed per mechanism)
            if values and max(values) - min(values) > 1e-9 * max(abs(v) for v in values):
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

        keys = ("study", "mechanism", "design", "area", "compactness", "mean",
                "conditioning_min", "dexterity_mean", "force_min", "threshold", "threshold_unit",
                "characteristic_length", "step", "phi_min",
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
