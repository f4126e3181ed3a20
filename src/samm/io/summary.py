"""``summary.json``, typed: :class:`RunSummary`, the one code that knows the file's keys.

:func:`samm.runs.run_study` builds a :class:`RunSummary` and writes
:meth:`RunSummary.to_json`; every reader (the CLI, the report, the explorer, the exports,
:class:`samm.io.run.FinishedRun`) reads :meth:`RunSummary.from_json` and uses its attributes.
The JSON is the one samm has always written (the same keys, in the same order, and the same
values): :meth:`~RunSummary.to_json` of :meth:`~RunSummary.from_json` gives back what a run
wrote. A summary of an older samm, without the keys added since (``unit``, ``uniqueness``,
``reference``, ``convergence``, ...), still reads: those attributes are then None (or empty).

``samm sweep`` (a sweep alone, no selection) writes a smaller summary, :class:`SweepSummary`;
:meth:`RunSummary.from_json` refuses it, saying so.

Examples
--------
>>> c = Counts.from_json({"designs": 4, "workspaces": 6, "post_threshold": 3, "pareto": 2,
...                       "smart": 1})
>>> c.pareto, c.to_json()["smart"], "within_constraints" in c.to_json()
(2, 1, False)
>>> RunSummary.from_json({"counts": {"designs": 4, "workspaces": 6}})  # doctest: +ELLIPSIS
Traceback (most recent call last):
...
samm.io.summary.SummaryError: counts: has no Pareto count: it is the summary of a sweep alone...
"""

from __future__ import annotations

import dataclasses
import os
from collections.abc import Mapping
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from ..errors import SammError
from .jsonio import atomic_write_json, loads

__all__ = ["CERTIFY_STATUSES", "CertifySummary", "ConvergenceDesign", "ConvergenceSummary",
           "Counts", "ReferenceSummary",
           "RunSummary", "SearchBaseline", "SearchReference", "SearchSummary", "SecondSweep",
           "Spread", "SummaryError", "SweepSummary", "Timings", "Uniqueness"]

_REQUIRED = object()


class SummaryError(SammError, ValueError):
    """A summary that is not what samm writes: the message names the key and the value."""


class _Reader:
    """Reads the keys of one JSON object, naming ``where`` (a dotted key path) in errors."""

    def __init__(self, data: Any, where: str):
        if not isinstance(data, dict):
            raise SummaryError(f"{where or 'summary'}: is {type(data).__name__}, not an object")
        self.data, self.where = data, where

    def _name(self, key: str) -> str:
        return f"{self.where}.{key}" if self.where else key

    def get(self, key: str, check, default: Any = _REQUIRED) -> Any:
        if key not in self.data:
            if default is _REQUIRED:
                raise SummaryError(f"{self._name(key)}: missing")
            return default
        value = self.data[key]
        if value is None and default is None:
            return None
        ok, want = check(value)
        if not ok:
            raise SummaryError(f"{self._name(key)} = {value!r}: must be {want}")
        return value


def _int(v):
    return isinstance(v, int) and not isinstance(v, bool), "an integer"


def _num(v):
    return isinstance(v, int | float) and not isinstance(v, bool), "a number"


def _num_or_null(v):
    return v is None or _num(v)[0], "a number or null"


def _str(v):
    return isinstance(v, str), "a string"


def _bool(v):
    return isinstance(v, bool), "true or false"


def _list(item):
    def check(v):
        return isinstance(v, list) and all(item(x)[0] for x in v), f"a list of {item(None)[1]}s"
    return check


def _dict(v):
    return isinstance(v, dict), "an object"


def _any(v):
    return True, "anything"


# ----------------------------------------------------------------------------------- parts


@dataclass(frozen=True)
class Counts:
    """Candidates left at each stage (``counts``; a reference's and a second sweep's too)."""

    designs: int
    workspaces: int
    post_threshold: int
    pareto: int
    smart: int
    within_constraints: int | None = None
    """With design constraints: the candidates within them (before the thresholds)."""

    def to_json(self) -> dict:
        out = {"designs": self.designs, "workspaces": self.workspaces}
        if self.within_constraints is not None:
            out["within_constraints"] = self.within_constraints
        return out | {"post_threshold": self.post_threshold, "pareto": self.pareto,
                      "smart": self.smart}

    @classmethod
    def from_json(cls, data: Any, where: str = "counts") -> Counts:
        r = _Reader(data, where)
        if "pareto" not in r.data:
            raise SummaryError(f"{where}: has no Pareto count: it is the summary of a sweep"
                               " alone ('samm sweep'), not of a finished study")
        return cls(**{k: r.get(k, _int) for k in ("designs", "workspaces", "post_threshold",
                                                  "pareto", "smart")},
                   within_constraints=r.get("within_constraints", _int, None))


@dataclass(frozen=True)
class Timings:
    """Seconds spent in each stage (``timings``)."""

    sweep_s: float
    selection_s: float
    final_s: float
    total_s: float
    compile_s: float
    uniqueness_s: float | None = None
    """Of ``final_s``: the uniqueness check (None in a run of an older samm)."""
    convergence_s: float | None = None
    """With ``--convergence STEP``: the second sweep and its selection."""

    def to_json(self) -> dict:
        out = {"sweep_s": self.sweep_s, "selection_s": self.selection_s,
               "final_s": self.final_s}
        if self.uniqueness_s is not None:
            out["uniqueness_s"] = self.uniqueness_s
        out |= {"total_s": self.total_s, "compile_s": self.compile_s}
        if self.convergence_s is not None:
            out["convergence_s"] = self.convergence_s
        return out

    @classmethod
    def from_json(cls, data: Any, where: str = "timings") -> Timings:
        r = _Reader(data, where)
        return cls(**{k: r.get(k, _num) for k in ("sweep_s", "selection_s", "final_s",
                                                  "total_s", "compile_s")},
                   uniqueness_s=r.get("uniqueness_s", _num, None),
                   convergence_s=r.get("convergence_s", _num, None))


@dataclass(frozen=True)
class Uniqueness:
    """Which kept designs' final workspaces are not uniqueness domains (``uniqueness``)."""

    checked: int
    not_domains: tuple[int, ...]

    def to_json(self) -> dict:
        return {"checked": self.checked, "not_domains": list(self.not_domains)}

    @classmethod
    def from_json(cls, data: Any, where: str = "uniqueness") -> Uniqueness:
        r = _Reader(data, where)
        return cls(r.get("checked", _int), tuple(r.get("not_domains", _list(_int))))


CERTIFY_STATUSES = ("certified", "counterexample", "undecided", "unavailable")
"""The values of a kept design's ``certified`` (``samm optimize --certify``, method.md §3.5):
proved over the whole region; a violating pose found; boxes left at the search's limits; not
certified (its workspace vanished at the final step, or the mechanism has no certificate)."""


@dataclass(frozen=True)
class CertifySummary:
    """The certificates of the kept designs (``certify``; ``samm optimize --certify``).

    Attributes
    ----------
    region : str
        The region certified (``inner`` or ``cells``, :func:`samm.certify.region_boxes`).
    max_depth, max_boxes : int
        The branch-and-bound's limits.
    seconds : float
        Wall time of all the certificates.
    designs : tuple of dict
        One per row of ``smart.parquet``, in its order: ``rank``, ``design_id``,
        ``workspace``, ``status`` (one of :data:`CERTIFY_STATUSES`), ``undecided_fraction``,
        ``boxes``, ``seconds``, ``counterexample`` (None, or the pose, its box and the
        conditions it breaks, as ``samm certify --json`` gives it) and ``reason`` (why it is
        ``unavailable``, else None).
    """

    region: str
    max_depth: int
    max_boxes: int
    seconds: float
    designs: tuple[Mapping[str, Any], ...] = ()

    def by_rank(self) -> dict[int, Mapping[str, Any]]:
        """The designs' entries by rank."""
        return {int(d["rank"]): d for d in self.designs}

    def to_json(self) -> dict:
        return {"region": self.region, "max_depth": self.max_depth,
                "max_boxes": self.max_boxes, "seconds": self.seconds,
                "designs": [dict(d) for d in self.designs]}

    @classmethod
    def from_json(cls, data: Any, where: str = "certify") -> CertifySummary:
        r = _Reader(data, where)
        designs = r.get("designs", _list(_dict))
        for k, d in enumerate(designs):
            e = _Reader(d, f"{where}.designs[{k}]")
            for key in ("rank", "design_id", "workspace", "boxes"):
                e.get(key, _int)
            status = e.get("status", _str)
            if status not in CERTIFY_STATUSES:
                raise SummaryError(f"{where}.designs[{k}].status = {status!r}: must be one of"
                                   f" {', '.join(CERTIFY_STATUSES)}")
            e.get("undecided_fraction", _num_or_null)
            e.get("counterexample", _dict, None)
        return cls(region=r.get("region", _str), max_depth=r.get("max_depth", _int),
                   max_boxes=r.get("max_boxes", _int), seconds=r.get("seconds", _num),
                   designs=tuple(dict(d) for d in designs))


@dataclass(frozen=True)
class ReferenceSummary:
    """The study's declared reference (``reference``: :meth:`samm.references.Reference.to_dict`
    and ``study_differs_in``, the keys in which the study differs from the reference's preset;
    empty: it is that study; None: the reference has no preset)."""

    name: str
    kind: str
    label: str
    citation: str
    counts: Counts
    total_s: float
    machine: str
    sweep_step: float
    final_step: float
    unit: str
    tables: Mapping[str, str]
    notes: tuple[str, ...]
    preset: str | None
    study_differs_in: tuple[str, ...] | None = None

    def to_json(self) -> dict:
        out = {"name": self.name, "kind": self.kind, "label": self.label,
               "citation": self.citation, "counts": self.counts.to_json(),
               "total_s": self.total_s, "machine": self.machine, "sweep_step": self.sweep_step,
               "final_step": self.final_step, "unit": self.unit, "tables": dict(self.tables),
               "notes": list(self.notes), "preset": self.preset}
        out["study_differs_in"] = (None if self.study_differs_in is None
                                   else list(self.study_differs_in))
        return out

    @classmethod
    def from_json(cls, data: Any, where: str = "reference") -> ReferenceSummary:
        r = _Reader(data, where)
        differs = r.get("study_differs_in", _list(_str), None)
        return cls(name=r.get("name", _str), kind=r.get("kind", _str),
                   label=r.get("label", _str), citation=r.get("citation", _str),
                   counts=Counts.from_json(r.get("counts", _dict), f"{where}.counts"),
                   total_s=r.get("total_s", _num), machine=r.get("machine", _str),
                   sweep_step=r.get("sweep_step", _num), final_step=r.get("final_step", _num),
                   unit=r.get("unit", _str), tables=dict(r.get("tables", _dict)),
                   notes=tuple(r.get("notes", _list(_str))), preset=r.get("preset", _str, None),
                   study_differs_in=None if differs is None else tuple(differs))


@dataclass(frozen=True)
class Spread:
    """The median and the largest of a set of values (None: no value)."""

    median: float | None
    max: float | None

    def to_json(self) -> dict:
        return {"median": self.median, "max": self.max}

    @classmethod
    def from_json(cls, data: Any, where: str) -> Spread:
        r = _Reader(data, where)
        return cls(r.get("median", _num_or_null), r.get("max", _num_or_null))


@dataclass(frozen=True)
class ConvergenceDesign:
    """One kept design at the final step (``convergence.designs``, in rank order)."""

    design_id: int
    workspace: int
    pareto_at_final: bool
    vanished_at_final: bool
    dominated_by: tuple[int, ...]
    passes_thresholds_at_final: bool
    change: Mapping[str, float | None]
    """The relative change of each objective, sweep step to final step (None: not finite)."""
    unbuildable_at_final: bool = False
    """With ``[build] link_width``: its links come closer than the link width at the final
    step (ranked after every buildable design); written only when true."""

    def to_json(self) -> dict:
        out = {"design_id": self.design_id, "workspace": self.workspace,
               "pareto_at_final": self.pareto_at_final,
               "vanished_at_final": self.vanished_at_final,
               "dominated_by": list(self.dominated_by),
               "passes_thresholds_at_final": self.passes_thresholds_at_final,
               "change": dict(self.change)}
        if self.unbuildable_at_final:
            out["unbuildable_at_final"] = True
        return out

    @classmethod
    def from_json(cls, data: Any, where: str) -> ConvergenceDesign:
        r = _Reader(data, where)
        change = r.get("change", _dict)
        for k, v in change.items():
            if not _num_or_null(v)[0]:
                raise SummaryError(f"{where}.change.{k} = {v!r}: must be a number or null")
        return cls(r.get("design_id", _int), r.get("workspace", _int),
                   r.get("pareto_at_final", _bool), r.get("vanished_at_final", _bool),
                   tuple(r.get("dominated_by", _list(_int))),
                   r.get("passes_thresholds_at_final", _bool), dict(change),
                   r.get("unbuildable_at_final", _bool, False))


@dataclass(frozen=True)
class SecondSweep:
    """The same study swept at a second step (``convergence.second_sweep``)."""

    step: float
    run: str
    """The second sweep's run directory, relative to the run's."""
    counts: Counts
    stability: float
    kept_jaccard: float
    pareto_jaccard: float
    kept_both: tuple[int, ...]
    kept_only_first: tuple[int, ...]
    kept_only_second: tuple[int, ...]

    def to_json(self) -> dict:
        return {"step": self.step, "run": self.run, "counts": self.counts.to_json(),
                "stability": self.stability, "kept_jaccard": self.kept_jaccard,
                "pareto_jaccard": self.pareto_jaccard, "kept_both": list(self.kept_both),
                "kept_only_first": list(self.kept_only_first),
                "kept_only_second": list(self.kept_only_second)}

    @classmethod
    def from_json(cls, data: Any, where: str = "convergence.second_sweep") -> SecondSweep:
        r = _Reader(data, where)
        ids = {k: tuple(r.get(k, _list(_int)))
               for k in ("kept_both", "kept_only_first", "kept_only_second")}
        return cls(step=r.get("step", _num), run=r.get("run", _str),
                   counts=Counts.from_json(r.get("counts", _dict), f"{where}.counts"),
                   stability=r.get("stability", _num), kept_jaccard=r.get("kept_jaccard", _num),
                   pareto_jaccard=r.get("pareto_jaccard", _num), **ids)


@dataclass(frozen=True)
class ConvergenceSummary:
    """Grid convergence of the kept set, sweep step to final step (``convergence``)."""

    sweep_step: float
    final_step: float
    kept: int
    still_pareto: int
    stability: float
    vanished: int
    failing_thresholds: int
    abs_relative_change: Mapping[str, Spread]
    designs: tuple[ConvergenceDesign, ...]
    second_sweep: SecondSweep | None = None
    unbuildable: int = 0
    """Kept designs whose links come closer than ``build.link_width`` at the final step
    (written only when some are)."""

    def to_json(self) -> dict:
        out = {"sweep_step": self.sweep_step, "final_step": self.final_step, "kept": self.kept,
               "still_pareto": self.still_pareto, "stability": self.stability,
               "vanished": self.vanished, "failing_thresholds": self.failing_thresholds,
               "abs_relative_change": {k: v.to_json()
                                       for k, v in self.abs_relative_change.items()},
               "designs": [d.to_json() for d in self.designs]}
        if self.second_sweep is not None:
            out["second_sweep"] = self.second_sweep.to_json()
        if self.unbuildable:
            out["unbuildable"] = self.unbuildable
        return out

    @classmethod
    def from_json(cls, data: Any, where: str = "convergence") -> ConvergenceSummary:
        r = _Reader(data, where)
        change = r.get("abs_relative_change", _dict)
        second = r.get("second_sweep", _dict, None)
        return cls(
            sweep_step=r.get("sweep_step", _num), final_step=r.get("final_step", _num),
            kept=r.get("kept", _int), still_pareto=r.get("still_pareto", _int),
            stability=r.get("stability", _num), vanished=r.get("vanished", _int),
            failing_thresholds=r.get("failing_thresholds", _int),
            abs_relative_change={k: Spread.from_json(v, f"{where}.abs_relative_change.{k}")
                                 for k, v in change.items()},
            designs=tuple(ConvergenceDesign.from_json(d, f"{where}.designs[{i}]")
                          for i, d in enumerate(r.get("designs", _list(_dict)))),
            second_sweep=None if second is None else SecondSweep.from_json(second),
            unbuildable=r.get("unbuildable", _int, 0))


@dataclass(frozen=True)
class SearchReference:
    """The set a search's hypervolume is normalized by (``search.reference``)."""

    reference_set: str
    """``"baseline"`` (a grid run's front) or ``"search"`` (the search's own)."""
    ideal: tuple[float, ...]
    nadir: tuple[float, ...]
    note: str

    def to_json(self) -> dict:
        return {"set": self.reference_set, "ideal": list(self.ideal),
                "nadir": list(self.nadir), "note": self.note}

    @classmethod
    def from_json(cls, data: Any, where: str = "search.reference") -> SearchReference:
        r = _Reader(data, where)
        return cls(r.get("set", _str), tuple(r.get("ideal", _list(_num))),
                   tuple(r.get("nadir", _list(_num))), r.get("note", _str))


@dataclass(frozen=True)
class SearchBaseline:
    """The grid run a search is compared with (``search.baseline``)."""

    run: str
    workspaces: int
    hypervolume: float
    ratio: tuple[float | None, ...]
    """The search's hypervolume over the baseline's, after each generation."""
    evaluations_to_reach: int | None

    def to_json(self) -> dict:
        return {"run": self.run, "workspaces": self.workspaces,
                "hypervolume": self.hypervolume, "ratio": list(self.ratio),
                "evaluations_to_reach": self.evaluations_to_reach}

    @classmethod
    def from_json(cls, data: Any, where: str = "search.baseline") -> SearchBaseline:
        r = _Reader(data, where)
        return cls(r.get("run", _str), r.get("workspaces", _int), r.get("hypervolume", _num),
                   tuple(r.get("ratio", _list(_num_or_null))),
                   r.get("evaluations_to_reach", _int, None))


@dataclass(frozen=True)
class SearchSummary:
    """A continuous search's settings and progress (``search``; absent for a grid run)."""

    strategy: str
    """The strategy key (``"nsga2"``, ``"nsga3"``: :data:`samm.optimizers.STRATEGY_NAMES`)."""
    evaluations: int
    population: int
    generations: int
    seed: int | None
    bounds: Mapping[str, tuple[float, float]]
    constraints: Mapping[str, Any]
    constraint_names: tuple[str, ...]
    objectives: tuple[str, ...]
    """``"name:direction"`` of each objective."""
    feasible_per_generation: tuple[int, ...]
    hypervolume: tuple[float, ...] | None = None
    """The front's hypervolume after each generation (None: no feasible design)."""
    reference: SearchReference | None = None
    baseline: SearchBaseline | None = None

    def to_json(self) -> dict:
        return {"strategy": self.strategy, "evaluations": self.evaluations,
                "population": self.population, "generations": self.generations,
                "seed": self.seed, "bounds": {k: list(v) for k, v in self.bounds.items()},
                "constraints": dict(self.constraints),
                "constraint_names": list(self.constraint_names),
                "objectives": list(self.objectives),
                "feasible_per_generation": list(self.feasible_per_generation),
                "hypervolume": None if self.hypervolume is None else list(self.hypervolume),
                "reference": None if self.reference is None else self.reference.to_json(),
                "baseline": None if self.baseline is None else self.baseline.to_json()}

    @classmethod
    def from_json(cls, data: Any, where: str = "search") -> SearchSummary:
        r = _Reader(data, where)
        bounds = r.get("bounds", _dict)
        for k, v in bounds.items():
            if not (_list(_num)(v)[0] and len(v) == 2):
                raise SummaryError(f"{where}.bounds.{k} = {v!r}: must be [low, high]")
        hv = r.get("hypervolume", _list(_num), None)
        ref = r.get("reference", _dict, None)
        base = r.get("baseline", _dict, None)
        return cls(
            strategy=r.get("strategy", _str), evaluations=r.get("evaluations", _int),
            population=r.get("population", _int), generations=r.get("generations", _int),
            seed=r.get("seed", _int, None), bounds={k: tuple(v) for k, v in bounds.items()},
            constraints=dict(r.get("constraints", _dict)),
            constraint_names=tuple(r.get("constraint_names", _list(_str))),
            objectives=tuple(r.get("objectives", _list(_str))),
            feasible_per_generation=tuple(r.get("feasible_per_generation", _list(_int))),
            hypervolume=None if hv is None else tuple(hv),
            reference=None if ref is None else SearchReference.from_json(ref),
            baseline=None if base is None else SearchBaseline.from_json(base))


# --------------------------------------------------------------------------------- the whole


@dataclass(frozen=True)
class RunSummary:
    """A finished study's ``summary.json``.

    Attributes
    ----------
    study : str
        The study's name.
    unit : str or None
        Its length unit (None in a run of an older samm: inches).
    counts : Counts
    timings : Timings
    selection : dict
        The selection settings used, as a full ``[selection]`` table
        (:meth:`samm.selection.SelectionSettings.to_table`).
    warnings : tuple of str
        What the run warned about (a threshold that removes no candidate, ...).
    idle_thresholds : tuple of str
        The thresholds that remove no candidate.
    sweep_step, final_step : float or None
        The handle grid steps of the sweep and of the final re-mapping.
    resumed_chunks : int
        Chunks already done when the run was resumed.
    redone_chunks : tuple of int
        Chunks whose part did not match the manifest and were computed again.
    smart : tuple of dict
        The ranked designs, best first: rank, score, ids, the mechanism's key variables and
        the final values (NaN or None where the workspace vanished).
    uniqueness : Uniqueness or None
    reference : ReferenceSummary or None
    convergence : ConvergenceSummary or None
        None in a run of an older samm.
    search : SearchSummary or None
        A continuous search's; None for a grid run.
    tables : dict or None
        Each table the run wrote (``candidates``, ``pareto``, ``smart``): ``{"sha256": hex,
        "bytes": int}`` of its file, which every reader of the run checks
        (:class:`samm.io.run.FinishedRun`); None in a run of an older samm.
    certify : CertifySummary or None
        The kept designs' certificates (``samm optimize --certify``); None without.
    """

    study: str
    unit: str | None
    counts: Counts
    timings: Timings
    selection: Mapping[str, Any]
    warnings: tuple[str, ...] = ()
    idle_thresholds: tuple[str, ...] = ()
    sweep_step: float | None = None
    final_step: float | None = None
    resumed_chunks: int = 0
    redone_chunks: tuple[int, ...] = ()
    smart: tuple[Mapping[str, Any], ...] = ()
    uniqueness: Uniqueness | None = None
    reference: ReferenceSummary | None = None
    convergence: ConvergenceSummary | None = None
    search: SearchSummary | None = None
    tables: Mapping[str, Mapping[str, Any]] | None = None
    certify: CertifySummary | None = None

    def replace(self, **changes) -> RunSummary:
        """A copy with ``changes`` (:func:`dataclasses.replace`)."""
        return dataclasses.replace(self, **changes)

    def to_json(self) -> dict:
        """The content of ``summary.json`` (plain JSON data; NaN is left to the writer)."""
        out = {
            "study": self.study, "unit": self.unit, "counts": self.counts.to_json(),
            "timings": self.timings.to_json(), "selection": dict(self.selection),
            "warnings": list(self.warnings), "idle_thresholds": list(self.idle_thresholds),
            "sweep_step": self.sweep_step, "final_step": self.final_step,
            "resumed_chunks": self.resumed_chunks, "redone_chunks": list(self.redone_chunks),
            "smart": [dict(r) for r in self.smart],
            "uniqueness": None if self.uniqueness is None else self.uniqueness.to_json(),
            "reference": None if self.reference is None else self.reference.to_json(),
            "convergence": None if self.convergence is None else self.convergence.to_json(),
        }
        if self.search is not None:
            out["search"] = self.search.to_json()
        if self.certify is not None:
            out["certify"] = self.certify.to_json()
        if self.tables is not None:
            out["tables"] = {k: dict(v) for k, v in self.tables.items()}
        return out

    @classmethod
    def from_json(cls, data: Any) -> RunSummary:
        """Read the content of a ``summary.json``.

        Raises
        ------
        SummaryError
            ``data`` is not a finished study's summary: the message names the key and value.
        """
        r = _Reader(data, "")
        counts = Counts.from_json(r.get("counts", _dict))  # first: a sweep's summary says so
        uniq = r.get("uniqueness", _dict, None)
        ref = r.get("reference", _dict, None)
        conv = r.get("convergence", _dict, None)
        search = r.get("search", _dict, None)
        cert = r.get("certify", _dict, None)
        return cls(
            study=r.get("study", _str), unit=r.get("unit", _str, None),
            counts=counts,
            timings=Timings.from_json(r.get("timings", _dict)),
            selection=dict(r.get("selection", _dict)),
            warnings=tuple(r.get("warnings", _list(_str), [])),
            idle_thresholds=tuple(r.get("idle_thresholds", _list(_str), [])),
            sweep_step=r.get("sweep_step", _num, None),
            final_step=r.get("final_step", _num, None),
            resumed_chunks=r.get("resumed_chunks", _int, 0),
            redone_chunks=tuple(r.get("redone_chunks", _list(_int), [])),
            smart=tuple(dict(x) for x in r.get("smart", _list(_dict), [])),
            uniqueness=None if uniq is None else Uniqueness.from_json(uniq),
            reference=None if ref is None else ReferenceSummary.from_json(ref),
            convergence=None if conv is None else ConvergenceSummary.from_json(conv),
            search=None if search is None else SearchSummary.from_json(search),
            tables=_tables(r.get("tables", _dict, None)),
            certify=None if cert is None else CertifySummary.from_json(cert))

    @classmethod
    def read(cls, path: str | os.PathLike[str]) -> RunSummary:
        """Read ``summary.json`` at ``path`` (strict JSON).

        Raises
        ------
        OSError
            The file does not read.
        ValueError
            It is not valid JSON, or (:class:`SummaryError`) not a finished study's summary.
        """
        return cls.from_json(loads(Path(path).read_bytes()))

    def write(self, path: str | os.PathLike[str]) -> Path:
        """Write :meth:`to_json` to ``path``, atomically, as strict JSON (NaN as null)."""
        return atomic_write_json(path, self.to_json())


def _tables(data: Any) -> dict | None:
    """``summary.json``'s ``tables``, checked: ``{name: {"sha256": hex, "bytes": int}}``."""
    if data is None:
        return None
    out = {}
    for name, entry in data.items():
        r = _Reader(entry, f"tables.{name}")
        digest = r.get("sha256", _str)
        if len(digest) != 64 or any(c not in "0123456789abcdef" for c in digest):
            raise SummaryError(f"tables.{name}.sha256 = {digest!r}: must be 64 hex digits")
        out[name] = {"sha256": digest, "bytes": r.get("bytes", _int)}
    return out


@dataclass(frozen=True)
class SweepSummary:
    """The ``summary.json`` of a sweep alone (``samm sweep``: no selection)."""

    study: str
    designs: int
    workspaces: int
    timings: Mapping[str, float]
    threads: int
    chunks: int
    resumed_chunks: int
    redone_chunks: tuple[int, ...]

    def to_json(self) -> dict:
        return {"study": self.study,
                "counts": {"designs": self.designs, "workspaces": self.workspaces},
                "timings": dict(self.timings), "threads": self.threads, "chunks": self.chunks,
                "resumed_chunks": self.resumed_chunks, "redone_chunks": list(self.redone_chunks)}
