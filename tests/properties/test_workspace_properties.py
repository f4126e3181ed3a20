"""Property tests of samm.workspaces: invariance to scan order and counting identities."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from hypothesis.extra.numpy import arrays
from numpy.testing import assert_allclose, assert_array_equal

from samm.workspaces import _label_reference, characterize, label

STEP = 0.3

maps = st.tuples(st.integers(1, 14), st.integers(1, 14)).flatmap(
    lambda shape: arrays(
        np.float64,
        shape,
        elements=st.sampled_from([0.0, 0.0, 0.25, 1.0, 3.5, -0.5, -2.0, np.nan]),
    )
)


def signature(values):
    """(sign, area_points, perimeter_points) rows, sorted, and the inscribed radii in that order."""
    ws = characterize(values, step=STEP)
    order = np.lexsort((ws.inscribed_radius, ws.perimeter_points, ws.area_points, ws.sign))
    keys = np.stack([ws.sign, ws.area_points, ws.perimeter_points], axis=1)[order]
    return keys, ws.inscribed_radius[order]


@pytest.mark.slow
@settings(derandomize=True, max_examples=150, deadline=None)
@given(maps)
def test_characteristics_do_not_depend_on_scan_order(values):
    keys, radii = signature(values)
    for transformed in (np.fliplr(values), np.flipud(values), values.T, np.rot90(values)):
        other_keys, other_radii = signature(np.ascontiguousarray(transformed))
        assert_array_equal(other_keys, keys)
        assert_allclose(other_radii, radii, rtol=1e-12)


@settings(derandomize=True, max_examples=150, deadline=None)
@given(maps)
def test_counting_identities(values):
    ws = characterize(values, step=STEP)
    usable = np.count_nonzero(np.nan_to_num(values))
    assert int(ws.area_points.sum()) == usable
    assert (ws.perimeter_points >= 1).all()
    assert (ws.perimeter_points <= ws.area_points).all()
    assert (np.diff(ws.area_points) <= 0).all()
    assert_allclose(ws.compactness, ws.perimeter_points**2 / ws.area_points)
    assert (ws.inscribed_radius >= 0.5 * STEP * (1 - 1e-12)).all()
    assert (ws.mean > 0).all()
    assert (ws.std >= 0).all()
    assert (ws.x_min <= ws.centroid_x + 1e-12).all()
    assert (ws.centroid_x <= ws.x_max + 1e-12).all()


@settings(derandomize=True, max_examples=150, deadline=None)
@given(maps)
def test_labels_match_reference_and_partition_the_usable_points(values):
    labels, signs = label(values)
    ref_labels, ref_signs = _label_reference(values)
    assert_array_equal(labels, ref_labels)
    assert_array_equal(signs, ref_signs)
    usable = np.nan_to_num(values) != 0
    assert_array_equal(labels > 0, usable)
    if signs.size:
        assert_array_equal(signs[labels[usable] - 1], np.sign(values[usable]).astype(np.int8))
