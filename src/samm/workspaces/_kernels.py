"""Numba kernels of the workspace stage: labelling, statistics, the inscribed disc and the
characterization of every label in one call (rows named by the registry's ``COL``). They validate
nothing; :func:`samm.workspaces.label` and :func:`samm.workspaces.characterize` do."""

from __future__ import annotations

import math

import numpy as np

from .._jit import jit
from .characteristics import COL, N_COLUMNS

__all__ = ["_characterize_kernel", "_label_kernel"]


# --------------------------------------------------------------------------------------------------
# Kernels (validate nothing)
# --------------------------------------------------------------------------------------------------


@jit
def _label_kernel(values):
    """Flood-fill labelling in row-major scan order; returns (labels int32, signs int8)."""
    ny, nx = values.shape
    n = ny * nx
    labels = np.zeros((ny, nx), dtype=np.int32)
    signs = np.empty(n, dtype=np.int8)
    stack = np.empty(n, dtype=np.int64)
    k = 0
    for iy0 in range(ny):
        for ix0 in range(nx):
            v0 = values[iy0, ix0]
            if labels[iy0, ix0] != 0 or not (v0 > 0.0 or v0 < 0.0):
                continue
            positive = v0 > 0.0
            k += 1
            signs[k - 1] = 1 if positive else -1
            labels[iy0, ix0] = k
            top = 0
            stack[top] = iy0 * nx + ix0
            top += 1
            while top > 0:
                top -= 1
                p = stack[top]
                iy = p // nx
                ix = p - iy * nx
                for j in range(4):
                    if j == 0:
                        qy, qx = iy - 1, ix
                    elif j == 1:
                        qy, qx = iy + 1, ix
                    elif j == 2:
                        qy, qx = iy, ix - 1
                    else:
                        qy, qx = iy, ix + 1
                    if qy < 0 or qy >= ny or qx < 0 or qx >= nx or labels[qy, qx] != 0:
                        continue
                    v = values[qy, qx]
                    if (v > 0.0) if positive else (v < 0.0):
                        labels[qy, qx] = k
                        stack[top] = qy * nx + qx
                        top += 1
    return labels, signs[:k].copy()


@jit
def _stats_kernel(values, labels, k):
    """One pass over the grid accumulating per-label sums.

    Returns count, perimeter count, mean of |v| (compensated sum), sums of ix and iy, and the
    bounding box in grid indices.
    """
    ny, nx = values.shape
    count = np.zeros(k, dtype=np.int64)
    perim = np.zeros(k, dtype=np.int64)
    total = np.zeros(k, dtype=np.float64)
    comp = np.zeros(k, dtype=np.float64)
    sum_ix = np.zeros(k, dtype=np.int64)
    sum_iy = np.zeros(k, dtype=np.int64)
    ix_min = np.full(k, nx, dtype=np.int64)
    ix_max = np.full(k, -1, dtype=np.int64)
    iy_min = np.full(k, ny, dtype=np.int64)
    iy_max = np.full(k, -1, dtype=np.int64)
    for iy in range(ny):
        for ix in range(nx):
            lab = labels[iy, ix]
            if lab == 0:
                continue
            j = lab - 1
            a = abs(values[iy, ix])
            count[j] += 1
            # Neumaier-compensated sum for the mean.
            t = total[j] + a
            if abs(total[j]) >= a:
                comp[j] += (total[j] - t) + a
            else:
                comp[j] += (a - t) + total[j]
            total[j] = t
            sum_ix[j] += ix
            sum_iy[j] += iy
            ix_min[j] = min(ix_min[j], ix)
            ix_max[j] = max(ix_max[j], ix)
            iy_min[j] = min(iy_min[j], iy)
            iy_max[j] = max(iy_max[j], iy)
            if (
                iy == 0
                or iy == ny - 1
                or ix == 0
                or ix == nx - 1
                or labels[iy - 1, ix] != lab
                or labels[iy + 1, ix] != lab
                or labels[iy, ix - 1] != lab
                or labels[iy, ix + 1] != lab
            ):
                perim[j] += 1
    mean = np.empty(k, dtype=np.float64)
    for j in range(k):
        mean[j] = (total[j] + comp[j]) / count[j] if count[j] > 0 else 0.0
    return count, perim, mean, sum_ix, sum_iy, ix_min, ix_max, iy_min, iy_max


@jit
def _gather_kernel(values, labels, count, mean):
    """Median and population std of |values| per label.

    Counting-sort gather of |values| by label (O(n)), then per segment: the median (by selection)
    and the two-pass sum of squared deviations from ``mean`` (accurate even when the
    spread is tiny next to the mean, where a one-pass formula loses digits).
    """
    ny, nx = values.shape
    k = count.shape[0]
    start = np.zeros(k + 1, dtype=np.int64)
    for j in range(k):
        start[j + 1] = start[j] + count[j]
    fill = start[:k].copy()
    gathered = np.empty(start[k], dtype=np.float64)
    for iy in range(ny):
        for ix in range(nx):
            lab = labels[iy, ix]
            if lab != 0:
                gathered[fill[lab - 1]] = abs(values[iy, ix])
                fill[lab - 1] += 1
    med = np.zeros(k, dtype=np.float64)
    std = np.zeros(k, dtype=np.float64)
    for j in range(k):
        n = count[j]
        if n == 0:
            continue
        seg = gathered[start[j] : start[j + 1]]
        med[j] = np.median(seg)  # selection on a copy; mean of the two middle values if n is even
        m = mean[j]
        ss = 0.0
        for i in range(n):
            ss += (seg[i] - m) * (seg[i] - m)
        std[j] = math.sqrt(ss / n)
    return med, std


@jit
def _edt_rows(f, n, d, v, z):
    """Exact 1-D squared distance transform of the finite int64 samples ``f[:n]`` into ``d``.

    Felzenszwalb-Huttenlocher lower envelope of parabolas; the intersections are ratios of
    exact integers, so the comparisons (hence the integer results) are exact.
    """
    k = 0
    v[0] = 0
    z[0] = -np.inf
    z[1] = np.inf
    for q in range(1, n):
        while True:
            r = v[k]
            s = float((f[q] + q * q) - (f[r] + r * r)) / float(2 * (q - r))
            if s <= z[k]:
                k -= 1
            else:
                break
        k += 1
        v[k] = q
        z[k] = s
        z[k + 1] = np.inf
    k = 0
    for q in range(n):
        while z[k + 1] < q:
            k += 1
        r = v[k]
        d[q] = (q - r) * (q - r) + f[r]


@jit
def _inscribed_kernel(labels, ix_min, ix_max, iy_min, iy_max):
    """Per label: largest squared distance (grid units) from a member point to the nearest
    non-member grid point (the grid padded by one ring of outside points), and the first point,
    in row-major order, achieving it. Exact squared Euclidean distance transform on the padded
    bounding box of each label."""
    ny, nx = labels.shape
    k = ix_min.shape[0]
    best = np.zeros(k, dtype=np.int64)
    best_ix = np.zeros(k, dtype=np.int64)
    best_iy = np.zeros(k, dtype=np.int64)
    # Work buffers sized for the largest padded bounding box, allocated once.
    max_area = 0
    max_w = 0
    for j in range(k):
        w = ix_max[j] - ix_min[j] + 3
        h = iy_max[j] - iy_min[j] + 3
        if w >= 3 and h >= 3:
            max_area = max(max_area, w * h)
            max_w = max(max_w, w)
    g = np.empty(max_area, dtype=np.int64)
    f = np.empty(max_w, dtype=np.int64)
    d = np.empty(max_w, dtype=np.int64)
    v = np.empty(max_w, dtype=np.int64)
    z = np.empty(max_w + 1, dtype=np.float64)
    for j in range(k):
        lab = j + 1
        x0 = ix_min[j] - 1
        y0 = iy_min[j] - 1
        w = ix_max[j] - ix_min[j] + 3
        h = iy_max[j] - iy_min[j] + 3
        if w < 3 or h < 3:  # label absent
            continue
        if w == 3 or h == 3:
            # One row or one column: every point touches the outside (d = 1); the first point in
            # row-major order is the bounding box's corner.
            best[j] = 1
            best_ix[j] = ix_min[j]
            best_iy[j] = iy_min[j]
            continue
        # Column pass: distance to the nearest non-member in the same column (finite thanks to
        # the padding rows, which are outside), then squared.
        for c in range(w):
            ix = x0 + c
            dist = 0
            for r in range(h):
                iy = y0 + r
                inside = 0 <= iy < ny and 0 <= ix < nx and labels[iy, ix] == lab
                dist = dist + 1 if inside else 0
                g[r * w + c] = dist
            dist = 0
            for r in range(h - 1, -1, -1):
                gi = g[r * w + c]
                if gi != 0:
                    dist += 1
                    gi = min(gi, dist)
                else:
                    dist = 0
                g[r * w + c] = gi * gi
        # Row pass (the padding rows hold no member point).
        b = -1
        bx = 0
        by = 0
        for r in range(1, h - 1):
            for c in range(w):
                f[c] = g[r * w + c]
            _edt_rows(f, w, d, v, z)
            iy = y0 + r
            for c in range(1, w - 1):
                ix = x0 + c
                if d[c] > b and labels[iy, ix] == lab:
                    b = d[c]
                    bx = ix
                    by = iy
        best[j] = b
        best_ix[j] = bx
        best_iy[j] = by
    return best, best_ix, best_iy



@jit
def _characterize_kernel(values, labels, signs, step, x0, y0):
    """Every characteristic of every label, as rows of :data:`COLUMNS` (float64; column
    ``COL.<name>`` holds characteristic ``<name>``), sorted by area_points descending, ties by
    label. Used by :func:`characterize` and by the sweep."""
    k = signs.shape[0]
    count, perim, mean, sum_ix, sum_iy, ix_min, ix_max, iy_min, iy_max = _stats_kernel(
        values, labels, k)
    median, std = _gather_kernel(values, labels, count, mean)
    d2, bx, by = _inscribed_kernel(labels, ix_min, ix_max, iy_min, iy_max)
    order = np.argsort(-count * (k + 1) + np.arange(k), kind="mergesort")
    rows = np.empty((k, N_COLUMNS))
    for r in range(k):
        j = order[r]
        n = count[j]
        rows[r, COL.label] = j + 1
        rows[r, COL.sign] = signs[j]
        rows[r, COL.area_points] = n
        rows[r, COL.area] = n * (step * step)
        rows[r, COL.perimeter_points] = perim[j]
        rows[r, COL.compactness] = float(perim[j]) ** 2 / n
        rows[r, COL.mean] = mean[j]
        rows[r, COL.std] = std[j]
        rows[r, COL.median] = median[j]
        rows[r, COL.centroid_x] = x0 + step * (sum_ix[j] / n)
        rows[r, COL.centroid_y] = y0 + step * (sum_iy[j] / n)
        rows[r, COL.x_min] = x0 + step * ix_min[j]
        rows[r, COL.x_max] = x0 + step * ix_max[j]
        rows[r, COL.y_min] = y0 + step * iy_min[j]
        rows[r, COL.y_max] = y0 + step * iy_max[j]
        rows[r, COL.inscribed_radius] = (math.sqrt(float(d2[j])) - 0.5) * step
        rows[r, COL.inscribed_x] = x0 + step * bx[j]
        rows[r, COL.inscribed_y] = y0 + step * by[j]
    return rows
