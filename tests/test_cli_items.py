"""Command-line items of issue 17: ``map --save``, the ranked table's design variables with
units, ``ik``/``jacobian`` naming the actuator limits a pose breaks, and exit status 2 for usage
and missing-path errors."""

from __future__ import annotations

import csv
import json
import math
import re

import numpy as np
import pytest

from samm.cli import main
from samm.cli.tables import variable_header, varied_variables
from samm.maps import fixed_phi_map
from samm.study import load_study


def run(capsys, *argv):
    code = main(list(argv))
    out, err = capsys.readouterr()
    return code, out, err


def _legs(study, x, y, phi):
    """Leg lengths of a 3-RPR pose from the plate construction (plain NumPy)."""
    m = study.mechanism
    u = lambda t: np.array([math.cos(t), math.sin(t)])  # noqa: E731
    a = np.array([x, y]) - m.e * u(phi + m.alpha)
    joints = [a, a + m.h2 * u(phi), a + m.h1 * u(phi + m.beta)]
    return [float(np.hypot(*(j - np.array(b)))) for j, b in
            zip(joints, (m.base_p, m.base_q, m.base_r), strict=True)]


# ------------------------------------------------------------------------------ map --save
def test_map_save_npy_is_the_map(tmp_path, capsys):
    path = tmp_path / "m.npy"
    code, out, err = run(capsys, "map", "--save", str(path), "--step", "0.5", "--phi", "10",
                         "--json")
    assert code == 0, err
    payload = json.loads(out)
    saved = np.load(path)
    study = load_study()
    want = fixed_phi_map(study.mechanism, math.radians(10), step=0.5)
    np.testing.assert_array_equal(saved, want.values)
    assert payload["shape"] == list(saved.shape)
    assert payload["origin"] == list(want.origin)
    assert payload["saved"] == str(path)
    assert payload["plot"] is None


def test_map_save_csv_has_a_row_per_point_with_units(tmp_path, capsys):
    from samm.mechanisms.rpr3 import manipulability

    path = tmp_path / "m.csv"
    plot = tmp_path / "m.png"
    code, out, err = run(capsys, "map", "--save", str(path), "--plot", str(plot), "--step",
                         "0.5")
    assert code == 0, err
    assert plot.is_file()
    assert f"map saved to {path}" in out
    rows = list(csv.reader(path.read_text().splitlines()))
    assert rows[0] == ["x (in)", "y (in)", "det_j (in)"]
    study = load_study()
    fmap = fixed_phi_map(study.mechanism, 0.0, step=0.5)
    assert len(rows) - 1 == fmap.values.size
    reachable = 0
    for x, y, v in rows[1:]:
        if v == "":
            continue
        reachable += 1
        want = float(manipulability(study.mechanism, [float(x), float(y), 0.0]))
        assert float(v) == pytest.approx(want, rel=1e-9, abs=1e-12)
    assert reachable == int(np.isfinite(fmap.values).sum()) > 0


@pytest.mark.parametrize(("argv", "fragment"), [
    (["map"], "required: --plot or --save"),
    (["map", "--save", "m.txt"], "use a .npy or .csv"),
    (["map", "--save", "/nonexistent-dir/m.npy"], "does not exist"),
])
def test_map_save_usage_errors(capsys, argv, fragment):
    code, _, err = run(capsys, *argv)
    assert code == 2
    assert fragment in err


# ------------------------------------------------------------------------ the ranked table
def test_the_ranked_table_shows_every_varied_variable_with_units(tmp_path, capsys):
    code, out, err = run(capsys, "optimize", "--preset", "serial2r-demo", "--out",
                         str(tmp_path / "r"), "--no-progress", "--no-report", "--json")
    assert code == 0, err
    code, text, err = run(capsys, "optimize", "--preset", "serial2r-demo", "--out",
                          str(tmp_path / "r"), "--resume", "--no-progress", "--no-report")
    assert code == 0, err
    table = text.split("ranked designs")[1].splitlines()
    header = table[1]
    assert re.search(r"a1 \(in\)\s+a2 \(in\)\s+design$", header), header
    summary = json.loads(out)
    rows = table[2:2 + len(summary["smart"])]
    assert rows
    for line, r in zip(rows, summary["smart"], strict=True):
        assert int(line.split()[2]) == r["design_id"]
        for name in ("a1", "a2"):  # right-aligned under its header
            end = header.index(f"{name} (in)") + len(f"{name} (in)")
            assert line[:end].split()[-1] == f"{r[name]:.6g}"


def test_the_varied_variables_of_the_thesis_space_and_a_grid():
    names = [v.name for v in varied_variables(load_study())]
    assert names == ["base_q_x", "base_q_y", "base_r_x", "base_r_y"]
    study = load_study(overrides=['design.space="grid"',
                                  "design.vary={h1={start=1, stop=2, step=1},"
                                  " beta={start=50, stop=60, step=10}}"])
    got = varied_variables(study)
    assert [v.name for v in got] == ["h1", "beta"]
    assert [variable_header(v, "mm") for v in got] == ["h1 (mm)", "β (deg)"]


# --------------------------------------------------------------------- ik/jacobian limits
def test_ik_and_jacobian_name_the_limits_a_pose_breaks(capsys):
    study = load_study()
    legs = _legs(study, 12.0, 1.0, 0.0)
    assert legs[0] > study.mechanism.d_max  # the oracle: this pose breaks leg 1's stroke
    for command in ("ik", "jacobian"):
        code, out, err = run(capsys, command, "--pose", "12", "1", "0")
        assert code == 0, err
        note = [line for line in out.splitlines() if line.startswith("note:")]
        assert len(note) == 1, out
        assert "outside the actuator limits" in note[0]
        assert f"d1 = {legs[0]:.6g} in (limits 3 to 10 in)" in note[0]  # lengths with the unit
        code, out, err = run(capsys, command, "--pose", "12", "1", "0", "--json")
        payload = json.loads(out)
        assert payload["within_limits"] is False
        assert payload["actuators_within_limits"] == [3 <= d <= 10 for d in legs]
    inside = _legs(study, 5.0, 4.0, 0.0)
    assert all(3 <= d <= 10 for d in inside)
    code, out, err = run(capsys, "jacobian", "--pose", "5", "4", "0", "--json")
    payload = json.loads(out)
    assert payload["within_limits"] is True
    code, out, err = run(capsys, "jacobian", "--pose", "5", "4", "0")
    assert "note:" not in out


def test_jacobian_of_an_arm_pose_out_of_reach_says_so(capsys):
    code, out, _ = run(capsys, "ik", "--preset", "serial2r-demo", "--pose", "0.3", "0.5")
    assert code == 0
    assert "out of reach" in out


# --------------------------------------------------------------------------- exit codes
@pytest.mark.parametrize("argv", [
    ["report", "{tmp}/missing"],
    ["export", "{tmp}/missing", "--design", "0"],
    ["evaluate", "{tmp}/missing.toml"],
    ["ik", "{tmp}/missing.toml", "--pose", "1", "2", "3"],
    ["map", "{tmp}/missing.toml", "--save", "{tmp}/m.npy"],
    ["explore", "{tmp}/missing"],
    ["optimize", "--out", "{tmp}/missing", "--resume", "--no-progress"],
])
def test_a_missing_path_is_a_usage_error(tmp_path, capsys, argv):
    code, _, err = run(capsys, *(a.format(tmp=tmp_path) for a in argv))
    assert code == 2, err
    lines = err.strip().splitlines()
    assert len(lines) == 1, err
    assert "missing" in lines[0]
    assert "Traceback" not in err


@pytest.mark.parametrize("argv", [
    ["bogus"], ["ik"], ["ik", "--pose", "1"], ["export", "x"], ["map", "--phi", "x"],
    ["report"], ["optimize", "--threads", "0"],
])
def test_usage_errors_exit_2(capsys, argv):
    code, _, err = run(capsys, *argv)
    assert code == 2
    assert "Traceback" not in err

