"""The sweep's shared-legs path (issue 20): designs that differ only in the 3-RPR's R share legs
1 and 2, and the rows are those of the per-design path, bit for bit.

Oracles: the per-design kernels (map_point, map_omega_all) for the shared-legs kernels, bit for
bit; the per-design sweep (``share=False``, itself checked against per-design evaluation in
test_sweep.py) for the shared sweep, bit for bit; brute force for the grouping.
"""

from __future__ import annotations

import itertools

import numba
import numpy as np
import pytest

from samm.designs import design_space
from samm.maps import EARLY_CHECKS, check_order, phi_samples
from samm.mechanisms import mechanism_class
from samm.mechanisms._dispatch import SHARED_IDS
from samm.mechanisms._ids import RPR3
from samm.mechanisms.base import protocol_problems
from samm.mechanisms.rpr3 import _kernels as k
from samm.mechanisms.rpr3._params import N_PARAMS
from samm.study import load_study
from samm.sweep import candidate_columns, sweep_designs
from samm.sweep import engine as sweep

# 245 designs (Q: 5 positions, R: 49 each) at a coarse handle step (as test_sweep.SMALL).
SMALL = ["workspace.h_step=1.0", "design.q_step=5.5", "design.r_step=5.5"]


def _assert_same_rows(got, want):
    assert list(got) == list(want) == candidate_columns()
    for name in want:
        np.testing.assert_array_equal(got[name], want[name], err_msg=name)


def test_shared_leg_kernels_give_map_point_bit_for_bit_and_its_decisions():
    study = load_study()
    space = design_space(study)
    w = study.workspace
    phis = phi_samples(w.phi_min, w.phi_max, w.phi_step)
    phis = phis[check_order(phis.size)]
    rng = np.random.default_rng(20)
    n = phis.size
    buf = np.empty((k.N_SHARED, n))
    out_shared = np.empty(n)
    out_plain = np.empty(n)
    threshold = 0.5  # the bound is checked where it matters: |det J| near T (T = 0.1 too small)
    checked = usable_legs = decided = 0
    for d in rng.choice(len(space), size=12, replace=False):
        p = np.ascontiguousarray(space.params(int(d), int(d) + 1)[0])
        table = k.map_prepare(p, phis)
        for x, y in rng.uniform(-14.0, 14.0, size=(300, 2)):
            shared_ok = k.map_shared_all(p, table, n, x, y, buf)
            plain_all = k.map_omega_all(p, table, 0, n, x, y, out_plain)
            late_ok = k.map_late_omega_all(p, table, buf, 0, n, x, y, out_shared)
            assert plain_all == (shared_ok and late_ok)
            reject = k.map_reject(p, table, x, y)
            assert reject == (k.map_shared_reject(p, table, x, y)
                              or k.map_late_reject(p, table, x, y))
            if reject:
                assert not plain_all  # the reach bound holds
            if not shared_ok:
                continue
            usable_legs += 1
            # where legs 1 and 2 are within limits, the same det J bits at every orientation
            assert out_shared.tobytes() == out_plain.tobytes()
            for j in range(n):
                ok, wv = k.map_point(p, table, j, x, y, phis[j])
                # the decision from det J itself, at T, at T = |w| (passes) and just above it
                for t in (threshold, abs(wv), np.nextafter(abs(wv), np.inf), 0.0):
                    want = 0 if (not ok or not abs(wv) >= t or wv == 0.0) else int(np.sign(wv))
                    assert k.map_late_sign(p, table, buf, j, x, y, t) == want
                if ok:
                    decided += abs(wv) >= threshold
                checked += 1
    assert usable_legs > 100
    assert checked > 100 * n
    assert 100 < decided < checked


def test_fused_force_kernel_gives_the_plain_kernels_bits():
    """map_late_omega_force_all (det J and the force layer in one loop, issue 15) against
    map_late_omega_all and layer_force, bit for bit (NaN where they give NaN)."""
    from samm.mechanisms._limits import limit_weights3

    study = load_study()
    space = design_space(study)
    w = study.workspace
    phis = phi_samples(w.phi_min, w.phi_max, w.phi_step)
    phis = phis[check_order(phis.size)]
    n = phis.size
    rng = np.random.default_rng(15)
    consts = np.zeros(8)
    limit_weights3(np.array([10.0, 20.0, 15.0, 0, 0, 0, 0, 0]), consts)
    assert len(set(consts[1:4])) == 3  # unequal weights: each leg's term is checked
    buf = np.empty((k.N_SHARED, n))
    det_fused, force_fused, det_plain = np.empty(n), np.empty(n), np.empty(n)
    checked = 0
    for d in rng.choice(len(space), size=8, replace=False):
        p = np.ascontiguousarray(space.params(int(d), int(d) + 1)[0])
        table = k.map_prepare(p, phis)
        for x, y in rng.uniform(-14.0, 14.0, size=(200, 2)):
            if not k.map_shared_all(p, table, n, x, y, buf):
                continue
            ok = k.map_late_omega_force_all(p, table, buf, n, x, y, consts, det_fused,
                                            force_fused)
            assert ok == k.map_late_omega_all(p, table, buf, 0, n, x, y, det_plain)
            assert det_fused.tobytes() == det_plain.tobytes()
            want = np.array([k.layer_force(p, table, consts, j, x, y, phis[j])
                             for j in range(n)])
            assert force_fused.tobytes() == want.tobytes()
            checked += 1
    assert checked > 50


def test_shared_sweep_rows_equal_the_per_design_sweep_bit_for_bit(monkeypatch):
    study = load_study(overrides=SMALL)
    space = design_space(study)
    params = space.params()
    starts = sweep.share_groups(space.mechanism_class, space.base.kernel_id, params)
    assert starts is not None
    assert starts[0] == 0
    assert starts[-1] == len(space)
    want = sweep_designs(space, 0, len(space), study.workspace, share=False)
    assert want["design_id"].size > 100
    got = sweep_designs(space, 0, len(space), study.workspace)
    _assert_same_rows(got, want)
    # designs in batches for memory (down to one design per batch), and a part of the space
    # that starts inside a group
    for budget in (500, 1):
        monkeypatch.setattr(sweep, "_GROUP_VALUES", budget)
        _assert_same_rows(sweep_designs(space, 0, len(space), study.workspace), want)
        counted = sweep.count_evaluations(space, 0, len(space), study.workspace)
        assert counted["usable"] == int(want["area_points"].sum())
    part = sweep_designs(space, 30, 200, study.workspace)
    ref = sweep_designs(space, 30, 200, study.workspace, share=False)
    _assert_same_rows(part, ref)
    # a design with more workspaces than the buffer holds is redone alone, by either path
    monkeypatch.setattr(sweep, "_CAPACITY", 1)
    _assert_same_rows(sweep_designs(space, 0, len(space), study.workspace), want)


LAYERED = [*SMALL, 'workspace.layers=["force", "conditioning", "torque", "wrench", "dexterity"]',
           "actuators.limit=[10, 20, 15]", "workspace.required_force=2",
           "workspace.required_torque=0.5"]


def test_shared_sweep_with_extra_layers_equals_the_per_design_sweep_bit_for_bit(monkeypatch):
    """Layer sweeps take the shared-legs path (issue 15): every column, the layers' summaries
    included, is the per-design path's, bit for bit (NaN where it has NaN), in batches down to
    one design, for a part of the space and with designs redone alone."""
    study = load_study(overrides=LAYERED)
    space = design_space(study)
    w = study.workspace
    want = sweep_designs(space, 0, len(space), w, share=False)
    assert want["design_id"].size > 100
    assert list(want) == candidate_columns(layers=w.layers)
    assert np.isfinite(want["force_min"]).sum() > 100
    assert np.isfinite(want["conditioning_mean"]).sum() > 100

    def same(got, ref):
        assert list(got) == list(ref)
        for name in ref:
            assert got[name].tobytes() == ref[name].tobytes(), name

    calls = []
    real = sweep._group_rows
    monkeypatch.setattr(sweep, "_group_rows", lambda *a: calls.append(1) or real(*a))
    same(sweep_designs(space, 0, len(space), w), want)
    assert calls
    for budget in (500, 1):
        monkeypatch.setattr(sweep, "_GROUP_VALUES", budget)
        same(sweep_designs(space, 0, len(space), w), want)
    lo = int(np.searchsorted(want["design_id"], 30))
    hi = int(np.searchsorted(want["design_id"], 200))
    same(sweep_designs(space, 30, 200, w), {k: v[lo:hi] for k, v in want.items()})
    monkeypatch.setattr(sweep, "_CAPACITY", 1)
    same(sweep_designs(space, 0, len(space), w), want)


def test_share_groups_brute_force(monkeypatch):
    cls = mechanism_class("rpr3")
    rng = np.random.default_rng(3)
    late = [cls.variable(n).param for n in cls.late_variables]
    base = rng.uniform(1, 2, size=N_PARAMS)
    # 5 runs of designs sharing all but R (one run repeats an earlier key: a new group)
    keys = [0, 0, 0, 0, 0, 1, 1, 1, 1, 1, 1, 1, 2, 2, 2, 2, 0, 0, 0, 0, 3, 3, 3, 3, 3]
    params = np.tile(base, (len(keys), 1))
    params[:, k.Q_X] = np.array(keys, dtype=float)
    params[:, late] = rng.uniform(size=(len(keys), len(late)))
    kind = RPR3
    assert kind in SHARED_IDS
    heads = [0] + [i for i in range(1, len(keys)) if keys[i] != keys[i - 1]] + [len(keys)]
    for threads in (1, 2):  # groups by the threads: each gets _GROUPS_PER_THREAD or more
        monkeypatch.setattr(numba, "get_num_threads", lambda t=threads: t)
        cap = -(-len(keys) // (sweep._GROUPS_PER_THREAD * threads))
        got = sweep.share_groups(cls, kind, params).tolist()
        assert got[0] == 0
        assert got[-1] == len(keys)
        assert set(heads) <= set(got)  # no group crosses a run of equal keys
        for a, b in itertools.pairwise(heads):
            inside = [g for g in got if a <= g <= b]
            sizes = np.diff(inside)
            assert len(sizes) == -(-(b - a) // cap)  # as few groups as the cap allows ...
            assert sizes.max() <= cap
            assert sizes.max() - sizes.min() <= 1  # ... of near-equal sizes
    # one design per group: not worth sharing; a mechanism without late variables: never
    singles = params.copy()
    singles[:, k.Q_X] = np.arange(len(keys))
    assert sweep.share_groups(cls, kind, singles) is None
    assert sweep.share_groups(mechanism_class("serial2r"), kind, params) is None


def test_late_variables_are_checked_by_the_protocol():
    cls = mechanism_class("rpr3")
    assert cls.late_variables == ("base_r_x", "base_r_y")
    assert protocol_problems(cls) == []

    class Bad(cls):
        late_variables = ("base_z",)

    assert any("late variable 'base_z'" in p for p in protocol_problems(Bad))


@pytest.mark.parametrize("layers", [False, True])
def test_share_is_on_with_or_without_extra_layers_and_can_be_switched_off(layers,
                                                                          monkeypatch):
    study = load_study(overrides=[*SMALL, *(['workspace.layers=["conditioning"]'] if layers
                                            else [])])
    space = design_space(study)
    calls = []
    real = sweep._group_rows
    monkeypatch.setattr(sweep, "_group_rows", lambda *a: calls.append(1) or real(*a))
    sweep_designs(space, 0, 60, study.workspace)
    assert calls  # issue 15: layer sweeps share the legs too
    calls.clear()
    sweep_designs(space, 0, 60, study.workspace, share=False)
    assert not calls


def test_evaluation_counts_agree_with_the_rows_and_bound_the_work():
    study = load_study(overrides=SMALL)
    space = design_space(study)
    w = study.workspace
    rows = sweep_designs(space, 0, len(space), w)
    n_phi = phi_samples(w.phi_min, w.phi_max, w.phi_step).size
    usable = int(rows["area_points"].sum())
    assert usable > 1000
    plain = sweep.count_evaluations(space, 0, len(space), w, share=False)
    shared = sweep.count_evaluations(space, 0, len(space), w)
    assert not plain["shared"]
    assert shared["shared"]
    for c in (plain, shared):
        assert c["designs"] == len(space)
        assert c["orientations"] == n_phi
        assert c["usable"] == usable  # the rows' areas: an independent count
        assert c["unavoidable"] == usable * n_phi
        # every usable location evaluates every orientation; the shared path tests the first
        # EARLY_CHECKS one by one, then computes all of a location that passed them
        assert c["unavoidable"] <= c["evaluations"]
        assert c["evaluations"] <= c["locations"] * (n_phi + EARLY_CHECKS * c["shared"])
    assert plain["shared_evaluations"] == 0
    assert shared["shared_evaluations"] > 0
    # the shared path visits fewer (design, location) pairs
    assert shared["locations"] < plain["locations"]
    assert shared["evaluations"] <= plain["evaluations"] + EARLY_CHECKS * usable


def test_evaluation_count_of_one_design_by_brute_force():
    """count_chunk against a plain Python loop over the per-design kernels (same rules: the
    reach bound, then the first EARLY_CHECKS orientations one by one, then all the rest)."""
    from samm.maps import grid_axis

    study = load_study(overrides=["workspace.h_step=1.5"])
    space = design_space(study)
    w = study.workspace
    phis = phi_samples(w.phi_min, w.phi_max, w.phi_step)
    phis = phis[check_order(phis.size)]
    rows = sweep_designs(space, 0, len(space), w)
    with_rows = np.unique(rows["design_id"])
    for d in (int(with_rows[0]), int(with_rows[len(with_rows) // 2]), 100):
        p = np.ascontiguousarray(space.params(d, d + 1)[0])
        mech = space.mechanism(d)
        table = k.map_prepare(p, phis)
        axis = grid_axis(mech.grid_center()[0], mech.grid_half_width(), w.h_step)
        ys = grid_axis(mech.grid_center()[1], mech.grid_half_width(), w.h_step)
        bx0, bx1, by0, by1 = k.map_box(p)
        evals = usable = 0
        for y in ys:
            if not by0 - 1e-9 <= y <= by1 + 1e-9:
                continue
            lo, hi = k.map_span(p, table, y)
            for x in axis:
                if not (bx0 - 1e-9 <= x <= bx1 + 1e-9 and lo <= x <= hi):
                    continue
                if k.map_reject(p, table, x, y):
                    continue
                ws = []
                for j in range(phis.size):
                    ok, wv = k.map_point(p, table, j, x, y, phis[j])
                    ws.append(wv if ok else np.nan)
                ws = np.array(ws)
                good = (np.abs(ws) >= w.threshold) & (ws != 0)
                same = np.sign(ws) == np.sign(ws[0])
                bad = np.flatnonzero(~(good & same))
                first_bad = bad[0] if bad.size else phis.size
                evals += first_bad + 1 if first_bad < EARLY_CHECKS else phis.size
                usable += bad.size == 0
        out = np.zeros((1, 3), dtype=np.int64)
        from samm.sweep._kernels import count_chunk

        count_chunk(RPR3, p[None, :], w.h_step, phis, w.threshold, out)
        assert out[0, 1] == evals
        assert out[0, 2] == usable
        assert (usable > 0) == (d in with_rows)
        assert evals > 0
