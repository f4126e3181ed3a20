"""The result type of a 3-D characterization, :class:`SpatialWorkspaces`."""

from __future__ import annotations

from dataclasses import dataclass, fields

import numpy as np

from ._columns import BOX_COLUMNS, COLUMNS3D, DTYPES3D

__all__ = ["SpatialWorkspaces"]


def _fields(cls):
    """Give ``cls`` one ndarray field per column of :data:`COLUMNS3D`, in order, and make it a
    frozen dataclass (the box's fields default to None)."""
    cls.__annotations__ = dict.fromkeys(COLUMNS3D, np.ndarray)
    for name in BOX_COLUMNS:
        setattr(cls, name, None)
    return dataclass(frozen=True, eq=False)(cls)


@_fields
class SpatialWorkspaces:
    """Characteristics of the workspaces of one 3-D map, one element per workspace.

    Every attribute is a read-only 1-D ndarray of shape ``(k,)``, ``k`` the number of workspaces,
    sorted by ``volume_points`` descending, ties by ``label``; the ``box_*`` attributes are None
    when the box was not asked for (``characterize3d(..., box=False)``). Lengths use the grid's
    ``step`` s and ``origin`` (see :func:`~samm.workspaces.spatial.characterize3d`).

    Attributes
    ----------
    label, sign : int32, int8
        The workspace's label (as :func:`~samm.workspaces.spatial.label3d` numbers it) and sign.
    volume_points, volume : int64, float64
        Its number of points V and its volume V·s³.
    surface_points : int64
        σ: its points with at least one of their 6 face neighbours outside it (beyond the grid's
        edge counts as outside).
    compactness : float64
        ζ = σ³/V² (count based, dimensionless; lower is rounder).
    mean, std, median, min : float64
        Of ``|values|`` over its points (``std`` the population one).
    centroid_x, centroid_y, centroid_z : float64
        The mean of its points' positions.
    x_min, x_max, y_min, y_max, z_min, z_max : float64
        Its bounding box (of the points).
    inscribed_radius, inscribed_x, inscribed_y, inscribed_z : float64
        The largest inscribed sphere centred on a member point: radius ``(sqrt(d2) - 0.5)·s``,
        d2 the largest squared distance, in grid steps, from a member point to the nearest
        non-member grid point (outside the grid is non-member), and its centre, the first such
        point in C (z, y, x) order.
    box_nx, box_ny, box_nz : int64
        The largest inscribed axis-aligned box of cells (cubes of side s centred on the
        points): the block of ``a x b x c`` member points (along x, y, z) with the largest
        ``a·b·c``, ties to the smallest ``(z_lo, y_lo, x_lo, z_hi, y_hi, x_hi)``.
    box_size_x, box_size_y, box_size_z, box_volume : float64
        Its sides ``a·s``, ``b·s``, ``c·s`` and volume ``a·b·c·s³``.
    box_x, box_y, box_z : float64
        Its centre.

    Examples
    --------
    >>> import numpy as np
    >>> from samm.workspaces.spatial import characterize3d
    >>> ws = characterize3d(np.ones((2, 3, 4)), step=0.5)
    >>> len(ws), ws.rows()[0]["volume_points"], ws.rows()[0]["box_volume"]
    (1, 24, 3.0)
    """

    def __post_init__(self):
        n = None
        for f in fields(self):
            value = getattr(self, f.name)
            if value is None and f.name in BOX_COLUMNS:
                continue
            arr = np.array(value, dtype=DTYPES3D[f.name], copy=True)
            if arr.ndim != 1:
                raise ValueError(f"SpatialWorkspaces.{f.name}: must be 1-D, got shape {arr.shape}")
            if n is None:
                n = arr.shape[0]
            elif arr.shape[0] != n:
                raise ValueError(
                    f"SpatialWorkspaces.{f.name}: has {arr.shape[0]} elements, expected {n}")
            arr.setflags(write=False)
            object.__setattr__(self, f.name, arr)
        given = [getattr(self, name) is not None for name in BOX_COLUMNS]
        if any(given) and not all(given):
            raise ValueError("SpatialWorkspaces: give every box_* field or none")

    @property
    def has_box(self) -> bool:
        """Whether the largest inscribed box was computed."""
        return self.box_volume is not None

    def __len__(self) -> int:
        """Return the number of workspaces."""
        return int(self.label.shape[0])

    def __repr__(self) -> str:
        return f"SpatialWorkspaces(n={len(self)}, volume_points={self.volume_points.tolist()})"

    def to_dict(self) -> dict[str, np.ndarray]:
        """Return the columns as ``{name: ndarray of shape (k,)}``, in field order (the box's
        only when computed)."""
        return {f.name: getattr(self, f.name) for f in fields(self)
                if getattr(self, f.name) is not None}

    def rows(self) -> list[dict[str, int | float]]:
        """Return one dict of Python scalars (``int`` or ``float``) per workspace, for JSON."""
        cols = self.to_dict()
        names = list(cols)
        columns = [cols[name].tolist() for name in names]
        return [dict(zip(names, row, strict=True)) for row in zip(*columns, strict=True)]


def _from_rows(rows: np.ndarray, box: bool) -> SpatialWorkspaces:
    """The result from the kernel's rows (k, N_COLUMNS3D)."""
    return SpatialWorkspaces(**{name: rows[:, j] for j, name in enumerate(COLUMNS3D)
                                if box or name not in BOX_COLUMNS})


def _empty3d(box: bool) -> SpatialWorkspaces:
    return _from_rows(np.empty((0, len(COLUMNS3D))), box)
