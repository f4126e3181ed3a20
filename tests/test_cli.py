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
    code = ("import sys, samm, samm.cli, samm.runs, samm.sweep; "
            "heavy = [m for m in ('matplotlib', 'dask', 'distributed', 'fastapi', 'uvicorn',"
            " 'pyarrow') if m in sys.modules]; "
            "assert not heavy, heavy")
    subprocess.run([sys.executable, "-c", code], check=True, timeout=120)


# ------------------------------------------------- the mechanism's own actuator rule (ik -> fk)
ROUND_TRIPS = [("harris2010", ["1.1", "4", "30"]), ("haply-2diy", ["0.01", "0.08"]),
               ("rrr3-demo", ["0.3", "0.2", "10"]), ("prr3-demo", ["0", "0", "0"]),
               ("serial2r-demo", ["1.5", "1"])]


def _ik_then_fk(argv_of, preset, pose):
    """``samm ik --json`` of a pose, its actuator values fed back to ``samm fk --json``."""
    ik = json.loads(argv_of("ik", "--preset", preset, "--pose", *pose, "--json"))
    key = next(k for k in ("lengths", "angles", "values") if k in ik)
    flag = {"lengths": "--lengths", "angles": "--joints", "values": "--actuators"}[key]
    values = [repr(v) for v in ik[key]]
    fk = json.loads(argv_of("fk", "--preset", preset, flag, *values, "--json"))
    return ik, values, fk


def _found(ik, fk) -> bool:
    want = ik["pose"]
    return any(all(math.isclose(s[k], v, rel_tol=1e-7, abs_tol=1e-7) for k, v in want.items())
               for s in fk["solutions"])


@pytest.mark.parametrize(("preset", "pose"), ROUND_TRIPS)
def test_fk_takes_back_what_ik_gives_for_every_mechanism(capsys, preset, pose):
    def argv_of(*argv):
        code, out, err = run(capsys, *argv)
        assert code == 0, err
        return out

    ik, values, fk = _ik_then_fk(argv_of, preset, pose)
    assert ik["reachable"]
    assert _found(ik, fk), (values, fk["solutions"])


def test_prr3_signed_sliders_round_trip_on_the_command_line():
    def argv_of(*argv):
        p = subprocess.run([sys.executable, "-m", "samm", *argv], capture_output=True,
                           text=True, timeout=300, check=False)
        assert p.returncode == 0, p.stderr
        return p.stdout

    ik, _, fk = _ik_then_fk(argv_of, "prr3-demo", ["0", "0", "0"])
    assert all(v < 0 for v in ik["lengths"])  # the sliders sit below zero: -4.6058 each
    assert math.isclose(ik["lengths"][0], -4.6058, abs_tol=1e-4)
    assert _found(ik, fk)


def test_a_leg_length_must_be_positive_and_names_the_leg(capsys):
    code, _, err = run(capsys, "fk", "--lengths", "6", "-0.5", "6")
    assert code == 2
    assert err.strip() == ("samm fk: error: --lengths must be positive (a leg length), got"
                           " d2 = -0.5")


# ------------------------------------------------------- negative numbers with exponents
@pytest.mark.parametrize(("text", "value"), [("-9.8e-05", -9.8e-05), ("-1e-3", -1e-3),
                                             ("-.5", -0.5), ("-2E+1", -20.0), ("-2.", -2.0),
                                             ("-3", -3.0)])
def test_negative_numbers_with_exponents_are_values(capsys, text, value):
    code, out, err = run(capsys, "ik", "--pose", text, "5", "30", "--json")
    assert code == 0, err
    assert json.loads(out)["pose"]["x"] == value
    code, out, err = run(capsys, "jacobian", "--pose", "1", "5", "30", "--wrench", "1", text,
                         "0", "--json")
    assert code == 0, err
    assert json.loads(out)["wrench"]["fy"] == value
    code, out, err = run(capsys, "force", "--pose", "1", "5", "30", "--direction", text, "1",
                         "--json")
    assert code == 0, err
    assert json.loads(out)["direction"] == [value, 1.0]


def test_negative_actuator_values_and_angles(capsys):
    code, out, err = run(capsys, "fk", "--preset", "serial2r-demo", "--joints", "-3.7e+01",
                         "-1.5E1", "--json")
    assert code == 0, err
    assert json.loads(out)["angles"] == [-37.0, -15.0]
    from samm.cli import build_parser

    args = build_parser().parse_args(["map", "--phi", "-1e1", "--plot", "m.png"])
    assert args.phi == -10.0
    args = build_parser().parse_args(["aspects", "--phi-range", "-1.8E2", "-.5e2"])
    assert list(args.phi_range) == [-180.0, -50.0]


@pytest.mark.parametrize("argv", [["ik", "--pose", "-x1", "5", "30"],
                                  ["jacobian", "--pose", "1", "5", "30", "--wrench", "-x1"],
                                  ["ik", "--pose", "1", "-1e", "30"]])
def test_a_bad_negative_value_is_one_line_naming_the_option(capsys, argv):
    code, out, err = run(capsys, *argv)
    assert code == 2
    assert out == ""
    assert len(err.strip().splitlines()) == 1
    assert "--pose" in err or "--wrench" in err
