"""Buildability (issue 28): segment distances, the clearance layer against a NumPy reference,
the pivot-spacing rule and the [build] filter of a run."""

from __future__ import annotations

import numpy as np
import pytest

from samm.designs.buildability import (
    build_keep,
    design_pivot_spacing,
    pose_clearance,
    segment_distance,
)
from samm.mechanisms import mechanism_from_table


def _dense(a, b, n=801):
    t = np.linspace(0.0, 1.0, n)[:, None]
    return a + t * (b - a)


def _brute(a, b, c, d):
    p, q = _dense(a, b), _dense(c, d)
    return float(np.min(np.hypot(*(p[:, None, :] - q[None, :, :]).transpose(2, 0, 1))))


def test_segment_distance_against_dense_sampling():
    rng = np.random.default_rng(28)
    for _ in range(200):
        a, b, c, d = rng.uniform(-1, 1, (4, 2))
        exact = float(segment_distance(a, b, c, d))
        brute = _brute(a, b, c, d)
        # sampling at 1/800 of each segment overestimates by at most that spacing
        step = max(np.hypot(*(b - a)), np.hypot(*(d - c))) / 800
        assert exact <= brute + 1e-12
        assert brute - exact <= step


def test_compiled_segment_distance_matches_numpy():
    from samm.mechanisms._clearance import segment_distance as compiled

    rng = np.random.default_rng(7)
    for _ in range(200):
        a, b, c, d = rng.uniform(-1, 1, (4, 2))
        if rng.random() < 0.2:  # touching and collinear cases
            c = a + rng.random() * (b - a)
            d = c + rng.random() * (b - a)
        assert compiled(*a, *b, *c, *d) == pytest.approx(float(segment_distance(a, b, c, d)),
                                                        abs=1e-12)



def test_near_distance_is_the_exact_one_within_rounding():
    """The 3-RPR pruning's cheap distance (squared distances, no hypot) equals the exact
    kernel's within a few ulps, also where the segments touch, cross or are collinear."""
    from samm.mechanisms._clearance import _exact, _near

    rng = np.random.default_rng(11)
    s = np.empty((9, 4))
    for _ in range(400):
        a, b, c, d = rng.uniform(-5, 5, (4, 2))
        if rng.random() < 0.3:  # touching and collinear cases
            c = a + rng.random() * (b - a)
            d = c + rng.random() * (b - a)
        s[0] = [*a, *b]
        s[1] = [*c, *d]
        exact = _exact(s, 0, 1)
        assert abs(_near(s, 0, 1) - exact) <= 1e-14 * (1.0 + np.abs(s[:2]).max())
        assert exact == pytest.approx(float(segment_distance(a, b, c, d)), abs=1e-12)

CASES = {
    "rpr3": ({"type": "rpr3", "base_q": [2.2, 0.0], "base_r": [2.2, 2.2]}, 0.6, 0.1),
    "fivebar": ({"type": "fivebar", "d": 0.02, "l1": 0.05, "l2": 0.05, "L1": 0.07,
                 "L2": 0.07, "working_mode": "-+", "assembly_mode": "+",
                 "min_transmission": 0.1}, 0.004, 0.0005),
    "rrr3": ({"type": "rrr3", "base_radius": 0.6928203230275509,
              "plate_radius": 0.14433756729740643, "l1": 0.6, "l2": 0.6,
              "working_mode": "+++", "assembly_mode": "-", "min_transmission": 0.1},
             0.05, 0.0125),
}


@pytest.mark.parametrize("name", sorted(CASES))
def test_clearance_layer_against_numpy_reference(name):
    """The compiled layer at every usable location of a map is the minimum over the sampled
    orientations of the NumPy reference (the mechanism's own drawing, the pairs of
    link_pairs)."""
    from samm.maps import phi_range_map

    table, step, threshold = CASES[name]
    mech = mechanism_from_table(table)
    three = len(mech.pose) == 3
    m = phi_range_map(mech, step=step, phi_min=np.radians(0.1) if three else 0.0,
                      phi_max=np.radians(20.1) if three else 0.0,
                      phi_step=np.radians(5.0) if three else 1.0, threshold=threshold,
                      layers=("clearance",))
    lay = m.layers["clearance"]
    iy, ix = np.nonzero(m.values != 0)
    assert iy.size > 20
    pick = np.random.default_rng(1).choice(iy.size, size=min(40, iy.size), replace=False)
    for k in pick:
        x, y = m.xs[ix[k]], m.ys[iy[k]]
        ref = min(pose_clearance(mech, (x, y, phi) if three else (x, y))
                  for phi in (m.phis if three else [0.0]))
        assert lay[iy[k], ix[k]] == pytest.approx(ref, rel=1e-9, abs=1e-12)


def test_interference_flag_over_a_workspace_numpy_reference():
    """Whether a workspace interferes (some usable pose with clearance < w) from the sweep's
    candidate column equals the flag from the NumPy reference over the map's usable poses."""
    from samm.maps import phi_range_map
    from samm.workspaces import label

    table, step, threshold = CASES["fivebar"]
    mech = mechanism_from_table(table)
    m = phi_range_map(mech, step=step, phi_min=0.0, phi_max=0.0, phi_step=1.0,
                      threshold=threshold, layers=("clearance",))
    labels, _ = label(m.values)
    iy, ix = np.nonzero(labels > 0)
    ref = np.array([pose_clearance(mech, (m.xs[j], m.ys[i])) for i, j in zip(iy, ix, strict=True)])
    for w in (0.5 * ref.min(), ref.min() * 1.01, float(np.median(ref))):
        flag_ref = bool(np.any(ref < w))
        flag = bool(np.nanmin(m.layers["clearance"][iy, ix]) < w)
        assert flag == flag_ref


def test_pivot_spacing_rules():
    # the 3-RPR: Q on P is no shared axis (refused), Q near P is refused, apart is kept
    on = mechanism_from_table({"type": "rpr3", "base_q": [0.0, 0.0], "base_r": [2.2, 4.4]})
    near = mechanism_from_table({"type": "rpr3", "base_q": [0.3, 0.0], "base_r": [2.2, 4.4]})
    far = mechanism_from_table({"type": "rpr3", "base_q": [4.4, 0.0], "base_r": [2.2, 4.4]})
    assert design_pivot_spacing(on) == 0.0
    assert design_pivot_spacing(near) == pytest.approx(0.3)
    # the plate's joints (h1 = h2 = 2, equilateral) bound the spacing of a far-apart base
    assert design_pivot_spacing(far) == pytest.approx(2.0)
    keep = build_keep(_build(0.5, None), np.array([0.0, 0.3, 2.0]), None)
    assert keep.tolist() == [False, False, True]
    # the five-bar: coaxial motors (d = 0) are one shared axis, 0 < d < joint_diameter is not
    coax = mechanism_from_table({**CASES["fivebar"][0], "d": 0.0})
    close = mechanism_from_table({**CASES["fivebar"][0], "d": 0.01})
    assert design_pivot_spacing(coax) == np.inf
    assert design_pivot_spacing(close) == pytest.approx(0.01)
    assert build_keep(_build(0.022, None), np.array([np.inf, 0.01]), None).tolist() == \
        [True, False]


def test_pivot_spacing_of_a_space_matches_per_design():
    from samm.designs import design_space
    from samm.designs.buildability import pivot_spacing
    from samm.study import load_study

    study = load_study(preset="harris2010", overrides=["design.q_step=2.2",
                                                       "design.r_step=4.4"])
    space = design_space(study)
    fast = pivot_spacing(space)
    slow = np.array([design_pivot_spacing(space.mechanism(k)) for k in range(len(space))])
    np.testing.assert_allclose(fast, slow, rtol=0, atol=1e-12)
    assert np.any(fast == 0.0)  # the grid has designs with Q = P


def _build(joint, width):
    from samm.designs.build import BuildSettings

    return BuildSettings(joint_diameter=joint, link_width=width)


FAST = {  # coarse steps, so that every preset runs in seconds
    "harris2010-refined": ["workspace.h_step=1.76", "workspace.final_h_step=1.76",
                           "design.q_step=2.2", "design.r_step=4.4"],
    "harris2010-nsga2": ["workspace.final_h_step=1.76", "design.evaluations=200",
                         "design.population=20"],
}


THESIS = ("harris2010", "harris2010-refined", "harris2010-nsga2")
"""The thesis's study and its two variants keep the thesis's numbers: no [build]."""


def _presets():
    from samm.study import load_study, preset_names

    # and not the spatial ones (the Delta's): no sweep nor [build] for them yet (issue 35)
    return [n for n in preset_names()
            if n not in THESIS and not load_study(preset=n).mechanism.spatial]


@pytest.mark.parametrize("name", THESIS)
def test_the_thesis_presets_have_no_build_table(name):
    from samm.study import load_study

    assert load_study(preset=name).build is None


@pytest.mark.slow
@pytest.mark.parametrize("name", _presets())
def test_optimize_keeps_only_buildable_designs(name, tmp_path):
    """Done when (issue 28): samm optimize on every preset but the thesis's keeps no design
    with coincident (or too close) pivots or interfering links."""
    import pyarrow.parquet as pq

    from samm.io.layout import RunLayout
    from samm.runs import run_study
    from samm.study import load_study

    study = load_study(preset=name, overrides=FAST.get(name, []))
    if study.search.strategy != "grid":
        pytest.importorskip("pymoo")
    from samm.runs import run_design_space

    assert study.build is not None
    result = run_study(study, tmp_path / "run")
    smart = pq.read_table(RunLayout(tmp_path / "run").table("smart")).to_pydict()
    assert len(smart["design_id"]) > 0, f"{name}: no buildable design kept"
    if study.build.joint_diameter is not None:
        assert min(smart["pivot_spacing"]) >= study.build.joint_diameter
        # and independently: no two base pivots of a kept design closer than a joint (a
        # five-bar's coaxial motors, exactly one point, are its one shared axis)
        space = run_design_space(study, smart)
        for d in set(smart["design_id"]):
            mech = space.mechanism(int(d))
            points = type(mech).base_points(np.asarray(mech.params)[None, :])
            if mech.type == "fivebar":  # motors at (0, 0) and (d, 0); d = 0 is one axis
                gaps = [mech.d] if mech.d > 1e-9 else []
            elif points is not None:  # the 3-RPR's P, Q, R
                base = points[0]
                gaps = [float(np.hypot(*(base[i] - base[k]))) for i in range(len(base))
                        for k in range(i + 1, len(base))]
            else:  # a symmetric base circle (3-RRR, 3-PRR) or one pivot (2R): by the column
                gaps = []
            assert all(g >= study.build.joint_diameter for g in gaps), (name, d, gaps)
    if study.build.link_width is not None:
        assert min(smart["clearance_min"]) >= study.build.link_width
    assert result is not None


# ---- the sweep's workspace minimum (bounds, pruning) ---------------------------------------
def _random_rpr3(rng):
    """A random 3-RPR design: base joints and plate of the thesis's sizes, any plate shape."""
    return mechanism_from_table({
        "type": "rpr3", "base_q": [float(rng.uniform(0.0, 8.0)), 0.0],
        "base_r": [float(rng.uniform(-4.0, 8.0)), float(rng.uniform(-2.0, 8.0))],
        "h1": float(rng.uniform(0.5, 3.0)), "h2": float(rng.uniform(0.5, 3.0)),
        "beta": float(rng.uniform(20.0, 140.0)), "e": float(rng.uniform(0.0, 2.0)),
        "alpha": float(rng.uniform(-90.0, 90.0))})


def test_rpr3_lipschitz_bounds_never_exceed_the_distance():
    """The bounds the pruning uses: a pair's distance (NumPy reference, on the compiled links)
    changes by at most |dH| + rate |dphi| between two poses, at random designs and poses."""
    from samm.mechanisms._clearance import _pair_list, _rpr3_turn_rates, segments
    from samm.mechanisms._ids import RPR3

    rng = np.random.default_rng(2028)
    s1, s2 = np.empty((9, 4)), np.empty((9, 4))
    for _ in range(40):
        mech = _random_rpr3(rng)
        params = np.asarray(mech.params)
        pairs = _pair_list(RPR3, params)
        rate = _rpr3_turn_rates(params, pairs)
        for _ in range(50):
            x, y, phi = rng.uniform(-2, 8), rng.uniform(-2, 8), rng.uniform(-np.pi, np.pi)
            dx, dy = rng.normal(0, 0.5 * rng.random(), 2)
            dphi = rng.normal(0, rng.random())
            segments(RPR3, params, s1, x, y, phi)
            segments(RPR3, params, s2, x + dx, y + dy, phi + dphi)
            for p, (a, b) in enumerate(pairs):
                d1 = float(segment_distance(s1[a, :2], s1[a, 2:], s1[b, :2], s1[b, 2:]))
                d2 = float(segment_distance(s2[a, :2], s2[a, 2:], s2[b, :2], s2[b, 2:]))
                bound = np.hypot(dx, dy) + rate[p] * abs(dphi)
                assert abs(d2 - d1) <= bound + 1e-12


def _map_and_labels(mech, step, phi_max_deg, phi_step_deg, threshold):
    from samm.maps import phi_range_map
    from samm.workspaces import label

    m = phi_range_map(mech, step=step, phi_min=np.radians(0.1), phi_max=np.radians(phi_max_deg),
                      phi_step=np.radians(phi_step_deg), threshold=threshold,
                      layers=("clearance",))
    labels, signs = label(m.values)
    return m, np.ascontiguousarray(labels, dtype=np.int32), len(signs)


@pytest.mark.parametrize("seed", range(4))
def test_pruned_workspace_min_equals_brute_force(seed):
    """rpr3_workspace_min (the branch and bound) and workspace_min with its bounds equal, bit
    for bit, the brute force (every pair at every pose, no bound), and the minimum of the
    map's clearance layer (the per-pose kernel, no workspace bound) over each workspace, at
    random 3-RPR designs."""
    from samm.mechanisms._clearance import rpr3_workspace_min, workspace_min
    from samm.mechanisms._ids import RPR3

    rng = np.random.default_rng(seed)
    done = 0
    while done < 3:
        mech = _random_rpr3(rng)
        m, labels, k = _map_and_labels(mech, 0.5, 90.1, 3.0, 0.05)
        if k == 0:
            continue
        done += 1
        params = np.asarray(mech.params)
        x0, y0, step = float(m.xs[0]), float(m.ys[0]), float(m.xs[1] - m.xs[0])
        args = (RPR3, params, labels, k, x0, y0, 0, 0, step, np.asarray(m.phis))
        pruned = rpr3_workspace_min(*args[1:])
        brute = workspace_min(*args, False)
        assert np.array_equal(pruned, brute)
        assert np.array_equal(workspace_min(*args, True), brute)  # the per-pose gap alone
        lay = m.layers["clearance"]
        for j in range(k):
            assert pruned[j] == pytest.approx(float(np.min(lay[labels == j + 1])), rel=1e-12,
                                              abs=1e-12)


@pytest.mark.parametrize("name", sorted(CASES))
def test_workspace_min_other_mechanisms_equals_brute_force(name):
    """The same for the mechanisms with elbows (no Lipschitz bound: the gap and the early
    stop at 0 only)."""
    from samm.maps import phi_range_map
    from samm.mechanisms._clearance import workspace_min
    from samm.workspaces import label

    table, step, threshold = CASES[name]
    mech = mechanism_from_table(table)
    three = len(mech.pose) == 3
    m = phi_range_map(mech, step=step, phi_min=np.radians(0.1) if three else 0.0,
                      phi_max=np.radians(20.1) if three else 0.0,
                      phi_step=np.radians(5.0) if three else 1.0, threshold=threshold,
                      layers=("clearance",))
    labels, signs = label(m.values)
    labels = np.ascontiguousarray(labels, dtype=np.int32)
    k = len(signs)
    assert k > 0
    args = (mech.kernel_id, np.asarray(mech.params), labels, k, float(m.xs[0]), float(m.ys[0]),
            0, 0, float(m.xs[1] - m.xs[0]), np.asarray(m.phis, dtype=np.float64))
    pruned = workspace_min(*args, True)
    assert np.array_equal(pruned, workspace_min(*args, False))
    for j in range(k):
        assert pruned[j] == pytest.approx(float(np.min(m.layers["clearance"][labels == j + 1])),
                                          rel=1e-12, abs=1e-12)


def test_sweep_clearance_min_equals_the_unpruned_reference():
    """The sweep's clearance_min (pruned, after the labelling, shared legs) equals, bit for
    bit, the brute-force minimum (flags bit 4), and its other columns are the plain sweep's."""
    from samm.designs import design_space
    from samm.study import load_study
    from samm.sweep import sweep_designs

    step = ["workspace.h_step=1.76"]
    plain = load_study(preset="harris2010", overrides=step)
    built = load_study(preset="harris2010",
                       overrides=[*step, "build.joint_diameter=0.87", "build.link_width=0.5"])
    space = design_space(plain)
    ids = slice(0, min(len(space), 1500))
    a = sweep_designs(space, ids.start, ids.stop, plain.workspace)
    b = sweep_designs(space, ids.start, ids.stop, built.workspace)
    ref = sweep_designs(space, ids.start, ids.stop, built.workspace, flags=31)
    assert all(np.array_equal(a[c], b[c], equal_nan=True) for c in a)
    assert np.array_equal(b["clearance_min"], ref["clearance_min"])
    assert 0 < np.count_nonzero(b["clearance_min"] > 0) < len(b["clearance_min"])


# ---- the build rule at the final step ------------------------------------------------------
def test_a_design_unbuildable_at_the_final_step_ranks_after_every_buildable_one(tmp_path):
    """The sweep keeps a workspace by its link clearance at the sweep's grid points (the
    thesis's 1.76 in here; the preset sweeps at 0.3 in for this reason); the final map's 0.3 in
    grid finds poses between them where two legs of some kept designs come closer than
    build.link_width. Those rank after every buildable design, the summary, the command's lines
    and the report say so, and the kept set is what it was."""
    import pyarrow.parquet as pq

    from samm.analysis.evaluation import evaluate
    from samm.designs import design_space
    from samm.io.run import FinishedRun
    from samm.report import write_report
    from samm.runs import run_study
    from samm.study import load_study

    study = load_study(preset="planar3-rpr3", overrides=["workspace.h_step=1.76"])
    width = study.build.link_width
    run_study(study, tmp_path / "run", progress=False)
    smart = pq.read_table(tmp_path / "run" / "smart.parquet").to_pydict()
    ok = np.asarray(smart["buildable_at_final"], dtype=bool)
    final = np.asarray(smart["final_clearance_min"], dtype=float)
    rank = np.asarray(smart["rank"])
    assert ok.any()  # this study has both
    assert not ok.all()
    np.testing.assert_array_equal(ok, final >= width)
    assert rank[ok].max() < rank[~ok].min()  # every buildable one first
    assert np.all(np.isfinite(np.asarray(smart["score"])[ok]))
    assert np.all(np.isnan(np.asarray(smart["score"])[~ok]))
    # the final clearance is the final map's, by a fresh evaluation of one unbuildable design
    i = int(np.flatnonzero(~ok)[0])
    mech = design_space(study).mechanism(int(smart["design_id"][i]))
    ev = evaluate(mech, study.workspace, step=study.workspace.final_h_step)
    row = int(np.flatnonzero(ev.workspaces.label == smart["final_label"][i])[0]) \
        if "final_label" in smart else 0
    assert ev.layer_characteristics["clearance_min"][row] == pytest.approx(final[i], abs=1e-12)
    assert ev.layer_characteristics["clearance_min"][row] < width
    # what the user reads
    conv = FinishedRun(tmp_path / "run").summary.convergence
    assert conv.unbuildable == int((~ok).sum())
    flagged = {d.design_id for d in conv.designs if d.unbuildable_at_final}
    assert flagged == {int(d) for d, k in zip(smart["design_id"], ok, strict=True) if not k}
    page = write_report(tmp_path / "run").read_text(encoding="utf-8")
    assert page.count("Not buildable: at the final step two of its links") == len(flagged)
    assert f"{len(flagged)} unbuildable there" in page
