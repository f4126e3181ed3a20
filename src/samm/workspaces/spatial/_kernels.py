"""Numba kernels of the 3-D workspace stage: labelling in 6-connectivity, per-label statistics,
the inscribed sphere (exact separable EDT), the largest inscribed box, and the characterization
of every label in one call (rows named by :data:`~._columns.C3`). They validate nothing;
:mod:`samm.workspaces.spatial` does.

Arrays are indexed ``[iz, iy, ix]`` (C order, x fastest), as the maps they come from."""

from __future__ import annotations

import math

import numpy as np

from ..._jit import jit
from .._kernels import _edt_rows, _gather_kernel
from ._columns import C3, N_COLUMNS3D

__all__ = ["_box_kernel", "_characterize3d_kernel", "_label3d_kernel", "_layer3d_kernel"]


@jit
def _label3d_kernel(values):
    """Flood-fill labelling, 6-connectivity, in C (z, y, x) scan order; returns (labels int32,
    signs int8). Each label's points share the sign of its first point; 0 and NaN are unusable."""
    nz, ny, nx = values.shape
    n = nz * ny * nx
    labels = np.zeros((nz, ny, nx), dtype=np.int32)
    signs = np.empty(n, dtype=np.int8)
    stack = np.empty(n, dtype=np.int64)
    nyx = ny * nx
    k = 0
    for iz0 in range(nz):
        for iy0 in range(ny):
            for ix0 in range(nx):
                v0 = values[iz0, iy0, ix0]
                if labels[iz0, iy0, ix0] != 0 or not (v0 > 0.0 or v0 < 0.0):
                    continue
                positive = v0 > 0.0
                k += 1
                signs[k - 1] = 1 if positive else -1
                labels[iz0, iy0, ix0] = k
                top = 0
                stack[top] = iz0 * nyx + iy0 * nx + ix0
                top += 1
                while top > 0:
                    top -= 1
                    p = stack[top]
                    iz = p // nyx
                    rem = p - iz * nyx
                    iy = rem // nx
                    ix = rem - iy * nx
                    for j in range(6):
                        qz, qy, qx = iz, iy, ix
                        if j == 0:
                            qz -= 1
                        elif j == 1:
                            qz += 1
                        elif j == 2:
                            qy -= 1
                        elif j == 3:
                            qy += 1
                        elif j == 4:
                            qx -= 1
                        else:
                            qx += 1
                        if (qz < 0 or qz >= nz or qy < 0 or qy >= ny or qx < 0 or qx >= nx
                                or labels[qz, qy, qx] != 0):
                            continue
                        v = values[qz, qy, qx]
                        if (v > 0.0) if positive else (v < 0.0):
                            labels[qz, qy, qx] = k
                            stack[top] = qz * nyx + qy * nx + qx
                            top += 1
    return labels, signs[:k].copy()


@jit
def _stats3d_kernel(values, labels, k):
    """One pass over the grid: per label the count, the surface count (points with a face
    neighbour outside the label or beyond the grid), the mean of |v| (Neumaier-compensated sum),
    the min of |v|, the sums of ix, iy, iz and the bounding box in grid indices (lo, hi; one
    (k, 3) array each, columns x, y, z)."""
    nz, ny, nx = values.shape
    count = np.zeros(k, dtype=np.int64)
    surf = np.zeros(k, dtype=np.int64)
    total = np.zeros(k, dtype=np.float64)
    comp = np.zeros(k, dtype=np.float64)
    vmin = np.full(k, np.inf)
    sums = np.zeros((k, 3), dtype=np.int64)
    lo = np.empty((k, 3), dtype=np.int64)
    hi = np.full((k, 3), -1, dtype=np.int64)
    for j in range(k):
        lo[j, 0] = nx
        lo[j, 1] = ny
        lo[j, 2] = nz
    for iz in range(nz):
        for iy in range(ny):
            for ix in range(nx):
                lab = labels[iz, iy, ix]
                if lab == 0:
                    continue
                j = lab - 1
                a = abs(values[iz, iy, ix])
                count[j] += 1
                t = total[j] + a
                if abs(total[j]) >= a:
                    comp[j] += (total[j] - t) + a
                else:
                    comp[j] += (a - t) + total[j]
                total[j] = t
                vmin[j] = min(vmin[j], a)
                sums[j, 0] += ix
                sums[j, 1] += iy
                sums[j, 2] += iz
                lo[j, 0] = min(lo[j, 0], ix)
                lo[j, 1] = min(lo[j, 1], iy)
                lo[j, 2] = min(lo[j, 2], iz)
                hi[j, 0] = max(hi[j, 0], ix)
                hi[j, 1] = max(hi[j, 1], iy)
                hi[j, 2] = max(hi[j, 2], iz)
                if (
                    iz == 0 or iz == nz - 1 or iy == 0 or iy == ny - 1 or ix == 0 or ix == nx - 1
                    or labels[iz - 1, iy, ix] != lab or labels[iz + 1, iy, ix] != lab
                    or labels[iz, iy - 1, ix] != lab or labels[iz, iy + 1, ix] != lab
                    or labels[iz, iy, ix - 1] != lab or labels[iz, iy, ix + 1] != lab
                ):
                    surf[j] += 1
    mean = np.empty(k, dtype=np.float64)
    for j in range(k):
        mean[j] = (total[j] + comp[j]) / count[j] if count[j] > 0 else 0.0
    return count, surf, mean, vmin, sums, lo, hi


@jit
def _gather3d_kernel(values, labels, count, mean):
    """Median and population std (two-pass, about ``mean``) of |values| per label: the planar
    ``_gather_kernel`` on the (nz·ny, nx) view of the C-contiguous map, whose row-major order is
    the 3-D map's C order."""
    nz, ny, nx = values.shape
    return _gather_kernel(values.reshape((nz * ny, nx)), labels.reshape((nz * ny, nx)),
                          count, mean)


@jit
def _inscribed3d_kernel(labels, lo, hi):
    """Per label: the largest squared distance (grid units) from a member point to the nearest
    non-member grid point (the grid padded by one layer of outside points), and the first point
    in C (z, y, x) order achieving it, as (d2 (k,), centre (k, 3) columns x, y, z).

    Exact separable squared EDT on each label's padded bounding box: run lengths along x
    (squared), then the Felzenszwalb-Huttenlocher lower envelope along y, then along z."""
    _, ny, nx = labels.shape
    k = lo.shape[0]
    best = np.zeros(k, dtype=np.int64)
    centre = np.zeros((k, 3), dtype=np.int64)
    max_vol = 0
    max_n = 0
    for j in range(k):
        if hi[j, 0] < 0:
            continue
        w = hi[j, 0] - lo[j, 0] + 3
        h = hi[j, 1] - lo[j, 1] + 3
        d = hi[j, 2] - lo[j, 2] + 3
        max_vol = max(max_vol, w * h * d)
        max_n = max(max_n, max(w, max(h, d)))
    g = np.empty(max_vol, dtype=np.int64)
    f = np.empty(max_n, dtype=np.int64)
    out = np.empty(max_n, dtype=np.int64)
    v = np.empty(max_n, dtype=np.int64)
    z = np.empty(max_n + 1, dtype=np.float64)
    for j in range(k):
        if hi[j, 0] < 0:  # label absent
            continue
        lab = j + 1
        x0 = lo[j, 0] - 1
        y0 = lo[j, 1] - 1
        z0 = lo[j, 2] - 1
        w = hi[j, 0] - lo[j, 0] + 3
        h = hi[j, 1] - lo[j, 1] + 3
        d = hi[j, 2] - lo[j, 2] + 3
        hw = h * w
        # Pass 1, along x: distance to the nearest non-member on the same x line (finite: the
        # padding is outside), squared. The padding planes, rows and columns hold 0; inside the
        # padding every index lies in the grid.
        g[:d * hw] = 0
        for rz in range(1, d - 1):
            iz = z0 + rz
            for ry in range(1, h - 1):
                iy = y0 + ry
                base = rz * hw + ry * w
                run = 0
                for c in range(1, w - 1):
                    run = run + 1 if labels[iz, iy, x0 + c] == lab else 0
                    g[base + c] = run
                run = 0
                for c in range(w - 2, 0, -1):
                    gi = g[base + c]
                    if gi != 0:
                        run += 1
                        gi = min(gi, run)
                    else:
                        run = 0
                    g[base + c] = gi * gi
        # Pass 2, along y (lines in the padding planes or columns are all 0: skipped); each
        # z line's largest value after it bounds the final values on that line from above.
        ncol = (h - 2) * (w - 2)
        colmax = np.zeros(ncol, dtype=np.int64)
        for rz in range(1, d - 1):
            for c in range(1, w - 1):
                base = rz * hw + c
                nonzero = False
                for ry in range(h):
                    f[ry] = g[base + ry * w]
                    nonzero = nonzero or f[ry] != 0
                if not nonzero:  # no member on the line: it stays 0
                    continue
                _edt_rows(f, h, out, v, z)
                for ry in range(1, h - 1):
                    g[base + ry * w] = out[ry]
                    q = (ry - 1) * (w - 2) + (c - 1)
                    colmax[q] = max(colmax[q], out[ry])
        # Pass 3, along z, on the z lines in decreasing order of that bound, until it falls
        # below the best value found: the first maximum over member points in C order.
        b = -1
        bi = 0
        for q in np.argsort(-colmax, kind="mergesort"):
            if colmax[q] < b:
                break
            ry = q // (w - 2) + 1
            c = q - (ry - 1) * (w - 2) + 1
            base = ry * w + c
            for rz in range(d):
                f[rz] = g[base + rz * hw]
            _edt_rows(f, d, out, v, z)
            for rz in range(1, d - 1):
                if out[rz] >= b and out[rz] > 0:
                    idx = ((z0 + rz) * ny + (y0 + ry)) * nx + (x0 + c)  # C order in the grid
                    if out[rz] > b or idx < bi:
                        b = out[rz]
                        bi = idx
        bz = bi // (ny * nx)
        by = (bi - bz * ny * nx) // nx
        bx = bi - (bz * ny + by) * nx
        best[j] = b
        centre[j, 0] = bx
        centre[j, 1] = by
        centre[j, 2] = bz
    return best, centre


@jit
def _box_kernel(mask, step, width, height, depth, prune):
    """The largest all-true block of the 3-D bool ``mask`` and the largest box scale.

    For each z-start ``z0`` (taken in decreasing order of a bound) the slices ``z0..z1`` are
    ANDed downwards into a slab, and the histogram-stack maximal rectangle (``rectangle.py``'s
    method) runs on each slab: every maximal block is met, O(nz²·ny·nx). Returns ``(volume, a,
    b, c, x_lo, y_lo, z_lo, scale)``: the block of ``a x b x c`` points (along x, y, z) with the
    largest ``a·b·c``, ties to the smallest ``(z_lo, y_lo, x_lo, z_hi, y_hi, x_hi)`` in
    lexicographic order (all 0 when ``mask`` has no true point), and the largest
    ``min(a·step/width, b·step/height, c·step/depth)`` over the blocks.

    ``prune = 1``: the volume only (the scale is then 0.0): a z-start whose slice count times its
    depth, or a slab whose point count (or, once scanned, its largest rectangle's area) times
    the remaining depth, is below the best volume is not pursued; ``prune = 2``: the scale only
    (the block is then all 0): the same with ``sqrt(count·step²/(width·height))`` (and
    ``depth``) against the best scale; 0: both, no pruning. The bounds are strict, so pruning
    changes no result. Validates nothing."""
    nz, ny, nx = mask.shape
    slab = np.empty((ny, nx), dtype=np.bool_)
    hist = np.zeros(nx, dtype=np.int64)
    stack = np.empty(nx + 1, dtype=np.int64)
    best = 0
    ba, bb, bc, bx, by, bz, bx1, by1, bz1 = 0, 0, 0, -1, -1, -1, -1, -1, -1
    scale = 0.0
    want_volume = prune != 2
    want_scale = prune != 1
    # The result does not depend on the order of the z-starts (the tie-break is a total order):
    # take them by decreasing bound (the slice's count times the depth below it) so that a
    # large box is met early and the bounds prune the rest.
    bound = np.zeros(nz, dtype=np.int64)
    for iz in range(nz):
        for iy in range(ny):
            for ix in range(nx):
                bound[iz] += mask[iz, iy, ix]
        bound[iz] *= nz - iz
    for z0 in np.argsort(-bound, kind="mergesort"):
        if prune == 1 and bound[z0] < best:
            break
        cnt = 0
        for iy in range(ny):
            for ix in range(nx):
                slab[iy, ix] = mask[z0, iy, ix]
                cnt += slab[iy, ix]
        if prune == 2 and min(math.sqrt(cnt * (step * step) / (width * height)),
                              (nz - z0) * step / depth) < scale:
            continue
        for z1 in range(z0, nz):
            if z1 > z0:
                cnt = 0
                for iy in range(ny):
                    for ix in range(nx):
                        t = slab[iy, ix] and mask[z1, iy, ix]
                        slab[iy, ix] = t
                        cnt += t
            if cnt == 0:
                break
            if prune == 1 and cnt * (nz - z0) < best:
                break
            if prune == 2 and math.sqrt(cnt * (step * step) / (width * height)) < scale:
                break
            c = z1 - z0 + 1
            area = 0
            for ix in range(nx):
                hist[ix] = 0
            for iy in range(ny):
                for ix in range(nx):
                    hist[ix] = hist[ix] + 1 if slab[iy, ix] else 0
                top = 0
                for ix in range(nx + 1):
                    cur = hist[ix] if ix < nx else 0
                    while top > 0 and hist[stack[top - 1]] >= cur:
                        b = hist[stack[top - 1]]
                        top -= 1
                        left = stack[top - 1] + 1 if top > 0 else 0
                        a = ix - left
                        if a <= 0 or b <= 0:
                            continue
                        area = max(area, a * b)
                        if want_scale:
                            sc = min(min(a * step / width, b * step / height), c * step / depth)
                            if sc > scale:
                                scale = sc
                        if want_volume:
                            vol = a * b * c
                            y_lo = iy - b + 1
                            x1 = ix - 1
                            better = vol > best
                            if vol == best and not better:
                                # Lexicographic (z_lo, y_lo, x_lo, z_hi, y_hi, x_hi).
                                if z0 != bz:
                                    better = z0 < bz
                                elif y_lo != by:
                                    better = y_lo < by
                                elif left != bx:
                                    better = left < bx
                                elif z1 != bz1:
                                    better = z1 < bz1
                                elif iy != by1:
                                    better = iy < by1
                                else:
                                    better = x1 < bx1
                            if better:
                                best = vol
                                ba, bb, bc = a, b, c
                                bx, by, bz, bx1, by1, bz1 = left, y_lo, z0, x1, iy, z1
                    stack[top] = ix
                    top += 1
            # A deeper slab's rectangles are no larger than this one's largest.
            if prune == 1 and area * (nz - z0) < best:
                break
            if prune == 2 and math.sqrt(area * (step * step) / (width * height)) < scale:
                break
    if best == 0:
        bx, by, bz = 0, 0, 0
    return best, ba, bb, bc, bx, by, bz, scale


@jit
def _characterize3d_kernel(values, labels, signs, step, x0, y0, z0, box):
    """Every characteristic of every label as rows of :data:`~._columns.COLUMNS3D` (float64;
    column ``C3.<name>`` holds ``<name>``), sorted by volume_points descending, ties by label
    (the planar ``_characterize_kernel``'s order). ``box`` false: the box columns are NaN."""
    k = signs.shape[0]
    count, surf, mean, vmin, sums, lo, hi = _stats3d_kernel(values, labels, k)
    median, std = _gather3d_kernel(values, labels, count, mean)
    d2, centre = _inscribed3d_kernel(labels, lo, hi)
    order = np.argsort(-count * (k + 1) + np.arange(k), kind="mergesort")
    s3 = step * step * step
    rows = np.empty((k, N_COLUMNS3D))
    for r in range(k):
        j = order[r]
        n = count[j]
        rows[r, C3.label] = j + 1
        rows[r, C3.sign] = signs[j]
        rows[r, C3.volume_points] = n
        rows[r, C3.volume] = n * s3
        rows[r, C3.surface_points] = surf[j]
        rows[r, C3.compactness] = float(surf[j]) ** 3 / float(n) ** 2
        rows[r, C3.mean] = mean[j]
        rows[r, C3.std] = std[j]
        rows[r, C3.median] = median[j]
        rows[r, C3.min] = vmin[j]
        rows[r, C3.centroid_x] = x0 + step * (sums[j, 0] / n)
        rows[r, C3.centroid_y] = y0 + step * (sums[j, 1] / n)
        rows[r, C3.centroid_z] = z0 + step * (sums[j, 2] / n)
        rows[r, C3.x_min] = x0 + step * lo[j, 0]
        rows[r, C3.x_max] = x0 + step * hi[j, 0]
        rows[r, C3.y_min] = y0 + step * lo[j, 1]
        rows[r, C3.y_max] = y0 + step * hi[j, 1]
        rows[r, C3.z_min] = z0 + step * lo[j, 2]
        rows[r, C3.z_max] = z0 + step * hi[j, 2]
        rows[r, C3.inscribed_radius] = (math.sqrt(float(d2[j])) - 0.5) * step
        rows[r, C3.inscribed_x] = x0 + step * centre[j, 0]
        rows[r, C3.inscribed_y] = y0 + step * centre[j, 1]
        rows[r, C3.inscribed_z] = z0 + step * centre[j, 2]
        if box:
            sub = labels[lo[j, 2]:hi[j, 2] + 1, lo[j, 1]:hi[j, 1] + 1,
                         lo[j, 0]:hi[j, 0] + 1] == j + 1
            vol, a, b, c, bx, by, bz, _ = _box_kernel(sub, 1.0, 1.0, 1.0, 1.0, 1)
            rows[r, C3.box_nx] = a
            rows[r, C3.box_ny] = b
            rows[r, C3.box_nz] = c
            rows[r, C3.box_size_x] = a * step
            rows[r, C3.box_size_y] = b * step
            rows[r, C3.box_size_z] = c * step
            rows[r, C3.box_volume] = vol * s3
            rows[r, C3.box_x] = x0 + step * (lo[j, 0] + bx + 0.5 * (a - 1))
            rows[r, C3.box_y] = y0 + step * (lo[j, 1] + by + 0.5 * (b - 1))
            rows[r, C3.box_z] = z0 + step * (lo[j, 2] + bz + 0.5 * (c - 1))
        else:
            for col in range(C3.box_nx, N_COLUMNS3D):
                rows[r, col] = np.nan
    return rows


@jit
def _layer3d_kernel(layer, labels, order, step):
    """Per workspace, in the order of ``order`` (int64: the label of each row of
    :func:`_characterize3d_kernel`, its column ``C3.label``), the mean and the min of the
    per-point ``layer`` over the workspace's points and their sum times ``step³``
    (Neumaier-compensated, as the |values| mean): a (k, 3) array, columns mean, min, integral
    (:data:`~._columns.LAYER3D_COLUMNS`'s order)."""
    nz, ny, nx = labels.shape
    k = order.shape[0]
    slot = np.full(k, -1, dtype=np.int64)   # label - 1 -> row
    for r in range(k):
        slot[order[r] - 1] = r
    count = np.zeros(k, dtype=np.int64)
    total = np.zeros(k, dtype=np.float64)
    comp = np.zeros(k, dtype=np.float64)
    vmin = np.full(k, np.inf)
    for iz in range(nz):
        for iy in range(ny):
            for ix in range(nx):
                lab = labels[iz, iy, ix]
                if lab == 0:
                    continue
                j = slot[lab - 1]
                a = layer[iz, iy, ix]
                count[j] += 1
                t = total[j] + a
                if abs(total[j]) >= abs(a):
                    comp[j] += (total[j] - t) + a
                else:
                    comp[j] += (a - t) + total[j]
                total[j] = t
                vmin[j] = min(vmin[j], a)
    s3 = step * step * step
    out = np.empty((k, 3))
    for j in range(k):
        full = total[j] + comp[j]
        out[j, 0] = full / count[j] if count[j] > 0 else np.nan
        out[j, 1] = vmin[j] if count[j] > 0 else np.nan
        out[j, 2] = full * s3
    return out
