"""Workspaces of a manipulability map and their characterization.

A manipulability map is a 2-D float array ``values`` of shape ``(ny, nx)``: ``values[iy, ix]`` is
the map at the grid point ``(x0 + ix*step, y0 + iy*step)``. A point is usable when its value is
non-zero (0 and NaN mean unusable); a usable point has a sign. A *workspace* is a connected
component, in 4-connectivity, of the map's positive points or, separately, of its negative points:
a positive and a negative point that touch belong to different workspaces.

:func:`label` numbers the workspaces; :func:`characterize` measures each of them (area,
perimeter, compactness, statistics of ``|values|``, centroid, bounding box, largest inscribed
disc) with the exact definitions of the thesis [1]_.

References
----------
.. [1] W. K. Harris, "Optimal Design of a Planar 3-RPR Haptic Interface Based on
   Manipulability", MSc thesis, Brigham Young University, 2010.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, fields

import numpy as np

from .._jit import jit
from .characteristics import CHARACTERISTICS, COL, COLUMNS, N_COLUMNS

__all__ = ["CHARACTERISTICS", "COLUMNS", "N_COLUMNS", "Workspaces", "characterize", "label"]


# --------------------------------------------------------------------------------------------------
# Result type
# --------------------------------------------------------------------------------------------------
def _attributes_doc() -> str:
    """The numpydoc Attributes section of :class:`Workspaces`, from the registry."""
    lines = []
    for c in CHARACTERISTICS:
        lines.append(f"    {c.name} : ndarray of shape (k,), {c.dtype}")
        words = c.doc.split()
        line = "       "
        for w in words:
            if len(line) + 1 + len(w) > 96:
                lines.append(line)
                line = "       "
            line += " " + w
        lines.append(line)
    return "\n".join(lines)


def _fields_from_registry(cls):
    """Give ``cls`` one ndarray field per characteristic, in the registry's order, then make it
    a frozen dataclass (its docstring's ``{attributes}`` filled in from the registry)."""
    cls.__annotations__ = {c.name: np.ndarray for c in CHARACTERISTICS}
    cls.__doc__ = cls.__doc__.replace("{attributes}", _attributes_doc())
    return dataclass(frozen=True, eq=False)(cls)


_DTYPES = {c.name: np.dtype(c.dtype) for c in CHARACTERISTICS}


@_fields_from_registry
class Workspaces:
    """Characteristics of the workspaces of one manipulability map, one element per workspace.

    Every attribute is a read-only 1-D ndarray of shape ``(k,)``, ``k`` being the number of
    workspaces; the workspaces are sorted by ``area_points`` descending, ties by ``label``.
    Physical quantities use the grid's ``step`` and ``origin`` (see :func:`characterize`).
    The attributes are the characteristics of :mod:`samm.workspaces.characteristics`, in its
    order and with its dtypes.

    Attributes
    ----------
{attributes}

    Examples
    --------
    >>> import numpy as np
    >>> from samm.workspaces import characterize
    >>> ws = characterize(np.ones((3, 3)), step=0.5)
    >>> len(ws)
    1
    >>> ws.rows()[0]["perimeter_points"], ws.rows()[0]["area"]
    (8, 2.25)
    """

    def __post_init__(self):
        n = None
        for f in fields(self):
            arr = np.array(getattr(self, f.name), dtype=_DTYPES[f.name], copy=True)
            if arr.ndim != 1:
                raise ValueError(f"Workspaces.{f.name}: must be 1-D, got shape {arr.shape}")
            if n is None:
                n = arr.shape[0]
            elif arr.shape[0] != n:
                raise ValueError(f"Workspaces.{f.name}: has {arr.shape[0]} elements, expected {n}")
            arr.setflags(write=False)
            object.__setattr__(self, f.name, arr)

    def __len__(self) -> int:
        """Return the number of workspaces."""
        return int(self.label.shape[0])

    def __repr__(self) -> str:
        return f"Workspaces(n={len(self)}, area_points={self.area_points.tolist()})"

    def to_dict(self) -> dict[str, np.ndarray]:
        """Return the columns as ``{name: ndarray of shape (k,)}``, in field order."""
        return {f.name: getattr(self, f.name) for f in fields(self)}

    def rows(self) -> list[dict[str, int | float]]:
        """Return one dict of Python scalars (``int`` or ``float``) per workspace, for JSON."""
        names = [f.name for f in fields(self)]
        columns = [getattr(self, name).tolist() for name in names]
        return [dict(zip(names, row, strict=True)) for row in zip(*columns, strict=True)]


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


# --------------------------------------------------------------------------------------------------
# Validation
# --------------------------------------------------------------------------------------------------


def _check_values(values) -> np.ndarray:
    arr = np.asarray(values)
    if arr.ndim != 2:
        raise ValueError(f"values: must be a 2-D array of shape (ny, nx), got shape {arr.shape}")
    if not (
        np.issubdtype(arr.dtype, np.floating)
        or np.issubdtype(arr.dtype, np.integer)
        or arr.dtype == np.bool_
    ):
        raise ValueError(f"values: must be a real float array, got dtype {arr.dtype}")
    arr = np.ascontiguousarray(arr, dtype=np.float64)
    if np.isinf(arr).any():
        raise ValueError("values: must be finite or NaN (NaN means unusable), got ±inf")
    return arr


def _check_grid(step, origin) -> tuple[float, float, float]:
    try:
        s = float(step)
    except (TypeError, ValueError):
        raise ValueError(f"step = {step!r}: must be a positive finite number") from None
    if not (math.isfinite(s) and s > 0.0):
        raise ValueError(f"step = {step!r}: must be a positive finite number")
    try:
        x0, y0 = (float(c) for c in origin)
    except (TypeError, ValueError):
        raise ValueError(
            f"origin = {origin!r}: must be a pair of finite numbers (x0, y0)"
        ) from None
    if not (math.isfinite(x0) and math.isfinite(y0)):
        raise ValueError(f"origin = {origin!r}: must be a pair of finite numbers (x0, y0)")
    return s, x0, y0


def _check_labels(values: np.ndarray, labels, signs) -> tuple[np.ndarray, np.ndarray]:
    if (labels is None) != (signs is None):
        raise ValueError("labels and signs: pass both (as returned by label(values)) or neither")
    lab = np.asarray(labels)
    sgn = np.asarray(signs)
    if lab.shape != values.shape:
        raise ValueError(f"labels: shape {lab.shape} differs from values' shape {values.shape}")
    if not np.issubdtype(lab.dtype, np.integer):
        raise ValueError(f"labels: must be an integer array, got dtype {lab.dtype}")
    if sgn.ndim != 1 or not (np.issubdtype(sgn.dtype, np.integer) or sgn.size == 0):
        raise ValueError(
            f"signs: must be a 1-D integer array, got {sgn.dtype} of shape {sgn.shape}"
        )
    if not np.isin(sgn, (-1, 1)).all():
        raise ValueError("signs: every element must be +1 or -1")
    k = sgn.shape[0]
    if lab.size and (lab.min() < 0 or lab.max() > k):
        raise ValueError(f"labels: must lie in 0..{k} (len(signs)), got {lab.min()}..{lab.max()}")
    lab = np.ascontiguousarray(lab, dtype=np.int32)
    sgn = np.ascontiguousarray(sgn, dtype=np.int8)
    point_sign = np.sign(np.nan_to_num(values, nan=0.0)).astype(np.int8)
    expected = np.where(lab > 0, sgn[np.maximum(lab, 1) - 1] if k else 0, 0)
    if not np.array_equal(point_sign, expected):
        raise ValueError(
            "labels, signs: inconsistent with values (labels must be > 0 exactly on the usable "
            "points, with signs[label - 1] the sign of their values); use label(values)"
        )
    return lab, sgn


# --------------------------------------------------------------------------------------------------
# Public API
# --------------------------------------------------------------------------------------------------


def label(values) -> tuple[np.ndarray, np.ndarray]:
    """Label the workspaces of a manipulability map.

    Workspaces are the connected components, in 4-connectivity, of the positive points and,
    separately, of the negative points [1]_; 0 and NaN are unusable.

    Parameters
    ----------
    values : array_like of shape (ny, nx)
        The map, real, finite or NaN; ``values[iy, ix]`` is the map at grid point ``(ix, iy)``.

    Returns
    -------
    labels : ndarray of shape (ny, nx), int32
        0 on unusable points, else the workspace's label 1 to k; labels are numbered in
        row-major order of each workspace's first point.
    signs : ndarray of shape (k,), int8
        ``signs[j - 1]`` is the sign (+1 or -1) of the workspace labelled ``j``.

    Raises
    ------
    ValueError
        If ``values`` is not 2-D, not real, or holds ±inf.

    References
    ----------
    .. [1] W. K. Harris, "Optimal Design of a Planar 3-RPR Haptic Interface Based on
       Manipulability", MSc thesis, Brigham Young University, 2010.

    Examples
    --------
    >>> import numpy as np
    >>> from samm.workspaces import label
    >>> values = np.array([[0.5, 0.4, 0.0, -0.2],
    ...                    [0.6, 0.0, 0.0, -0.3],
    ...                    [0.0, 0.0, 0.7, np.nan]])
    >>> labels, signs = label(values)
    >>> labels
    array([[1, 1, 0, 2],
           [1, 0, 0, 2],
           [0, 0, 3, 0]], dtype=int32)
    >>> signs
    array([ 1, -1,  1], dtype=int8)
    """
    arr = _check_values(values)
    return _label_kernel(arr)


def characterize(values, labels=None, signs=None, *, step, origin=(0.0, 0.0)) -> Workspaces:
    """Characterize every workspace of a manipulability map.

    Parameters
    ----------
    values : array_like of shape (ny, nx)
        The map, real, finite or NaN (0 and NaN are unusable); ``values[iy, ix]`` is the map at
        the physical point ``(x0 + ix*step, y0 + iy*step)``.
    labels : ndarray of shape (ny, nx), optional
        Workspace labels as returned by :func:`label`; computed when omitted.
    signs : ndarray of shape (k,), optional
        Workspace signs as returned by :func:`label`; pass it with ``labels``.
    step : float
        Grid step (> 0), in physical units.
    origin : tuple of float, optional
        Physical coordinates ``(x0, y0)`` of grid point ``values[0, 0]``.

    Returns
    -------
    Workspaces
        One entry per workspace, sorted by ``area_points`` descending (ties by label); empty when
        the map has no usable point. See :class:`Workspaces` for the definitions [1]_: area λ
        (points), perimeter ρ (points with a 4-neighbour outside the workspace, the grid's edge
        included), compactness ζ = ρ²/λ, mean, population std and median of ``|values|``,
        centroid, bounding box, and the largest inscribed disc: the largest disc centred on a
        grid point that stays inside the union of the workspace's cells (squares of side
        ``step``), to the grid's resolution; a one-point workspace has radius ``0.5·step``.

    Raises
    ------
    ValueError
        If ``values`` is not 2-D, not real or holds ±inf; if ``step`` is not positive and
        finite; if ``origin`` is not two finite numbers; or if ``labels``/``signs`` are not both
        given or do not match ``values``.

    References
    ----------
    .. [1] W. K. Harris, "Optimal Design of a Planar 3-RPR Haptic Interface Based on
       Manipulability", MSc thesis, Brigham Young University, 2010.

    Examples
    --------
    >>> import numpy as np
    >>> from samm.workspaces import characterize
    >>> values = np.zeros((5, 6))
    >>> values[1:4, 1:4] = 0.5   # a 3 x 3 positive block
    >>> values[2, 5] = -0.2      # a one-point negative workspace
    >>> ws = characterize(values, step=0.3, origin=(-1.0, 0.0))
    >>> ws.area_points, ws.perimeter_points, ws.sign
    (array([9, 1]), array([8, 1]), array([ 1, -1], dtype=int8))
    >>> ws.compactness
    array([7.11111111, 1.        ])
    >>> ws.centroid_x, ws.inscribed_radius
    (array([-0.4,  0.5]), array([0.45, 0.15]))
    """
    arr = _check_values(values)
    s, x0, y0 = _check_grid(step, origin)
    if labels is None and signs is None:
        lab, sgn = _label_kernel(arr)
    else:
        lab, sgn = _check_labels(arr, labels, signs)
    if sgn.shape[0] == 0:
        return _empty()
    if labels is not None:
        count = np.bincount(lab.ravel(), minlength=sgn.shape[0] + 1)[1:]
        if (count == 0).any():
            missing = int(np.flatnonzero(count == 0)[0]) + 1
            raise ValueError(f"labels: label {missing} has no point; use label(values)")
    rows = _characterize_kernel(arr, lab, sgn, s, x0, y0)
    return Workspaces(**{name: rows[:, j] for j, name in enumerate(COLUMNS)})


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


def _empty() -> Workspaces:
    return Workspaces(**{f.name: np.empty(0) for f in fields(Workspaces)})


def _assemble(*, sign, area_points, perimeter_points, step, **columns) -> Workspaces:
    """Build a Workspaces from per-label columns (index j = label j + 1), sorted (reference)."""
    k = sign.shape[0]
    lab = np.arange(1, k + 1, dtype=np.int32)
    area_points = np.asarray(area_points, dtype=np.int64)
    perimeter_points = np.asarray(perimeter_points, dtype=np.int64)
    order = np.lexsort((lab, -area_points))
    cols = {
        "label": lab,
        "sign": sign,
        "area_points": area_points,
        "area": area_points * (step * step),
        "perimeter_points": perimeter_points,
        "compactness": perimeter_points.astype(np.float64) ** 2 / area_points,
        **columns,
    }
    return Workspaces(**{f.name: np.asarray(cols[f.name])[order] for f in fields(Workspaces)})


# --------------------------------------------------------------------------------------------------
# Plain NumPy/SciPy reference (for tests)
# --------------------------------------------------------------------------------------------------


def _label_reference(values) -> tuple[np.ndarray, np.ndarray]:
    """Reference of :func:`label` with ``scipy.ndimage.label``."""
    from scipy import ndimage

    arr = _check_values(values)
    structure = ndimage.generate_binary_structure(2, 1)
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
