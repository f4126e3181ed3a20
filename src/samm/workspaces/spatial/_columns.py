"""The columns of the 3-D characterization, in the order of the kernel's rows: names, dtypes and
the index namespace ``C3`` the kernels write through (``rows[:, C3.volume]``). Kept free of
Numba so that :class:`~samm.workspaces.spatial.SpatialWorkspaces` loads without the kernels."""

from __future__ import annotations

from collections import namedtuple

# The kernels read ``C3`` (frozen into them at compile time): the kernel-cache stamp covers this
# module (marker: __kernel_constants__).
__kernel_constants__ = True

__all__ = ["BOX_COLUMNS", "C3", "COLUMNS3D", "DTYPES3D", "LAYER3D_COLUMNS", "LAYERS3D",
           "N_COLUMNS3D"]

_SPEC: tuple[tuple[str, str], ...] = (
    ("label", "int32"),
    ("sign", "int8"),
    ("volume_points", "int64"),
    ("volume", "float64"),
    ("surface_points", "int64"),
    ("compactness", "float64"),
    ("mean", "float64"),
    ("std", "float64"),
    ("median", "float64"),
    ("min", "float64"),
    ("centroid_x", "float64"),
    ("centroid_y", "float64"),
    ("centroid_z", "float64"),
    ("x_min", "float64"),
    ("x_max", "float64"),
    ("y_min", "float64"),
    ("y_max", "float64"),
    ("z_min", "float64"),
    ("z_max", "float64"),
    ("inscribed_radius", "float64"),
    ("inscribed_x", "float64"),
    ("inscribed_y", "float64"),
    ("inscribed_z", "float64"),
    ("box_nx", "int64"),
    ("box_ny", "int64"),
    ("box_nz", "int64"),
    ("box_size_x", "float64"),
    ("box_size_y", "float64"),
    ("box_size_z", "float64"),
    ("box_volume", "float64"),
    ("box_x", "float64"),
    ("box_y", "float64"),
    ("box_z", "float64"),
)

COLUMNS3D: tuple[str, ...] = tuple(name for name, _ in _SPEC)
"""The characteristics of a 3-D workspace, in the kernel's column order."""
DTYPES3D: dict[str, str] = dict(_SPEC)
"""Each column's dtype in :class:`~samm.workspaces.spatial.SpatialWorkspaces`."""
N_COLUMNS3D = len(COLUMNS3D)
BOX_COLUMNS: tuple[str, ...] = tuple(name for name in COLUMNS3D if name.startswith("box_"))
"""The columns of the largest inscribed box (NaN in the rows, None in the result, with
``box=False``)."""

LAYERS3D: tuple[str, ...] = ("conditioning",)
"""The per-point layers a 3-D map may carry beside omega (``layers=`` of
:func:`samm.analysis.spatial.evaluate_spatial` and :func:`samm.sweep.spatial.sweep_spatial`):
``conditioning``, 1/kappa = sigma_min/sigma_max of the mechanism's Jacobian (2-norm)."""
LAYER3D_COLUMNS: dict[str, tuple[str, str, str]] = {
    "conditioning": ("conditioning_mean", "conditioning_min", "gci_integral"),
}
"""Each layer's per-workspace columns (float64), in the layer kernel's order: the mean and the
min of the layer over the workspace's points and its integral, the sum times s³ (for
``conditioning`` the unnormalized global conditioning index of Stamper 1997, Eq. 5.1,
restricted to the workspace: ∫ 1/κ dV, a volume)."""

Columns3D = namedtuple("Columns3D", COLUMNS3D)
C3 = Columns3D(*range(N_COLUMNS3D))
"""``C3.<name>`` is the column index of characteristic ``<name>`` in the kernel's rows."""
