"""Plain NumPy/SciPy references of the 3-D workspace kernels (the tests compare them; the
benchmark times them). The boxes are found by brute force over every block, so the box
references are for small grids (a few hundred thousand blocks)."""

from __future__ import annotations

import numpy as np

from .._inputs import _check_labels
from .._reference import _label_by_sign
from ._columns import BOX_COLUMNS, COLUMNS3D
from ._inputs import _check_grid3d, _check_values3d
from ._result import SpatialWorkspaces, _empty3d

__all__ = ["_box_reference", "_box_scale3d_reference", "_characterize3d_reference",
           "_label3d_reference"]


def _label3d_reference(values) -> tuple[np.ndarray, np.ndarray]:
    """Reference of :func:`label3d`: ``scipy.ndimage.label`` with the 6-connectivity structure
    on the positive and on the negative points, renumbered in C order of first points."""
    return _label_by_sign(_check_values3d(values))


def _pairs(n: int) -> tuple[np.ndarray, np.ndarray]:
    """Every (lo, hi) with 0 <= lo <= hi < n, lexicographically."""
    lo, hi = np.triu_indices(n)
    return lo, hi


def _all_blocks(mask):
    """Every all-true block of the 3-D bool ``mask`` by brute force (a summed-volume table):
    arrays (z_lo, y_lo, x_lo, z_hi, y_hi, x_hi) of the all-true ones."""
    m = np.asarray(mask, dtype=bool)
    nz, ny, nx = m.shape
    p = np.zeros((nz + 1, ny + 1, nx + 1), dtype=np.int64)
    p[1:, 1:, 1:] = m.cumsum(0).cumsum(1).cumsum(2)
    zl, zh = _pairs(nz)
    yl, yh = _pairs(ny)
    xl, xh = _pairs(nx)
    iz, iy, ix = (g.ravel() for g in np.meshgrid(np.arange(zl.size), np.arange(yl.size),
                                                  np.arange(xl.size), indexing="ij"))
    z0, z1, y0, y1, x0, x1 = zl[iz], zh[iz] + 1, yl[iy], yh[iy] + 1, xl[ix], xh[ix] + 1
    count = (p[z1, y1, x1] - p[z0, y1, x1] - p[z1, y0, x1] - p[z1, y1, x0]
             + p[z0, y0, x1] + p[z0, y1, x0] + p[z1, y0, x0] - p[z0, y0, x0])
    full = count == (z1 - z0) * (y1 - y0) * (x1 - x0)
    return z0[full], y0[full], x0[full], z1[full] - 1, y1[full] - 1, x1[full] - 1


def _box_reference(mask) -> tuple[int, int, int, int, int, int, int]:
    """Brute force of the largest block: ``(volume, a, b, c, x_lo, y_lo, z_lo)``, the largest
    ``a·b·c``, ties to the smallest ``(z_lo, y_lo, x_lo, z_hi, y_hi, x_hi)``;
    ``(0, 0, 0, 0, 0, 0, 0)`` for no true point."""
    z0, y0, x0, z1, y1, x1 = _all_blocks(mask)
    if z0.size == 0:
        return 0, 0, 0, 0, 0, 0, 0
    vol = (z1 - z0 + 1) * (y1 - y0 + 1) * (x1 - x0 + 1)
    best = vol == vol.max()
    keys = [a[best] for a in (z0, y0, x0, z1, y1, x1)]
    i = np.lexsort(keys[::-1])[0]
    bz0, by0, bx0, bz1, by1, bx1 = (int(a[i]) for a in keys)
    a, b, c = bx1 - bx0 + 1, by1 - by0 + 1, bz1 - bz0 + 1
    return a * b * c, a, b, c, bx0, by0, bz0


def _box_scale3d_reference(mask, *, width, height, depth, step) -> float:
    """Brute force of :func:`box_scale3d`: the largest ``min(a·step/width, b·step/height,
    c·step/depth)`` over every all-true block."""
    z0, y0, x0, z1, y1, x1 = _all_blocks(mask)
    if z0.size == 0:
        return 0.0
    a, b, c = x1 - x0 + 1, y1 - y0 + 1, z1 - z0 + 1
    return float(np.max(np.minimum(np.minimum(a * step / width, b * step / height),
                                   c * step / depth)))


def _characterize3d_reference(values, labels=None, signs=None, *, step,
                              origin=(0.0, 0.0, 0.0), box=True) -> SpatialWorkspaces:
    """Reference of :func:`characterize3d` with NumPy and ``scipy.ndimage``, one label at a
    time (the box by brute force: small grids only)."""
    from scipy import ndimage

    arr = _check_values3d(values)
    s, x0, y0, z0 = _check_grid3d(step, origin)
    if labels is None and signs is None:
        lab, sgn = _label3d_reference(arr)
    else:
        lab, sgn = _check_labels(arr, labels, signs)
    k = sgn.shape[0]
    if k == 0:
        return _empty3d(box)
    cols: dict[str, list] = {name: [] for name in COLUMNS3D}
    for j in range(1, k + 1):
        mask = lab == j
        iz, iy, ix = np.nonzero(mask)
        a = np.abs(arr[mask])
        n = int(mask.sum())
        p = np.pad(mask, 1)
        interior = (p[1:-1, 1:-1, 1:-1] & p[:-2, 1:-1, 1:-1] & p[2:, 1:-1, 1:-1]
                    & p[1:-1, :-2, 1:-1] & p[1:-1, 2:, 1:-1] & p[1:-1, 1:-1, :-2]
                    & p[1:-1, 1:-1, 2:])
        sigma = int((mask & ~interior).sum())
        lo = (ix.min(), iy.min(), iz.min())
        hi = (ix.max(), iy.max(), iz.max())
        sub = mask[lo[2]:hi[2] + 1, lo[1]:hi[1] + 1, lo[0]:hi[0] + 1]
        edt = ndimage.distance_transform_edt(np.pad(sub, 1))
        rz, ry, rx = np.unravel_index(np.argmax(edt), edt.shape)
        row = {
            "label": j, "sign": sgn[j - 1], "volume_points": n, "volume": n * (s * s * s),
            "surface_points": sigma, "compactness": float(sigma) ** 3 / float(n) ** 2,
            "mean": np.mean(a), "std": np.std(a), "median": np.median(a), "min": np.min(a),
            "centroid_x": np.mean(x0 + ix * s), "centroid_y": np.mean(y0 + iy * s),
            "centroid_z": np.mean(z0 + iz * s),
            "x_min": x0 + lo[0] * s, "x_max": x0 + hi[0] * s,
            "y_min": y0 + lo[1] * s, "y_max": y0 + hi[1] * s,
            "z_min": z0 + lo[2] * s, "z_max": z0 + hi[2] * s,
            "inscribed_radius": (edt[rz, ry, rx] - 0.5) * s,
            "inscribed_x": x0 + (lo[0] - 1 + rx) * s, "inscribed_y": y0 + (lo[1] - 1 + ry) * s,
            "inscribed_z": z0 + (lo[2] - 1 + rz) * s,
        }
        if box:
            vol, na, nb, nc, bx, by, bz = _box_reference(sub)
            row.update({
                "box_nx": na, "box_ny": nb, "box_nz": nc,
                "box_size_x": na * s, "box_size_y": nb * s, "box_size_z": nc * s,
                "box_volume": vol * (s * s * s),
                "box_x": x0 + (lo[0] + bx + (na - 1) / 2) * s,
                "box_y": y0 + (lo[1] + by + (nb - 1) / 2) * s,
                "box_z": z0 + (lo[2] + bz + (nc - 1) / 2) * s,
            })
        for name in cols:
            if box or name not in BOX_COLUMNS:
                cols[name].append(row[name])
    order = np.lexsort((np.asarray(cols["label"]), -np.asarray(cols["volume_points"])))
    return SpatialWorkspaces(**{name: np.asarray(v)[order] for name, v in cols.items()
                                if box or name not in BOX_COLUMNS})
