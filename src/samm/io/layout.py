"""The names of a run directory's files and folders: the one place that spells them.

A study's run directory (``samm optimize --out DIR``) holds:

``manifest.json`` (:data:`MANIFEST`)
    The run store's manifest (:mod:`samm.io.store`): the study, its hash, the finished chunks.
``parts/`` (:data:`PARTS`), ``parts/chunk-000123.parquet`` (:func:`part_name`)
    One Parquet file per finished chunk of the sweep.
``candidates.parquet``, ``pareto.parquet``, ``smart.parquet`` (:data:`TABLES`)
    The candidate table, its Pareto-optimal rows, the ranked re-mapped reduced set.
``summary.json`` (:data:`SUMMARY`)
    The study's summary (:class:`samm.io.summary.RunSummary`).
``final/`` (:data:`FINAL`), ``final/design-ID.npz``
    Each kept design's final map and workspaces, as the final stage computed them
    (:mod:`samm.analysis.stored`), read by ``samm export`` and ``samm datasheet``.
``report.html`` (:data:`REPORT`), ``figures/`` (:data:`FIGURES`) and its
``figures/.samm-figures.json`` (:data:`FIGURE_MANIFEST`)
    The report (``samm report``) and its figures.
``convergence/`` (:data:`CONVERGENCE`)
    With ``--convergence STEP``: the same study swept at a second step, a run directory of its
    own.
``.lock`` (:data:`LOCK`)
    Held by the process writing the run.

:class:`RunLayout` gives the paths of one run directory.

Examples
--------
>>> layout = RunLayout("results/demo")
>>> layout.manifest.as_posix(), layout.table("smart").name, layout.part(7).name
('results/demo/manifest.json', 'smart.parquet', 'chunk-000007.parquet')
"""

from __future__ import annotations

import os
from dataclasses import dataclass
from pathlib import Path
from types import MappingProxyType

__all__ = ["CANDIDATES", "CONVERGENCE", "FIGURES", "FIGURE_MANIFEST", "FINAL", "LOCK", "MANIFEST",
           "PARETO", "PARTS", "REPORT", "SMART", "SUMMARY", "TABLES", "RunLayout", "part_name"]

MANIFEST = "manifest.json"
"""The run store's manifest."""
SUMMARY = "summary.json"
"""The study's summary."""
CANDIDATES = "candidates.parquet"
"""The candidate table: every workspace of every design swept."""
PARETO = "pareto.parquet"
"""The Pareto-optimal candidates."""
SMART = "smart.parquet"
"""The reduced set, re-mapped at the final step and ranked."""
TABLES = MappingProxyType({"candidates": CANDIDATES, "pareto": PARETO, "smart": SMART})
"""The tables of a finished run, by name: their file names in the run directory."""
PARTS = "parts"
"""The folder of the sweep's Parquet parts, one per finished chunk."""
FINAL = "final"
"""The folder of the kept designs' final evaluations (:mod:`samm.analysis.stored`)."""
LOCK = ".lock"
"""The lock file held by the process that writes the run."""
REPORT = "report.html"
"""The report page."""
FIGURES = "figures"
"""The report's figures folder."""
FIGURE_MANIFEST = ".samm-figures.json"
"""The figures folder's own manifest (what the last report drew), inside :data:`FIGURES`."""
CONVERGENCE = "convergence"
"""The run directory of the second sweep (``--convergence STEP``), inside the run."""


def part_name(i: int) -> str:
    """The file name of chunk ``i``'s part (in :data:`PARTS`)."""
    return f"chunk-{i:06d}.parquet"


@dataclass(frozen=True)
class RunLayout:
    """The paths of one run directory's files.

    Parameters
    ----------
    root : str or os.PathLike
        The run directory.
    """

    root: Path

    def __init__(self, root: str | os.PathLike[str]):
        object.__setattr__(self, "root", Path(root))

    @property
    def manifest(self) -> Path:
        return self.root / MANIFEST

    @property
    def summary(self) -> Path:
        return self.root / SUMMARY

    @property
    def candidates(self) -> Path:
        return self.root / CANDIDATES

    @property
    def pareto(self) -> Path:
        return self.root / PARETO

    @property
    def smart(self) -> Path:
        return self.root / SMART

    @property
    def parts(self) -> Path:
        return self.root / PARTS

    @property
    def lock(self) -> Path:
        return self.root / LOCK

    @property
    def report(self) -> Path:
        return self.root / REPORT

    @property
    def figures(self) -> Path:
        return self.root / FIGURES

    @property
    def figure_manifest(self) -> Path:
        return self.root / FIGURES / FIGURE_MANIFEST

    @property
    def convergence(self) -> Path:
        """The second sweep's run directory (a run directory of its own)."""
        return self.root / CONVERGENCE

    def part(self, i: int) -> Path:
        """The part of chunk ``i``."""
        return self.root / PARTS / part_name(i)

    def table(self, name: str) -> Path:
        """The file of table ``name`` (one of :data:`TABLES`)."""
        if name not in TABLES:
            raise ValueError(f"no table {name!r} in a run; tables are {', '.join(TABLES)}")
        return self.root / TABLES[name]
