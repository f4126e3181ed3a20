"""Property tests of samm.selection.pareto_front: the brute-force oracle and the front's laws."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from numpy.testing import assert_array_equal

from samm.selection import _front_indices, _pareto_brute, pareto_front


@st.composite
def objective_matrices(draw, max_rows: int = 60, nan: bool = False):
    """(n, m) float matrices of small integers: many ties and exact duplicates."""
    m = draw(st.integers(2, 5))
    n = draw(st.integers(0, max_rows))
    top = draw(st.integers(0, 4))
    values = draw(st.lists(st.integers(0, top), min_size=n * m, max_size=n * m))
    F = np.array(values, dtype=np.float64).reshape(n, m)
    if nan and n:
        holes = draw(st.lists(st.tuples(st.integers(0, n - 1), st.integers(0, m - 1)),
                              max_size=3))
        for i, j in holes:
            F[i, j] = np.nan
    return F


def dominates(a, b) -> bool:
    return bool(np.all(a <= b) and np.any(a < b))


@pytest.mark.slow
@settings(derandomize=True, max_examples=300, deadline=None)
@given(objective_matrices(nan=True))
def test_front_equals_brute_force(F):
    expected = _pareto_brute(F)
    assert_array_equal(pareto_front(F), expected)
    # the divide and conquer from blocks of one row, and the pivot prefilter, on small inputs
    assert_array_equal(_front_indices(F, leaf=1, prefilter_min_rows=1), expected)
    assert_array_equal(_front_indices(F, leaf=3, prefilter_min_rows=1), expected)


@settings(derandomize=True, max_examples=200, deadline=None)
@given(objective_matrices())
def test_front_is_mutually_non_dominated_and_covers_the_rest(F):
    front = pareto_front(F)
    kept = F[front]
    for a in range(len(front)):
        for b in range(len(front)):
            assert not dominates(kept[a], kept[b])
            if a != b:
                assert not np.array_equal(kept[a], kept[b])  # duplicates kept once
    for p in np.setdiff1d(np.arange(len(F)), front):
        covered = [dominates(q, F[p]) or np.array_equal(q, F[p]) for q in kept]
        assert any(covered), f"row {p} dropped but neither dominated nor a duplicate"


@settings(derandomize=True, max_examples=200, deadline=None)
@given(objective_matrices(), st.randoms(use_true_random=False))
def test_front_does_not_depend_on_row_order(F, random):
    perm = np.arange(len(F))
    random.shuffle(perm)
    rows = F[pareto_front(F)]
    rows_perm = F[perm][pareto_front(F[perm])]
    assert_array_equal(np.unique(rows_perm, axis=0), np.unique(rows, axis=0))
    assert len(rows_perm) == len(rows)


@settings(derandomize=True, max_examples=200, deadline=None)
@given(objective_matrices())
def test_front_is_idempotent(F):
    front = pareto_front(F)
    assert_array_equal(pareto_front(F[front]), np.arange(len(front)))


@settings(derandomize=True, max_examples=200, deadline=None)
@given(objective_matrices())
def test_duplicated_rows_are_kept_once_at_the_lowest_index(F):
    front = pareto_front(F)
    assert_array_equal(pareto_front(np.vstack([F, F])), front)
    assert_array_equal(pareto_front(np.vstack([F, F[::-1]])), front)
