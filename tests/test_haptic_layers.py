"""The haptic layers (issue 28): their own pass (samm.workspaces.haptic) against the NumPy
reference (samm.mechanisms.haptics) pose by pose and location by location for every mechanism,
the candidate pass's summaries against the NumPy reduction and brute force, the sweep's other
columns unchanged, no haptic code loaded by a study without the layers, the prerequisites and
the units."""

from __future__ import annotations

import json
import os
import subprocess
import sys

import numpy as np
import pytest

from samm.designs import design_space
from samm.errors import ConfigError, SingularPoseError
from samm.maps import fixed_phi_map, phi_range_map, phi_samples
from samm.mechanisms import haptics
from samm.study import load_study

LAYERS = 'workspace.layers=["resolution", "force_resolution", "inertia"]'
PRESETS = ("harris2010", "haply-2diy", "rrr3-demo", "prr3-demo", "serial2r-demo")


def _study(preset, *more):
    n = len(load_study(preset=preset).mechanism.actuators)
    return load_study(preset=preset, overrides=[
        f"actuators.encoder_cpr={[4000, 5000, 6000][:n]}",
        f"actuators.rotor_inertia={[0.3, 0.5, 0.7][:n]}",
        f"actuators.torque_constant={[0.03, 0.04, 0.05][:n]}", "actuators.current_step=0.01",
        f"actuators.transmission={[2.0, 3.0, 1.5][:n]}",
        "links.mass_per_length=0.2", "links.handle_mass=0.05", LAYERS, *more])


def _reference(st, pose):
    """(resolution, force resolution, lightest, heaviest) of the NumPy reference."""
    f = haptics.haptic_figures(st, pose)
    mass = f["apparent_mass"]
    return (f["position_resolution"], f["force_resolution"], mass["min"], mass["max"])


def _close(got, ref):
    """The kernel's figures against the reference's: the smallest eigenvalue to the largest's
    scale (it carries the block's conditioning)."""
    res, fres, _lo, hi = ref
    for g, r, scale in zip(got, ref, (res, fres, hi, hi), strict=True):
        assert abs(g - r) <= 1e-11 * abs(scale), (got, ref)


@pytest.mark.parametrize("preset", PRESETS)
def test_pose_kernel_matches_numpy_reference(preset):
    from samm.mechanisms._haptic_kernels import haptic_poses

    st = _study(preset)
    mech = st.mechanism
    three = len(mech.wrench) == 3
    phi = 0.3 if three else 0.0
    m = fixed_phi_map(mech, phi, step=mech.grid_half_width() / 8)
    iy, ix = np.nonzero(np.isfinite(m.values) & (m.values != 0))
    xs = np.ascontiguousarray(m.xs[ix])
    ys = np.ascontiguousarray(m.ys[iy])
    phis = np.full(xs.size, phi)
    out = np.empty((xs.size, 4))
    haptic_poses(mech.kernel_id, mech.params, phis, np.asarray(st.workspace.haptic_inputs),
                 xs, ys, out)
    checked = 0
    for i in range(xs.size):
        pose = np.array((xs[i], ys[i], phi) if three else (xs[i], ys[i]))
        try:
            ref = _reference(st, pose)
        except SingularPoseError:
            continue
        _close(out[i], ref)
        checked += 1
    assert checked >= 10


@pytest.mark.parametrize("preset", PRESETS)
def test_location_figures_are_the_worst_over_phi(preset):
    from samm.mechanisms._haptic_kernels import haptic_locations

    st = _study(preset)
    mech, ws = st.mechanism, st.workspace
    phis = phi_samples(ws.phi_min, ws.phi_max, ws.phi_step * 10)
    m = phi_range_map(mech, step=mech.grid_half_width() / 10, threshold=ws.threshold,
                      phi_min=ws.phi_min, phi_max=ws.phi_max, phi_step=ws.phi_step * 10)
    iy, ix = np.nonzero(m.values)
    pick = np.linspace(0, iy.size - 1, min(iy.size, 6)).astype(int)
    xs = np.ascontiguousarray(m.xs[ix[pick]])
    ys = np.ascontiguousarray(m.ys[iy[pick]])
    out = np.empty((xs.size, 5))
    haptic_locations(mech.kernel_id, mech.params, phis, np.asarray(ws.haptic_inputs), xs, ys,
                     out)
    assert xs.size >= 3
    for i in range(xs.size):
        at = phis if len(mech.wrench) == 3 else phis[:1]
        refs = np.array([_reference(st, np.array((xs[i], ys[i], p)[:len(mech.wrench)]))
                         for p in at])
        ratio = refs[:, 3] / refs[:, 2]
        want = (refs[:, 0].max(), refs[:, 1].max(), refs[:, 2].min(), refs[:, 3].max())
        _close(out[i, :4], want)
        assert abs(out[i, 4] - ratio.max()) <= 1e-10 * ratio.max()


@pytest.mark.parametrize("preset", ["harris2010", "haply-2diy", "serial2r-demo"])
def test_candidate_pass_matches_evaluate_and_the_plain_sweep(preset):
    """The candidate pass (its kernel's reduction) against evaluate's (summarize_figures, the
    NumPy reduction) design by design, and the other columns against the plain sweep's."""
    from samm.analysis.evaluation import evaluate
    from samm.sweep import sweep_designs
    from samm.workspaces.haptic import HAPTIC_COLUMNS

    step = {"harris2010": ["workspace.h_step=0.6", "workspace.phi_step=10"]}.get(preset, [])
    st = _study(preset, *step)
    # the same study without the haptic layers (the haptic presets name them themselves)
    plain = load_study(preset=preset, overrides=[*step, "workspace.layers=[]"])
    assert st.workspace.layers == ("resolution", "force_resolution", "inertia",
                                   *plain.workspace.layers)
    space = design_space(st)
    start = len(space) // 2  # harris2010's first designs (Q on P) have no workspace
    stop = min(len(space), start + 12)
    rows = sweep_designs(space, start, stop, st.workspace)
    base = sweep_designs(space, start, stop, plain.workspace)
    for key, col in base.items():
        assert np.array_equal(rows[key], col), key
    assert [c for c in rows if c in HAPTIC_COLUMNS] == list(HAPTIC_COLUMNS)  # in layer order
    assert set(rows) == set(base) | set(HAPTIC_COLUMNS)
    assert len(rows["design_id"]) > 0
    for d in np.unique(rows["design_id"]):
        ev = evaluate(space.mechanism(int(d)), st.workspace)
        mine = rows["design_id"] == d
        for c in HAPTIC_COLUMNS:
            np.testing.assert_allclose(rows[c][mine], ev.layer_characteristics[c], rtol=1e-12,
                                       err_msg=c)


def test_summaries_match_brute_force():
    """summarize_figures against a plain loop over every usable location of each workspace,
    the figures from the NumPy reference (the five-bar: one orientation)."""
    from samm.analysis.evaluation import evaluate

    st = _study("haply-2diy")
    ev = evaluate(st.mechanism, st.workspace)
    got = ev.layer_characteristics
    assert len(ev.workspaces.label) >= 1
    for j, lab in enumerate(ev.workspaces.label):
        iy, ix = np.nonzero(ev.labels == lab)
        refs = np.array([_reference(st, np.array((ev.map.xs[b], ev.map.ys[a])))
                         for a, b in zip(iy, ix, strict=True)])
        ratio = refs[:, 3] / refs[:, 2]
        want = {"resolution_min": refs[:, 0].min(), "resolution_mean": refs[:, 0].mean(),
                "resolution_max": refs[:, 0].max(), "force_resolution_min": refs[:, 1].min(),
                "force_resolution_mean": refs[:, 1].mean(),
                "force_resolution_max": refs[:, 1].max(), "inertia_min": refs[:, 2].min(),
                "inertia_mean": refs[:, 3].mean(), "inertia_max": refs[:, 3].max(),
                "inertia_ratio_mean": ratio.mean(), "inertia_ratio_max": ratio.max()}
        for c, v in want.items():
            assert abs(got[c][j] - v) <= 1e-10 * abs(v), c
        assert got["inertia_min"][j] <= got["inertia_mean"][j] <= got["inertia_max"][j]


def test_a_study_without_the_layers_loads_none_of_their_code():
    code = ("import sys, json\n"
            "from samm.study import load_study\n"
            "from samm.designs import design_space\n"
            "from samm.sweep import sweep_designs\n"
            "from samm.analysis.evaluation import evaluate\n"
            "st = load_study(preset='serial2r-demo', overrides=['workspace.layers=[\"force\"]'])\n"
            "sweep_designs(design_space(st), 0, 2, st.workspace)\n"
            "evaluate(st.mechanism, st.workspace)\n"
            "print(json.dumps(sorted(m for m in sys.modules if 'haptic' in m)))\n")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                         check=True, env=dict(os.environ))
    loaded = json.loads(out.stdout.strip().splitlines()[-1])
    assert loaded == [], loaded


@pytest.mark.parametrize(("layer", "missing"), [("resolution", "actuators.encoder_cpr"),
                                                ("force_resolution", "actuators.torque_constant"),
                                                ("inertia", "[links]")])
def test_prerequisites(layer, missing):
    with pytest.raises(ConfigError) as exc:
        load_study(overrides=[f'workspace.layers=["{layer}"]'])
    assert exc.value.key == "workspace.layers"
    assert missing in str(exc.value)


def test_not_a_map_layer():
    st = _study("haply-2diy")
    with pytest.raises(ConfigError, match="pass of its own"):
        phi_range_map(st.mechanism, step=0.01, layers=["resolution"])


def test_units_and_labels():
    from samm.workspaces.characteristics import Units

    u = Units.of_study(load_study(preset="haply-2diy"))
    assert u.of("inertia_min") == "kg"
    assert u.of("inertia_max") == "kg"
    assert u.of("resolution_max") == "m"
    assert u.of("force_resolution_max") == "N"
    assert u.of("inertia_ratio_max") == ""
    assert Units.of_study(load_study(preset="harris2010")).of("resolution_mean") == "in"
