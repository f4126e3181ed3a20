"""The 3-D map stage (issue 35): the grid over a spatial mechanism's reach box, the compiled map
against the NumPy reference at every grid point, the reach box against brute force, the memory
bound, and `samm evaluate` of a Delta as the user reads it."""

from __future__ import annotations

import itertools
import json
import math

import numpy as np
import pytest

from samm.analysis.spatial import evaluate_spatial
from samm.cli import main
from samm.errors import ConfigError, NotAvailableError
from samm.maps.spatial import spatial_axes, spatial_map
from samm.mechanisms.delta import Delta, ik_all
from samm.mechanisms.serial2r import Serial2R
from samm.workspaces.settings import WorkspaceSettings

FALCON = Delta.novint_falcon()
T = 1e-5  # m³: about 5 % of the Falcon's a³


def test_the_grid_is_the_step_multiples_covering_the_reach_box():
    lo, hi = FALCON.spatial_box()
    for step in (0.01, 0.0125, 0.007):
        axes = spatial_axes(FALCON, step)
        for axis, a, b in zip(axes, lo, hi, strict=True):
            k = axis / step
            np.testing.assert_allclose(k, np.round(k), atol=1e-9)   # multiples of the step
            assert np.all(np.diff(np.round(k)) == 1)
            assert axis[0] <= a + 1e-12 < axis[0] + step            # covering, no more
            assert axis[-1] - step < b - 1e-12 <= axis[-1]


def test_the_map_is_the_numpy_reference_at_every_grid_point():
    m = spatial_map(FALCON, 0.008, T)
    zz, yy, xx = np.meshgrid(m.zs, m.ys, m.xs, indexing="ij")
    ok, omega = FALCON.reachable_manipulability(np.stack([xx, yy, zz], axis=-1))
    usable = ok & (np.abs(omega) >= T)
    # away from the threshold, the kernel's decision is the reference's
    clear = np.abs(np.abs(omega) - T) > 1e-9 * T
    np.testing.assert_array_equal((m.values != 0)[clear], usable[clear])
    np.testing.assert_allclose(m.values[usable & clear], omega[usable & clear], rtol=1e-9,
                               atol=1e-18)
    assert np.count_nonzero(m.values) > 1000
    assert np.all(m.values[~ok] == 0)


@pytest.mark.parametrize("design", [FALCON, Delta.stamper_table31(), Delta.stamper_table34(),
                                    Delta(a=1.0, b=2.0, c=0.3, d=0.2, e=-0.5, r=0.8,
                                          phi=(0.3, 2.0, 4.4), f=0.1, s=-0.2)])
def test_no_point_outside_the_reach_box_is_reached_in_any_mode(design):
    lo, hi = design.spatial_box()
    rng = np.random.default_rng(3)
    span = np.maximum(hi - lo, 1e-3)
    pts = lo - span + 3 * span * rng.random((40_000, 3))
    t1, _, _ = ik_all(design, pts)                       # (n, leg, mode)
    reached = np.all(np.any(np.isfinite(t1), axis=2), axis=1)  # every leg, some mode
    inside = np.all((pts >= lo) & (pts <= hi), axis=1)
    assert reached.any()
    assert not np.any(reached & ~inside)
    # and the box is not loose: the reached points span most of it on every axis
    got = pts[reached]
    assert np.all(got.max(axis=0) - got.min(axis=0) >= 0.5 * (hi - lo))


def test_a_huge_map_is_refused_before_allocation_naming_the_key():
    with pytest.raises(ConfigError, match=r"^workspace\.h_step = 1e-05: .* grid points") as err:
        spatial_map(FALCON, 1e-5, T)
    assert err.value.key == "workspace.h_step"
    for bad in (0.0, -0.01, math.nan, "0.01"):
        with pytest.raises(ConfigError, match=r"workspace\.h_step"):
            spatial_map(FALCON, bad, T)
    with pytest.raises(ConfigError, match=r"workspace\.threshold = -1"):
        spatial_map(FALCON, 0.01, -1)


def test_a_planar_mechanism_has_no_spatial_map():
    with pytest.raises(NotAvailableError, match="serial2r: it is planar"):
        spatial_map(Serial2R(a1=1.0, a2=1.0), 0.1)


def test_evaluate_spatial_labels_the_map_six_connected():
    scipy_ndimage = pytest.importorskip("scipy.ndimage")
    ev = evaluate_spatial(FALCON, WorkspaceSettings(h_step=0.008, threshold=T))
    six = scipy_ndimage.generate_binary_structure(3, 1)
    volumes = []
    for sign in (1, -1):
        lab, _ = scipy_ndimage.label(np.sign(ev.map.values) == sign, structure=six)
        volumes += np.bincount(lab.ravel())[1:].tolist()
    assert sorted(volumes, reverse=True) == ev.workspaces.volume_points.tolist()
    np.testing.assert_allclose(ev.workspaces.volume, ev.workspaces.volume_points * 0.008 ** 3)
    # the Falcon's own region, in front of its base (z > 0), is the largest, of det J's sign
    assert ev.workspaces.centroid_z[0] > 0.05
    assert ev.workspaces.sign[0] == np.sign(FALCON.det_j_at([0.0, 0.0, 0.11]))
    assert ev.workspaces.has_box


def test_samm_evaluate_prints_the_spatial_workspaces(capsys, tmp_path):
    study = tmp_path / "falcon.toml"
    table = FALCON.to_table()
    lines = ['name = "falcon"', 'unit = "m"', "[mechanism]"]
    lines += [f"{k} = {json.dumps(v)}" for k, v in table.items()]
    lines += ["[workspace]", "h_step = 0.008", f"threshold = {T}"]
    study.write_text("\n".join(lines) + "\n", encoding="utf-8")
    assert main(["evaluate", str(study), "--json"]) == 0
    data = json.loads(capsys.readouterr().out)
    ev = evaluate_spatial(FALCON, WorkspaceSettings(h_step=0.008, threshold=T))
    assert data["map"]["nx"] == ev.map.xs.size
    assert data["map"]["nz"] == ev.map.zs.size
    assert data["map"]["connectivity"] == 6
    assert data["units"]["volume"] == "m³"
    assert data["units"]["mean"] == "m³"
    assert data["units"]["inscribed_radius"] == "m"
    assert data["units"]["compactness"] == ""
    assert data["units"]["volume_points"] == "pts"
    assert [w["volume"] for w in data["workspaces"]] == ev.workspaces.volume.tolist()
    assert main(["evaluate", str(study)]) == 0
    text = capsys.readouterr().out
    nz, ny, nx = ev.map.shape
    assert f"map: {nx} x {ny} x {nz} points at step 0.008 m over the reach box, T = 1e-05 m³" \
        in text
    assert f"{len(ev.workspaces)} workspace(s) (6-connected), largest first:" in text
    head = next(line for line in text.splitlines() if line.strip().startswith("#"))
    for column in ("volume (m³)", "compact", "mean (m³)", "sphere r (m)", "box x (m)"):
        assert column in head
    first = next(line for line in text.splitlines() if line.strip().startswith("1 "))
    assert f"{ev.workspaces.volume[0]:.4g}" in first.replace(",", "")
    assert first.split()[1] == f"{int(ev.workspaces.sign[0]):+d}"
    assert main(["evaluate", str(study), "--certify", "cells"]) == 2
    assert "not available for mechanism delta yet" in capsys.readouterr().err
    figure = tmp_path / "slices.svg"
    assert main(["evaluate", str(study), "--plot", str(figure)]) == 0
    assert f"figure written to {figure} (the largest workspace on three planes z)" in \
        capsys.readouterr().out
    svg = figure.read_text(encoding="utf-8")
    for text in ("z = ", "x (m)", "y (m)", "|ω| (m³)"):
        assert text in svg
    assert sorted(p.name for p in tmp_path.iterdir()) == ["falcon.toml", "slices.svg"]


def test_grid_corners_follow_the_reach_box_of_each_leg_angle_set():
    # the box is symmetric for symmetric legs (120 deg apart, f = s = 0) about the z axis'
    # three-fold turns: its xy extent is the same under a 120 deg turn of the design
    base = Delta.stamper_table31()
    turned = Delta(a=base.a, b=base.b, c=base.c, d=base.d, e=base.e, r=base.r,
                   phi=tuple(p + 2 * math.pi / 3 for p in base.phi))
    for (lo1, hi1), (lo2, hi2) in itertools.pairwise([base.spatial_box(),
                                                       turned.spatial_box()]):
        np.testing.assert_allclose(lo1, lo2, atol=1e-12)
        np.testing.assert_allclose(hi1, hi2, atol=1e-12)
