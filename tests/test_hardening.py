"""Hardening of the command line and the study loading (issue 13, items 4, 5, 7 and 10): safe
run-directory names, finite values only, strict JSON, I/O errors and odd files as one line,
Ctrl-C as status 130, and the smaller messages."""

from __future__ import annotations

import math
import os
import signal
import subprocess
import sys
import threading
import warnings
from pathlib import Path

import numpy as np
import pytest

from _tools import without_first_run_notice
from samm.cli import main, safe_name
from samm.errors import ConfigError
from samm.io.jsonio import loads
from samm.mechanisms.rpr3 import AngleUnitWarning, Rpr3, forward_kinematics
from samm.selection.tradeoff import tradeoff_scores
from samm.study import Study, WorkspaceSettings, load_study

SRC = str(Path(__file__).resolve().parents[1] / "src")
# A study small enough to run in about a second.
TINY = ["--set", "workspace.h_step=0.8", "--set", "workspace.final_h_step=0.8",
        "--set", "design.q_step=4.4", "--set", "design.r_step=4.4"]
TABLE = """[mechanism]
type = "rpr3"
base_q = [10.0, 0.0]
base_r = [5.0, 8.0]
"""


def run(capsys, *argv):
    code = main(list(argv))
    out, err = capsys.readouterr()
    return code, out, err


def one_line_error(err: str) -> str:
    assert "Traceback" not in err
    lines = err.strip().splitlines()
    assert len(lines) == 1, err
    return lines[0]


# -- item 4: the study name in paths ----------------------------------------------------------
@pytest.mark.parametrize(("name", "slug"), [
    ("harris2010", "harris2010"),
    ("../../../x", "x"),
    ("/etc/passwd", "etc_passwd"),
    ("..", "study"),
    (".hidden", "hidden"),
    ("a\x00b", "a_b"),
    ("a/../../b", "a_._._b"),
    ("Harris 2010 (MSc)", "Harris_2010_MSc"),
    ("-rf", "rf"),
    ("ünïcode", "n_code"),
])
def test_safe_name(name, slug):
    assert safe_name(name) == slug


def test_safe_name_is_bounded_and_never_escapes():
    for name in ["x" * 300, "/" * 300, "." * 300, "a" + "/.." * 100, "\x00" * 10, "\\..\\x"]:
        slug = safe_name(name)
        assert 1 <= len(slug) <= 64
        assert "/" not in slug
        assert "\\" not in slug
        assert ".." not in slug
        assert not slug.startswith(".")
        assert (Path("results") / slug).resolve().parent == Path("results").resolve()


@pytest.mark.parametrize("name", ["../../../escaped", "/tmp/absolute-escape", "nul\x00name",
                                  "n" * 300])
def test_optimize_default_directory_stays_in_results(name, tmp_path, monkeypatch, capsys):
    work = tmp_path / "a" / "b" / "c"
    work.mkdir(parents=True)
    monkeypatch.chdir(work)
    code, out, err = run(capsys, "optimize", *TINY, "--set", f"name={name!r}".replace("\x00",
                         "\\u0000"), "--no-report", "--json")
    assert code == 0, err
    run_dir = Path(loads(out)["run_directory"])
    assert run_dir.resolve().parent == (work / "results").resolve()
    assert len(run_dir.name) <= 64 + len("-20240101-120000-99")
    assert sorted(p.name for p in tmp_path.rglob("manifest.json")) == ["manifest.json"]


# -- item 5: finite values and strict JSON ------------------------------------------------------
@pytest.mark.parametrize(("argv", "flag"), [
    (["jacobian", "--pose", "5", "4", "30", "--wrench", "nan", "0", "0"], "--wrench"),
    (["jacobian", "--pose", "5", "4", "30", "--wrench", "1", "inf", "0"], "--wrench"),
    (["jacobian", "--pose", "5", "4", "30", "--forces", "1", "1", "inf"], "--forces"),
    (["jacobian", "--pose", "5", "nan", "30"], "--pose"),
    (["ik", "--pose", "inf", "4", "30"], "--pose"),
    (["fk", "--lengths", "6", "NaN", "6"], "--lengths"),
])
def test_non_finite_values_are_one_line_usage_errors(argv, flag, capsys):
    code, out, err = run(capsys, *argv)
    assert code == 2
    assert out == ""
    line = one_line_error(err)
    assert flag in line
    assert "finite" in line


def test_json_is_strict_where_values_are_not_finite(capsys):
    # an unreachable pose: the actuator values are NaN inside, null in the JSON
    code, out, err = run(capsys, "ik", "--preset", "serial2r-demo", "--pose", "100", "100",
                         "--json")
    assert code == 0, err
    data = loads(out)  # refuses NaN and Infinity
    assert data["reachable"] is False
    assert data["angles"] == [None, None]


def test_optimize_and_convergence_json_are_strict(tmp_path, capsys):
    code, out, err = run(capsys, "optimize", *TINY, "--out", str(tmp_path / "run"),
                         "--no-report", "--convergence", "0.4", "--json")
    assert code == 0, err
    data = loads(out)
    assert data["convergence"]["second_sweep"]["step"] == 0.4
    assert "NaN" not in out
    assert "Infinity" not in out


def test_huge_and_tiny_weights_give_finite_scores_and_the_same_ranks():
    cols = {"area": np.array([10.0, 8.0, 5.0, 9.0]),
            "compactness": np.array([12.0, 10.0, 20.0, 11.0]),
            "mean": np.array([0.5, 0.4, 0.5, 0.45]), "std": np.array([0.1, 0.2, 0.05, 0.1])}
    base = {"area": 1.0, "compactness": 2.0, "mean": 0.5, "std": 3.0}
    _, want_score, want_rank = tradeoff_scores(cols, weights=base)
    for scale in (1e300, 1.7e308 / 3.0, 1e-300, 1e-320):
        weights = {k: v * scale for k, v in base.items()}
        _, score, rank = tradeoff_scores(cols, weights=weights)
        assert np.all(np.isfinite(score))
        np.testing.assert_array_equal(rank, want_rank)
        np.testing.assert_allclose(score, want_score, rtol=1e-12 if scale > 1e-310 else 1e-3)
    with pytest.raises(ValueError, match="finite"):
        tradeoff_scores(cols, weights={"area": math.inf})


# -- item 7: study files and run directories that cannot be read or written -----------------
def _fifo(tmp_path):
    if not hasattr(os, "mkfifo"):
        pytest.skip("no FIFOs on this system")
    path = tmp_path / "study.toml"
    os.mkfifo(path)
    return path


def _load_with_timeout(path, seconds=20.0):
    """load_study(path) in a thread: a hang fails the test instead of blocking the suite."""
    result = {}

    def target():
        try:
            result["value"] = load_study(path)
        except Exception as exc:  # handed to the test
            result["error"] = exc

    t = threading.Thread(target=target, daemon=True)
    t.start()
    t.join(seconds)
    if t.is_alive():  # unblock the reader, then fail
        with open(path, "w"):
            pass
        pytest.fail(f"load_study({path}) blocked")
    return result


def test_a_fifo_is_refused_without_blocking(tmp_path):
    path = _fifo(tmp_path)
    result = _load_with_timeout(path)
    exc = result.get("error")
    assert isinstance(exc, ConfigError)
    assert "FIFO" in str(exc)
    assert str(path) in str(exc)


@pytest.mark.parametrize(("make", "says"), [
    (lambda p: p.mkdir(), "is a directory"),
    (lambda p: p.write_bytes(b"name = 'x'\n\x00\x01\x02"), "binary"),
    (lambda p: p.write_bytes(("name = 'caf\xe9'\n" + TABLE).encode("latin-1")), "not UTF-8"),
    (lambda p: None, "No such file"),
])
def test_unreadable_study_files_are_one_line_errors(make, says, tmp_path, capsys):
    path = tmp_path / "study.toml"
    make(path)
    with pytest.raises(ConfigError, match=says) as info:
        load_study(path)
    assert str(path) in str(info.value)
    code, _out, err = run(capsys, "ik", str(path), "--pose", "5", "4", "30")
    assert code == 2
    line = one_line_error(err)
    assert says in line
    assert str(path) in line


def test_device_files_are_refused(capsys):
    if not os.path.exists("/dev/zero"):
        pytest.skip("no /dev/zero")
    with pytest.raises(ConfigError, match="a device, not a regular file"):
        load_study("/dev/zero")  # would never end if it were read
    code, _, err = run(capsys, "evaluate", "/dev/null")
    assert code == 2
    assert "/dev/null" in one_line_error(err)


def test_a_nul_in_the_path_is_a_config_error():
    with pytest.raises(ConfigError, match="cannot read study file"):
        load_study("stu\x00dy.toml")


def test_a_utf8_byte_order_mark_is_accepted(tmp_path):
    path = tmp_path / "bom.toml"
    path.write_bytes(b"\xef\xbb\xbf" + f"name = 'bom'\n{TABLE}".encode())
    study = load_study(path)
    assert study.name == "bom"
    assert study.mechanism.base_q == (10.0, 0.0)


def test_out_that_is_a_file_is_a_usage_error(tmp_path, capsys):
    f = tmp_path / "file"
    f.write_text("mine")
    for out_dir in (f, f / "run"):
        code, _, err = run(capsys, "optimize", *TINY, "--out", str(out_dir), "--no-report")
        assert code == 2
        assert "not a directory" in one_line_error(err)
    assert f.read_text() == "mine"


def _mount_tmpfs(path: Path, options: str) -> None:
    if sys.platform != "linux" or os.geteuid() != 0:
        pytest.skip("mounting a tmpfs needs root on Linux")
    path.mkdir()
    r = subprocess.run(["mount", "-t", "tmpfs", "-o", options, "tmpfs", str(path)],
                       capture_output=True, text=True)
    if r.returncode != 0:
        pytest.skip(f"cannot mount a tmpfs here: {r.stderr.strip()}")


def _umount(path: Path) -> None:
    subprocess.run(["umount", "-l", str(path)], capture_output=True)


@pytest.mark.parametrize(("options", "says"), [("size=48k", "No space left on device"),
                                               ("ro,size=1m", "Read-only file system")])
def test_disk_full_and_read_only_are_one_line_errors(options, says, tmp_path):
    mnt = tmp_path / "mnt"
    _mount_tmpfs(mnt, options)
    try:
        env = {**os.environ, "PYTHONPATH": SRC}
        r = subprocess.run([sys.executable, "-m", "samm", "optimize", *TINY,
                            "--set", "design.q_step=1.1", "--out", str(mnt / "run"),
                            "--no-report"], capture_output=True, text=True, env=env,
                           timeout=300)
    finally:
        _umount(mnt)
    assert r.returncode == 1, r.stderr
    line = one_line_error(without_first_run_notice(r.stderr))
    assert says in line
    assert str(mnt) in line


# -- item 10: Ctrl-C, FK out of range, the smaller messages ------------------------------------
def test_ctrl_c_is_a_quiet_130(monkeypatch, capsys):
    import samm.cli.kinematics as kinematics

    def interrupted(args):
        raise KeyboardInterrupt

    monkeypatch.setattr(kinematics, "_run_ik", interrupted)
    code, _out, err = run(capsys, "ik", "--pose", "5", "4", "30")
    assert code == 130
    assert one_line_error(err) == "samm: interrupted"


@pytest.mark.xdist_group("signals")  # timed signals: one at a time
@pytest.mark.slow
def test_sigint_to_a_real_optimize_exits_130_without_a_traceback(tmp_path):
    env = {**os.environ, "PYTHONPATH": SRC}
    p = subprocess.Popen([sys.executable, "-m", "samm", "optimize", "--out",
                          str(tmp_path / "run"), "--no-report", "--no-progress",
                          "--set", "workspace.h_step=0.1", "--chunk-size", "64"],
                         stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, env=env)
    try:
        deadline = 120
        import time

        start = time.monotonic()
        parts = tmp_path / "run" / "parts"
        # the first chunk is stored: the kernels are compiled (a signal that arrives inside
        # Numba's compiler callbacks is reported there and lost) and the sweep is under way
        while not (parts.is_dir() and any(parts.iterdir())):
            assert p.poll() is None, p.communicate()
            assert time.monotonic() - start < deadline
            time.sleep(0.05)
        p.send_signal(signal.SIGINT)
        _out, err = p.communicate(timeout=120)
    finally:
        if p.poll() is None:
            p.kill()
            p.wait()
    assert p.returncode == 130, err
    assert "Traceback" not in err
    assert err.strip().splitlines()[-1] == "samm: interrupted"


@pytest.mark.xdist_group("signals")  # timed signals: one at a time
@pytest.mark.own_kernel_cache
@pytest.mark.slow
def test_sigint_while_the_kernels_compile_still_exits_130_quietly(tmp_path):
    """A Ctrl-C during Numba's compilation (no disk cache: it compiles for many seconds) is
    raised inside the compiler's callbacks, where Python drops it; the CLI's guard still ends
    the command, quietly, with 130."""
    import time

    env = {**os.environ, "PYTHONPATH": SRC, "SAMM_JIT_CACHE": "0"}
    # (before the guard, `samm optimize` ran on to rc 0 after a Ctrl-C in this window)
    p = subprocess.Popen([sys.executable, "-m", "samm", "optimize", "--out", str(tmp_path / "r"),
                          "--no-report", "--no-progress", "--set", "workspace.h_step=1.0"],
                         stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, env=env,
                         cwd=tmp_path)
    try:
        time.sleep(3.0)  # imported, main() running, compiling (an uncached compile takes longer)
        if p.poll() is not None:
            pytest.skip(f"the command ended before the signal ({p.returncode}): compiled fast")
        sent = time.monotonic()
        p.send_signal(signal.SIGINT)
        _out, err = p.communicate(timeout=60)
        took = time.monotonic() - sent
    finally:
        if p.poll() is None:
            p.kill()
            p.wait()
    assert p.returncode == 130, err
    assert "Traceback" not in err, err
    assert "Exception ignored" not in err, err
    assert err.strip().splitlines()[-1] == "samm: interrupted"
    assert took < 20, took


def test_fk_with_huge_lengths_says_out_of_range(capsys):
    mech = load_study().mechanism  # the thesis's design: long equal legs assemble
    with pytest.raises(ValueError, match="out of range"):
        forward_kinematics(mech, [1e12, 1e12, 1e12])
    code, _, err = run(capsys, "fk", "--lengths", "1e12", "1e12", "1e12")
    assert code == 2
    line = one_line_error(err)
    assert "out of range" in line
    assert "singular" not in line
    # past the study's bound on a number (issue 30): refused as such, before the kinematics
    code, _, err = run(capsys, "fk", "--lengths", "1e200", "1e200", "1e200")
    assert code == 2
    assert "1e200 is too large (at most 1e+15 in magnitude)" in one_line_error(err)
    # long legs that still assemble are not refused
    assert len(forward_kinematics(mech, [1e8, 1e8, 1e8]).poses) == 4


def test_too_many_pose_values_say_so(capsys):
    code, _, err = run(capsys, "ik", "--pose", "1", "3", "4", "5")
    assert code == 2
    line = one_line_error(err)
    assert "expected 3 arguments" in line
    assert "got 4" in line
    assert "study" not in line


def test_overrides_as_one_string_and_refused_types():
    study = load_study(preset="serial2r-demo", overrides="mechanism.a2=1.5")
    assert study.mechanism.a2 == 1.5
    with pytest.raises(TypeError, match="overrides must be a string or an iterable"):
        load_study(overrides=5)
    with pytest.raises(TypeError, match="each override must be a string"):
        load_study(overrides=[b"workspace.h_step=1"])


def test_rpr3_angles_beyond_two_pi_warn_and_from_degrees():
    with pytest.warns(AngleUnitWarning, match="from_degrees"):
        Rpr3(base_q=(10.0, 0.0), base_r=(5.0, 8.0), beta=60)
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        m = Rpr3.from_degrees(base_q=(10.0, 0.0), base_r=(5.0, 8.0), beta=60, alpha=30)
    assert m == Rpr3.from_table({"base_q": [10, 0], "base_r": [5, 8], "beta": 60,
                                 "alpha": 30})
    assert math.isclose(m.beta, math.pi / 3, rel_tol=1e-15)


@pytest.mark.parametrize(("kwargs", "key"), [
    ({"h_step": -1.0}, "workspace.h_step"),
    ({"final_h_step": 0.0}, "workspace.final_h_step"),
    ({"phi_step": math.nan}, "workspace.phi_step"),
    ({"phi_min": math.inf}, "workspace.phi_min"),
    ({"threshold": -0.1}, "workspace.threshold"),
    ({"phi_min": 1.0, "phi_max": 0.5}, "workspace.phi_min"),
    ({"h_step": "1"}, "workspace.h_step"),
    ({"layers": "conditioning"}, "workspace.layers"),
])
def test_workspace_settings_validate_on_construction(kwargs, key):
    with pytest.raises(ConfigError) as info:
        WorkspaceSettings(**kwargs)
    assert info.value.key == key


@pytest.mark.parametrize(("kwargs", "key"), [
    ({"name": ""}, "name"),
    ({"name": 3}, "name"),
    ({"description": None}, "description"),
    ({"unit": "furlong"}, "unit"),
    ({"reference": "nobody"}, "reference"),
    ({"workspace": {"h_step": 1.0}}, "workspace"),
    ({"mechanism": None}, "mechanism"),
    ({"design": []}, "design"),
])
def test_study_validates_on_construction(kwargs, key):
    good = {"name": "s", "mechanism": Rpr3(base_q=(10.0, 0.0), base_r=(5.0, 8.0))}
    Study(**good)
    with pytest.raises(ConfigError) as info:
        Study(**{**good, **kwargs})
    assert info.value.key == key


def test_a_local_cluster_is_bounded_by_the_cpus(tmp_path, capsys):
    """The hostile probe (benchmarks/probe_hostile.py): '--workers 214' started 189 worker
    processes before its first chunk; a local cluster now runs at most 4 per CPU."""
    from samm.sweep.dask import dask_client, max_local_workers

    n = max_local_workers() + 1
    out = tmp_path / "out"
    code = main(["optimize", "--preset", "serial2r-demo", "--out", str(out), "--no-report",
                 "--workers", str(n)])
    err = capsys.readouterr().err.strip()
    assert code == 2
    assert err == (f"samm optimize: error: --workers {n}: a local cluster runs at most"
                   f" {n - 1} worker processes on this machine (4 per CPU)")
    assert not out.exists()
    with pytest.raises(ValueError, match=rf"^workers = {n}: a local cluster runs at most"), \
            dask_client(workers=n):
        pass


@pytest.mark.parametrize("argv", [
    ["evaluate", "--preset", "serial2r-demo", "--step", "1e-308"],
    ["evaluate", "--preset", "icube-pantograph", "--step", "5e-324", "--json"],
    ["map", "--preset", "rrr3-demo", "--step", "2.2250738585072014e-308", "--save", "m.npy"],
    ["optimize", "--preset", "rrr3-demo", "--no-report", "--set", "workspace.h_step=5e-324"],
    ["compare", "--preset", "harris2010", "--preset", "prr3-demo", "--step", "1e-308",
     "--no-figures"],
])
def test_a_subnormal_step_is_refused_by_the_budget_not_an_overflow(argv, tmp_path, capsys,
                                                                   monkeypatch):
    """The hostile probe (benchmarks/probe_hostile.py): a step of 1e-308 or 5e-324 made the
    grid's point count infinite, an OverflowError traceback in the memory check itself; the
    count is now exact (about 10^308 points) and refused by the budget, in one line."""
    monkeypatch.chdir(tmp_path)
    if argv[0] in ("optimize", "compare"):
        argv = [*argv, "--out", str(tmp_path / "out")]
    assert main(argv) == 2
    err = capsys.readouterr().err.strip()
    assert "Traceback" not in err
    assert len(err.splitlines()) == 1, err
    for phrase in ("grid points", "about 10^3", "refused before allocating"):
        assert phrase in err, err
    assert not (tmp_path / "out").exists()
