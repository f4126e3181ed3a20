"""The summary.json of a run, assembled from its stages (:class:`samm.io.summary.RunSummary` is
the one code that knows the file's keys): the ranked set's rows, the uniqueness check, the
declared reference and, for a search, the ``search`` entry."""

from __future__ import annotations

import dataclasses

import numpy as np

from ..io.summary import (
    ConvergenceSummary,
    Counts,
    ReferenceSummary,
    RunSummary,
    SearchBaseline,
    SearchReference,
    SearchSummary,
    Timings,
    Uniqueness,
)
from ..references import reference
from ..selection import SelectionSettings
from ..workspaces.layers import layer_columns

__all__ = ["run_summary", "search_summary"]


def run_summary(study, space, sweep, *, counts: Counts, timings: Timings,
                settings: SelectionSettings, warnings: dict[str, str], smart: dict,
                convergence: ConvergenceSummary) -> RunSummary:
    """The summary of a run of ``study`` over the designs ``space``: its ``sweep`` (the
    :class:`samm.sweep.SweepResult`, or a search's), the ``counts`` at each stage and the
    ``timings``, the selection ``settings`` used and the ``warnings`` of its idle thresholds
    (:func:`samm.runs.threshold_warnings`), the ranked set ``smart`` (the columns of
    ``smart.parquet``, in rank order) and the ``convergence`` entry."""
    return RunSummary(
        study=study.name,
        unit=study.unit,
        counts=counts,
        timings=timings,
        selection=settings.to_table(),
        warnings=tuple(warnings.values()),
        idle_thresholds=tuple(warnings),
        sweep_step=study.workspace.h_step,
        final_step=study.workspace.final_h_step,
        resumed_chunks=int(sweep.resumed_chunks),
        redone_chunks=tuple(int(i) for i in sweep.redone_chunks),
        smart=tuple(_summary_row(smart, i, space.mechanism_class.key_variables(),
                                 layer_columns(study.workspace.layers))
                    for i in range(len(smart["rank"]))),
        uniqueness=_uniqueness_summary(smart),
        reference=_reference_summary(study),
        convergence=convergence,
    )


def search_summary(columns: dict, goals, search, feasible, base_columns=None,
                   baseline=None) -> SearchSummary:
    """The ``search`` entry of summary.json: the settings, the feasible designs and the
    hypervolume of the front per generation (:mod:`samm.optimizers.quality`), against the
    grid baseline's front when there is one."""
    from ..optimizers.quality import (
        candidate_objectives,
        hypervolume,
        hypervolume_by_generation,
        normalizer,
    )

    ref_set = (candidate_objectives(base_columns, goals) if base_columns is not None
               else candidate_objectives(columns, goals))
    out = SearchSummary(
        strategy=search.strategy,
        evaluations=search.evaluations,
        population=search.population,
        generations=search.generations,
        seed=search.seed,
        bounds={k: tuple(v) for k, v in search.bounds.items()},
        constraints=dict(search.constraints),
        constraint_names=tuple(search.constraint_names()),
        objectives=tuple(f"{n}:{d}" for n, d in goals.objectives),
        feasible_per_generation=tuple(feasible),
    )
    if len(ref_set) == 0:
        return out
    ideal, nadir = normalizer(ref_set)
    hv = hypervolume_by_generation(columns, goals, search.population, search.generations,
                                   ideal, nadir)
    reference = SearchReference(
        reference_set="baseline" if base_columns is not None else "search",
        ideal=tuple(ideal.tolist()), nadir=tuple(nadir.tolist()),
        note="objectives in minimize form, normalized to (f - ideal) / (nadir - ideal);"
             " reference point (1, ..., 1)")
    base = None
    if base_columns is not None:
        grid_hv = hypervolume(ref_set, ideal, nadir)
        reached = [i for i, v in enumerate(hv) if v >= grid_hv]
        base = SearchBaseline(
            run=str(baseline),
            workspaces=len(base_columns["design_id"]),
            hypervolume=grid_hv,
            ratio=tuple(v / grid_hv if grid_hv > 0 else None for v in hv),
            evaluations_to_reach=((reached[0] + 1) * search.population if reached else None),
        )
    return dataclasses.replace(out, hypervolume=tuple(hv), reference=reference, baseline=base)


def _uniqueness_summary(smart: dict) -> Uniqueness:
    """Which kept designs' final workspaces are not uniqueness domains (ids in rank order)."""
    u = np.asarray(smart["final_uniqueness"], dtype=np.float64)
    checked = np.isfinite(u)
    bad = checked & (u < 1.0)
    return Uniqueness(checked=int(checked.sum()),
                      not_domains=tuple(int(d) for d in np.asarray(smart["design_id"])[bad]))


def _reference_summary(study) -> ReferenceSummary | None:
    """The declared reference (:mod:`samm.references`), with ``study_differs_in``: the keys in
    which this study differs from the reference's own preset (empty: it is that study)."""
    if study.reference is None:
        return None
    from ..study import differing_keys, load_study

    ref = reference(study.reference)
    differs = differing_keys(study, load_study(preset=ref.preset)) if ref.preset else None
    return dataclasses.replace(ReferenceSummary.from_json(ref.to_dict()),
                               study_differs_in=None if differs is None else tuple(differs))


def _summary_row(smart: dict, i: int, key_variables: tuple[str, ...],
                 layer_names: tuple[str, ...] = ()) -> dict:
    """One ranked design for summary.json: ids, the variables that name it, final values (with
    the final summaries ``layer_names`` of the study's extra layers)."""
    keys = ("rank", "score", "design_id", "workspace", *key_variables, "final_area_points",
            "final_area", "final_compactness", "final_mean", "final_std",
            *(f"final_{c}" for c in layer_names), "final_uniqueness")
    return {k: (int(smart[k][i]) if np.issubdtype(np.asarray(smart[k]).dtype, np.integer)
                else float(smart[k][i])) for k in keys}
