"""The haptic map layers (issue 28): the compiled kernels against the NumPy reference
(samm.mechanisms.haptics) pose by pose for every mechanism, the per-workspace summaries against
a brute-force NumPy reduction, and the layers' prerequisites."""

from __future__ import annotations

import numpy as np
import pytest

from samm.errors import ConfigError, SingularPoseError
from samm.maps import fixed_phi_map, phi_range_map
from samm.mechanisms import haptics
from samm.study import load_study
from samm.workspaces import characterize, label
from samm.workspaces.layers import _characterize_layers_reference, characterize_layers

LAYERS = 'workspace.layers=["resolution", "force_resolution", "inertia"]'
PRESETS = ("harris2010", "haply-2diy", "rrr3-demo", "prr3-demo", "serial2r-demo")


def _study(preset):
    n = len(load_study(preset=preset).mechanism.actuators)
    return load_study(preset=preset, overrides=[
        f"actuators.encoder_cpr={[4000, 5000, 6000][:n]}",
        f"actuators.rotor_inertia={[0.3, 0.5, 0.7][:n]}",
        f"actuators.torque_constant={[0.03, 0.04, 0.05][:n]}", "actuators.current_step=0.01",
        f"actuators.transmission={[2.0, 3.0, 1.5][:n]}",
        "links.mass_per_length=0.2", "links.handle_mass=0.05", LAYERS])


@pytest.mark.parametrize("preset", PRESETS)
def test_kernels_match_numpy_reference(preset):
    st = _study(preset)
    mech, ws = st.mechanism, st.workspace
    three = len(mech.wrench) == 3
    phi = 0.3 if three else 0.0
    m = fixed_phi_map(mech, phi, step=mech.grid_half_width() / 8, layers=ws.layers,
                      layer_options=ws.layer_options())
    assert list(m.layers) == ["resolution", "force_resolution", "inertia_light",
                              "inertia_heavy", "inertia_ratio"]
    checked = 0
    for iy, y in enumerate(m.ys):
        for ix, x in enumerate(m.xs):
            if not np.isfinite(m.values[iy, ix]) or m.values[iy, ix] == 0:
                continue
            pose = np.array((x, y, phi) if three else (x, y))
            try:
                f = haptics.haptic_figures(st, pose)
            except SingularPoseError:
                continue
            mass = f["apparent_mass"]
            ref = {"resolution": f["position_resolution"],
                   "force_resolution": f["force_resolution"],
                   "inertia_light": mass["min"], "inertia_heavy": mass["max"],
                   "inertia_ratio": mass["ratio"]}
            for k, v in ref.items():
                # the smallest eigenvalue and the ratio carry the conditioning of the block
                scale = mass["max"] if k == "inertia_light" else abs(v)
                tol = 1e-11 * (mass["ratio"] if k == "inertia_ratio" else 1.0)
                assert abs(m.layers[k][iy, ix] - v) <= tol * scale, (k, pose)
            checked += 1
    assert checked >= 10


@pytest.mark.parametrize("preset", ["harris2010", "haply-2diy"])
def test_summaries_match_brute_force(preset):
    st = _study(preset)
    mech, ws = st.mechanism, st.workspace
    phis = {'phi_min': ws.phi_min, 'phi_max': ws.phi_max, 'phi_step': ws.phi_step * 5}
    m = phi_range_map(mech, step=mech.grid_half_width() / 20, threshold=ws.threshold,
                      layers=ws.layers, layer_options=ws.layer_options(), **phis)
    labels, signs = label(m.values)
    wss = characterize(m.values, labels, signs, step=m.step)
    got = characterize_layers(m.layers, labels, wss, step=m.step)
    ref = _characterize_layers_reference(m.layers, labels, wss, step=m.step)
    assert list(got) == ["resolution_min", "resolution_mean", "resolution_max",
                         "force_resolution_min", "force_resolution_mean",
                         "force_resolution_max", "inertia_min", "inertia_mean", "inertia_max",
                         "inertia_ratio_mean", "inertia_ratio_max"]
    for k in got:
        np.testing.assert_allclose(got[k], ref[k], rtol=1e-12)
    # brute force over the first workspace's points
    mask = labels == wss.label[0]
    assert got["inertia_min"][0] == np.min(m.layers["inertia_light"][mask])
    assert got["inertia_max"][0] == np.max(m.layers["inertia_heavy"][mask])
    assert got["resolution_max"][0] == np.max(m.layers["resolution"][mask])
    assert got["inertia_min"][0] <= got["inertia_mean"][0] <= got["inertia_max"][0]


@pytest.mark.parametrize(("layer", "missing"), [("resolution", "actuators.encoder_cpr"),
                                                ("force_resolution", "actuators.torque_constant"),
                                                ("inertia", "[links]")])
def test_prerequisites(layer, missing):
    with pytest.raises(ConfigError) as exc:
        load_study(overrides=[f'workspace.layers=["{layer}"]'])
    assert exc.value.key == "workspace.layers"
    assert missing in str(exc.value)


def test_units_and_labels():
    from samm.workspaces.characteristics import Units

    u = Units.of_study(load_study(preset="haply-2diy"))
    assert u.of("inertia_min") == "kg"
    assert u.of("inertia_max") == "kg"
    assert u.of("resolution_max") == "m"
    assert u.of("force_resolution_max") == "N"
    assert u.of("inertia_ratio_max") == ""
    assert u.header("inertia_max") == "Λ max (kg)"
