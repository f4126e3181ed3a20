"""The characteristics of a workspace, in one registry: the single source of their names, types,
dimensions, symbols, labels and definitions.

Everything that lists characteristics reads :data:`CHARACTERISTICS`: the fields of
:class:`samm.workspaces.Workspaces` (in this order, with these dtypes), the row layout of the
characterization kernel (:data:`COL` names its column indices), the candidate table's columns
and dtypes (:mod:`samm.sweep.engine`), the command line's headers, the report's labels and the
explorer's (sent by its server). A new characteristic is one entry here plus the kernel and
reference code that compute it. The summaries of the extra per-pose map layers
(:mod:`samm.maps.layers`: ``conditioning``, ...) are :data:`LAYER_CHARACTERISTICS`, made by
:func:`layer_summaries` from each layer's registry entry: a new layer gets its
``<layer>_min`` and ``<layer>_mean`` here, with their units and labels, and with them its place
in selection, tables, the report and the explorer, without an edit to this module.

A characteristic's *dimension* is a power of the study's length unit (``unit`` of the study
file: area is a length², a centroid a length, compactness dimensionless), a count of grid
points, or a power of the mechanism's manipulability ω (the mapped quantity, method.md §2.11;
the thesis's det J for the 3-RPR, hence the column names ``det_j``), whose own dimension the
mechanism states as ``det_j_length_power`` (a length for the 3-RPR, 3-RRR and 3-PRR; a length²
for the five-bar and the serial 2R arm, ω = det J = a1·a2·sin θ2). :class:`Units` turns
dimensions into unit strings and labels for one study.

Examples
--------
>>> CHARACTERISTICS[2].name, CHARACTERISTICS[2].symbol, CHARACTERISTICS[2].dtype
('area_points', 'λ', 'int64')
>>> units = Units("mm", det_j_length_power=1)
>>> units.of("area"), units.of("mean"), units.of("area_points"), units.of("compactness")
('mm²', 'mm', 'pts', '')
>>> units.label("mean", "max")
'mean |ω| (mm; higher is better)'
>>> COL.area, N_COLUMNS
(3, 18)
"""

from __future__ import annotations

import dataclasses
import json
from collections import namedtuple
from collections.abc import Iterable, Mapping
from dataclasses import dataclass
from types import MappingProxyType

from .._units import DEFAULT_UNIT, force_unit, power_unit
from ..maps.layers import (
    ALL_LAYERS,
    HAPTIC_LAYERS,
    check_layer_names,
    extra_layers,
    kernel_layer_names,
)

# The kernels read COL (named column indices) as compile-time constants: samm._jit's cache
# stamp covers this module (marker: __kernel_constants__).
__kernel_constants__ = True

__all__ = [
    "AREA",
    "CHARACTERISTICS",
    "COL",
    "COLUMNS",
    "COUNT",
    "DET_J",
    "DIMENSIONLESS",
    "KEPT_CHARACTERISTICS",
    "KEPT_NAMES",
    "KERNEL_STATISTICS",
    "LAYER_CHARACTERISTICS",
    "LAYER_STATISTICS",
    "LENGTH",
    "MORE_LAYER_CHARACTERISTICS",
    "N_COLUMNS",
    "TABLES",
    "TABLE_CHARACTERISTICS",
    "Characteristic",
    "Dimension",
    "Units",
    "by_name",
    "layer_characteristics",
    "layer_columns",
    "layer_kernel_offsets",
    "layer_kernel_width",
    "layer_summaries",
    "layers_in",
    "table_columns",
]


@dataclass(frozen=True)
class Dimension:
    """The physical dimension of a characteristic.

    Attributes
    ----------
    length : int
        Power of the study's length unit.
    det_j : int
        Power of the mechanism's det J (itself length^``det_j_length_power``).
    count : bool
        A number of grid points (unit "pts"); ``length`` and ``det_j`` are then 0.
    force : int
        Power of force (N, :data:`samm._units.FORCE_UNIT`): a force layer's summaries.
    mass : int
        Power of mass (kg, :data:`samm._units.MASS_UNIT`): the apparent mass's summaries.

    A map layer states its dimension as a plain length power
    (:attr:`samm.maps.layers.Layer.dimension`); :meth:`of_layer` turns it into one.
    """

    length: int = 0
    det_j: int = 0
    count: bool = False
    force: int = 0
    mass: int = 0

    def length_power(self, det_j_length_power: int) -> int:
        """The total power of the length unit, given the mechanism's det J dimension."""
        return self.length + self.det_j * det_j_length_power

    def unit(self, length_unit: str, det_j_length_power: int) -> str:
        """The unit string: 'pts' for a count, '' when dimensionless, e.g. 'in²' otherwise."""
        if self.count:
            return "pts"
        return force_unit(length_unit, self.length_power(det_j_length_power), self.force,
                          self.mass)

    @classmethod
    def of_layer(cls, power: int, force: int = 0) -> Dimension:
        """The dimension of a map layer whose unit is the study's length unit to ``power``
        (:attr:`samm.maps.layers.Layer.dimension`), times force (N) to ``force``
        (:attr:`samm.maps.layers.Layer.force`)."""
        return cls(length=int(power), force=int(force))

    def describe(self) -> str:
        """The dimension in words, e.g. 'length^2', 'det J', 'count', 'dimensionless'."""
        if self.count:
            return "count"
        parts = []
        if self.mass:
            parts.append("mass" if self.mass == 1 else f"mass^{self.mass}")
        if self.force:
            parts.append("force" if self.force == 1 else f"force^{self.force}")
        if self.length:
            parts.append("length" if self.length == 1 else f"length^{self.length}")
        if self.det_j:
            parts.append("det J" if self.det_j == 1 else f"det J^{self.det_j}")
        return "·".join(parts) or "dimensionless"


DIMENSIONLESS = Dimension()
LENGTH = Dimension(length=1)
AREA = Dimension(length=2)
COUNT = Dimension(count=True)
DET_J = Dimension(det_j=1)

_DTYPES = ("int8", "int32", "int64", "float64")
TABLES = ("workspaces", "ranked")
"""The printed tables a characteristic can be a column of (:attr:`Characteristic.tables`)."""


@dataclass(frozen=True)
class Characteristic:
    """One characteristic of a workspace.

    Attributes
    ----------
    name : str
        Its field of :class:`samm.workspaces.Workspaces` and column of the candidate table.
    dtype : str
        NumPy dtype of the Workspaces field: ``"int8"``, ``"int32"``, ``"int64"`` or
        ``"float64"``. The candidate table stores integers as int64 (:attr:`table_dtype`).
    dimension : Dimension
    symbol : str
        The thesis's symbol (λ, ρ, ζ, ω̄, σ, …), or ''.
    label : str
        Words for an axis or a table header, without the unit ("compactness ζ = ρ²/λ").
    short : str
        A header of at most 9 characters for narrow tables ("compact").
    doc : str
        Its definition.
    in_table : bool
        Whether it is a column of the candidate table (the label is not: a candidate's
        ``workspace`` column ranks it within its design instead).
    layer : str or None
        For a summary of a map layer (:func:`layer_summaries`), the layer's name (``"det_j"``
        for ``mean``, ``"conditioning"`` for the entries of :data:`LAYER_CHARACTERISTICS`);
        None otherwise.
    statistic : str or None
        For a layer summary, which statistic (``"min"``, ``"mean"``, ...).
    tables : tuple of str
        The printed tables that show it as a column (:data:`TABLES`): ``"workspaces"``, the
        table of one design's workspaces (``samm evaluate``); ``"ranked"``, the ranked designs
        (``samm optimize``). A layer's summaries are in both (:func:`table_columns`).
    format : str
        Its cell's format spec in a table of significant digits (``"workspaces"``); '' (the
        default) derives it from the dtype: ``d`` for integers, ``.4g`` for floats.
    rank_format : str
        Its cell's format spec, with the column's least width, in a table of fixed decimals
        (``"ranked"``); '' derives it from the dtype: ``7d`` for integers, ``7.4f`` for floats.
    """

    name: str
    dtype: str
    dimension: Dimension
    symbol: str
    label: str
    short: str
    doc: str
    in_table: bool = True
    layer: str | None = None
    statistic: str | None = None
    tables: tuple[str, ...] = ()
    format: str = ""
    rank_format: str = ""

    def __post_init__(self):
        if self.dtype not in _DTYPES:
            raise ValueError(f"Characteristic {self.name!r}: dtype = {self.dtype!r}: must be one"
                             f" of {', '.join(_DTYPES)}")
        if len(self.short) > 9:
            raise ValueError(f"Characteristic {self.name!r}: short = {self.short!r}: at most 9"
                             " characters")
        unknown = [t for t in self.tables if t not in TABLES]
        if unknown:
            raise ValueError(f"Characteristic {self.name!r}: tables = {self.tables!r}: "
                             f"{unknown[0]!r} is not one of {', '.join(TABLES)}")

    @property
    def cell_format(self) -> str:
        """The format spec of its cell in a table of significant digits: :attr:`format`, else
        ``d`` for an integer, ``.4g`` for a float."""
        return self.format or ("d" if self.is_integer else ".4g")

    @property
    def rank_cell_format(self) -> str:
        """The format spec (with least width) of its cell in a ranked table: :attr:`rank_format`,
        else ``7d`` for an integer, ``7.4f`` for a float."""
        return self.rank_format or ("7d" if self.is_integer else "7.4f")

    @property
    def is_integer(self) -> bool:
        """True for an integer-valued characteristic."""
        return self.dtype != "float64"

    @property
    def table_dtype(self) -> str:
        """Its dtype in the candidate table: int64 for integers, float64 otherwise."""
        return "int64" if self.is_integer else "float64"

    def to_dict(self, units: Units | None = None) -> dict[str, object]:
        """A JSON-ready description; with ``units``, its unit and full label for that study."""
        out: dict[str, object] = {
            "name": self.name, "dtype": self.table_dtype, "dimension": self.dimension.describe(),
            "symbol": self.symbol, "label": self.label, "short": self.short, "doc": self.doc,
        }
        if self.layer is not None:
            out["layer"], out["statistic"] = self.layer, self.statistic
        if units is not None:
            out["unit"] = units.of(self.name)
            out["axis_label"] = units.label(self.name)
            out["header"] = units.header(self.name)
        return out


_STATS = {
    "mean": ("mean {q}", "Mean of {q} over its points."),
    "std": ("std of {q}", "Population standard deviation of {q} over its points."),
    "median": ("median {q}", "Median of {q} over its points."),
    "min": ("min {q}", "Smallest {q} over its points."),
    "max": ("max {q}", "Largest {q} over its points."),
    "area": ("area where {q} ≥ 1", "Area of its points where {q} is at least 1 (the wrench"
             " margin: its wrench-feasible area, where the required wrench is available at"
             " every orientation)."),
    "p05": ("5th percentile of {q}", "5th percentile of {q} over its points (linear"
            " interpolation, NumPy's default): 95% of the points have at least this much."),
}


def layer_summaries(layer: str, *, quantity: str, dimension: Dimension,
                    stats: Iterable[str] = ("mean", "std", "median"),
                    names: Mapping[str, str] | None = None,
                    symbols: Mapping[str, str] | None = None,
                    shorts: Mapping[str, str] | None = None,
                    note: str = "",
                    tables: Mapping[str, tuple[str, ...]] | None = None
                    ) -> tuple[Characteristic, ...]:
    """The characteristics summarizing one per-pose map layer over a workspace's points.

    Parameters
    ----------
    layer : str
        The layer's name (``"det_j"``, ``"inv_cond"``, …); the characteristics are named
        ``{layer}_{stat}`` unless ``names`` says otherwise.
    quantity : str
        The summarized quantity in words, for labels (``"|ω|"``, the manipulability).
    dimension : Dimension
        The layer's dimension (every statistic of :data:`_STATS` keeps it).
    stats : iterable of str
        Which statistics, in order: ``mean``, ``std``, ``median``, ``min``, ``max``.
    names, symbols, shorts : mapping of str to str, optional
        Per statistic: its characteristic's name, symbol and short header.
    note : str, optional
        A sentence appended to every definition (what the layer is).
    tables : mapping of str to tuple of str, optional
        Per statistic: the printed tables that show it (:attr:`Characteristic.tables`);
        default every one of :data:`TABLES`.

    Returns
    -------
    tuple of Characteristic
        float64 characteristics (their ``layer`` is ``layer``, their ``statistic`` the
        statistic), for :data:`CHARACTERISTICS` or :data:`LAYER_CHARACTERISTICS`.

    Examples
    --------
    >>> [c.name for c in layer_summaries("inv_cond", quantity="1/κ", dimension=DIMENSIONLESS,
    ...                                  stats=("min", "mean"))]
    ['inv_cond_min', 'inv_cond_mean']
    """
    names, symbols, shorts = dict(names or {}), dict(symbols or {}), dict(shorts or {})
    tables = dict(tables or {})
    out = []
    for stat in stats:
        if stat not in _STATS:
            raise ValueError(f"stats: {stat!r} is not one of {', '.join(_STATS)}")
        label, doc = _STATS[stat]
        name = names.get(stat, f"{layer}_{stat}")
        out.append(Characteristic(name=name, dtype="float64", dimension=dimension,
                                  symbol=symbols.get(stat, ""), label=label.format(q=quantity),
                                  short=shorts.get(stat, name[:9]),
                                  doc=" ".join(filter(None, (doc.format(q=f"``{quantity}``"),
                                                             note))),
                                  layer=layer, statistic=stat,
                                  tables=tuple(tables.get(stat, TABLES))))
    return tuple(out)


# --------------------------------------------------------------------------------------------
# The registry: the order is that of the Workspaces fields and of the kernel's rows.
# --------------------------------------------------------------------------------------------
def _c(name, dtype, dimension, symbol, label, short, doc, in_table=True, *, tables=(),
       format="", rank_format=""):
    return Characteristic(name, dtype, dimension, symbol, label, short, doc, in_table,
                          tables=tables, format=format, rank_format=rank_format)


_W = ("workspaces",)  # the table of one design's workspaces only


_F = "float64"
CHARACTERISTICS: tuple[Characteristic, ...] = (
    _c("label", "int32", DIMENSIONLESS, "", "label", "label",
       "The workspace's label in the array returned by :func:`samm.workspaces.label` (1 to k).",
       in_table=False),
    _c("sign", "int8", DIMENSIONLESS, "", "sign", "sign",
       "+1 for a workspace of positive values, -1 for one of negative values.", tables=_W,
       format="+d"),
    _c("area_points", "int64", COUNT, "λ", "area λ", "area pts",
       "Area λ: the number of its grid points.", tables=_W),
    _c("area", _F, AREA, "λ·s²", "area λ·s²", "area", "Physical area λ·step².", tables=TABLES,
       rank_format="8.3f"),
    _c("perimeter_points", "int64", COUNT, "ρ", "perimeter ρ", "perim pts",
       "Perimeter ρ: the number of its points with at least one of their 4 neighbours outside"
       " the workspace (beyond the grid's edge, unusable, of the other sign or of another"
       " workspace).", tables=_W),
    _c("compactness", _F, DIMENSIONLESS, "ζ", "compactness ζ = ρ²/λ", "compact",
       "ζ = ρ²/λ (lower is rounder; a digital disc gives about 10).", tables=TABLES,
       rank_format="8.3f"),
    *layer_summaries("det_j", quantity="|ω|", dimension=DET_J,
                     names={"mean": "mean", "std": "std", "median": "median"},
                     symbols={"mean": "ω̄", "std": "σ", "median": "ω̃"},
                     shorts={"mean": "mean", "std": "std", "median": "median"},
                     tables={"median": _W}),
    _c("centroid_x", _F, LENGTH, "x̄", "centroid x", "centr x",
       "Mean of the physical x coordinates of its points."),
    _c("centroid_y", _F, LENGTH, "ȳ", "centroid y", "centr y",
       "Mean of the physical y coordinates of its points."),
    _c("x_min", _F, LENGTH, "", "x min", "x min", "Bounding box of its points: smallest x."),
    _c("x_max", _F, LENGTH, "", "x max", "x max", "Bounding box of its points: largest x."),
    _c("y_min", _F, LENGTH, "", "y min", "y min", "Bounding box of its points: smallest y."),
    _c("y_max", _F, LENGTH, "", "y max", "y max", "Bounding box of its points: largest y."),
    _c("inscribed_radius", _F, LENGTH, "r", "inscribed radius", "r inscr",
       "Radius of the largest disc centred on a grid point that stays inside the union of the"
       " workspace's cells (squares of side ``step`` centred on its points), to the grid's"
       " resolution: ``(d - 0.5)·step``, ``d`` being the largest distance, in grid units, from"
       " one of its points to the nearest grid point outside it (points beyond the grid's edge"
       " are outside). A one-point workspace has radius ``0.5·step``.", tables=_W),
    _c("inscribed_x", _F, LENGTH, "", "inscribed disc x", "inscr x",
       "Physical x of the disc's centre: the first point, in row-major order, achieving ``d``."),
    _c("inscribed_y", _F, LENGTH, "", "inscribed disc y", "inscr y",
       "Physical y of the disc's centre (see ``inscribed_x``)."),
)
"""Every characteristic, in the order of the Workspaces fields and of the kernel's rows."""

COLUMNS: tuple[str, ...] = tuple(c.name for c in CHARACTERISTICS)
"""Their names, in order."""
N_COLUMNS = len(COLUMNS)
TABLE_CHARACTERISTICS: tuple[Characteristic, ...] = tuple(c for c in CHARACTERISTICS
                                                          if c.in_table)
"""The characteristics that are columns of the candidate table, in order."""

# --------------------------------------------------------------------------------------------
# The summaries of the extra map layers (samm.maps.layers): columns of the candidate table
# after TABLE_CHARACTERISTICS when a study asks for the layer (``[workspace] layers``).
# --------------------------------------------------------------------------------------------
LAYER_STATISTICS: tuple[str, ...] = ("min", "mean")
"""The summaries of every extra layer over a workspace, in column order (a layer may add more:
:attr:`samm.maps.layers.Layer.statistics`)."""

KERNEL_STATISTICS: tuple[str, ...] = ("min", "mean", "p05", "area")
"""The summaries the kernel computes for every layer, in its column order
(:func:`samm.workspaces.layers._layer_summary_kernel`); a layer's characteristics are those of
its :attr:`~samm.maps.layers.Layer.statistics` (issue 15: ``p05``, the 5th percentile over the
workspace's points, for the force layers)."""


def _layer_entries(name: str) -> tuple[Characteristic, ...]:
    layer = ALL_LAYERS[name]
    out = []
    for s in layer.statistics:  # the area statistic is an area, whatever the layer's unit
        out += layer_summaries(
            name, quantity=layer.label,
            dimension=AREA if s == "area" else Dimension.of_layer(layer.dimension, layer.force),
            stats=(s,), symbols={s: f"{s} {layer.symbol}"},
            shorts={s: f"{layer.symbol} {s}"[:9]},
            note=f"The layer {name!r} is the {layer.reduce} over the orientations at each"
                 f" location of: {layer.doc}")
    return tuple(out)


def _haptic_entries(name: str) -> tuple[Characteristic, ...]:
    """The summaries of haptic layer ``name`` (issue 28; :mod:`samm.workspaces.haptic`):
    ``resolution`` and ``force_resolution`` their min, mean and max; ``inertia`` the smallest
    eigenvalue's min (``inertia_min``), the largest's mean and max, and the ratio's mean and
    max (``inertia_ratio_mean``, ``inertia_ratio_max``)."""
    layer = ALL_LAYERS[name]
    note = (f"The layer {name!r} (its own pass over the workspace's usable locations, method.md"
            f" §2.12) is, at each location, {layer.doc}")
    if name != "inertia":
        return _significant(layer_summaries(
            name, quantity=layer.label, dimension=Dimension.of_layer(layer.dimension, layer.force),
            stats=layer.statistics, symbols={s: f"{s} {layer.symbol}" for s in layer.statistics},
            shorts={s: f"{layer.symbol} {s}"[:9] for s in layer.statistics}, note=note))
    mass = Dimension(mass=1)
    out = (*layer_summaries(
        name, quantity="apparent mass, lightest direction", dimension=mass, stats=("min",),
        symbols={"min": "min Λ_min"}, shorts={"min": "Λmin min"}, note=note),
        *layer_summaries(
        name, quantity="apparent mass, heaviest direction", dimension=mass,
        stats=("mean", "max"), symbols={"mean": "mean Λ_max", "max": "max Λ_max"},
        shorts={"mean": "Λmax mean", "max": "Λmax max"}, note=note),
        *layer_summaries(
        "inertia_ratio", quantity="apparent-mass anisotropy Λ_max/Λ_min",
        dimension=DIMENSIONLESS, stats=("mean", "max"),
        symbols={"mean": "mean Λ ratio", "max": "max Λ ratio"},
        shorts={"mean": "Λ ratio m", "max": "Λ ratio x"}, note=note))
    return _significant(out)


def _significant(entries) -> tuple[Characteristic, ...]:
    """``entries`` printed with significant digits in the ranked table (the haptic figures'
    small numbers: a resolution of 1e-4 m is 0.0001 in 7.4f)."""
    return tuple(dataclasses.replace(c, rank_format="9.3g") for c in entries)


_LAYER_ENTRIES: Mapping[str, tuple[Characteristic, ...]] = MappingProxyType(
    {**{name: _layer_entries(name) for name in (*extra_layers(more=True), "clearance")},
     **{name: _haptic_entries(name) for name in HAPTIC_LAYERS}})
LAYER_CHARACTERISTICS: tuple[Characteristic, ...] = tuple(
    c for n in extra_layers() for c in _LAYER_ENTRIES[n] if c.statistic in LAYER_STATISTICS)
"""The min and mean of every extra map layer (``conditioning_min``, ``conditioning_mean``,
...), built from the layer registry's entries: a study's candidate table has those of its
layers, and :data:`MORE_LAYER_CHARACTERISTICS`' of them."""
MORE_LAYER_CHARACTERISTICS: tuple[Characteristic, ...] = tuple(
    c for entries in _LAYER_ENTRIES.values() for c in entries
    if c not in LAYER_CHARACTERISTICS)
"""The other summaries of layers (issue 15): ``force_p05``, and every summary of the moment
layers (``torque_min``, ``torque_mean``, ``torque_p05``)."""


def layer_kernel_offsets(names: Iterable[str]) -> tuple[int, ...]:
    """The kernel column (after the N_COLUMNS characteristics) of each characteristic of
    :func:`layer_columns` ``(names)``: layer i's statistic s is at
    ``len(KERNEL_STATISTICS) i + KERNEL_STATISTICS.index(s)``."""
    names = kernel_layer_names(names)
    return tuple(len(KERNEL_STATISTICS) * i + KERNEL_STATISTICS.index(c.statistic)
                 for i, n in enumerate(names) for c in _LAYER_ENTRIES[n])


def layer_kernel_width(names: Iterable[str]) -> int:
    """The kernel's columns for layers ``names``: every :data:`KERNEL_STATISTICS` of each
    (the haptic layers, which their own pass computes, have none)."""
    return len(KERNEL_STATISTICS) * len(kernel_layer_names(names))


def layer_characteristics(names: Iterable[str] | None = None) -> tuple[Characteristic, ...]:
    """The characteristics summarizing extra layers ``names`` (every extra layer by default),
    in column order.

    Raises
    ------
    ConfigError
        For an unknown layer, the primary one, or one named twice (key ``layers``).

    Examples
    --------
    >>> [(c.name, c.short) for c in layer_characteristics(["conditioning"])]
    [('conditioning_min', '1/κ min'), ('conditioning_mean', '1/κ mean')]
    >>> [c.name for c in layer_characteristics(["force"])]
    ['force_min', 'force_mean', 'force_p05']
    """
    names = extra_layers() if names is None else check_layer_names(names)
    return tuple(c for n in names for c in _LAYER_ENTRIES[n])


def layer_columns(names: Iterable[str]) -> tuple[str, ...]:
    """The characteristic names of extra layers ``names``, in column order
    (``conditioning`` -> ``conditioning_min``, ``conditioning_mean``; ``force`` adds
    ``force_p05``)."""
    return tuple(c.name for c in layer_characteristics(names))


def layers_in(names: Iterable[str]) -> tuple[str, ...]:
    """The extra layers whose summaries are all among ``names`` (a table's columns), in
    registry order: the layers a candidate table was swept with.

    Examples
    --------
    >>> layers_in(["area", "conditioning_min", "conditioning_mean"]), layers_in(["area"])
    (('conditioning',), ())
    """
    names = set(names)
    return tuple(n for n, entries in _LAYER_ENTRIES.items()
                 if all(c.name in names for c in entries))


def table_columns(table: str, layers: Iterable[str] = ()) -> tuple[Characteristic, ...]:
    """The columns of printed table ``table`` (one of :data:`TABLES`), in order: the
    characteristics it shows (:attr:`Characteristic.tables`), then those of the summaries of
    extra layers ``layers`` (a study's ``workspace.layers``) that it shows.

    Examples
    --------
    >>> [c.name for c in table_columns("ranked", ["conditioning"])]
    ['area', 'compactness', 'mean', 'std', 'conditioning_min', 'conditioning_mean']
    >>> [c.cell_format for c in table_columns("workspaces")][:3]
    ['+d', 'd', '.4g']
    """
    if table not in TABLES:
        raise ValueError(f"table = {table!r}: must be one of {', '.join(TABLES)}")
    return tuple(c for c in (*CHARACTERISTICS, *layer_characteristics(layers))
                 if table in c.tables)


# --------------------------------------------------------------------------------------------
# Characteristics of the kept designs only (computed after selection, on the final map): not
# columns of the candidate table; a threshold on one is checked on the kept designs' final
# workspaces (samm.runs), like the final re-check of the other thresholds.
# --------------------------------------------------------------------------------------------
KEPT_CHARACTERISTICS: tuple[Characteristic, ...] = (
    Characteristic(
        "uniqueness", "float64", DIMENSIONLESS, "", "uniqueness (fraction of unique poses)",
        "unique",
        "The fraction of the workspace's usable poses whose actuator values have no other"
        " assembly mode in the same workspace (samm.analysis.uniqueness): 1 for a uniqueness"
        " domain. Computed for the kept designs, on their final workspaces.",
        in_table=False),
)
"""Characteristics computed for the kept designs only, after selection (``uniqueness``)."""
KEPT_NAMES: tuple[str, ...] = tuple(c.name for c in KEPT_CHARACTERISTICS)

_BY_NAME = {c.name: c for c in (*CHARACTERISTICS, *LAYER_CHARACTERISTICS,
                                *MORE_LAYER_CHARACTERISTICS, *KEPT_CHARACTERISTICS)}
_N_NAMES = (N_COLUMNS + len(LAYER_CHARACTERISTICS) + len(MORE_LAYER_CHARACTERISTICS)
            + len(KEPT_CHARACTERISTICS))
if len(_BY_NAME) != _N_NAMES:  # pragma: no cover
    raise RuntimeError(f"characteristics: repeated names in {COLUMNS} and the layers'")

Columns = namedtuple("Columns", COLUMNS)
"""The type of :data:`COL` (a module attribute, so that a kernel reading COL pickles it by
name: the on-disk cache key of a kernel calling such a kernel stays the same across
processes; see :func:`samm._jit._named`)."""
COL = Columns(*range(N_COLUMNS))
"""The column index of each characteristic in the kernel's rows: ``COL.area`` is 3."""


def by_name(name: str) -> Characteristic:
    """The characteristic called ``name``.

    Raises
    ------
    KeyError
        Naming the unknown name and the known ones.
    """
    try:
        return _BY_NAME[name]
    except KeyError:
        raise KeyError(f"unknown characteristic {name!r} (known: {', '.join(_BY_NAME)})"
                       ) from None


# --------------------------------------------------------------------------------------------
# Units of one study
# --------------------------------------------------------------------------------------------
_BETTER = {"max": "higher is better", "min": "lower is better"}


@dataclass(frozen=True)
class Units:
    """The units of one study: its length unit and its mechanism's det J dimension.

    Parameters
    ----------
    length : str
        The study's length unit (``"in"``, ``"mm"``, …).
    det_j_length_power : int
        det J of the study's mechanism is a length^this (1 for the 3-RPR, 2 for the serial 2R).
    """

    length: str = DEFAULT_UNIT
    det_j_length_power: int = 1

    @classmethod
    def of_study(cls, study) -> Units:
        """The units of a :class:`samm.study.Study` (its ``unit`` and its mechanism)."""
        return cls(study.unit, study.mechanism.det_j_length_power)

    @property
    def det_j(self) -> str:
        """The unit of det J ('in', 'mm²', …)."""
        return power_unit(self.length, self.det_j_length_power)

    @property
    def area(self) -> str:
        """The unit of an area ('in²')."""
        return power_unit(self.length, 2)

    def of(self, name: str) -> str:
        """The unit of characteristic ``name`` ('' when dimensionless, 'pts' for counts).

        A name the registry does not know (a design variable, say) has no unit here: ''.
        """
        c = self._known(name)
        return c.dimension.unit(self.length, self.det_j_length_power) if c is not None else ""

    def _known(self, name: str) -> Characteristic | None:
        """The characteristic called ``name`` in the registry these units read (None for a
        name it does not know); :class:`~samm.workspaces.spatial.characteristics.SpatialUnits`
        reads the 3-D one."""
        return _BY_NAME.get(name)

    def label(self, name: str, direction: str | None = None) -> str:
        """An axis label with its unit, e.g. ``mean |ω| (in)``, and which way is better."""
        c = self._known(name)
        label = c.label if c is not None else name
        parts = [u] if (u := self.of(name)) else []
        if direction in _BETTER:
            parts.append(_BETTER[direction])
        return f"{label} ({'; '.join(parts)})" if parts else label

    def header(self, name: str) -> str:
        """A short table header with its unit, e.g. ``area (in²)``; counts keep their words."""
        c = self._known(name)
        if c is None:
            by_name(name)  # the KeyError naming the known ones
        u = self.of(name)
        return f"{c.short} ({u})" if u and not c.dimension.count else c.short

    def table(self, layers: Iterable[str] = ()) -> dict[str, dict[str, object]]:
        """``{name: description}`` of every characteristic, then of the summaries of extra
        layers ``layers`` (a study's ``workspace.layers``), for JSON (the explorer's labels)."""
        return {c.name: c.to_dict(self)
                for c in (*CHARACTERISTICS, *layer_characteristics(layers))}

    def table_metadata(self, names: Iterable[str]) -> dict[str, str]:
        """Key-value metadata for a table of columns ``names`` (Parquet): ``samm.unit``, the
        study's length unit, and ``samm.units``, the JSON ``{column: unit}`` of its
        characteristic columns (see :meth:`column_units`)."""
        return {"samm.unit": self.length,
                "samm.units": json.dumps(self.column_units(names), ensure_ascii=False)}

    def column_units(self, names: Iterable[str]) -> dict[str, str]:
        """``{column: unit}`` for the characteristic columns among ``names``, ``final_``
        characteristics included (for a table's metadata)."""
        out = {}
        for name in names:
            base = name[len("final_"):] if name.startswith("final_") else name
            if self._known(base) is not None:
                out[name] = self.of(base)
        return out
