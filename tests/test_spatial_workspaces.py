"""Tests of samm.workspaces.spatial: hand-checked grids, the digital ball, validation, and the
kernels against their NumPy/SciPy references and brute force.

Bit for bit (``assert_array_equal``): labels, signs, every count, the box, ``min`` and
``median`` (the same values selected), the bounding box, the inscribed sphere's radius and centre
(the same integer squared distance; ``sqrt`` correctly rounded in both) and every length made
of a grid index (``x0 + i·s`` the same expression). To 1e-12 only: ``mean`` (the kernel's
compensated sum against NumPy's pairwise sum), ``std`` (the kernel's two-pass sum about its own
mean) and the centroid (an integer sum divided, against the mean of the positions).
"""

from __future__ import annotations

import json
import math
from pathlib import Path

import numpy as np
import pytest
from numpy.testing import assert_allclose, assert_array_equal
from scipy import ndimage

from samm import _jit
from samm.workspaces.spatial import (
    COLUMNS3D,
    SpatialWorkspaces,
    box_scale3d,
    characterize3d,
    label3d,
)
from samm.workspaces.spatial._kernels import _box_kernel
from samm.workspaces.spatial._reference import (
    _box_reference,
    _box_scale3d_reference,
    _characterize3d_reference,
    _label3d_reference,
)

SEED = 35
INT_FIELDS = {"label", "sign", "volume_points", "surface_points", "box_nx", "box_ny", "box_nz"}
APPROX_FIELDS = {"mean", "std", "centroid_x", "centroid_y", "centroid_z"}


# --------------------------------------------------------------------------------------------------
# Random maps
# --------------------------------------------------------------------------------------------------


def smooth_map(rng, shape, threshold=None):
    """A smooth random field cut around 0: blobs of both signs, with holes; a few NaNs."""
    field = ndimage.gaussian_filter(rng.standard_normal(shape), rng.uniform(0.6, 3.0))
    field /= max(np.abs(field).max(), 1e-300)
    cut = rng.uniform(0.0, 0.5) if threshold is None else threshold
    values = np.where(np.abs(field) > cut, field, 0.0)
    values[rng.random(shape) < 0.01] = np.nan
    return values


def sign_noise(rng, shape, density):
    """Each point usable with probability ``density``, of either sign."""
    usable = rng.random(shape) < density
    sign = np.where(rng.random(shape) < 0.5, -1.0, 1.0)
    return np.where(usable, sign * rng.uniform(0.1, 1.0, shape), 0.0)


SHAPES = [(1, 1, 1), (1, 1, 9), (1, 7, 1), (8, 1, 1), (1, 6, 5), (4, 1, 6), (5, 5, 1), (2, 2, 2),
          (9, 10, 11), (16, 5, 12), (20, 20, 20)]


def assert_same(a: SpatialWorkspaces, b: SpatialWorkspaces, scale: float):
    da, db = a.to_dict(), b.to_dict()
    assert list(da) == list(db)
    for name in da:
        assert da[name].dtype == db[name].dtype, name
        if name in APPROX_FIELDS:
            assert_allclose(da[name], db[name], rtol=1e-12, atol=1e-12 * scale, err_msg=name)
        else:
            assert_array_equal(da[name], db[name], err_msg=name)


# --------------------------------------------------------------------------------------------------
# Labelling
# --------------------------------------------------------------------------------------------------


def test_label3d_is_six_connected():
    values = np.zeros((2, 2, 2))
    values[0, 0, 0] = values[1, 1, 0] = 1.0   # an edge neighbour (dz = dy = 1)
    values[0, 1, 1] = 1.0                      # a vertex neighbour of (1, 0, 0) below
    values[1, 0, 1] = -1.0
    labels, signs = label3d(values)
    assert_array_equal(labels, [[[1, 0], [0, 2]], [[0, 3], [4, 0]]])
    assert_array_equal(signs, [1, 1, -1, 1])
    values[0, 1, 0] = 1.0                      # a face neighbour of all three positive points
    labels, signs = label3d(values)
    assert_array_equal(labels, [[[1, 0], [1, 1]], [[0, 2], [1, 0]]])
    assert_array_equal(signs, [1, -1])


def test_label3d_signs_split_and_nan_is_unusable():
    values = np.array([[[0.5, -0.5, np.nan, 0.2]]])
    labels, signs = label3d(values)
    assert_array_equal(labels, [[[1, 2, 0, 3]]])
    assert_array_equal(signs, [1, -1, 1])
    labels, signs = label3d(np.zeros((3, 4, 5)))
    assert labels.shape == (3, 4, 5)
    assert not labels.any()
    assert signs.size == 0
    labels, signs = label3d(np.full((2, 3, 1), np.nan))
    assert not labels.any()
    assert signs.size == 0


@pytest.mark.parametrize("kind", ["smooth", "noise"])
def test_label3d_matches_scipy(kind):
    rng = np.random.default_rng(SEED + (kind == "noise"))
    counts = {1: 0, -1: 0}
    for trial in range(40):
        shape = SHAPES[trial] if trial < len(SHAPES) else tuple(rng.integers(1, 24, size=3))
        if kind == "smooth":
            values = smooth_map(rng, shape)
        else:
            values = sign_noise(rng, shape, (0.1, 0.3, 0.5, 0.7, 0.95)[trial % 5])
        labels, signs = label3d(values)
        ref_labels, ref_signs = _label3d_reference(values)
        assert labels.dtype == np.int32
        assert signs.dtype == np.int8
        assert_array_equal(labels, ref_labels)
        assert_array_equal(signs, ref_signs)
        for s in (1, -1):
            counts[s] += int(np.count_nonzero(signs == s))
    assert min(counts.values()) > 50  # both signs were exercised


# --------------------------------------------------------------------------------------------------
# Characterization: hand-checked grids
# --------------------------------------------------------------------------------------------------


def test_a_cuboid():
    values = np.zeros((6, 7, 8))
    values[1:4, 2:6, 1:6] = -0.25          # 5 x 4 x 3 points (x, y, z)
    s = 0.5
    ws = characterize3d(values, step=s, origin=(1.0, -2.0, 3.0))
    assert len(ws) == 1
    assert ws.sign[0] == -1
    assert ws.volume_points[0] == 60
    assert ws.volume[0] == 60 * s**3
    assert ws.surface_points[0] == 60 - 3 * 2 * 1   # the interior is 3 x 2 x 1
    assert ws.compactness[0] == 54**3 / 60**2
    assert_allclose([ws.centroid_x[0], ws.centroid_y[0], ws.centroid_z[0]],
                    [1.0 + 3 * s, -2.0 + 3.5 * s, 3.0 + 2 * s])
    assert (ws.x_min[0], ws.x_max[0], ws.z_min[0], ws.z_max[0]) == (1.5, 3.5, 3.5, 4.5)
    # Nearest outside point of the best centre at 2 steps (along z: 3 layers); the first
    # such point in C order is (ix, iy, iz) = (2, 3, 2).
    assert ws.inscribed_radius[0] == 1.5 * s
    assert (ws.inscribed_x[0], ws.inscribed_y[0], ws.inscribed_z[0]) == (2.0, -0.5, 4.0)
    assert (ws.box_nx[0], ws.box_ny[0], ws.box_nz[0]) == (5, 4, 3)
    assert ws.box_volume[0] == 60 * s**3
    assert ws.box_size_y[0] == 2.0
    assert (ws.box_x[0], ws.box_y[0], ws.box_z[0]) == (2.5, -0.25, 4.0)
    assert ws.mean[0] == ws.median[0] == ws.min[0] == 0.25
    assert ws.std[0] == 0.0


def test_the_grid_edge_counts_as_outside():
    ws = characterize3d(np.ones((3, 3, 3)), step=1.0)
    assert ws.surface_points[0] == 26
    assert ws.inscribed_radius[0] == 1.5   # the centre's nearest outside point: 2 steps away
    one = characterize3d(np.ones((1, 1, 1)), step=2.0)
    assert one.surface_points[0] == 1
    assert one.inscribed_radius[0] == 1.0
    assert one.compactness[0] == 1.0


def test_statistics_of_the_values():
    values = np.zeros((2, 3, 3))
    values[0] = np.arange(1.0, 10.0).reshape(3, 3)
    values[1, 0, 0] = 10.0
    ws = characterize3d(values, step=1.0, box=False)
    a = np.arange(1.0, 11.0)
    assert_allclose([ws.mean[0], ws.std[0]], [a.mean(), a.std()], rtol=1e-15)
    assert ws.median[0] == 5.5
    assert ws.min[0] == 1.0


def test_the_box_tie_break():
    """Largest a·b·c, then the smallest (z_lo, y_lo, x_lo, z_hi, y_hi, x_hi)."""
    mask = np.zeros((1, 2, 2), dtype=bool)
    mask[0, 0, 0] = mask[0, 0, 1] = mask[0, 1, 0] = True   # 2 x 1 along x or 1 x 2 along y
    assert _box_kernel(mask, 1.0, 1.0, 1.0, 1.0, 1)[:7] == (2, 2, 1, 1, 0, 0, 0)
    mask = np.zeros((3, 3, 5), dtype=bool)
    mask[2, 0, 0:2] = True                 # volume 2, late in z
    mask[0, 2, 3:5] = True                 # volume 2, first in C order: this one
    mask[1, 1, 2] = mask[2, 1, 2] = True   # volume 2 along z, corner (2, 1, 1): between them
    assert _box_kernel(mask, 1.0, 1.0, 1.0, 1.0, 1)[:7] == (2, 2, 1, 1, 3, 2, 0)
    assert _box_reference(mask) == (2, 2, 1, 1, 3, 2, 0)
    assert _box_kernel(np.zeros((2, 2, 2), bool), 1.0, 1.0, 1.0, 1.0, 1)[:7] == (0,) * 7


# --------------------------------------------------------------------------------------------------
# The digital ball
# --------------------------------------------------------------------------------------------------

# A point at depth t below a surface of outward unit normal n has a face neighbour outside when
# t < max_i |n_i|: the surface points are a layer of ‖n‖∞ points per unit area, so
# σ ≈ R²·∫_S² ‖n‖∞ dΩ = R²·6·(area of {2x² + y² ≤ 1, x² + 2y² ≤ 1}) = 12√2·atan(1/√2)·R²,
# and with V ≈ 4πR³/3 the compactness of a digital ball of radius R tends to
# ζ∞ = (12√2·atan(1/√2))³ / (4π/3)² ≈ 64.946 (not 36π ≈ 113.1, the continuous sphere's
# (area)³/V²: σ counts points, not area). At R = 10 it is 53.82, at R = 40 61.73.
SIGMA_PER_R2 = 12.0 * math.sqrt(2.0) * math.atan(1.0 / math.sqrt(2.0))
ZETA_BALL = SIGMA_PER_R2**3 / (4.0 * math.pi / 3.0) ** 2


def ball(radius):
    n = 2 * radius + 3
    i = np.arange(n) - (radius + 1)
    z, y, x = np.meshgrid(i, i, i, indexing="ij")
    return x * x + y * y + z * z <= radius * radius


def test_ball_against_brute_force():
    r = 6
    inside = ball(r)
    ws = characterize3d(inside.astype(float), step=1.0, box=False)
    pts = np.argwhere(inside)
    member = {tuple(p) for p in pts}
    faces = [(1, 0, 0), (-1, 0, 0), (0, 1, 0), (0, -1, 0), (0, 0, 1), (0, 0, -1)]
    sigma = sum(any((p[0] + d[0], p[1] + d[1], p[2] + d[2]) not in member for d in faces)
                for p in map(tuple, pts))
    assert ws.volume_points[0] == len(pts)
    assert ws.surface_points[0] == sigma
    # The inscribed sphere: every member's squared distance to every outside point of the
    # padded grid; the largest of the nearest, first in C order.
    out = np.argwhere(~np.pad(inside, 1)) - 1
    d2 = np.array([((out - p) ** 2).sum(axis=1).min() for p in pts])
    first = pts[np.argmax(d2)]
    # ... at the centre, whose nearest outside point is the smallest |v|² > r² of the lattice
    i = np.arange(-r - 1, r + 2)
    sq = (i[:, None, None] ** 2 + i[None, :, None] ** 2 + i[None, None, :] ** 2).ravel()
    assert tuple(first) == (r + 1,) * 3
    assert d2.max() == sq[sq > r * r].min()
    assert ws.inscribed_radius[0] == math.sqrt(d2.max()) - 0.5
    assert (ws.inscribed_z[0], ws.inscribed_y[0], ws.inscribed_x[0]) == tuple(first)


def test_ball_compactness_tends_to_the_derived_limit():
    zeta = {}
    for r in (10, 20, 40):
        ws = characterize3d(ball(r).astype(float), step=1.0, box=False)
        zeta[r] = ws.compactness[0]
        assert ws.surface_points[0] / r**2 < SIGMA_PER_R2
    err = {r: ZETA_BALL - z for r, z in zeta.items()}
    assert 0 < err[40] < err[20] < err[10]          # from below, toward the limit
    assert err[40] / ZETA_BALL < 0.06
    # The error is O(1/R): Richardson's extrapolation 2ζ(40) - ζ(20) lands on the limit.
    assert abs(2 * zeta[40] - zeta[20] - ZETA_BALL) / ZETA_BALL < 0.005


# --------------------------------------------------------------------------------------------------
# Kernels against references
# --------------------------------------------------------------------------------------------------


@pytest.mark.parametrize("kind", ["smooth", "noise"])
def test_characterize3d_matches_reference_with_box(kind):
    rng = np.random.default_rng(SEED + 2 + (kind == "noise"))
    seen = 0
    for trial in range(50):
        shape = (SHAPES[trial] if trial < len(SHAPES) - 1
                 else tuple(rng.integers(1, 13, size=3)))
        values = (smooth_map(rng, shape) if kind == "smooth"
                  else sign_noise(rng, shape, (0.3, 0.6, 0.9)[trial % 3]))
        step = float(rng.uniform(0.05, 2.0))
        origin = tuple(float(c) for c in rng.uniform(-20, 20, size=3))
        scale = sum(abs(c) for c in origin) + step * max(shape)
        ws = characterize3d(values, step=step, origin=origin)
        assert_same(ws, _characterize3d_reference(values, step=step, origin=origin), scale)
        seen += len(ws)
    assert seen > 100


def test_characterize3d_matches_reference_without_box():
    rng = np.random.default_rng(SEED + 4)
    for trial in range(12):
        shape = tuple(rng.integers(1, 36, size=3)) if trial else (30, 30, 30)
        values = smooth_map(rng, shape)
        step, origin = 0.01, (-0.2, 0.1, -0.05)
        ws = characterize3d(values, step=step, origin=origin, box=False)
        assert not ws.has_box
        assert ws.box_volume is None
        ref = _characterize3d_reference(values, step=step, origin=origin, box=False)
        assert_same(ws, ref, 1.0)
        with_box = characterize3d(values, step=step, origin=origin)
        for name, col in ws.to_dict().items():   # box=False changes nothing else
            assert_array_equal(col, getattr(with_box, name), err_msg=name)


def test_box_kernel_matches_brute_force():
    rng = np.random.default_rng(SEED + 5)
    for trial in range(150):
        shape = tuple(rng.integers(1, 8, size=3))
        density = (0.5, 0.8, 0.95)[trial % 3]
        mask = rng.random(shape) < density
        if trial % 7 == 0:   # a smooth blob with holes
            mask = ndimage.gaussian_filter(rng.standard_normal(shape), 1.0) > -0.1
        got = _box_kernel(mask, 1.0, 1.0, 1.0, 1.0, 1)[:7]
        assert got == _box_reference(mask), (trial, shape)
        assert _box_kernel(mask, 1.0, 1.0, 1.0, 1.0, 0)[:7] == got   # pruning changes nothing


def test_box_scale3d_matches_brute_force():
    rng = np.random.default_rng(SEED + 6)
    for trial in range(120):
        shape = tuple(rng.integers(1, 8, size=3))
        mask = rng.random(shape) < (0.5, 0.8, 0.95)[trial % 3]
        w, h, d = (float(x) for x in rng.uniform(0.1, 3.0, size=3))
        step = float(rng.uniform(0.1, 1.0))
        got = box_scale3d(mask, width=w, height=h, depth=d, step=step)
        assert got == _box_scale3d_reference(mask, width=w, height=h, depth=d, step=step)
        assert got == _box_kernel(mask, step, w, h, d, 0)[7]   # unpruned


def test_box_scale3d_hand_cases():
    mask = np.zeros((4, 5, 6), dtype=bool)
    mask[1:4, 0:2, 1:6] = True          # 5 x 2 x 3 cells
    assert box_scale3d(mask, width=5.0, height=2.0, depth=3.0, step=1.0) == 1.0
    assert box_scale3d(mask, width=2.0, height=2.0, depth=2.0, step=1.0) == 1.0
    assert box_scale3d(mask, width=1.0, height=4.0, depth=1.0, step=1.0) == 0.5
    assert box_scale3d(np.zeros((2, 2, 2), bool), width=1.0, height=1.0, depth=1.0,
                       step=1.0) == 0.0


# --------------------------------------------------------------------------------------------------
# The result, given labels, validation
# --------------------------------------------------------------------------------------------------


def test_result_object():
    rng = np.random.default_rng(SEED + 7)
    values = smooth_map(rng, (12, 10, 9), threshold=0.2)
    ws = characterize3d(values, step=0.1)
    assert list(ws.to_dict()) == list(COLUMNS3D)
    assert ws.has_box
    json.dumps(ws.rows())
    with pytest.raises(ValueError, match="read-only"):
        ws.volume[0] = 1.0
    assert np.all(np.diff(ws.volume_points) <= 0)
    assert np.all(ws.box_volume <= ws.volume + 1e-15)
    assert np.all(ws.inscribed_radius > 0)
    assert np.all(ws.min <= ws.median)
    empty = characterize3d(np.zeros((2, 3, 4)), step=1.0, box=False)
    assert len(empty) == 0
    assert not empty.has_box
    assert len(characterize3d(np.zeros((2, 3, 4)), step=1.0).box_x) == 0
    with pytest.raises(ValueError, match="every box_"):
        SpatialWorkspaces(**{**ws.to_dict(), "box_x": None})


def test_passing_labels_gives_the_same_result():
    rng = np.random.default_rng(SEED + 8)
    values = sign_noise(rng, (9, 8, 7), 0.6)
    labels, signs = label3d(values)
    assert_same(characterize3d(values, labels.astype(np.int64), signs, step=0.3),
                characterize3d(values, step=0.3), 3.0)


def test_validation_names_the_bad_input():
    values = np.ones((2, 2, 2))
    with pytest.raises(ValueError, match="3-D"):
        label3d(np.ones((2, 2)))
    with pytest.raises(ValueError, match="inf"):
        characterize3d(np.full((1, 1, 2), np.inf), step=1.0)
    with pytest.raises(ValueError, match="dtype"):
        label3d(np.ones((1, 1, 1), dtype=complex))
    with pytest.raises(ValueError, match="step"):
        characterize3d(values, step=0.0)
    with pytest.raises(ValueError, match="origin"):
        characterize3d(values, step=1.0, origin=(0.0, 0.0))
    with pytest.raises(ValueError, match="origin"):
        characterize3d(values, step=1.0, origin=(0.0, np.nan, 0.0))
    labels, signs = label3d(values)
    with pytest.raises(ValueError, match="both"):
        characterize3d(values, labels, step=1.0)
    with pytest.raises(ValueError, match="inconsistent"):
        characterize3d(values, labels, -signs, step=1.0)
    with pytest.raises(ValueError, match="no point"):
        characterize3d(values, 2 * labels, np.array([1, 1]), step=1.0)
    with pytest.raises(ValueError, match="mask"):
        box_scale3d(np.ones((2, 2)), width=1.0, height=1.0, depth=1.0, step=1.0)
    with pytest.raises(Exception, match="depth"):
        box_scale3d(np.ones((2, 2, 2), bool), width=1.0, height=1.0, depth=-1.0, step=1.0)


def test_the_cache_stamp_covers_the_spatial_kernels():
    package = Path(_jit.__file__).resolve().parent
    stamped = {p.relative_to(package).as_posix() for p in _jit._kernel_sources(package)}
    assert {"workspaces/spatial/_kernels.py", "workspaces/spatial/_columns.py"} <= stamped


def test_the_package_loads_without_numba_and_its_lazy_names_resolve():
    """``import samm.workspaces.spatial`` (the result type, the columns) imports no Numba; the
    kernels load on first use, and the ``if TYPE_CHECKING:`` imports are the ``_WHERE`` table."""
    import ast
    import importlib.util
    import subprocess
    import sys

    code = """
import sys
import samm.workspaces.spatial as sp
assert "numba" not in sys.modules, "numba imported"
from samm.workspaces.spatial import label3d, _box_kernel
from samm.workspaces.spatial._compute import label3d as lab
assert label3d is lab and "characterize3d" in dir(sp)
print("ok")
"""
    done = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                          timeout=300, check=False)
    assert done.returncode == 0, done.stderr
    assert done.stdout.strip() == "ok"
    import samm.workspaces.spatial as mod

    tree = ast.parse(Path(mod.__file__).read_text(encoding="utf-8"))
    block = next(node for node in tree.body if isinstance(node, ast.If)
                 and isinstance(node.test, ast.Name) and node.test.id == "TYPE_CHECKING")
    imported = {}
    for node in block.body:
        source = importlib.util.resolve_name("." * node.level + (node.module or ""), mod.__name__)
        for alias in node.names:
            imported[alias.asname or alias.name] = source
    where = {name: importlib.util.resolve_name(path, mod.__name__)
             for name, path in mod._WHERE.items()}
    assert imported == where
