"""The 3-D design sweep (issue 35): samm.sweep.spatial.sweep_spatial against the one-design
path, samm.analysis.spatial.evaluate_spatial, design by design and bit for bit."""

from __future__ import annotations

import numpy as np
import pytest

from samm.analysis.spatial import evaluate_spatial
from samm.errors import ConfigError, NotAvailableError
from samm.mechanisms.delta import Delta
from samm.mechanisms.delta import _kernels as kernels
from samm.mechanisms.delta._params import pack
from samm.mechanisms.delta.compiled import omega_map
from samm.sweep.spatial import sweep_spatial
from samm.workspaces.settings import WorkspaceSettings
from samm.workspaces.spatial import BOX_COLUMNS, COLUMNS3D, characterize3d

NAMES = ["a", "b", "r", "phi2"]
STEP = 1.0


def _designs(n: int, seed: int) -> np.ndarray:
    """Variations of Stamper's Table 3.1 design: a, b, phi2 random, some invalid (a <= 0, leg 2
    parallel to leg 1 or 3), some whose legs reach no common point (r = 30)."""
    rng = np.random.default_rng(seed)
    a = rng.uniform(2.0, 6.0, n)
    b = rng.uniform(3.0, 8.0, n)
    r = np.full(n, 5.0)
    phi2 = rng.uniform(70.0, 170.0, n)
    a[rng.random(n) < 0.05] = -1.0
    phi2[rng.random(n) < 0.03] = 180.0    # parallel to leg 1 (0 degrees)
    phi2[rng.random(n) < 0.03] = 60.0     # parallel to leg 3 (240 degrees)
    r[rng.random(n) < 0.05] = 30.0        # the legs' rectangles do not meet
    return np.column_stack([a, b, r, phi2])


def _oracle(base, row, threshold, box=False):
    """evaluate_spatial of the design, or None where it is invalid or reaches nothing."""
    try:
        delta = Delta.from_table(base.with_variables(dict(zip(NAMES, row, strict=True))))
        return evaluate_spatial(delta, WorkspaceSettings(h_step=STEP, threshold=threshold),
                                box=box)
    except ConfigError:
        return None


def _check_rows(table, values, base, threshold, box=False, designs=None, k=16):
    """Each design's rows are its first (largest) k workspaces of evaluate_spatial."""
    ids = table["design_id"]
    nonempty = invalid = 0
    for d in range(values.shape[0]) if designs is None else designs:
        mine = ids == d
        ev = _oracle(base, values[d], threshold, box)
        if ev is None:
            invalid += 1
            assert not mine.any(), d
            continue
        ws = ev.workspaces
        kept = min(k, len(ws))
        assert mine.sum() == kept, d
        nonempty += len(ws) > 0
        for name in COLUMNS3D:
            if name == "label":
                continue
            if name in BOX_COLUMNS and not box:
                assert name not in table
                continue
            assert table[name].dtype == getattr(ws, name).dtype, name
            np.testing.assert_array_equal(table[name][mine], getattr(ws, name)[:kept],
                                          err_msg=name)
        np.testing.assert_array_equal(table["workspace"][mine], np.arange(kept))
        np.testing.assert_array_equal(table["n_workspaces"][mine], len(ws))
        for j, name in enumerate(NAMES):
            np.testing.assert_array_equal(table[name][mine], values[d, j])
    return nonempty, invalid


def test_map_into_is_omega_map_bit_for_bit():
    tab = np.empty((15, 40 * 40))
    good = np.empty(40 * 40, dtype=np.bool_)
    buf = np.empty(40 * 40 * 40)
    for delta, step in [(Delta.stamper_table31(), 0.37), (Delta.novint_falcon(), 0.004)]:
        origin = np.array([-11.0, -10.0, -3.0]) * step
        for modes, shape in [((0, 0, 0), (33, 31, 29)), ((1, 3, 2), (40, 7, 3))]:
            for thr in (0.0, 1e-6):
                ref = omega_map(delta, modes, origin, step, shape, thr)
                nx, ny, nz = shape
                out = buf[:nx * ny * nz].reshape(nz, ny, nx)
                out[:] = np.nan
                kernels.omega_map_into(pack(delta), *modes, *origin, step, nx, ny, nz, thr, tab,
                                       good, out)
                np.testing.assert_array_equal(out, ref)
                assert (ref != 0).any()


def test_rows_are_evaluate_spatial_bit_for_bit():
    base = Delta.stamper_table31()
    values = _designs(300, seed=35)
    threshold = 2.0
    table = sweep_spatial(base, NAMES, values, STEP, threshold)
    nonempty, invalid = _check_rows(table, values, base, threshold)
    assert nonempty > 200, nonempty
    assert invalid > 20, invalid
    assert table["n_workspaces"].max() > 16   # some designs are capped at the default 16
    assert table["n_workspaces"].max() > 1
    # one thread: the same rows
    one = sweep_spatial(base, NAMES, values, STEP, threshold, threads=1)
    assert one.keys() == table.keys()
    for name in table:
        np.testing.assert_array_equal(one[name], table[name], err_msg=name)


def test_empty_maps_give_no_rows():
    base = Delta.stamper_table31()
    values = _designs(40, seed=7)
    threshold = 1e9   # above every |omega|: every map is empty
    table = sweep_spatial(base, NAMES, values, STEP, threshold)
    assert table["design_id"].size == 0
    assert all(v.size == 0 for v in table.values())
    nonempty, invalid = _check_rows(table, values, base, threshold)
    assert nonempty == 0
    assert invalid < 40


def test_box_rows_are_characterize3d_with_box():
    base = Delta.stamper_table31()
    values = _designs(30, seed=3)
    table = sweep_spatial(base, NAMES, values, STEP, 2.0, box=True)
    assert all(name in table for name in BOX_COLUMNS)
    nonempty, _ = _check_rows(table, values, base, 2.0, box=True)
    assert nonempty > 15
    # and against characterize3d(box=True) of the map itself
    d = int(table["design_id"][0])
    ev = _oracle(base, values[d], 2.0, box=False)
    ws = characterize3d(ev.map.values, step=ev.map.step, origin=ev.map.origin, box=True)
    mine = table["design_id"] == d
    for name in BOX_COLUMNS:
        np.testing.assert_array_equal(table[name][mine], getattr(ws, name), err_msg=name)


def test_at_most_k_workspaces_a_design():
    base = Delta.novint_falcon()
    values = np.column_stack([np.linspace(0.05, 0.08, 12)])
    full = sweep_spatial(base, ["a"], values, 0.008, 1e-5)
    assert full["n_workspaces"].max() > 2
    capped = sweep_spatial(base, ["a"], values, 0.008, 1e-5, max_workspaces=2)
    keep = full["workspace"] < 2
    for name in full:
        np.testing.assert_array_equal(capped[name], full[name][keep], err_msg=name)
    # the dropped ones are counted: each design's n_workspaces is its full count
    dropped = sum(max(0, int(n) - 2) for n in full["n_workspaces"][full["workspace"] == 0])
    assert dropped == int((~keep).sum()) > 0


def test_memory_refusal_names_the_step(monkeypatch):
    monkeypatch.setenv("SAMM_MEMORY_LIMIT", "1MB")
    with pytest.raises(ConfigError, match=r"workspace\.h_step"):
        sweep_spatial(Delta.novint_falcon(), ["a"], np.array([[0.06]]), 0.002, 1e-5)
    monkeypatch.delenv("SAMM_MEMORY_LIMIT")
    assert sweep_spatial(Delta.novint_falcon(), ["a"], np.array([[0.06]]), 0.02,
                         1e-5)["design_id"].size >= 1


def test_arguments_are_checked():
    from samm.mechanisms.serial2r import Serial2R

    f = Delta.novint_falcon()
    one = np.array([[0.06]])
    with pytest.raises(ConfigError, match=r"workspace\.h_step"):
        sweep_spatial(f, ["a"], one, 0.0)
    with pytest.raises(ConfigError, match=r"workspace\.threshold"):
        sweep_spatial(f, ["a"], one, 0.01, -1.0)
    with pytest.raises(ConfigError, match="max_workspaces"):
        sweep_spatial(f, ["a"], one, 0.01, max_workspaces=0)
    with pytest.raises(ValueError, match="threads"):
        sweep_spatial(f, ["a"], one, 0.01, threads=0)
    with pytest.raises(ValueError, match="values"):
        sweep_spatial(f, ["a", "b"], one, 0.01)
    with pytest.raises(NotAvailableError, match="planar"):
        sweep_spatial(Serial2R(a1=1.0, a2=1.0), ["a1"], one, 0.01)
    with pytest.raises(ValueError, match="names: 'q'"):
        sweep_spatial(f, ["q"], one, 0.01)
