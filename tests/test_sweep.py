"""The design sweep (samm.sweep, `samm optimize`): rows, files, resume, refusals, memory.

The sweep's rows are checked design by design against an independent evaluation of each design
(samm.analysis.evaluation.evaluate: its own map over its own grid, labelled and characterized);
the run
directory is exercised through the real command line in subprocesses, killed with SIGKILL.
"""

from __future__ import annotations

import errno
import json
import os
import random
import re
import signal
import subprocess
import sys
import time
from pathlib import Path

import numba
import numpy as np
import pytest

pa = pytest.importorskip("pyarrow")
pq = pytest.importorskip("pyarrow.parquet")

from _tools import without_first_run_notice  # noqa: E402
from samm.analysis.evaluation import evaluate  # noqa: E402
from samm.cli import main  # noqa: E402
from samm.designs import design_space  # noqa: E402
from samm.mechanisms.rpr3 import RPR3_VARIABLES  # noqa: E402
from samm.study import load_study  # noqa: E402
from samm.sweep import CHARACTERISTICS, candidate_columns, run_sweep, sweep_designs  # noqa: E402
from samm.sweep import engine as sweep  # noqa: E402

SAMM = [sys.executable, "-m", "samm"]

# 245 designs (Q: 5 positions, R: 49) mapped at a coarse handle step: 144 workspaces.
SMALL = ["workspace.h_step=1.0", "design.q_step=5.5", "design.r_step=5.5"]
SMALL_DESIGNS = 245
# A grid study over non-default variables: 2^7 = 128 designs. h1 stays <= h2, so every design
# has the base mechanism's handle grid (see test_sweep_uses_each_designs_own_grid).
GRID = ['design.space="grid"', "workspace.h_step=0.5",
        "design.vary={base_q_x=[8.0, 12.0], base_r_x=[4.0, 6.0], base_r_y=[7.0, 9.0],"
        " beta=[50, 70], h1=[1.5, 1.8], e=[0.8, 1.4], d_min=[2.5, 3.0]}"]
GRID_DESIGNS = 128
# harris2010 at a handle step of 0.5 in chunks of 64: 105 chunks, about 1.5 s of sweep here.
KILL = ["workspace.h_step=0.5"]
KILL_CHUNK = 64

INT_COLUMNS = ("design_id", "workspace", "sign", "area_points", "perimeter_points")


def sets(overrides):
    """``--set`` arguments of the command line (these tests are about the sweep: no report)."""
    return ["--no-report", *(a for o in overrides for a in ("--set", o))]


def samm_run(*args, cwd=None, env=None, timeout=120):
    return subprocess.run([*SAMM, *args], capture_output=True, text=True, cwd=cwd, env=env,
                          timeout=timeout, check=False)


def read_columns(path: Path) -> dict[str, np.ndarray]:
    table = pq.read_table(path)
    return {name: table.column(name).to_numpy() for name in table.column_names}


def snapshot(directory: Path) -> dict[str, tuple[bytes, int]]:
    """Every file under ``directory``: its bytes and mtime."""
    return {str(p.relative_to(directory)): (p.read_bytes(), p.stat().st_mtime_ns)
            for p in sorted(directory.rglob("*")) if p.is_file()}


def tmp_files(directory: Path) -> list[str]:
    return sorted(str(p) for p in directory.rglob(".*.tmp"))


def one_line(text: str) -> str:
    lines = text.strip().splitlines()
    assert len(lines) == 1, text
    return lines[0]


def finished_chunks(run: Path) -> int:
    try:
        return len(json.loads((run / "manifest.json").read_text())["finished"])
    except FileNotFoundError:
        return 0


# --------------------------------------------------------------------------------------------
# Oracle: the sweep's rows are those of an independent evaluation of each design
# --------------------------------------------------------------------------------------------


def check_against_evaluate(study, columns: dict[str, np.ndarray], n_designs: int) -> int:
    """Compare the sweep's rows with ``evaluate`` design by design; return the rows checked."""
    space = design_space(study)
    assert len(space) == n_designs
    step = study.workspace.h_step
    ids = columns["design_id"]
    assert np.all(np.diff(ids) >= 0)
    checked = 0
    for i in range(len(space)):
        mech = space.mechanism(i)
        ws = evaluate(mech, study.workspace, step=step).workspaces
        sel = np.flatnonzero(ids == i)
        assert sel.size == len(ws), f"design {i}: {sel.size} rows, evaluate finds {len(ws)}"
        checked += sel.size
        if not sel.size:
            continue
        np.testing.assert_array_equal(columns["workspace"][sel], np.arange(sel.size))
        for name in CHARACTERISTICS:
            got, want = columns[name][sel], getattr(ws, name)
            if name in INT_COLUMNS:
                np.testing.assert_array_equal(got, want, err_msg=f"design {i}: {name}")
            else:  # coordinates come from the sweep's box origin: equal to the last bits
                np.testing.assert_allclose(got, want, rtol=1e-12, atol=1e-12,
                                           err_msg=f"design {i}: {name}")
        table = space.table(i)  # the design's [mechanism] table: lengths, angles in degrees
        expect = {"h1": table["h1"], "h2": table["h2"], "beta": table["beta"], "e": table["e"],
                  "alpha": table["alpha"], "d_min": table["d_min"], "d_max": table["d_max"]}
        for key in ("base_p", "base_q", "base_r"):
            expect[f"{key}_x"], expect[f"{key}_y"] = table[key]
        for name in RPR3_VARIABLES:
            np.testing.assert_array_equal(columns[name][sel], expect[name],
                                          err_msg=f"design {i}: {name}")
        # ... and the same geometry as the mechanism evaluated (radians there)
        np.testing.assert_allclose(columns["beta"][sel], np.degrees(mech.beta), rtol=1e-12)
        np.testing.assert_allclose(columns["alpha"][sel], np.degrees(mech.alpha), rtol=1e-12)
        assert columns["base_r_x"][sel[0]] == mech.base_r[0]
        assert columns["e"][sel[0]] == mech.e
    assert checked == ids.size  # no row of a design outside the space
    return checked


def test_sweep_matches_per_design_evaluation_thesis_space(tmp_path):
    study = load_study(overrides=SMALL)
    # a chunk size that does not divide the designs: rows cross chunk boundaries
    result = run_sweep(study, tmp_path / "run", chunk_size=37, progress=False)
    assert result.n_designs == SMALL_DESIGNS
    columns = read_columns(result.candidates)
    rows = check_against_evaluate(study, columns, SMALL_DESIGNS)
    assert rows == result.n_workspaces > 100
    assert len(np.unique(columns["design_id"])) > 50
    assert set(np.unique(columns["sign"]).tolist()) == {-1, 1}


def test_sweep_matches_per_design_evaluation_grid_space(tmp_path):
    study = load_study(overrides=GRID)
    space = design_space(study)
    assert space.names == ("base_q_x", "base_r_x", "base_r_y", "beta", "h1", "e", "d_min")
    result = run_sweep(study, tmp_path / "run", chunk_size=20, progress=False)
    columns = read_columns(result.candidates)
    rows = check_against_evaluate(study, columns, GRID_DESIGNS)
    assert rows == result.n_workspaces > 50
    # every varied variable does vary among the designs that have workspaces
    for name in ("beta", "h1", "e", "d_min", "base_q_x"):
        assert len(np.unique(columns[name])) == 2, name
    assert set(np.unique(columns["beta"]).tolist()) == {50.0, 70.0}  # degrees


@pytest.mark.parametrize("vary", [
    "design.vary={h1=[2.6]}",  # L = 2 d_max + max(h1, h2) grows: another lattice
    "design.vary={d_max=[10.3]}",
    "design.vary={base_p_x=[30.0], base_q_x=[40.0], base_r_x=[35.0]}",  # translated design
])
def test_sweep_uses_each_designs_own_grid(vary):
    study = load_study(overrides=['design.space="grid"', "workspace.h_step=0.7",
                                  "mechanism.base_q=[10,0]", "mechanism.base_r=[5,8]", vary])
    space = design_space(study)
    assert len(space) == 1
    rows = sweep_designs(space, 0, 1, study.workspace)
    ws = evaluate(space.mechanism(0), study.workspace).workspaces
    assert len(ws) > 0
    assert rows["area_points"].tolist() == ws.area_points.tolist()
    np.testing.assert_allclose(rows["x_min"], ws.x_min, atol=1e-9)


def test_pruning_switches_and_buffer_overflow_do_not_change_the_rows(monkeypatch):
    study = load_study(overrides=SMALL)
    space = design_space(study)
    ref = sweep_designs(space, 0, len(space), study.workspace)
    assert ref["design_id"].size > 100
    variants = [{"flags": f, "natural_phi_order": o} for f in (0, 1, 3, 7) for o in (False, True)]
    for kw in variants:
        got = sweep_designs(space, 0, len(space), study.workspace, **kw)
        for name in candidate_columns():
            if name in INT_COLUMNS:
                np.testing.assert_array_equal(got[name], ref[name], err_msg=f"{kw} {name}")
            else:  # phi order changes the sum's rounding; no box, the coordinates' origin
                np.testing.assert_allclose(got[name], ref[name], rtol=1e-12, atol=1e-12,
                                           err_msg=f"{kw} {name}")
    # A design with more workspaces than the kernel's buffer is redone alone.
    assert np.bincount(ref["design_id"]).max() >= 2
    monkeypatch.setattr(sweep, "_CAPACITY", 1)
    small_buffer = sweep_designs(space, 0, len(space), study.workspace)
    for name in candidate_columns():
        np.testing.assert_array_equal(small_buffer[name], ref[name], err_msg=name)


# --------------------------------------------------------------------------------------------
# Files of a run
# --------------------------------------------------------------------------------------------


def test_candidate_table_columns_types_order_and_summary(tmp_path):
    study = load_study(overrides=SMALL)
    result = run_sweep(study, tmp_path / "run", chunk_size=50, progress=False)
    assert result.path == tmp_path / "run"
    assert result.candidates == tmp_path / "run" / "candidates.parquet"
    table = pq.read_table(result.candidates)
    assert table.column_names == candidate_columns()
    assert candidate_columns()[:13] == list(RPR3_VARIABLES)
    assert candidate_columns()[13:15] == ["design_id", "workspace"]
    assert "label" not in candidate_columns()
    for field in table.schema:
        want = pa.int64() if field.name in INT_COLUMNS else pa.float64()
        assert field.type == want, field
        assert table.column(field.name).null_count == 0
    assert table.num_rows == result.n_workspaces > 0
    ids = table.column("design_id").to_numpy()
    ws = table.column("workspace").to_numpy()
    order = np.lexsort((ws, ids))
    np.testing.assert_array_equal(order, np.arange(table.num_rows))  # sorted by (id, rank)
    assert len({(a, b) for a, b in zip(ids.tolist(), ws.tolist(), strict=True)}) == len(ids)
    assert ids.min() >= 0
    assert ids.max() < SMALL_DESIGNS
    # the largest workspace first within a design
    area = table.column("area_points").to_numpy()
    for d in np.unique(ids):
        assert np.all(np.diff(area[ids == d]) <= 0)

    summary = json.loads((tmp_path / "run" / "summary.json").read_text())
    assert summary["counts"] == {"designs": SMALL_DESIGNS, "workspaces": table.num_rows}
    assert summary["timings"]["sweep_s"] > 0
    assert summary["timings"]["sweep_s"] == pytest.approx(result.timings["sweep_s"])
    manifest = json.loads((tmp_path / "run" / "manifest.json").read_text())
    assert manifest["n_designs"] == SMALL_DESIGNS
    assert manifest["chunk_size"] == 50
    assert manifest["finished"] == list(range(5))
    assert manifest["columns"] == candidate_columns()
    parts = sorted((tmp_path / "run" / "parts").iterdir())
    assert [p.name for p in parts] == [f"chunk-{i:06d}.parquet" for i in range(5)]
    assert sum(pq.read_metadata(p).num_rows for p in parts) == table.num_rows
    assert tmp_files(tmp_path / "run") == []


def test_interrupted_in_process_run_resumes(tmp_path):
    study = load_study(overrides=SMALL)
    done = []

    def stop_after_two(i):
        done.append(i)
        if len(done) == 2:
            raise KeyboardInterrupt

    with pytest.raises(KeyboardInterrupt):
        run_sweep(study, tmp_path / "run", chunk_size=30, progress=False,
                  on_chunk=stop_after_two)
    assert done == [0, 1]
    assert not (tmp_path / "run" / "candidates.parquet").exists()
    result = run_sweep(study, tmp_path / "run", resume=True, chunk_size=999, progress=False)
    assert result.resumed_chunks == 2
    assert json.loads((tmp_path / "run" / "manifest.json").read_text())["chunk_size"] == 30
    full = run_sweep(study, tmp_path / "ref", chunk_size=SMALL_DESIGNS, progress=False)
    assert pq.read_table(result.candidates).equals(pq.read_table(full.candidates))


@pytest.mark.skipif(numba.config.NUMBA_NUM_THREADS < 2, reason="needs two cores")
def test_default_thread_count_after_an_explicit_one(tmp_path):
    study = load_study(overrides=SMALL)
    all_threads = numba.config.NUMBA_NUM_THREADS
    try:
        run_sweep(study, tmp_path / "one", threads=1, progress=False)
        run_sweep(study, tmp_path / "default", progress=False)
        summary = json.loads((tmp_path / "default" / "summary.json").read_text())
    finally:
        numba.set_num_threads(all_threads)
    assert summary["threads"] == all_threads


# --------------------------------------------------------------------------------------------
# `samm optimize` in subprocesses: SIGKILL and resume, lock, default directory, progress
# --------------------------------------------------------------------------------------------


@pytest.mark.xdist_group("signals")  # timed signals: one at a time
@pytest.mark.slow
def test_sigkill_at_random_moments_then_resume_equals_uninterrupted_run(tmp_path):
    args = ["--chunk-size", str(KILL_CHUNK), "--no-progress", *sets(KILL)]
    ref = samm_run("optimize", "--out", str(tmp_path / "ref"), *args)
    assert ref.returncode == 0, ref.stderr
    n_chunks = json.loads((tmp_path / "ref" / "manifest.json").read_text())["n_chunks"]
    assert n_chunks == 105

    run = tmp_path / "run"
    rng = random.Random(20101213)
    before, killed = 0, 0
    for attempt in range(3):
        cmd = [*SAMM, "optimize", "--out", str(run), *args, *(["--resume"] if attempt else [])]
        proc = subprocess.Popen(cmd, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
        try:
            deadline = time.monotonic() + 60
            # kill only after this process finished a chunk of its own
            while finished_chunks(run) <= before and proc.poll() is None:
                assert time.monotonic() < deadline, "no chunk finished in 60 s"
                time.sleep(0.002)
            time.sleep(rng.uniform(0.0, 0.15))
            proc.send_signal(signal.SIGKILL)
            _, err = proc.communicate(timeout=30)
        finally:
            proc.kill()
            proc.wait(10)
        assert proc.returncode in (0, -signal.SIGKILL), err
        killed += proc.returncode == -signal.SIGKILL
        now = finished_chunks(run)
        assert now > before
        before = now
    assert killed >= 2, "the runs finished before they could be killed"
    assert before < n_chunks
    assert not (run / "candidates.parquet").exists()

    parts = {p.name: (p.stat().st_mtime_ns, p.stat().st_ino, p.read_bytes())
             for p in (run / "parts").glob("chunk-*.parquet")}
    listed = json.loads((run / "manifest.json").read_text())["finished"]
    assert len(listed) == before
    resumed = samm_run("optimize", "--out", str(run), "--resume", "--no-progress", *sets(KILL))
    assert resumed.returncode == 0, resumed.stderr
    assert f"resumed: {before} chunk(s) were already done" in resumed.stdout
    assert json.loads((run / "summary.json").read_text())["resumed_chunks"] == before
    # finished parts are never rewritten
    for i in listed:
        name = f"chunk-{i:06d}.parquet"
        p = run / "parts" / name
        assert (p.stat().st_mtime_ns, p.stat().st_ino, p.read_bytes()) == parts[name]
    assert tmp_files(run) == []

    got = pq.read_table(run / "candidates.parquet")
    want = pq.read_table(tmp_path / "ref" / "candidates.parquet")
    assert want.num_rows > 1000
    assert got.equals(want)
    assert got.schema.equals(want.schema)
    counts = json.loads((run / "summary.json").read_text())["counts"]
    ref_counts = json.loads((tmp_path / "ref" / "summary.json").read_text())["counts"]
    assert counts["designs"] == ref_counts["designs"] == 6657
    assert counts["workspaces"] == ref_counts["workspaces"] == want.num_rows


@pytest.mark.xdist_group("signals")  # timed signals: one at a time
def test_second_process_on_a_run_in_use_is_refused(tmp_path):
    run = tmp_path / "run"
    slow = ["--set", "workspace.h_step=0.3"]  # 6657 designs in 833 chunks, one thread: seconds
    first = subprocess.Popen([*SAMM, "optimize", "--out", str(run), "--threads", "1",
                              "--chunk-size", "8", "--no-progress", *slow],
                             stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    try:
        deadline = time.monotonic() + 60
        while True:  # the first run holds the lock once its pid is in .lock
            try:
                if (run / ".lock").read_text().strip() == str(first.pid):
                    break
            except FileNotFoundError:
                pass
            assert first.poll() is None, first.communicate()
            assert time.monotonic() < deadline
            time.sleep(0.005)
        second = samm_run("optimize", "--out", str(run), "--resume", "--no-progress", *slow)
        still_running = first.poll() is None
    finally:
        first.send_signal(signal.SIGKILL)
        _, first_err = first.communicate(timeout=30)
    assert still_running, "the first run ended before the second one tried"
    assert second.returncode == 1, second.stderr
    # the first run may still be compiling: then the second one found the cache cold and said so
    line = one_line(without_first_run_notice(second.stderr))
    assert "in use" in line
    assert str(run) in line
    assert f"pid {first.pid}" in line
    assert second.stdout == ""
    assert "error" not in first_err


def test_default_run_directory_and_quiet_when_piped(tmp_path):
    env = {k: v for k, v in os.environ.items() if k != "CI"}  # quiet because piped, not CI
    proc = samm_run("optimize", *sets(SMALL), cwd=tmp_path, env=env)
    assert proc.returncode == 0, proc.stderr
    runs = list((tmp_path / "results").iterdir())
    assert len(runs) == 1
    name = runs[0].name
    assert re.fullmatch(r"harris2010-\d{8}-\d{6}", name), name
    assert f"results/{name}" in proc.stdout
    assert f"{SMALL_DESIGNS} designs" in proc.stdout
    for f in ("manifest.json", "summary.json", "candidates.parquet"):
        assert (runs[0] / f).is_file(), f
    assert "\r" not in proc.stderr
    assert "designs/s" not in proc.stderr


def read_terminal(fd: int) -> str:
    """Everything written to a pseudo-terminal until its last writer closes it."""
    chunks = []
    while True:
        try:
            data = os.read(fd, 4096)
        except OSError as exc:  # EIO: the child closed the terminal
            if exc.errno != errno.EIO:
                raise
            break
        if not data:
            break
        chunks.append(data)
    return b"".join(chunks).decode()


def test_progress_line_on_a_terminal_only(tmp_path, capsys):
    import pty

    env = {k: v for k, v in os.environ.items() if k != "CI"}
    master, slave = pty.openpty()
    try:
        proc = subprocess.Popen([*SAMM, "optimize", "--out", str(tmp_path / "tty"),
                                 *sets(SMALL)], stdout=subprocess.PIPE, stderr=slave, env=env)
        os.close(slave)
        slave = -1
        tty_err = read_terminal(master)
        proc.communicate(timeout=60)
    finally:
        os.close(master)
        if slave >= 0:
            os.close(slave)
    assert proc.returncode == 0
    assert "\r" in tty_err
    assert f"{SMALL_DESIGNS}/{SMALL_DESIGNS} designs" in tty_err
    # The library: off unless asked, on when asked.
    study = load_study(overrides=SMALL)
    run_sweep(study, tmp_path / "off", progress=False)
    assert capsys.readouterr().err == ""
    run_sweep(study, tmp_path / "on", progress=True)
    err = capsys.readouterr().err
    assert "\r" in err
    assert "designs/s" in err


# --------------------------------------------------------------------------------------------
# Refusals and usage errors (the command line, in this process)
# --------------------------------------------------------------------------------------------


def test_existing_run_without_resume_is_refused(tmp_path):
    run = tmp_path / "run"
    run_sweep(load_study(overrides=SMALL), run, chunk_size=100, progress=False)
    before = snapshot(run)
    proc = samm_run("optimize", "--out", str(run), "--no-progress", *sets(SMALL))
    assert proc.returncode == 1
    line = one_line(without_first_run_notice(proc.stderr))  # a kernel run_sweep left cold
    assert str(run) in line
    assert "--resume" in line
    assert proc.stdout == ""
    assert snapshot(run) == before


def test_resume_with_another_study_is_refused_and_touches_nothing(tmp_path, capsys):
    run = tmp_path / "run"
    study = load_study(overrides=SMALL)
    done = []

    def stop(i):  # leave the run unfinished, like a killed one
        done.append(i)
        if len(done) == 2:
            raise KeyboardInterrupt

    with pytest.raises(KeyboardInterrupt):
        run_sweep(study, run, chunk_size=50, progress=False, on_chunk=stop)
    before = snapshot(run)
    assert {"manifest.json", "parts/chunk-000000.parquet", "parts/chunk-000001.parquet"} <= set(
        before)
    code = main(["optimize", "--out", str(run), "--resume", *sets(SMALL),
                 "--set", "mechanism.h1=2.5"])
    out, err = capsys.readouterr()
    assert code == 1
    line = one_line(err)
    assert str(run) in line
    assert "different study" in line
    assert out == ""
    assert snapshot(run) == before
    # the right study still resumes it
    assert main(["optimize", "--out", str(run), "--resume", "--no-progress", *sets(SMALL)]) == 0
    assert "resumed: 2 chunk(s)" in capsys.readouterr().out


def test_resume_of_a_directory_without_a_run_is_refused(tmp_path, capsys):
    empty = tmp_path / "empty"
    empty.mkdir()
    other = tmp_path / "other"
    other.mkdir()
    (other / "notes.txt").write_text("mine\n")
    missing = tmp_path / "missing"
    for path in (empty, other, missing):
        code = main(["optimize", "--out", str(path), "--resume", *sets(SMALL)])
        out, err = capsys.readouterr()
        # a missing path is a usage error (2), as for every command; a directory without a
        # run is a run-directory error (1), as for 'samm report'
        assert code == (2 if path is missing else 1), path
        line = one_line(err)
        assert str(path) in line
        assert ("does not exist" if path is missing else "no run") in line
        assert out == ""
    assert list(empty.iterdir()) == []
    assert [p.name for p in other.iterdir()] == ["notes.txt"]
    assert not missing.exists()
    # and a new run into a directory holding other files is refused too
    code = main(["optimize", "--out", str(other), *sets(SMALL)])
    assert code == 1
    line = one_line(capsys.readouterr().err)
    assert str(other) in line
    assert "not empty" in line
    assert [p.name for p in other.iterdir()] == ["notes.txt"]


@pytest.mark.parametrize(("argv", "fragment"), [
    (["--out", "{tmp}/a", "--threads", "0"], "--threads must be at least 1"),
    (["--out", "{tmp}/a", "--chunk-size", "0"], "--chunk-size must be at least 1"),
    (["--out", "{tmp}/a", "--chunk-size", "-3"], "--chunk-size must be at least 1"),
    (["--resume"], "--resume needs --out"),
    (["--out", "{tmp}/a", "--threads", "1000000"], "--threads 1000000: this machine runs at most"),
    (["--out", "{tmp}/a", "--chunk-size", "many"], "invalid int value"),
])
def test_usage_errors_exit_2_with_one_line(tmp_path, capsys, argv, fragment):
    argv = [a.replace("{tmp}", str(tmp_path)) for a in argv]
    code = main(["optimize", *argv, *sets(SMALL)])
    out, err = capsys.readouterr()
    assert code == 2
    assert out == ""
    assert fragment in one_line(err)
    assert list(tmp_path.iterdir()) == []  # nothing created


def test_usage_error_exit_status_of_the_console_script(tmp_path):
    proc = samm_run("optimize", "--out", str(tmp_path / "a"), "--threads", "0", *sets(SMALL))
    assert proc.returncode == 2
    assert "--threads must be at least 1" in one_line(proc.stderr)
    assert not (tmp_path / "a").exists()


# --------------------------------------------------------------------------------------------
# Memory does not grow with the number of designs
# --------------------------------------------------------------------------------------------

# The child's own high-water mark (VmHWM): ru_maxrss would report the forked parent's resident
# size when that is larger (Linux keeps the pre-exec image's peak), hiding the child's.
MEMORY_CHILD = """
import json, sys
from samm.study import load_study
from samm.sweep import run_sweep
study = load_study(overrides=json.loads(sys.argv[2]))
r = run_sweep(study, sys.argv[1], chunk_size=512, progress=False)
with open("/proc/self/status") as f:
    peak_kb = int(next(line for line in f if line.startswith("VmHWM:")).split()[1])
print(json.dumps({"designs": r.n_designs, "rows": r.n_workspaces, "peak_kb": peak_kb}))
"""


def _peak(tmp_path: Path, name: str, overrides: list[str]) -> dict:
    proc = subprocess.run([sys.executable, "-c", MEMORY_CHILD, str(tmp_path / name),
                           json.dumps(overrides)], capture_output=True, text=True, timeout=300,
                          check=False)
    assert proc.returncode == 0, proc.stderr
    return json.loads(proc.stdout)


@pytest.mark.slow
@pytest.mark.skipif(not sys.platform.startswith("linux"), reason="reads /proc/self/status")
def test_peak_memory_does_not_grow_with_the_number_of_designs(tmp_path):
    coarse = ["workspace.h_step=2.0"]
    base = _peak(tmp_path, "base", coarse)
    ten_x = _peak(tmp_path, "ten", [*coarse, "design.vary={beta=[55, 56, 57, 58, 59, 60, 61,"
                                              " 62, 63, 64]}"])
    assert base["designs"] == 6657
    assert ten_x["designs"] == 66570
    assert ten_x["rows"] > 5 * base["rows"] > 0
    limit = 1.3 * base["peak_kb"] + 30 * 1024
    assert ten_x["peak_kb"] <= limit, (base, ten_x)
