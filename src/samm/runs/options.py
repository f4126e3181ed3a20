"""What a study run takes and gives: :func:`check_run_options`, the study's selection settings
and :class:`StudyResult`."""

from __future__ import annotations

import math
import os
from dataclasses import dataclass
from pathlib import Path

from ..errors import ConfigError
from ..io.summary import RunSummary
from ..selection import SelectionSettings

__all__ = ["StudyResult", "check_run_options", "selection_settings"]


@dataclass
class StudyResult:
    """What a study produced.

    Attributes
    ----------
    path : Path
        The run directory.
    summary : RunSummary
        What ``summary.json`` holds (:meth:`RunSummary.to_json` is its content).
    smart : dict of str to ndarray
        The ranked, re-mapped set (the columns of ``smart.parquet``).
    """

    path: Path
    summary: RunSummary
    smart: dict

    @property
    def run(self):
        """The finished run directory, opened (:class:`samm.io.run.FinishedRun`)."""
        from ..io.run import FinishedRun

        return FinishedRun(self.path)

    def to_pandas(self, name: str = "smart", columns=None):
        """:meth:`samm.io.run.FinishedRun.to_pandas` of the run (needs pandas)."""
        return self.run.to_pandas(name, columns)

    def plot(self, ax=None, *, y: str | None = None):
        """:meth:`samm.io.run.FinishedRun.plot`: a Pareto plot of the run. Returns the axes."""
        return self.run.plot(ax, y=y)

    def _repr_html_(self) -> str:
        return self.run._repr_html_()

    def __repr__(self) -> str:
        c = self.summary.counts
        return (f"StudyResult(path={str(self.path)!r}, designs={c.designs}, pareto={c.pareto},"
                f" kept={c.smart})")


def selection_settings(study) -> SelectionSettings:
    """The study's ``[selection]`` table, validated, with its defaults filled in: its
    :attr:`~samm.study.Study.selection`."""
    return study.selection


def check_run_options(study, *, convergence_step: float | str | None = None,
                      baseline: str | os.PathLike | None = None) -> float | None:
    """Check :func:`run_study`'s ``convergence_step`` and ``baseline`` against the study.

    The one check of both, made by :func:`run_study` and by ``samm optimize`` before it
    creates anything.

    Parameters
    ----------
    study : Study
    convergence_step : float, str or None
        The handle step of a second sweep: a positive number (or its text) other than
        ``workspace.h_step``; ``"auto"``: ``workspace.final_h_step``, or half the sweep step
        when the two are equal. Only for a grid study.
    baseline : path-like or None
        A grid run for a search to be measured against; only with ``design.strategy =
        "nsga2"`` or ``"nsga3"``, and of the study's mechanism, unit and sweep step.

    Returns
    -------
    float or None
        The second sweep step (None: no second sweep).

    Raises
    ------
    ConfigError
        Naming ``convergence_step`` or ``baseline`` and the value.
    RunDirectoryError
        If ``baseline`` holds no run (its manifest is missing or damaged).

    Examples
    --------
    >>> from samm.study import load_study
    >>> check_run_options(load_study(), convergence_step="auto")  # the final step
    0.3
    >>> check_run_options(load_study(), convergence_step=0)
    Traceback (most recent call last):
    ...
    samm.errors.ConfigError: convergence_step = 0: must be a positive handle step
    """
    ws = study.workspace
    step = None
    if convergence_step == "auto":
        step = ws.final_h_step if ws.final_h_step != ws.h_step else ws.h_step / 2
    elif convergence_step is not None:
        try:
            step = (math.nan if isinstance(convergence_step, bool)
                    else float(convergence_step))
        except (TypeError, ValueError):
            step = math.nan
        if not (math.isfinite(step) and step > 0):
            raise ConfigError("convergence_step", convergence_step,
                              "must be a positive handle step")
        if step == ws.h_step:
            raise ConfigError("convergence_step", convergence_step, "equals the sweep step"
                              " (workspace.h_step); nothing to compare")
    if study.search.strategy == "grid":
        if baseline is not None:
            raise ConfigError("baseline", str(baseline), 'needs design.strategy = "nsga2" or'
                              ' "nsga3" (a search to compare with the grid)')
    elif convergence_step is not None:
        raise ConfigError("convergence_step", convergence_step, "a grid study's check; not"
                          f' with design.strategy = "{study.search.strategy}"')
    if baseline is not None and study.search.strategy != "grid":
        _check_baseline(study, baseline)
    return step


def baseline_study(baseline):
    """The study of the run directory ``baseline``, from its checked manifest
    (RunDirectoryError where it holds no run)."""
    from ..io.store import read_manifest
    from ..study import study_from_tables

    return study_from_tables(read_manifest(baseline)["study"])


def _check_baseline(study, baseline) -> None:
    """A search's baseline is a grid run of the same mechanism, unit and sweep step (else its
    front's hypervolume measures something else: another device, other lengths, other point
    counts). A directory that holds no run is the store's RunDirectoryError (an I/O error)."""
    base = baseline_study(baseline)
    problems = []
    if base.search.strategy != "grid":
        problems.append(f'is a {base.search.strategy} search, not a grid run')
    if base.mechanism.type != study.mechanism.type:
        problems.append(f"is a run of the {base.mechanism.type}; this study's mechanism is the"
                        f" {study.mechanism.type}")
    if base.unit != study.unit:
        problems.append(f"is in {base.unit}; this study is in {study.unit}")
    if base.workspace.h_step != study.workspace.h_step:
        problems.append(f"was swept at workspace.h_step = {base.workspace.h_step:g}; this study"
                        f" at {study.workspace.h_step:g} (areas in points would not compare)")
    if problems:
        raise ConfigError("baseline", str(baseline), "; ".join(problems))
