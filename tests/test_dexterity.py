"""Dexterity that does not depend on the unit (issue 18): the ``dexterity`` layer (1/kappa
reduced by the mean over phi) and its workspace mean, the global conditioning index, against a
brute-force NumPy computation over every pose of the workspace; the characteristic length made
explicit (each mechanism's default scales with the unit; the one maximizing the mean 1/kappa
against a brute-force search); both for the 3-RPR and the 3-RRR."""

from __future__ import annotations

import math

import numpy as np
import pytest

from samm import maps
from samm.analysis.dexterity import best_characteristic_length, global_conditioning_index
from samm.analysis.evaluation import evaluate
from samm.maps.layers import LAYERS
from samm.mechanisms.rpr3 import Rpr3
from samm.mechanisms.rrr3 import Rrr3
from samm.study import WorkspaceSettings

RPR3 = Rpr3(base_q=(2.2, 0.0), base_r=(2.2, 2.2))
RRR3 = Rrr3(base_radius=6.0, plate_radius=2.0 / math.sqrt(3.0), l1=4.0, l2=4.0)
SETTINGS = {  # a coarse map of each, with several orientations
    "rpr3": {"h_step": 0.6, "phi_min": math.radians(0.1), "phi_max": math.radians(30.1),
             "phi_step": math.radians(5.0), "threshold": 0.1},
    "rrr3": {"h_step": 0.6, "phi_min": math.radians(-10.0), "phi_max": math.radians(10.0),
             "phi_step": math.radians(5.0), "threshold": 0.1},  # omega, a length (rrr3-demo's T)
}


def _scaled(mech, k):
    if isinstance(mech, Rpr3):
        return Rpr3(base_p=tuple(k * v for v in mech.base_p),
                    base_q=tuple(k * v for v in mech.base_q),
                    base_r=tuple(k * v for v in mech.base_r), h1=k * mech.h1, h2=k * mech.h2,
                    beta=mech.beta, e=k * mech.e, alpha=mech.alpha, d_min=k * mech.d_min,
                    d_max=k * mech.d_max)
    return Rrr3(base_radius=k * mech.base_radius, plate_radius=k * mech.plate_radius,
                l1=k * mech.l1, l2=k * mech.l2, working_mode=mech.working_mode,
                assembly_mode=mech.assembly_mode, min_transmission=mech.min_transmission)


def test_the_dexterity_layer_is_conditioning_reduced_by_the_mean():
    d, c = LAYERS["dexterity"], LAYERS["conditioning"]
    assert (d.reduce, d.dimension, d.options, d.pose_name) == ("mean", 0, c.options,
                                                               "conditioning")
    assert c.pose_name == "conditioning"


@pytest.mark.parametrize("mech", [RPR3, RRR3], ids=["rpr3", "rrr3"])
def test_the_dexterity_map_matches_the_reference(mech):
    s = SETTINGS[mech.type]
    kw = {"step": s["h_step"], "phi_min": s["phi_min"], "phi_max": s["phi_max"],
          "phi_step": s["phi_step"], "threshold": s["threshold"],
          "layers": ["conditioning", "dexterity"], "layer_options": {"characteristic_length": 0.9}}
    fast = maps.phi_range_map(mech, **kw)
    ref = maps._phi_range_map_reference(mech, **kw)
    usable = fast.values != 0
    assert usable.sum() > 20
    np.testing.assert_array_equal(usable, ref.values != 0)
    for name in kw["layers"]:
        np.testing.assert_allclose(fast.layers[name], ref.layers[name], rtol=1e-8, atol=1e-10)
    # the mean over phi is at least the minimum over phi
    assert np.all(fast.layers["dexterity"][usable] >= fast.layers["conditioning"][usable])


@pytest.mark.parametrize("mech", [RPR3, RRR3], ids=["rpr3", "rrr3"])
def test_dexterity_mean_is_the_global_conditioning_index(mech):
    """dexterity_mean = mean of 1/kappa over every (x, y, phi) pose of the workspace, each
    1/kappa from a full SVD of the mechanism's NumPy Jacobian."""
    settings = WorkspaceSettings(**SETTINGS[mech.type], layers=("dexterity",))
    ev = evaluate(mech, settings)
    phis = ev.map.phis
    gci = ev.layer_characteristics["dexterity_mean"]
    assert len(gci) >= 1
    for j, lab in enumerate(ev.workspaces.label):
        iy, ix = np.nonzero(ev.labels == lab)
        pts = np.stack([np.repeat(ev.map.xs[ix], phis.size), np.repeat(ev.map.ys[iy], phis.size),
                        np.tile(phis, ix.size)], axis=-1)
        if isinstance(mech, Rpr3):
            from samm.mechanisms.rpr3 import inverse_condition_number

            inv = inverse_condition_number(mech, pts)
        else:
            from samm.mechanisms.rrr3 import inverse_condition_number, inverse_kinematics

            inv = inverse_condition_number(mech, pts, inverse_kinematics(mech, pts))
        assert gci[j] == pytest.approx(float(np.mean(inv)), rel=1e-9)
        assert gci[j] == pytest.approx(global_conditioning_index(mech, pts), rel=1e-9)
        assert 0.0 < gci[j] <= 1.0


@pytest.mark.parametrize("mech", [RPR3, RRR3], ids=["rpr3", "rrr3"])
def test_dexterity_does_not_depend_on_the_unit(mech):
    """The same device in mm (every length x 25.4, the threshold by 25.4^power): the default
    characteristic length scales with the unit, so 1/kappa and its means do not change."""
    k = 25.4
    big = _scaled(mech, k)
    s = SETTINGS[mech.type]
    kw = {"phi_min": s["phi_min"], "phi_max": s["phi_max"], "phi_step": s["phi_step"],
          "layers": ["conditioning", "dexterity"]}
    a = maps.phi_range_map(mech, step=s["h_step"], threshold=s["threshold"], **kw)
    b = maps.phi_range_map(big, step=k * s["h_step"],
                           threshold=k ** mech.det_j_length_power * s["threshold"], **kw)
    both = (a.values != 0) & (b.values != 0)
    assert both.sum() >= 0.95 * max((a.values != 0).sum(), (b.values != 0).sum())
    for name in kw["layers"]:
        np.testing.assert_allclose(a.layers[name][both], b.layers[name][both], rtol=1e-9)
    # ... and a characteristic length given in one unit, not scaled, changes them
    c = maps.phi_range_map(big, step=k * s["h_step"],
                           threshold=k ** mech.det_j_length_power * s["threshold"],
                           **{**kw, "layer_options": {"characteristic_length": 1.0}})
    assert not np.allclose(a.layers["dexterity"][both], c.layers["dexterity"][both], rtol=1e-3)


@pytest.mark.parametrize("mech", [RPR3, RRR3], ids=["rpr3", "rrr3"])
def test_the_best_characteristic_length_beats_a_brute_force_search(mech):
    settings = WorkspaceSettings(**SETTINGS[mech.type])
    ev = evaluate(mech, settings)
    iy, ix = np.nonzero(ev.labels == ev.workspaces.label[0])
    phis = ev.map.phis
    pts = np.stack([np.repeat(ev.map.xs[ix], phis.size), np.repeat(ev.map.ys[iy], phis.size),
                    np.tile(phis, ix.size)], axis=-1)
    best = best_characteristic_length(mech, pts)
    top = global_conditioning_index(mech, pts, best)
    grid = np.geomspace(0.01, 30.0, 300)
    brute = [global_conditioning_index(mech, pts, float(length)) for length in grid]
    assert top >= max(brute) - 1e-9
    assert abs(math.log(best / grid[int(np.argmax(brute))])) < 0.05
    # it scales with the unit
    big = _scaled(mech, 25.4)
    pts_big = pts * np.array([25.4, 25.4, 1.0])
    assert best_characteristic_length(big, pts_big) == pytest.approx(25.4 * best, rel=1e-4)
