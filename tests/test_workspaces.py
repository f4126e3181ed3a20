"""Tests of samm.workspaces: hand-checked grids, validation, and kernel vs reference."""

from __future__ import annotations

import json
import math

import numpy as np
import pytest
from numpy.testing import assert_allclose, assert_array_equal
from scipy import ndimage

from samm.workspaces import (
    Workspaces,
    _characterize_reference,
    _label_reference,
    characterize,
    label,
)

SEED = 20100817
INT_FIELDS = ("label", "sign", "area_points", "perimeter_points")


def block(shape, rows, cols, value=1.0):
    values = np.zeros(shape)
    values[rows, cols] = value
    return values


# --------------------------------------------------------------------------------------------------
# Hand-built grids
# --------------------------------------------------------------------------------------------------


def test_single_point():
    values = block((5, 5), 2, 3, 0.7)
    ws = characterize(values, step=0.4)
    assert len(ws) == 1
    assert ws.area_points.tolist() == [1]
    assert ws.perimeter_points.tolist() == [1]
    assert_allclose(ws.compactness, [1.0])
    assert_allclose(ws.area, [0.16])
    assert_allclose(ws.inscribed_radius, [0.5 * 0.4])
    assert_allclose([ws.inscribed_x[0], ws.inscribed_y[0]], [3 * 0.4, 2 * 0.4])
    assert_allclose([ws.mean[0], ws.median[0]], [0.7, 0.7])
    assert_allclose(ws.std, [0.0], atol=0)


def test_one_point_grid():
    ws = characterize(np.array([[-2.0]]), step=1.0)
    assert ws.area_points.tolist() == [1]
    assert ws.perimeter_points.tolist() == [1]
    assert ws.sign.tolist() == [-1]
    assert_allclose(ws.inscribed_radius, [0.5])


def test_block_3x3():
    values = block((7, 8), slice(2, 5), slice(3, 6))
    ws = characterize(values, step=1.0)
    assert ws.area_points.tolist() == [9]
    assert ws.perimeter_points.tolist() == [8]
    assert_allclose(ws.compactness, [64 / 9])
    assert_allclose(ws.inscribed_radius, [1.5])  # centre (4, 3): nearest outside point at 2
    assert_allclose([ws.inscribed_x[0], ws.inscribed_y[0]], [4.0, 3.0])


def test_block_5x5():
    values = block((9, 9), slice(2, 7), slice(2, 7))
    ws = characterize(values, step=0.5)
    assert ws.area_points.tolist() == [25]
    assert ws.perimeter_points.tolist() == [16]
    assert_allclose(ws.compactness, [16**2 / 25])
    assert_allclose(ws.inscribed_radius, [2.5 * 0.5])


def test_digital_disc():
    r = 10
    iy, ix = np.mgrid[-15:16, -15:16]
    values = np.where(ix**2 + iy**2 <= r**2, 0.8, 0.0)
    step = 0.3
    ws = characterize(values, step=step)
    assert len(ws) == 1
    assert ws.area_points[0] == np.count_nonzero(values)
    assert 9 < ws.compactness[0] < 11.5
    assert abs(ws.inscribed_radius[0] - r * step) <= step
    # The nearest outside point from the centre is (±1, ±10): distance sqrt(101).
    assert_allclose(ws.inscribed_radius, [(math.sqrt(101) - 0.5) * step])
    assert_allclose([ws.inscribed_x[0], ws.inscribed_y[0]], [15 * step, 15 * step])
    assert_allclose([ws.centroid_x[0], ws.centroid_y[0]], [15 * step, 15 * step])


def test_ring_is_one_workspace_with_inner_and_outer_boundary():
    values = block((9, 9), slice(1, 8), slice(1, 8))
    values[3:6, 3:6] = 0.0  # a 3 x 3 hole in a 7 x 7 block
    labels, signs = label(values)
    assert signs.tolist() == [1]
    assert set(np.unique(labels).tolist()) == {0, 1}
    ws = characterize(values, step=1.0)
    assert ws.area_points.tolist() == [40]
    # 24 on the outer square, 12 that 4-touch the hole (the hole's diagonal corners do not).
    assert ws.perimeter_points.tolist() == [36]
    assert_allclose(ws.inscribed_radius, [math.sqrt(2) - 0.5])
    assert_allclose([ws.inscribed_x[0], ws.inscribed_y[0]], [2.0, 2.0])


def test_opposite_signs_touching_are_two_workspaces():
    values = np.zeros((5, 8))
    values[1:4, 1:4] = 0.5
    values[1:4, 4:7] = -0.5
    labels, signs = label(values)
    assert signs.tolist() == [1, -1]
    assert_array_equal(labels[1:4, 1:4], 1)
    assert_array_equal(labels[1:4, 4:7], 2)
    ws = characterize(values, labels, signs, step=1.0)
    assert ws.label.tolist() == [1, 2]  # equal areas: by label
    assert ws.sign.tolist() == [1, -1]
    assert ws.area_points.tolist() == [9, 9]
    # The middle point of each touching column counts: 8, not 7.
    assert ws.perimeter_points.tolist() == [8, 8]


def test_same_sign_blocks_touching_merge():
    values = np.zeros((5, 8))
    values[1:4, 1:4] = 0.5
    values[1:4, 4:7] = 0.9
    ws = characterize(values, step=1.0)
    assert ws.area_points.tolist() == [18]
    assert ws.perimeter_points.tolist() == [14]


def test_block_touching_grid_edge():
    values = np.zeros((5, 5))
    values[0:3, :] = 1.0  # full width, top edge
    ws = characterize(values, step=1.0)
    assert ws.area_points.tolist() == [15]
    assert ws.perimeter_points.tolist() == [12]  # only (1, 1..3) are interior
    full = characterize(np.ones((4, 4)), step=1.0)
    assert full.perimeter_points.tolist() == [12]
    assert_allclose(full.inscribed_radius, [1.5])  # beyond the edge counts as outside
    corner = characterize(block((5, 5), slice(0, 3), slice(0, 3)), step=1.0)
    assert corner.perimeter_points.tolist() == [8]


def test_diagonal_contact_is_two_workspaces():
    values = np.array([[1.0, 0.0, 0.0], [0.0, 2.0, 0.0], [0.0, 0.0, -1.0]])
    labels, signs = label(values)
    assert_array_equal(labels, [[1, 0, 0], [0, 2, 0], [0, 0, 3]])
    assert signs.tolist() == [1, 1, -1]
    ws = characterize(values, step=1.0)
    assert ws.area_points.tolist() == [1, 1, 1]
    assert ws.label.tolist() == [1, 2, 3]


def test_labels_row_major_numbering():
    values = np.array(
        [
            [0.0, 0.0, 0.0, 1.0],
            [-1.0, 0.0, 1.0, 1.0],
            [-1.0, 0.0, 0.0, 0.0],
            [0.0, 2.0, 2.0, 0.0],
        ]
    )
    labels, signs = label(values)
    assert_array_equal(labels, [[0, 0, 0, 1], [2, 0, 1, 1], [2, 0, 0, 0], [0, 3, 3, 0]])
    assert signs.dtype == np.int8
    assert labels.dtype == np.int32
    assert signs.tolist() == [1, -1, 1]


def test_statistics_on_known_values():
    values = np.zeros((5, 5))
    values[1:4, 1:4] = np.arange(1.0, 10.0).reshape(3, 3)
    ws = characterize(values, step=1.0)
    assert_allclose(ws.mean, [5.0])
    assert_allclose(ws.std, [math.sqrt(60 / 9)])
    assert_allclose(ws.median, [5.0])


def test_median_of_even_count():
    values = np.zeros((4, 4))
    values[1:3, 1:3] = [[1.0, 10.0], [3.0, 2.0]]
    ws = characterize(values, step=1.0)
    assert_allclose(ws.median, [2.5])
    assert_allclose(ws.mean, [4.0])


def test_negative_values_use_absolute_value():
    values = np.zeros((5, 5))
    values[1:4, 1:4] = -np.arange(1.0, 10.0).reshape(3, 3)
    ws = characterize(values, step=1.0)
    assert ws.sign.tolist() == [-1]
    assert_allclose(ws.mean, [5.0])
    assert_allclose(ws.std, [math.sqrt(60 / 9)])
    assert_allclose(ws.median, [5.0])


def test_nan_is_unusable():
    values = np.array([[1.0, np.nan, 1.0], [np.nan, np.nan, np.nan], [0.5, np.nan, -0.5]])
    labels, signs = label(values)
    assert_array_equal(labels, [[1, 0, 2], [0, 0, 0], [3, 0, 4]])
    assert signs.tolist() == [1, 1, 1, -1]
    ws = characterize(values, step=1.0)
    assert len(ws) == 4
    assert np.isfinite(ws.mean).all()
    # A NaN neighbour is outside: every point is on the perimeter.
    assert ws.perimeter_points.tolist() == [1, 1, 1, 1]


def test_all_zero_map_is_empty():
    for values in (np.zeros((6, 4)), np.full((3, 3), np.nan), np.zeros((0, 5))):
        labels, signs = label(values)
        assert labels.shape == values.shape
        assert signs.shape == (0,)
        ws = characterize(values, step=0.3)
        assert len(ws) == 0
        assert ws.rows() == []
        for name, arr in ws.to_dict().items():
            assert arr.shape == (0,)
            want = {"label": np.int32, "sign": np.int8}.get(
                name, np.int64 if name in INT_FIELDS else np.float64
            )
            assert arr.dtype == want, name


def test_physical_quantities_with_origin_and_step():
    step, origin = 0.3, (-2.0, 1.5)
    values = np.zeros((5, 7))
    values[1:3, 2:5] = 0.6  # iy 1..2, ix 2..4
    ws = characterize(values, step=step, origin=origin)
    assert_allclose(ws.area, [6 * step**2])
    assert_allclose(ws.centroid_x, [-2.0 + 3 * step])
    assert_allclose(ws.centroid_y, [1.5 + 1.5 * step])
    assert_allclose(ws.x_min, [-2.0 + 2 * step])
    assert_allclose(ws.x_max, [-2.0 + 4 * step])
    assert_allclose(ws.y_min, [1.5 + 1 * step])
    assert_allclose(ws.y_max, [1.5 + 2 * step])
    assert_allclose(ws.inscribed_radius, [0.5 * step])  # every point touches the outside
    assert_allclose([ws.inscribed_x[0], ws.inscribed_y[0]], [-2.0 + 2 * step, 1.5 + step])


def test_sorted_by_area_then_label():
    values = np.zeros((6, 9))
    values[0, 0] = 1.0  # label 1, area 1
    values[0, 2:4] = -1.0  # label 2, area 2
    values[2:5, 2:5] = 1.0  # label 3, area 9
    values[2:4, 7] = 1.0  # label 4, area 2 (first point (2, 7) after (2, 2))
    values[5, 8] = 1.0  # label 5, area 1
    ws = characterize(values, step=1.0)
    assert ws.label.tolist() == [3, 2, 4, 1, 5]
    assert ws.area_points.tolist() == [9, 2, 2, 1, 1]


# --------------------------------------------------------------------------------------------------
# Result type
# --------------------------------------------------------------------------------------------------


def test_workspaces_container():
    values = np.zeros((6, 6))
    values[1:4, 1:4] = 0.5
    values[5, 5] = -1.0
    ws = characterize(values, step=0.3)
    assert isinstance(ws, Workspaces)
    assert len(ws) == 2
    d = ws.to_dict()
    assert list(d) == [
        "label", "sign", "area_points", "area", "perimeter_points", "compactness", "mean",
        "std", "median", "centroid_x", "centroid_y", "x_min", "x_max", "y_min", "y_max",
        "inscribed_radius", "inscribed_x", "inscribed_y",
    ]  # fmt: skip
    assert all(arr.shape == (2,) for arr in d.values())
    rows = ws.rows()
    assert len(rows) == 2
    for row in rows:
        assert list(row) == list(d)
        for name, value in row.items():
            assert type(value) is (int if name in INT_FIELDS else float), name
    assert rows[1]["sign"] == -1
    json.dumps(rows)
    with pytest.raises(ValueError, match="read-only"):
        ws.area[0] = 1.0
    with pytest.raises(AttributeError):
        ws.area = np.zeros(2)


def test_workspaces_rejects_ragged_columns():
    cols = {name: np.zeros(2) for name in characterize(np.ones((2, 2)), step=1.0).to_dict()}
    cols["mean"] = np.zeros(3)
    with pytest.raises(ValueError, match="mean"):
        Workspaces(**cols)


# --------------------------------------------------------------------------------------------------
# Validation
# --------------------------------------------------------------------------------------------------


@pytest.mark.parametrize(
    ("values", "match"),
    [
        (np.zeros(5), "2-D"),
        (np.zeros((2, 2, 2)), "2-D"),
        (np.array([[1.0, np.inf]]), "inf"),
        (np.array([[1.0, -np.inf]]), "inf"),
        (np.zeros((2, 2), dtype=complex), "real"),
        (np.array([["a", "b"]]), "real"),
    ],
)
def test_invalid_values(values, match):
    with pytest.raises(ValueError, match=match):
        label(values)
    with pytest.raises(ValueError, match=match):
        characterize(values, step=1.0)


@pytest.mark.parametrize("step", [0.0, -0.3, np.nan, np.inf, "x", None])
def test_invalid_step(step):
    with pytest.raises(ValueError, match="step"):
        characterize(np.ones((2, 2)), step=step)


@pytest.mark.parametrize("origin", [(0.0,), (0.0, 1.0, 2.0), (np.nan, 0.0), 3.0, ("a", 0.0)])
def test_invalid_origin(origin):
    with pytest.raises(ValueError, match="origin"):
        characterize(np.ones((2, 2)), step=1.0, origin=origin)


def test_integer_and_bool_maps_are_accepted():
    ws_int = characterize(np.array([[0, 2], [0, 3]]), step=1.0)
    assert ws_int.area_points.tolist() == [2]
    assert_allclose(ws_int.mean, [2.5])
    ws_bool = characterize(np.array([[True, False], [False, True]]), step=1.0)
    assert ws_bool.area_points.tolist() == [1, 1]


def test_invalid_labels():
    values = np.array([[1.0, 0.0, -1.0]])
    labels, signs = label(values)
    with pytest.raises(ValueError, match="both"):
        characterize(values, labels, step=1.0)
    with pytest.raises(ValueError, match="both"):
        characterize(values, signs=signs, step=1.0)
    with pytest.raises(ValueError, match="shape"):
        characterize(values, labels.T, signs, step=1.0)
    with pytest.raises(ValueError, match="integer"):
        characterize(values, labels.astype(float), signs, step=1.0)
    with pytest.raises(ValueError, match=r"\+1 or -1"):
        characterize(values, labels, np.array([1, 0]), step=1.0)
    with pytest.raises(ValueError, match="lie in"):
        characterize(values, labels, signs[:1], step=1.0)
    with pytest.raises(ValueError, match="inconsistent"):
        characterize(values, labels, -signs, step=1.0)
    with pytest.raises(ValueError, match="inconsistent"):
        characterize(values, np.array([[1, 1, 2]]), signs, step=1.0)
    with pytest.raises(ValueError, match="no point"):
        characterize(values, np.array([[2, 0, 3]]), np.array([-1, 1, -1]), step=1.0)


def test_passing_labels_gives_same_result():
    rng = np.random.default_rng(SEED)
    values = random_sign_noise(rng, (30, 25))
    labels, signs = label(values)
    assert_same(
        characterize(values, labels.astype(np.int64), signs, step=0.3),
        characterize(values, step=0.3),
        scale=30 * 0.3,
    )


# --------------------------------------------------------------------------------------------------
# Kernel vs reference on random maps
# --------------------------------------------------------------------------------------------------


def random_smooth_map(rng, shape):
    """A smooth random field thresholded around zero: many components of both signs."""
    field = ndimage.gaussian_filter(rng.standard_normal(shape), rng.uniform(0.7, 4.0))
    field /= max(np.abs(field).max(), 1e-300)
    values = np.where(np.abs(field) > rng.uniform(0.0, 0.4), field, 0.0)
    values[rng.random(shape) < 0.01] = np.nan
    return values


def random_sign_noise(rng, shape):
    signs = rng.choice([-1.0, 0.0, 1.0], size=shape, p=[0.35, 0.3, 0.35])
    return signs * rng.uniform(0.1, 1.0, size=shape)


def assert_same(a: Workspaces, b: Workspaces, scale: float):
    da, db = a.to_dict(), b.to_dict()
    assert list(da) == list(db)
    for name in da:
        assert da[name].dtype == db[name].dtype, name
        if name in INT_FIELDS:
            assert_array_equal(da[name], db[name], err_msg=name)
        else:
            # Coordinates near 0 lose relative precision by cancellation: an absolute floor
            # scaled to the grid's extent.
            assert_allclose(da[name], db[name], rtol=1e-12, atol=1e-12 * scale, err_msg=name)


SHAPES = [(1, 1), (1, 17), (23, 1), (2, 2), (40, 40), (31, 57), (64, 19), (80, 90)]


@pytest.mark.parametrize("kind", ["smooth", pytest.param("noise", marks=pytest.mark.slow)])
def test_kernel_matches_reference(kind):
    rng = np.random.default_rng(SEED + (kind == "noise"))
    make = random_smooth_map if kind == "smooth" else random_sign_noise
    n_components = {1: 0, -1: 0}
    for trial in range(60):
        shape = (
            SHAPES[trial % len(SHAPES)]
            if trial < len(SHAPES)
            else tuple(rng.integers(1, 70, size=2))
        )
        values = make(rng, shape)
        labels, signs = label(values)
        ref_labels, ref_signs = _label_reference(values)
        assert_array_equal(labels, ref_labels)
        assert_array_equal(signs, ref_signs)
        for s in (1, -1):
            n_components[s] += int(np.count_nonzero(signs == s))
        step = float(rng.uniform(0.05, 2.0))
        origin = (float(rng.uniform(-20, 20)), float(rng.uniform(-20, 20)))
        scale = abs(origin[0]) + abs(origin[1]) + step * max(shape)
        assert_same(
            characterize(values, step=step, origin=origin),
            _characterize_reference(values, step=step, origin=origin),
            scale,
        )
    assert min(n_components.values()) > 100  # the maps did exercise both signs


def test_inscribed_radius_matches_distance_transform():
    rng = np.random.default_rng(SEED + 2)
    for _ in range(10):
        values = random_smooth_map(rng, (50, 60))
        labels, _ = label(values)
        ws = characterize(values, step=1.0)
        for lab, radius in zip(ws.label, ws.inscribed_radius, strict=True):
            edt = ndimage.distance_transform_edt(np.pad(labels == lab, 1))
            assert_allclose(radius, edt.max() - 0.5, rtol=1e-12)
