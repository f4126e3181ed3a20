"""The command line: output, JSON, and one-line usage errors with exit status 2."""

from __future__ import annotations

import json
import math
import subprocess
import sys

import numpy as np
import pytest

from samm.cli import main
from samm.mechanisms.rpr3 import Rpr3, forward_kinematics, inverse_kinematics, jacobian

ISSUE_EXAMPLE = ["--preset", "harris2010", "--set", "mechanism.base_q=[10,0]",
                 "--set", "mechanism.base_r=[5,8]"]


def run(capsys, *argv):
    code = main(list(argv))
    out, err = capsys.readouterr()
    return code, out, err


def test_fk_json_matches_library(capsys):
    code, out, err = run(capsys, "fk", *ISSUE_EXAMPLE, "--lengths", "6", "6", "6", "--json")
    assert code == 0, err
    data = json.loads(out)
    assert set(data) >= {"solutions"}
    mech = Rpr3(base_q=(10.0, 0.0), base_r=(5.0, 8.0))
    assert len(data["solutions"]) == 2
    for s in data["solutions"]:
        assert set(s) == {"x", "y", "phi", "det_j"}
        pose = [s["x"], s["y"], math.radians(s["phi"])]  # degrees in JSON
        np.testing.assert_allclose(inverse_kinematics(mech, pose), 6.0, rtol=1e-9)


def test_fk_no_assembly_is_not_an_error(capsys):
    code, out, _ = run(capsys, "fk", *ISSUE_EXAMPLE, "--lengths", "7", "7", "7", "--json")
    assert code == 0
    assert json.loads(out)["solutions"] == []
    code, out, _ = run(capsys, "fk", *ISSUE_EXAMPLE, "--lengths", "7", "7", "7")
    assert "cannot be assembled" in out


def test_ik_and_jacobian(capsys):
    code, out, _ = run(capsys, "ik", *ISSUE_EXAMPLE, "--pose", "5", "3", "30", "--json")
    assert code == 0
    data = json.loads(out)
    mech = Rpr3(base_q=(10.0, 0.0), base_r=(5.0, 8.0))
    np.testing.assert_allclose(data["lengths"],
                               inverse_kinematics(mech, [5, 3, math.radians(30)]))
    assert data["pose"]["phi"] == pytest.approx(30.0)
    code, out, _ = run(capsys, "jacobian", *ISSUE_EXAMPLE, "--pose", "5", "3", "30", "--json",
                       "--forces", "1", "2", "3")
    data = json.loads(out)
    j = jacobian(mech, [5, 3, math.radians(30)])
    np.testing.assert_allclose(data["jacobian"], j)
    np.testing.assert_allclose(data["det_j"], np.linalg.det(j))
    np.testing.assert_allclose([data["wrench"][k] for k in ("fx", "fy", "m")], j.T @ [1, 2, 3])
    code, out, _ = run(capsys, "jacobian", "--pose", "4", "3", "30", "--wrench", "1", "0", "0")
    assert code == 0
    assert "actuator forces" in out
    code, out, _ = run(capsys, "ik", "--pose", "4", "3", "30")
    assert code == 0
    assert "d1 =" in out


def test_study_file_argument(capsys, tmp_path):
    code, out, _ = run(capsys, "preset", "show", "harris2010")
    assert code == 0
    path = tmp_path / "study.toml"
    text = out.replace("base_r = [2.2, 2.2]", "base_r = [5.0, 8.0]")
    text = text.replace("base_q = [2.2, 0.0]", "base_q = [10.0, 0.0]")
    assert text != out
    path.write_text(text)
    code, out2, _ = run(capsys, "fk", str(path), "--lengths", "6", "6", "6", "--json")
    code, out3, _ = run(capsys, "fk", *ISSUE_EXAMPLE, "--lengths", "6", "6", "6", "--json")
    assert json.loads(out2) == json.loads(out3)


@pytest.mark.parametrize(
    ("argv", "fragment"),
    [
        (["fk", "--lengths", "1", "2"], "expected 3 arguments"),
        (["fk"], "required: --lengths"),
        (["fk", "--lengths", "1", "x", "3"], "invalid float value: 'x'"),
        (["fk", "--lengths", "-1", "2", "3"], "--lengths must be positive"),
        (["ik", "--pose", "1", "2", "nan"], "--pose values must be finite"),
        (["fk", "--set", "mechanism.h1=-1", "--lengths", "6", "6", "6"],
         "mechanism.h1 = -1.0: must be positive"),
        (["fk", "--set", "mechanism.nope=1", "--lengths", "6", "6", "6"],
         "mechanism.nope = 1: unknown key"),
        (["fk", "missing.toml", "--lengths", "6", "6", "6"], "cannot read study file"),
        (["fk", "--preset", "nope", "--lengths", "6", "6", "6"], "no such preset"),
        (["frobnicate"], "invalid choice"),
        (["preset"], "choose an action"),
        (["jacobian", "--pose", "1", "2", "3", "--forces", "1", "2", "3", "--wrench", "1", "2",
          "3"], "not allowed with"),
    ],
)
def test_usage_errors_exit_2_with_one_line(capsys, argv, fragment):
    code, out, err = run(capsys, *argv)
    assert code == 2
    assert out == ""
    lines = err.strip().splitlines()
    assert len(lines) == 1, err
    assert fragment in lines[0]


def test_singular_wrench_is_an_error_not_a_traceback(capsys):
    code, _, err = run(capsys, "jacobian", "--set", "mechanism.base_q=[0,0]",
                       "--set", "mechanism.base_r=[0,0]", "--pose", "5", "5", "20",
                       "--wrench", "1", "0", "0")
    assert code == 1
    assert "singular" in err
    assert len(err.strip().splitlines()) == 1


def test_help_explains_every_command(capsys):
    for argv in (["--help"], ["fk", "--help"], ["ik", "--help"], ["jacobian", "--help"],
                 ["preset", "--help"]):
        with pytest.raises(SystemExit) as info:
            main(argv)
        assert info.value.code == 0
        out = capsys.readouterr().out
        assert "usage: samm" in out


def test_console_script_runs():
    out = subprocess.run([sys.executable, "-m", "samm", "fk", "--lengths", "6", "6", "6",
                          "--json"], capture_output=True, text=True, check=True)
    mech = Rpr3(base_q=(2.2, 0.0), base_r=(2.2, 2.2))  # the default preset's design
    expected = forward_kinematics(mech, [6.0, 6.0, 6.0])
    got = json.loads(out.stdout)["solutions"]
    assert len(got) == len(expected) >= 2
    np.testing.assert_allclose([s["x"] for s in got], expected.poses[:, 0])


def test_import_samm_pulls_in_no_plotting_web_or_distributed_library():
    code = ("import sys, samm, samm.cli, samm.pipeline, samm.sweep; "
            "heavy = [m for m in ('matplotlib', 'dask', 'distributed', 'fastapi', 'uvicorn',"
            " 'pyarrow') if m in sys.modules]; "
            "assert not heavy, heavy")
    subprocess.run([sys.executable, "-c", code], check=True, timeout=120)
