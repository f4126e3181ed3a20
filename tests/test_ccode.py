"""The device's kinematics as C code (samm.exports.ccode; issue 29 item 3).

The generated ``samm_design.c`` is compiled with the system C compiler (C99, ``-Wall -Wextra
-Werror -pedantic``), loaded with ctypes and compared with samm itself, the oracle, at 1,000
random usable poses of each preset's design: ``samm_ik`` with ``mech.ik``, ``samm_jacobian``
with ``mech.jacobian_at``, ``samm_efforts`` with ``mech.forces_for_wrench`` (what ``samm
jacobian --wrench`` prints), ``samm_fk`` from a guess near the pose with ``mech.track_pose``
and with the pose itself, each to 1e-9 relative to the largest entry; then the return codes
where samm says the pose is out of reach, beyond the actuator limits or singular.
"""

from __future__ import annotations

import ctypes
import dataclasses
import math
import os
import shutil
import subprocess
import sysconfig
from pathlib import Path

import numpy as np
import pytest

from samm.errors import SingularPoseError
from samm.exports.ccode import C_HEADER, C_SOURCE, ERROR_CODES, c_sources, literal
from samm.study import load_study

CODES = {name: value for name, value, _ in ERROR_CODES}
OK, UNREACHABLE, LIMITS, SINGULAR = (CODES[k] for k in (
    "SAMM_OK", "SAMM_ERR_UNREACHABLE", "SAMM_ERR_LIMITS", "SAMM_ERR_SINGULAR"))
INVALID = CODES["SAMM_ERR_INVALID"]
N_POSES = 1000
RTOL = 1e-9
CFLAGS = ["-shared", "-fPIC", "-O2", "-std=c99", "-Wall", "-Wextra", "-Werror", "-pedantic"]

# one preset per mechanism (two 3-RRRs: samm's and a published one)
PRESETS = ["harris2010", "haply-2diy", "rrr3-demo", "kotlarski2012-3rrr", "prr3-demo",
           "serial2r-demo"]


def c_compiler() -> str | None:
    """The system C compiler: ``CC``, ``cc`` on the PATH, or the one Python was built with."""
    for cand in (os.environ.get("CC"), shutil.which("cc"),
                 (sysconfig.get_config_var("CC") or "").split(" ")[0] or None):
        if cand and shutil.which(cand):
            return shutil.which(cand)
    return None


@pytest.fixture(scope="module")
def cc():
    exe = c_compiler()
    if exe is None:
        reason = "no C compiler (cc) found: the generated C code cannot be compiled here"
        if os.environ.get("SAMM_REQUIRE_CC") == "1":
            pytest.fail(f"{reason} (SAMM_REQUIRE_CC=1: CI must install one)")
        pytest.skip(reason)
    return exe


class Lib:
    """The four generated functions of one design, compiled and loaded, called on NumPy rows."""

    def __init__(self, path, n_pose, n_q, n_wrench):
        self.lib = ctypes.CDLL(str(path))
        p = ctypes.POINTER(ctypes.c_double)
        for name, nargs in (("samm_ik", 2), ("samm_fk", 3), ("samm_jacobian", 2),
                            ("samm_efforts", 3)):
            f = getattr(self.lib, name)
            f.argtypes = [p] * nargs
            f.restype = ctypes.c_int
        self.n_pose, self.n_q, self.n_wrench = n_pose, n_q, n_wrench

    @staticmethod
    def _p(a):
        return a.ctypes.data_as(ctypes.POINTER(ctypes.c_double))

    def ik(self, pose):
        q = np.empty(self.n_q)
        return self.lib.samm_ik(self._p(np.ascontiguousarray(pose, float)), self._p(q)), q

    def fk(self, q, guess):
        out = np.empty(self.n_pose)
        rc = self.lib.samm_fk(self._p(np.ascontiguousarray(q, float)),
                              self._p(np.ascontiguousarray(guess, float)), self._p(out))
        return rc, out

    def jacobian(self, pose):
        j = np.empty(self.n_q * self.n_pose)
        rc = self.lib.samm_jacobian(self._p(np.ascontiguousarray(pose, float)), self._p(j))
        return rc, j.reshape(self.n_q, self.n_pose)

    def efforts(self, pose, wrench):
        e = np.empty(self.n_q)
        rc = self.lib.samm_efforts(self._p(np.ascontiguousarray(pose, float)),
                                   self._p(np.ascontiguousarray(wrench, float)), self._p(e))
        return rc, e


def build(cc, mech, folder) -> Lib:
    """Write the design's C files into ``folder``, compile them to a shared object, load it."""
    folder.mkdir(parents=True, exist_ok=True)
    for name, data in c_sources(mech, study="test", unit="u").items():
        (folder / name).write_bytes(data)
    lib = folder / "libsamm_design.so"
    r = subprocess.run([cc, *CFLAGS, "-o", str(lib), str(folder / C_SOURCE), "-lm"],
                       capture_output=True, text=True)
    assert r.returncode == 0, f"the generated C does not compile cleanly:\n{r.stderr}"
    cls = type(mech)
    return Lib(lib, len(cls.pose), len(cls.actuators), len(cls.wrench))


def rel_err(c, p) -> float:
    """max |c - p| over max |p| (the largest entry: the error relative to the quantity)."""
    c, p = np.asarray(c, float), np.asarray(p, float)
    return float(np.max(np.abs(c - p)) / max(np.max(np.abs(p)), 1e-300))


def angle_aware(mech, q_c, q_py):
    """``q_c`` with each revolute actuator moved by whole turns to the value nearest samm's."""
    out = np.array(q_c, dtype=float)
    for i, a in enumerate(type(mech).actuators):
        if a.kind == "revolute":
            out[i] = q_py[i] + math.remainder(out[i] - q_py[i], 2 * math.pi)
    return out


def candidate_poses(study, rng, n, mech=None):
    """n random poses in the square the maps cover, at random orientations of the range."""
    mech = study.mechanism if mech is None else mech
    cx, cy = mech.grid_center()
    h = mech.grid_half_width()
    xy = np.column_stack([rng.uniform(cx - h, cx + h, n), rng.uniform(cy - h, cy + h, n)])
    if not mech.has_orientation:
        return xy
    ws = study.workspace
    lo, hi = ws.phi_min, ws.phi_max
    return np.column_stack([xy, rng.uniform(lo, hi, n) if hi > lo else np.full(n, lo)])


def usable_poses(study, rng, n=N_POSES):
    """n random poses where the design is usable (its modes, margins and limits: the maps'
    test), so that every comparison runs in the design's working and assembly mode."""
    mech = study.mechanism
    found = []
    while sum(len(f) for f in found) < n:
        p = candidate_poses(study, rng, 20 * n)
        ok, _ = mech.reachable_manipulability(p)
        found.append(p[np.asarray(ok, bool)])
    return np.concatenate(found)[:n]


@pytest.fixture(scope="module", params=PRESETS)
def design(request, cc, tmp_path_factory):
    study = load_study(preset=request.param)
    lib = build(cc, study.mechanism, tmp_path_factory.mktemp(request.param))
    return study, lib


def test_literals_are_exact():
    for v in (0.1, 2.2, 1 / 3, math.pi, 1e-300, -5e17, 3.0, 0.0):
        text = literal(v)
        assert float(text) == v
        assert any(c in text for c in ".e")


def test_ik_jacobian_efforts_match_samm(design):
    study, lib = design
    mech = study.mechanism
    rng = np.random.default_rng(29)
    poses = usable_poses(study, rng)
    length = mech.grid_half_width()
    worst = {"ik": 0.0, "jacobian": 0.0, "efforts": 0.0}
    for pose in poses:
        rc, q = lib.ik(pose)
        q_py = np.asarray(mech.ik(pose), float)
        assert rc == OK, (pose, rc)
        worst["ik"] = max(worst["ik"], rel_err(angle_aware(mech, q, q_py), q_py))
        rc, j = lib.jacobian(pose)
        assert rc == OK, (pose, rc)
        worst["jacobian"] = max(worst["jacobian"], rel_err(j, mech.jacobian_at(pose)))
        w = rng.normal(size=len(mech.wrench))
        if len(w) >= 3:
            w[2] *= length  # a moment: a force times a length of the design's size
        rc, e = lib.efforts(pose, w)
        assert rc == OK, (pose, rc)
        worst["efforts"] = max(worst["efforts"], rel_err(e, mech.forces_for_wrench(pose, w)))
    assert max(worst.values()) <= RTOL, worst


def test_fk_tracks_like_samm_and_returns_the_pose(design):
    study, lib = design
    mech = study.mechanism
    rng = np.random.default_rng(30)
    poses = usable_poses(study, rng)
    step = 2e-3 * mech.grid_half_width()
    worst_pose = worst_track = 0.0
    for pose in poses:
        q = np.asarray(mech.ik(pose), float)
        guess = pose + np.concatenate([rng.normal(0, step, 2),
                                       rng.normal(0, 2e-3, len(pose) - 2)])
        rc, out = lib.fk(q, guess)
        ref, status = mech.track_pose(q, guess)
        assert rc == OK, (pose, rc)
        assert status == 0, (pose, status)
        worst_pose = max(worst_pose, rel_err(out, pose))
        worst_track = max(worst_track, rel_err(out, ref))
    assert worst_pose <= RTOL, worst_pose
    assert worst_track <= RTOL, worst_track


def _limited(mech):
    """The design with actuator limits that some usable poses exceed (the five-bar's and the
    3-RRR's presets have free motors)."""
    if mech.type == "fivebar":
        return dataclasses.replace(mech, q1_limits=(math.radians(60), math.radians(200)),
                                   q2_limits=(math.radians(-20), math.radians(120)))
    if mech.type == "rrr3":
        return dataclasses.replace(mech, q1_limits=(-2.0, 1.0), q2_limits=(-1.0, 2.0),
                                   q3_limits=(0.0, 3.0))
    return mech


def test_ik_codes_follow_samm_reach_and_limits(cc, tmp_path):
    """At random poses of the square the maps cover (in and out of reach): UNREACHABLE where
    samm's IK has no solution, LIMITS where an actuator is beyond samm's limits (q written,
    equal to samm's), OK otherwise; FK from the IK's values returns LIMITS with the pose."""
    for preset in PRESETS:
        study = load_study(preset=preset)
        mech = _limited(study.mechanism)
        lib = build(cc, mech, tmp_path / preset)
        seen = set()
        for pose in candidate_poses(study, np.random.default_rng(31), 600, mech):
            rc, q = lib.ik(pose)
            q_py = np.asarray(mech.ik(pose), float)
            if not np.all(np.isfinite(q_py)):
                want = UNREACHABLE
            elif not np.all(mech.actuators_within_limits(q_py)):
                want = LIMITS
            else:
                want = OK
            assert rc == want, (preset, pose, rc, want)
            seen.add(rc)
            if rc == UNREACHABLE:
                assert np.all(np.isnan(q))
                continue
            assert rel_err(angle_aware(mech, q, q_py), q_py) <= RTOL
            if rc == LIMITS:
                frc, out = lib.fk(q_py, pose)
                ref, status = mech.track_pose(q_py, pose)
                if status == 0:
                    assert frc == LIMITS, (preset, pose, frc)
                    assert rel_err(out, ref) <= RTOL, (preset, pose)
        expected = {OK, UNREACHABLE, LIMITS}
        if mech.type == "rpr3":
            expected = {OK, LIMITS}  # every pose has leg lengths: out of reach is out of stroke
        if mech.type == "serial2r":
            expected = {OK, UNREACHABLE}  # no joint limits
        assert seen == expected, (preset, seen)
        nan = np.full(len(mech.pose), np.nan)
        assert lib.ik(nan)[0] == INVALID
        assert lib.fk(np.full(len(mech.actuators), np.nan), np.zeros(len(mech.pose)))[0] == INVALID


def _singular_measure(mech, pose):
    """The determinant whose zero samm refuses: det J (3-RPR), det A (the others' type 2)."""
    if mech.type == "rpr3":
        return mech.det_j_at(pose)
    from samm.mechanisms import fivebar, prr3, rrr3

    mod = {"fivebar": fivebar, "rrr3": rrr3, "prr3": prr3}[mech.type]
    q = mech.ik(pose)
    a, _ = mod.implicit_jacobians(mech, pose, q)
    return float(np.linalg.det(a))


@pytest.mark.parametrize("preset", ["harris2010", "haply-2diy", "rrr3-demo", "prr3-demo"])
def test_singular_poses_are_refused_as_samm_refuses_them(cc, tmp_path, preset):
    """Bisection on a segment between two reachable poses whose determinant has opposite
    signs finds a singular pose; there samm raises SingularPoseError and the C returns
    SAMM_ERR_SINGULAR (the Jacobian, for the five-bar and the 3-RRR, whose J is infinite
    there; the efforts for all)."""
    study = load_study(preset=preset)
    mech = study.mechanism
    lib = build(cc, mech, tmp_path)
    rng = np.random.default_rng(32)
    pts = candidate_poses(study, rng, 8000)
    if mech.has_orientation:  # every orientation: both signs of det A in every preset
        pts[:, 2] = rng.uniform(-math.pi, math.pi, len(pts))
    reach = np.all(np.isfinite(np.asarray([mech.ik(p) for p in pts], float)), axis=1)
    pts = pts[reach]
    sign = np.sign([_singular_measure(mech, p) for p in pts])
    scale = np.r_[1.0, 1.0, mech.grid_half_width()][:pts.shape[1]]  # phi as an arc length
    found = 0
    for i in np.flatnonzero(sign > 0):
        other = np.flatnonzero(sign < 0)
        j = other[np.argmin(np.linalg.norm((pts[other] - pts[i]) * scale, axis=1))]
        a, b = pts[i], pts[j]
        line = a + np.linspace(0, 1, 40)[:, None] * (b - a)
        if not np.all(np.isfinite(np.asarray([mech.ik(p) for p in line], float))):
            continue
        fa = _singular_measure(mech, a)
        for _ in range(200):
            m = 0.5 * (a + b)
            fm = _singular_measure(mech, m)
            if fm == 0.0 or np.all(m == a) or np.all(m == b):
                break
            if np.sign(fm) == np.sign(fa):
                a, fa = m, fm
            else:
                b = m
        pose = m
        w = np.ones(len(mech.wrench))
        # the five-bar's forces_for_wrench is J^T f, finite; its J^-T refuses the pose
        refuse = (mech.wrench_from_forces if mech.type == "fivebar" else mech.forces_for_wrench)
        with pytest.raises(SingularPoseError):
            refuse(pose, w)
        assert lib.efforts(pose, w)[0] == SINGULAR
        if mech.type in ("fivebar", "rrr3"):
            assert lib.jacobian(pose)[0] == SINGULAR
        found += 1
        if found == 3:
            break
    assert found == 3, f"{preset}: fewer than 3 sign changes of the determinant found"


def test_files_name_the_design_and_declare_the_api():
    study = load_study(preset="harris2010")
    files = c_sources(study.mechanism, study="harris2010", design_id=7, unit="in")
    header = files[C_HEADER].decode("ascii")
    for proto in ("int samm_ik(const double *pose, double *q);",
                  "int samm_fk(const double *q, const double *guess, double *pose);",
                  "int samm_jacobian(const double *pose, double *J);",
                  "int samm_efforts(const double *pose, const double *wrench, double *efforts);"):
        assert proto in header
    for name, _value, _ in ERROR_CODES:
        assert f"#define {name} " in header
    assert "design 7 of study 'harris2010'" in header
    assert '#define SAMM_UNIT "in"' in header
    assert f"#define SAMM_Q_X {literal(study.mechanism.base_q[0])}" in header
    source = files[C_SOURCE].decode("ascii")
    assert "malloc" not in source
    assert source.count("#include") == 2
    assert c_sources(study.mechanism, study="harris2010", design_id=7, unit="in") == files


SMALL = ["workspace.h_step=0.8", "workspace.final_h_step=0.4", "design.q_step=2.2",
         "design.r_step=4.4", "selection.thresholds={area={min=4.0}}"]


@pytest.fixture(scope="module")
def run_dir(tmp_path_factory):
    from samm.runs import run_study

    out = tmp_path_factory.mktemp("ccode-run") / "run"
    run_study(load_study(overrides=SMALL), out, progress=False)
    return out


def test_samm_export_code_c_writes_the_top_designs_kinematics(cc, run_dir, tmp_path, capsys):
    """``samm export RUN --design ID --code c``: both files, for the run's top design, whose
    compiled IK and FK agree with that design (not the preset's) at its reference pose."""
    import json

    import pyarrow.parquet as pq

    from samm.cli import main
    from samm.designs import design_space
    from samm.io.run import FinishedRun
    from samm.study import study_from_tables

    smart = pq.read_table(run_dir / "smart.parquet").to_pydict()
    top = int(smart["design_id"][int(np.argmin(smart["rank"]))])
    out = tmp_path / "export"
    assert main(["export", str(run_dir), "--design", str(top), "--out", str(out), "--no-dxf",
                 "--code", "c", "--json"]) == 0
    payload = json.loads(capsys.readouterr().out)
    assert {"c_header", "c_source"} <= set(payload["files"])
    assert (out / C_HEADER).is_file()
    assert (out / C_SOURCE).is_file()
    header = (out / C_HEADER).read_text("ascii")
    assert f"design {top} of study" in header
    mech = design_space(study_from_tables(FinishedRun(run_dir).study_tables)).mechanism(top)
    assert f"#define SAMM_R_X {literal(mech.base_r[0])}" in header
    lib = tmp_path / "lib.so"
    r = subprocess.run([cc, *CFLAGS, "-o", str(lib), str(out / C_SOURCE), "-lm"],
                       capture_output=True, text=True)
    assert r.returncode == 0, r.stderr
    c = Lib(lib, 3, 3, 3)
    ref = payload["reference_pose"]
    pose = np.array([ref["x"], ref["y"], math.radians(ref["phi"])])
    rc, q = c.ik(pose)
    assert rc == OK
    assert rel_err(q, mech.ik(pose)) <= RTOL
    rc, back = c.fk(q, pose + np.array([0.01, -0.01, 0.01]))
    assert rc == OK
    assert rel_err(back, pose) <= RTOL


def test_an_unknown_code_language_is_refused(run_dir, tmp_path):
    from samm.exports import ExportError, export_design

    with pytest.raises(ExportError, match="code = 'rust'"):
        export_design(run_dir, 0, tmp_path / "x", dxf=False, code="rust")


NO_KERNEL_CHILD = '''
import json, sys
from samm.exports.ccode import c_sources
from samm.study import load_study
files = c_sources(load_study(preset=sys.argv[1]).mechanism)
print(json.dumps({"files": sorted(files), "numba": "numba" in sys.modules,
                  "kernels": sorted(m for m in sys.modules if m.endswith("._kernels"))}))
'''


@pytest.mark.parametrize("preset", [p for p in PRESETS if p != "prr3-demo"])
def test_the_c_code_of_a_design_loads_no_kernel(preset):
    """Writing a design's C code imports no Numba and no kernel module (the 3-RRR's base
    circle from the kernel-free ``_planar.circle``); the 3-PRR alone still calls its compiled
    ``rail`` so that its rails equal the tracker's to the bit."""
    import json
    import sys

    env = {**os.environ, "PYTHONPATH": str(Path(__file__).resolve().parents[1] / "src")}
    out = subprocess.run([sys.executable, "-c", NO_KERNEL_CHILD, preset], capture_output=True,
                         text=True, env=env, timeout=300, check=True)
    got = json.loads(out.stdout.strip().splitlines()[-1])
    assert got["files"] == ["samm_design.c", "samm_design.h"]
    assert got["numba"] is False, got
    assert got["kernels"] == [], got
