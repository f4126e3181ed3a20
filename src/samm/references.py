"""Published studies a study may declare as its reference (``reference = "NAME"`` in a study file).

A study that declares a reference is compared with it: the report puts the reference's published
counts, timings and handle steps beside the run's, and ``samm optimize`` prints the published
counts under its own. A study that declares none (the default) is compared with nothing: a
thesis's numbers mean something only beside the thesis's own study.

This module holds data only and imports nothing of samm's, so that every layer may read it.

References
----------
.. [1] W. K. Harris, "Optimal Design of a Planar 3-RPR Haptic Interface Based on
   Manipulability", MSc thesis, Brigham Young University, 2010.

Examples
--------
>>> ref = reference("harris2010")
>>> ref.counts["pareto"], ref.counts["smart"]
(72, 8)
>>> reference_names()
('harris2010',)
"""

from __future__ import annotations

from dataclasses import dataclass, field
from types import MappingProxyType

__all__ = ["REFERENCES", "Reference", "reference", "reference_names"]


@dataclass(frozen=True, kw_only=True)
class Reference:
    """What a published study reports about its own run.

    Attributes
    ----------
    name : str
        The key a study file gives as ``reference``.
    kind : str
        What it is, for "the thesis's Table 4-5": ``"thesis"``, ``"paper"``, ...
    label : str
        A short name for column headers, e.g. ``"thesis (Harris 2010)"``.
    citation : str
        The full citation.
    counts : mapping of str to int
        Candidates left at each stage, keyed as ``summary.json``'s ``counts``: ``designs``,
        ``workspaces``, ``post_threshold``, ``pareto``, ``smart``.
    total_s : float
        The whole study's reported wall time, in seconds.
    machine : str
        What it ran on.
    sweep_step, final_step : float
        Its handle grid steps, in its length unit.
    unit : str
        Its length unit.
    tables : mapping of str to str
        Where it tabulates each thing samm reports: ``counts``, ``final`` (characteristics at the
        final step), ``scores`` (ratios to the best, trade-off scores), ``areas`` (physical
        areas), ``bases`` (base joints), ``pareto_plots``, ``surfaces`` (each kept design's
        manipulability surface) and ``devices`` (each kept design drawn).
    notes : tuple of str
        What a reader must know before comparing (each a sentence).
    preset : str or None
        The built-in preset that is its study, to tell a user how their study differs from it.
    mechanism : str
        The ``type`` of the mechanism it studies: only a study of that mechanism may declare it
        (its counts mean nothing beside another mechanism's).
    """

    name: str
    kind: str = "reference"
    label: str
    citation: str
    counts: MappingProxyType
    total_s: float
    machine: str
    sweep_step: float
    final_step: float
    unit: str
    tables: MappingProxyType = field(default_factory=lambda: MappingProxyType({}))
    notes: tuple[str, ...] = ()
    preset: str | None = None
    mechanism: str = "rpr3"

    def to_dict(self) -> dict:
        """The reference as JSON-ready data (for ``summary.json``)."""
        return {"name": self.name, "kind": self.kind, "label": self.label,
                "citation": self.citation, "counts": dict(self.counts),
                "total_s": self.total_s, "machine": self.machine,
                "sweep_step": self.sweep_step, "final_step": self.final_step,
                "unit": self.unit, "tables": dict(self.tables), "notes": list(self.notes),
                "preset": self.preset}


REFERENCES = MappingProxyType({
    "harris2010": Reference(
        name="harris2010",
        kind="thesis",
        label="thesis (Harris 2010)",
        citation=("W. K. Harris, Optimal Design of a Planar 3-RPR Haptic Interface Based on"
                  " Manipulability, MSc thesis, Brigham Young University, 2010"),
        counts=MappingProxyType({"designs": 6657, "workspaces": 21520, "post_threshold": 601,
                                 "pareto": 72, "smart": 8}),
        total_s=8 * 3600.0,
        machine="Mathematica on a 2.4 GHz Core 2 Duo",
        preset="harris2010",
        sweep_step=1.76,
        final_step=0.30,
        unit="in",
        tables=MappingProxyType({
            "counts": "Table 4-3",
            "pareto_plots": "Figure 4-1",
            "surfaces": "Table 4-4",
            "devices": "Table 4-8",
            "final": "Table 4-5",
            "scores": "Table 4-6",
            "areas": "Table 4-7",
            "bases": "Table 4-9",
        }),
        notes=(
            "Its 21,520 candidate workspaces cannot be rebuilt from the text under any reading"
            " of its steps (every reading gives 3,000 to 5,000); the later stages are close to"
            " what its study gives here (docs/method.md §2.6). Compare with them; they are not"
            " targets to tune to.",
            "Its Table 4-7 converts points to in² inconsistently with its own 0.30 in grid,"
            " on which a point covers 0.09 in²; likewise its area threshold, stated as 24 in²,"
            " is 192 points = 17.28 in² on that grid (docs/method.md §2.5). Compare the point"
            " counts λ with its Table 4-5 rather than its in² figures; samm's areas are λ·s².",
        ),
    ),
})
"""The known references, by name."""


def reference_names() -> tuple[str, ...]:
    """Names a study may give as ``reference``."""
    return tuple(REFERENCES)


def reference(name: str) -> Reference:
    """The reference called ``name``.

    Raises
    ------
    KeyError
        If there is none of that name (the message names the known ones).
    """
    try:
        return REFERENCES[name]
    except KeyError:
        raise KeyError(f"no reference {name!r} (known: {', '.join(REFERENCES)})") from None
