"""Plain NumPy/SciPy references of the workspace kernels (the tests compare them; the benchmarks
time them)."""

from __future__ import annotations

import numpy as np

from ._inputs import _check_grid, _check_labels, _check_values
from ._result import Workspaces, _assemble, _empty

__all__ = ["_characterize_reference", "_label_reference", "_rectangle_scale_reference"]

# --------------------------------------------------------------------------------------------------
# Plain NumPy/SciPy reference (for tests)
# --------------------------------------------------------------------------------------------------


def _label_reference(values) -> tuple[np.ndarray, np.ndarray]:
    """Reference of :func:`label` with ``scipy.ndimage.label``."""
    return _label_by_sign(_check_values(values))


def _label_by_sign(arr: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """``scipy.ndimage.label`` of the positive and of the negative points of ``arr`` (any
    dimension, face neighbours only: 4-connectivity in 2-D, 6 in 3-D), renumbered in C order
    of each component's first point; ``(labels int32, signs int8)``."""
    from scipy import ndimage

    structure = ndimage.generate_binary_structure(arr.ndim, 1)
    lp, kp = ndimage.label(arr > 0, structure)
    ln, kn = ndimage.label(arr < 0, structure)
    combined = np.where(ln > 0, ln + kp, lp).ravel()
    uniq, first = np.unique(combined, return_index=True)
    keep = uniq > 0
    uniq, first = uniq[keep], first[keep]
    old = uniq[np.argsort(first)]
    mapping = np.zeros(kp + kn + 1, dtype=np.int32)
    mapping[old] = np.arange(1, old.size + 1, dtype=np.int32)
    labels = mapping[combined].reshape(arr.shape)
    signs = np.where(old <= kp, 1, -1).astype(np.int8)
    return labels, signs


def _characterize_reference(
    values, labels=None, signs=None, *, step, origin=(0.0, 0.0)
) -> Workspaces:
    """Reference of :func:`characterize` with NumPy and ``scipy.ndimage``, one label at a time."""
    from scipy import ndimage

    arr = _check_values(values)
    s, x0, y0 = _check_grid(step, origin)
    if labels is None and signs is None:
        lab, sgn = _label_reference(arr)
    else:
        lab, sgn = _check_labels(arr, labels, signs)
    k = sgn.shape[0]
    if k == 0:
        return _empty()
    names = (
        "area_points", "perimeter_points", "mean", "std", "median", "centroid_x", "centroid_y",
        "x_min", "x_max", "y_min", "y_max", "inscribed_radius", "inscribed_x", "inscribed_y",
    )  # fmt: skip
    cols: dict[str, list] = {name: [] for name in names}
    for j in range(1, k + 1):
        mask = lab == j
        iy, ix = np.nonzero(mask)
        a = np.abs(arr[mask])
        p = np.pad(mask, 1)
        interior = p[1:-1, 1:-1] & p[:-2, 1:-1] & p[2:, 1:-1] & p[1:-1, :-2] & p[1:-1, 2:]
        xs = x0 + ix * s
        ys = y0 + iy * s
        sub = np.pad(mask[iy.min() : iy.max() + 1, ix.min() : ix.max() + 1], 1)
        edt = ndimage.distance_transform_edt(sub)
        r, c = np.unravel_index(np.argmax(edt), edt.shape)
        cols["area_points"].append(int(mask.sum()))
        cols["perimeter_points"].append(int((mask & ~interior).sum()))
        cols["mean"].append(np.mean(a))
        cols["std"].append(np.std(a))
        cols["median"].append(np.median(a))
        cols["centroid_x"].append(np.mean(xs))
        cols["centroid_y"].append(np.mean(ys))
        cols["x_min"].append(x0 + ix.min() * s)
        cols["x_max"].append(x0 + ix.max() * s)
        cols["y_min"].append(y0 + iy.min() * s)
        cols["y_max"].append(y0 + iy.max() * s)
        cols["inscribed_radius"].append((edt[r, c] - 0.5) * s)
        cols["inscribed_x"].append(x0 + (ix.min() - 1 + c) * s)
        cols["inscribed_y"].append(y0 + (iy.min() - 1 + r) * s)
    return _assemble(sign=sgn, step=s, **{name: np.asarray(v) for name, v in cols.items()})


def _rectangle_scale_reference(mask, *, width: float, height: float, step: float) -> float:
    """Brute force of :func:`samm.workspaces.rectangle.rectangle_scale`: every block of the
    mask, tested point by point, ``min(a·step/width, b·step/height)`` of the all-true ones."""
    arr = np.asarray(mask, dtype=bool)
    ny, nx = arr.shape
    best = 0.0
    for y0 in range(ny):
        for y1 in range(y0, ny):
            for x0 in range(nx):
                for x1 in range(x0, nx):
                    if arr[y0:y1 + 1, x0:x1 + 1].all():
                        a, b = x1 - x0 + 1, y1 - y0 + 1
                        best = max(best, min(a * step / width, b * step / height))
    return best
