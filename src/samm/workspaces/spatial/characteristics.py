"""The characteristics of a 3-D workspace as the registry states them: name, dtype, dimension,
symbol, label, short header, definition and the printed tables that show each, and the units of
one spatial study (:class:`SpatialUnits`, the planar :class:`~samm.workspaces.characteristics.Units`
over this list).

The planar registry (:mod:`samm.workspaces.characteristics`) is the list of a planar map's
workspaces; this one is the list of the columns :func:`samm.workspaces.spatial.characterize3d`
writes (:data:`~samm.workspaces.spatial.COLUMNS3D`, the same order), so that the candidate
table of a spatial study, its ranked table, the command line and the report read their labels
and units here. Names shared with the planar list (``sign``, ``mean``, ``centroid_x``, ...)
mean the same thing in three dimensions; ``compactness`` is ζ = σ³/V² here (ρ²/λ in the
plane).

Examples
--------
>>> units = SpatialUnits("m", det_j_length_power=3)
>>> units.of("volume"), units.of("mean"), units.of("surface_points"), units.of("compactness")
('m³', 'm³', 'pts', '')
>>> units.header("inscribed_radius")
'sphere r (m)'
"""

from __future__ import annotations

from collections.abc import Iterable
from dataclasses import dataclass

from ..characteristics import (
    COUNT,
    DET_J,
    DIMENSIONLESS,
    LENGTH,
    Characteristic,
    Dimension,
    Units,
)
from ._columns import COLUMNS3D

__all__ = ["SPATIAL_CHARACTERISTICS", "SPATIAL_LAYER_CHARACTERISTICS",
           "SPATIAL_TABLE_CHARACTERISTICS", "SpatialUnits",
           "spatial_by_name", "spatial_layer_columns", "spatial_table_columns"]

VOLUME = Dimension(length=3)
_F = "float64"
_BOTH = ("workspaces", "ranked")
_W = ("workspaces",)


def _c(name, dtype, dimension, symbol, label, short, doc, *, tables=(), in_table=True,
       format="", rank_format=""):
    return Characteristic(name, dtype, dimension, symbol, label, short, doc, in_table,
                          tables=tables, format=format, rank_format=rank_format)


SPATIAL_CHARACTERISTICS: tuple[Characteristic, ...] = (
    _c("label", "int32", DIMENSIONLESS, "", "label", "label",
       "The workspace's label in the array returned by label3d (1 to k).", in_table=False),
    _c("sign", "int8", DIMENSIONLESS, "", "sign", "sign",
       "+1 for a workspace of positive ω, -1 for one of negative ω.", tables=_W,
       format="+d"),
    _c("volume_points", "int64", COUNT, "V", "volume V", "vol pts",
       "Volume V: the number of its grid points."),
    _c("volume", _F, VOLUME, "V·s³", "volume V·s³", "volume", "Physical volume V·step³.",
       tables=_BOTH, rank_format="10.4g"),
    _c("surface_points", "int64", COUNT, "σ", "surface σ", "surf pts",
       "Surface σ: the number of its points with at least one of their 6 face neighbours"
       " outside the workspace (beyond the grid's edge counts as outside)."),
    _c("compactness", _F, DIMENSIONLESS, "ζ", "compactness ζ = σ³/V²", "compact",
       "ζ = σ³/V² (count based, lower is rounder; a digital ball tends to about 65).",
       tables=_BOTH, rank_format="8.2f"),
    _c("mean", _F, DET_J, "ω̄", "mean |ω|", "mean", "Mean of |ω| over its points.",
       tables=_BOTH, rank_format="10.4g"),
    _c("std", _F, DET_J, "σ_ω", "std |ω|", "std",
       "Population standard deviation of |ω| over its points.", tables=_BOTH,
       rank_format="10.4g"),
    _c("median", _F, DET_J, "ω̃", "median |ω|", "median", "Median of |ω| over its points."),
    _c("min", _F, DET_J, "", "min |ω|", "min", "Smallest |ω| over its points."),
    _c("centroid_x", _F, LENGTH, "x̄", "centroid x", "centr x", "Mean x of its points."),
    _c("centroid_y", _F, LENGTH, "ȳ", "centroid y", "centr y", "Mean y of its points."),
    _c("centroid_z", _F, LENGTH, "z̄", "centroid z", "centr z", "Mean z of its points.",
       tables=_W),
    _c("x_min", _F, LENGTH, "", "x min", "x min", "Bounding box of its points: smallest x."),
    _c("x_max", _F, LENGTH, "", "x max", "x max", "Bounding box of its points: largest x."),
    _c("y_min", _F, LENGTH, "", "y min", "y min", "Bounding box of its points: smallest y."),
    _c("y_max", _F, LENGTH, "", "y max", "y max", "Bounding box of its points: largest y."),
    _c("z_min", _F, LENGTH, "", "z min", "z min", "Bounding box of its points: smallest z."),
    _c("z_max", _F, LENGTH, "", "z max", "z max", "Bounding box of its points: largest z."),
    _c("inscribed_radius", _F, LENGTH, "r", "inscribed sphere radius", "sphere r",
       "Radius of the largest sphere centred on a grid point inside the union of its cells"
       " (cubes of side step centred on its points): (d - 0.5)·step, d the largest distance,"
       " in steps, from one of its points to the nearest grid point outside it.", tables=_BOTH,
       rank_format="9.4g"),
    _c("inscribed_x", _F, LENGTH, "", "inscribed sphere x", "sphere x",
       "x of the sphere's centre: the first point, in C (z, y, x) order, achieving d."),
    _c("inscribed_y", _F, LENGTH, "", "inscribed sphere y", "sphere y",
       "y of the sphere's centre."),
    _c("inscribed_z", _F, LENGTH, "", "inscribed sphere z", "sphere z",
       "z of the sphere's centre."),
    _c("box_nx", "int64", COUNT, "", "inscribed box, x points", "box nx",
       "The largest inscribed axis-aligned box of cells: its points along x."),
    _c("box_ny", "int64", COUNT, "", "inscribed box, y points", "box ny",
       "The inscribed box's points along y."),
    _c("box_nz", "int64", COUNT, "", "inscribed box, z points", "box nz",
       "The inscribed box's points along z."),
    _c("box_size_x", _F, LENGTH, "", "inscribed box, x side", "box x",
       "The inscribed box's side along x, box_nx·step.", tables=_W),
    _c("box_size_y", _F, LENGTH, "", "inscribed box, y side", "box y",
       "The inscribed box's side along y.", tables=_W),
    _c("box_size_z", _F, LENGTH, "", "inscribed box, z side", "box z",
       "The inscribed box's side along z.", tables=_W),
    _c("box_volume", _F, VOLUME, "", "inscribed box volume", "box vol",
       "The inscribed box's volume, the largest of all-member blocks of cells."),
    _c("box_x", _F, LENGTH, "", "inscribed box centre x", "box cx", "x of the box's centre."),
    _c("box_y", _F, LENGTH, "", "inscribed box centre y", "box cy", "y of the box's centre."),
    _c("box_z", _F, LENGTH, "", "inscribed box centre z", "box cz", "z of the box's centre."),
)
"""Every characteristic of a 3-D workspace, in the order of :data:`COLUMNS3D`."""
if tuple(c.name for c in SPATIAL_CHARACTERISTICS) != COLUMNS3D:  # pragma: no cover
    raise RuntimeError("spatial characteristics: not the columns of characterize3d")

SPATIAL_TABLE_CHARACTERISTICS = tuple(c for c in SPATIAL_CHARACTERISTICS if c.in_table)
"""The characteristics that are columns of a spatial study's candidate table."""

SPATIAL_LAYER_CHARACTERISTICS: tuple[Characteristic, ...] = (
    Characteristic("conditioning_mean", _F, DIMENSIONLESS, "", "mean 1/κ", "1/κ mean",
                   "Mean over its points of 1/κ = σ_min/σ_max of the Jacobian (2-norm): the"
                   " global conditioning index of Gosselin and Angeles over the workspace.",
                   layer="conditioning", statistic="mean"),
    Characteristic("conditioning_min", _F, DIMENSIONLESS, "", "worst 1/κ", "1/κ min",
                   "Smallest 1/κ over its points.", layer="conditioning", statistic="min"),
    Characteristic("gci_integral", _F, VOLUME, "η", "∫ 1/κ dV", "∫1/κ dV",
                   "The sum of 1/κ·step³ over its points: Stamper's (1997, Eq. 5.1)"
                   " unnormalized global conditioning index, restricted to the workspace.",
                   layer="conditioning", statistic="integral"),
)
"""The per-workspace summaries of the 3-D layers (``conditioning``), in
:data:`~samm.workspaces.spatial._columns.LAYER3D_COLUMNS`' order."""
_BY_NAME = {c.name: c for c in (*SPATIAL_CHARACTERISTICS, *SPATIAL_LAYER_CHARACTERISTICS)}


def spatial_by_name(name: str) -> Characteristic:
    """The 3-D characteristic called ``name`` (KeyError naming the known ones)."""
    try:
        return _BY_NAME[name]
    except KeyError:
        raise KeyError(f"unknown 3-D characteristic {name!r} (known: {', '.join(_BY_NAME)})"
                       ) from None


def spatial_table_columns(table: str, layers=()) -> tuple[Characteristic, ...]:
    """The characteristics a printed table (``"workspaces"`` or ``"ranked"``) shows, then the
    summaries of the 3-D layers ``layers`` (in both tables)."""
    return (*(c for c in SPATIAL_CHARACTERISTICS if table in c.tables),
            *(c for c in SPATIAL_LAYER_CHARACTERISTICS if c.layer in tuple(layers)))


@dataclass(frozen=True)
class SpatialUnits(Units):
    """The units of one spatial study: :class:`Units` over the 3-D characteristics."""

    @classmethod
    def of_study(cls, study) -> SpatialUnits:
        """The units of a spatial :class:`samm.study.Study`."""
        return cls(study.unit, study.mechanism.det_j_length_power)

    def _known(self, name: str) -> Characteristic | None:
        """The 3-D characteristic called ``name`` (None for a name it does not know)."""
        return _BY_NAME.get(name)

    def header(self, name: str) -> str:
        """A short header with its unit, e.g. ``volume (m³)``; counts keep their words."""
        if self._known(name) is None:
            spatial_by_name(name)  # the KeyError naming the known 3-D ones
        return super().header(name)

    def table(self, layers: Iterable[str] = ()) -> dict[str, dict[str, object]]:
        """``{name: description}`` of every 3-D characteristic, for JSON."""
        return {c.name: c.to_dict(self) for c in SPATIAL_CHARACTERISTICS}


def spatial_layer_columns(layers) -> tuple[str, ...]:
    """The per-workspace columns of the 3-D layers ``layers`` (a study's ``workspace.layers``
    that a spatial map carries: ``conditioning``)."""
    return tuple(c.name for c in SPATIAL_LAYER_CHARACTERISTICS if c.layer in tuple(layers))
