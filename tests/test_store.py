"""Tests of samm.io.store: the run directory (parts, manifest, resume, lock), on real files."""

from __future__ import annotations

import json
import math
import os
import random
import selectors
import shutil
import signal
import subprocess
import sys
import textwrap
import time
from pathlib import Path

import numpy as np
import pytest

pa = pytest.importorskip("pyarrow")
pq = pytest.importorskip("pyarrow.parquet")

from samm.errors import SammError  # noqa: E402
from samm.io.store import (  # noqa: E402
    RunDirectoryError,
    RunStore,
    atomic_write_bytes,
    atomic_write_json,
    study_hash,
)

STUDY = {"name": "store-test", "mechanism": {"kind": "rpr3", "h1": 2.0},
         "design": {"base_q": [[10.0, 0.0], [8.0, 2.0]], "n": 500},
         "selection": {"min_area": 0.5}}
COLUMNS = ["design_id", "workspace", "area", "sign"]

# Shared by the tests and by the child processes they spawn: the rows of chunk i, a pure
# function of (i, start, stop). Every fifth chunk, from the third, has no rows.
CHUNK_SRC = textwrap.dedent("""
    import numpy as np

    def make_chunk(i, start, stop):
        ids, ws, area, sign = [], [], [], []
        for d in range(start, stop):
            k = 0 if i % 5 == 2 else (d * 7) % 4
            for j in range(k):
                ids.append(d)
                ws.append(j)
                area.append(d + j / 8 + 0.1)
                sign.append(1 if (d + j) % 2 else -1)
        return {"design_id": np.array(ids, dtype=np.int64),
                "workspace": np.array(ws, dtype=np.int32),
                "area": np.array(area, dtype=np.float64),
                "sign": np.array(sign, dtype=np.int8)}
""")
_ns: dict = {}
exec(CHUNK_SRC, _ns)
make_chunk = _ns["make_chunk"]


def new_run(path: Path, n_designs: int = 23, chunk_size: int = 5) -> RunStore:
    return RunStore.create(path, study=STUDY, n_designs=n_designs, chunk_size=chunk_size,
                           columns=COLUMNS)


def fill(store: RunStore, order=None) -> None:
    for i in order if order is not None else store.pending():
        store.write_chunk(i, make_chunk(i, *store.chunk_range(i)))


def expected_table(store: RunStore):
    parts = [pa.table(make_chunk(i, *store.chunk_range(i))) for i in range(store.n_chunks)]
    return pa.concat_tables(parts)


def tmp_files(path: Path) -> list[Path]:
    return sorted(p for p in path.rglob(".*.tmp"))


# --------------------------------------------------------------------------------------------------
# Writing and finalizing
# --------------------------------------------------------------------------------------------------


def test_chunks_out_of_order_finalize_in_chunk_order(tmp_path):
    store = new_run(tmp_path / "run")
    assert store.n_chunks == 5
    assert [store.chunk_range(i) for i in range(5)] == [(0, 5), (5, 10), (10, 15), (15, 20),
                                                        (20, 23)]
    order = [3, 0, 4, 2, 1]
    for k, i in enumerate(order):
        store.write_chunk(i, make_chunk(i, *store.chunk_range(i)))
        assert store.finished == frozenset(order[:k + 1])
    assert store.pending() == []
    assert pq.read_metadata(store.part_path(2)).num_rows == 0  # the zero-row chunk

    path = store.finalize()
    assert path == tmp_path / "run" / "candidates.parquet"
    table = store.read_candidates()
    assert table.equals(expected_table(store))
    assert table.schema.types == [pa.int64(), pa.int32(), pa.float64(), pa.int8()]
    ids = table.column("design_id").to_numpy()
    assert np.all(np.diff(ids) >= 0)
    assert table.num_rows == sum((d * 7) % 4 for d in range(23) if not 10 <= d < 15)

    manifest = json.loads((tmp_path / "run" / "manifest.json").read_text())
    assert manifest["format"] == "samm-run/1"
    assert manifest["study"] == STUDY
    assert manifest["study_hash"] == study_hash(STUDY)
    assert (manifest["n_designs"], manifest["chunk_size"], manifest["n_chunks"]) == (23, 5, 5)
    assert manifest["columns"] == COLUMNS
    assert manifest["finished"] == [0, 1, 2, 3, 4]
    assert set(manifest) >= {"created", "updated"}
    assert tmp_files(tmp_path) == []


def test_zero_row_chunks_with_default_dtypes_take_the_schema_of_the_others(tmp_path):
    store = new_run(tmp_path / "run", n_designs=10, chunk_size=5)
    # A zero-row chunk built with np.array([]) has float64 columns everywhere.
    store.write_chunk(0, {c: np.array([]) for c in COLUMNS})
    store.write_chunk(1, make_chunk(1, 5, 10))
    table = pq.read_table(store.finalize())
    assert table.equals(pa.table(make_chunk(1, 5, 10)))
    assert table.schema.types == [pa.int64(), pa.int32(), pa.float64(), pa.int8()]


def test_all_chunks_empty_and_no_designs(tmp_path):
    store = new_run(tmp_path / "empty", n_designs=7, chunk_size=5)
    for i in (1, 0):
        store.write_chunk(i, {k: v[:0] for k, v in make_chunk(0, 0, 5).items()})
    assert store.finalize().is_file()
    table = store.read_candidates()
    assert table.num_rows == 0
    assert table.column_names == COLUMNS
    assert table.schema.types == [pa.int64(), pa.int32(), pa.float64(), pa.int8()]

    none = new_run(tmp_path / "none", n_designs=0)
    assert none.n_chunks == 0
    assert none.pending() == []
    table = pq.read_table(none.finalize())
    assert table.num_rows == 0
    assert table.column_names == COLUMNS


def test_pyarrow_table_input_and_reopen(tmp_path):
    store = new_run(tmp_path / "run")
    store.write_chunk(1, pa.table(make_chunk(1, 5, 10)))
    again = RunStore.open(tmp_path / "run", study=dict(reversed(list(STUDY.items()))))
    assert again.finished == {1}
    assert again.pending() == [0, 2, 3, 4]
    assert again.study == STUDY
    assert again.columns == tuple(COLUMNS)
    fill(again)
    assert pq.read_table(again.finalize()).equals(expected_table(again))


def test_writing_a_finished_chunk_again_changes_nothing(tmp_path):
    store = new_run(tmp_path / "run")
    store.write_chunk(0, make_chunk(0, 0, 5))
    part = store.part_path(0)
    manifest = tmp_path / "run" / "manifest.json"
    before = (part.read_bytes(), part.stat().st_mtime_ns, manifest.read_bytes(),
              manifest.stat().st_mtime_ns)
    other = make_chunk(0, 0, 5)
    other["area"] = other["area"] * 2
    store.write_chunk(0, other)
    store.write_chunk(0, make_chunk(0, 0, 5))
    # ... also from a fresh handle on the run
    RunStore.open(tmp_path / "run", study=STUDY).write_chunk(0, other)
    after = (part.read_bytes(), part.stat().st_mtime_ns, manifest.read_bytes(),
             manifest.stat().st_mtime_ns)
    assert after == before


def test_wrong_columns_raise_value_error(tmp_path):
    store = new_run(tmp_path / "run")
    good = make_chunk(0, 0, 5)
    with pytest.raises(ValueError, match="missing sign"):
        store.write_chunk(0, {k: v for k, v in good.items() if k != "sign"})
    with pytest.raises(ValueError, match="unexpected extra"):
        store.write_chunk(0, {**good, "extra": good["area"]})
    with pytest.raises(ValueError, match="wrong order"):
        store.write_chunk(0, dict(reversed(list(good.items()))))
    with pytest.raises(ValueError, match="do not match"):
        store.write_chunk(0, pa.table(good).rename_columns(["a", "b", "c", "d"]))
    with pytest.raises(ValueError, match="different lengths"):
        store.write_chunk(0, {**good, "area": good["area"][:-1]})
    with pytest.raises(ValueError, match="1-D"):
        store.write_chunk(0, {**good, "area": good["area"][:, None]})
    with pytest.raises(ValueError, match=r"design_id must lie in \[0, 5\)"):
        store.write_chunk(0, make_chunk(1, 5, 10))
    with pytest.raises(ValueError, match="sorted by design_id"):
        store.write_chunk(0, {k: v[::-1] for k, v in good.items()})
    with pytest.raises(ValueError, match="chunk index 5"):
        store.write_chunk(5, good)
    with pytest.raises(ValueError, match="chunk index"):
        store.chunk_range(-1)
    with pytest.raises(TypeError, match="dict of 1-D arrays"):
        store.write_chunk(0, [1, 2, 3])
    assert store.finished == frozenset()
    assert list((tmp_path / "run" / "parts").iterdir()) == []


def test_create_argument_checks(tmp_path):
    for kwargs, match in [({"n_designs": -1}, "n_designs"), ({"chunk_size": 0}, "chunk_size"),
                          ({"n_designs": 2.5}, "n_designs"), ({"columns": []}, "columns"),
                          ({"columns": ["a", "a"]}, "repeated")]:
        args = {"study": STUDY, "n_designs": 10, "chunk_size": 5, "columns": COLUMNS, **kwargs}
        with pytest.raises(ValueError, match=match):
            RunStore.create(tmp_path / "x", **args)
    assert not (tmp_path / "x").exists()
    with pytest.raises(TypeError, match=r"use RunStore\.create"):
        RunStore(tmp_path, {})


def test_finalize_refuses_missing_chunks_and_read_needs_finalize(tmp_path):
    store = new_run(tmp_path / "run")
    fill(store, [0, 3, 4])
    with pytest.raises(RunDirectoryError, match=r"2 of 5 chunks are not finished \(1, 2\)"):
        store.finalize()
    with pytest.raises(RunDirectoryError, match=r"no candidates\.parquet"):
        store.read_candidates()
    assert not store.candidates_path.exists()


# --------------------------------------------------------------------------------------------------
# Creating and opening: errors
# --------------------------------------------------------------------------------------------------


def test_create_refuses_non_empty_or_existing_runs(tmp_path):
    (tmp_path / "busy").mkdir()
    (tmp_path / "busy" / "notes.txt").write_text("mine")
    with pytest.raises(RunDirectoryError, match=r"busy: is not empty \(notes.txt\)"):
        new_run(tmp_path / "busy")
    assert sorted(p.name for p in (tmp_path / "busy").iterdir()) == ["notes.txt"]

    new_run(tmp_path / "run")
    with pytest.raises(RunDirectoryError,
                       match=r"holds a run already: add --resume to continue it.*another --out"):
        new_run(tmp_path / "run")
    (tmp_path / "file").write_text("")
    with pytest.raises(RunDirectoryError, match="not a directory"):
        new_run(tmp_path / "file")
    assert issubclass(RunDirectoryError, SammError)

    # An existing empty directory, or one with only a lock and leftovers, is fine.
    (tmp_path / "empty").mkdir()
    (tmp_path / "empty" / ".lock").write_text("")
    (tmp_path / "empty" / ".manifest.json.99999999.0badcafe.tmp").write_text("{")
    assert new_run(tmp_path / "empty").pending() == [0, 1, 2, 3, 4]
    assert tmp_files(tmp_path / "empty") == []


def test_open_errors(tmp_path):
    new_run(tmp_path / "run")
    other = {**STUDY, "design": {**STUDY["design"], "n": 501}, "extra": 1}
    with pytest.raises(RunDirectoryError,
                       match=r"holds a different study \(differs in: design, extra\)"):
        RunStore.open(tmp_path / "run", study=other)
    with pytest.raises(RunDirectoryError, match="does not exist"):
        RunStore.open(tmp_path / "nowhere", study=STUDY)
    (tmp_path / "plain").mkdir()
    with pytest.raises(RunDirectoryError, match=r"plain: holds no samm run \(no manifest.json\)"):
        RunStore.open(tmp_path / "plain", study=STUDY)

    manifest = tmp_path / "run" / "manifest.json"
    good = manifest.read_text()
    manifest.write_text(good[:40])
    with pytest.raises(RunDirectoryError, match=r"manifest\.json is not valid JSON"):
        RunStore.open(tmp_path / "run", study=STUDY)
    manifest.write_text(good.replace("samm-run/1", "samm-run/9"))
    with pytest.raises(RunDirectoryError, match="format 'samm-run/9'"):
        RunStore.open(tmp_path / "run", study=STUDY)
    data = json.loads(good)
    data["finished"] = [1]
    manifest.write_text(json.dumps(data))
    # a finished chunk without its part is recomputed, as a truncated part is (issue 30: one
    # damage policy), not a damaged run
    store = RunStore.open(tmp_path / "run", study=STUDY)
    assert store.redone == (1,)
    assert 1 not in store.finished
    assert 1 in store.pending()


def test_open_removes_leftover_temp_files_of_dead_processes(tmp_path):
    store = new_run(tmp_path / "run")
    store.write_chunk(0, make_chunk(0, 0, 5))
    parts = tmp_path / "run" / "parts"
    dead = parts / ".chunk-000001.parquet.99999999.0123abcd.tmp"
    dead.write_bytes(b"PAR1 half written")
    anonymous = tmp_path / "run" / ".manifest.json.tmp"
    anonymous.write_text("{")
    mine = parts / f".chunk-000002.parquet.{os.getpid()}.0123abcd.tmp"
    mine.write_bytes(b"in flight")
    again = RunStore.open(tmp_path / "run", study=STUDY)
    assert tmp_files(tmp_path) == [mine]
    assert again.finished == {0}
    mine.unlink()


# --------------------------------------------------------------------------------------------------
# JSON helpers
# --------------------------------------------------------------------------------------------------


def test_atomic_write_json_converts_nan_to_null(tmp_path):
    data = {"b": math.nan, "a": [1.5, float("inf"), np.float64("nan")], "n": np.int64(3),
            "arr": np.array([1.0, np.nan]), "t": (1, 2)}
    path = atomic_write_json(tmp_path / "s.json", data)
    text = path.read_text()
    assert "NaN" not in text
    assert "Infinity" not in text
    assert json.loads(text) == {"b": None, "a": [1.5, None, None], "n": 3, "arr": [1.0, None],
                                "t": [1, 2]}
    assert list(json.loads(text)) == ["b", "a", "n", "arr", "t"]  # order kept
    assert text.startswith('{\n  "b": null')
    assert atomic_write_bytes(tmp_path / "b.bin", b"\x00\x01").read_bytes() == b"\x00\x01"
    assert tmp_files(tmp_path) == []
    with pytest.raises(TypeError):
        atomic_write_json(tmp_path / "bad.json", {"x": object()})
    assert tmp_files(tmp_path) == []
    assert not (tmp_path / "bad.json").exists()


def test_write_json(tmp_path):
    store = new_run(tmp_path / "run")
    path = store.write_json("summary.json", {"counts": {"designs": 23}, "best": math.nan})
    assert path == tmp_path / "run" / "summary.json"
    assert json.loads(path.read_text()) == {"counts": {"designs": 23}, "best": None}
    for bad in ["manifest.json", "../x.json", "sub/x.json", ".hidden", ""]:
        with pytest.raises(ValueError, match="plain file name"):
            store.write_json(bad, {})


def test_study_hash_is_canonical():
    assert study_hash(STUDY) == study_hash(dict(reversed(list(STUDY.items()))))
    assert study_hash(STUDY) != study_hash({**STUDY, "name": "x"})
    assert len(study_hash({})) == 64


def test_import_does_not_load_pyarrow():
    code = "import sys, samm.io.store; print('pyarrow' in sys.modules)"
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                         check=True, timeout=60)
    assert out.stdout.strip() == "False"


# --------------------------------------------------------------------------------------------------
# Child processes: lock and SIGKILL
# --------------------------------------------------------------------------------------------------


def _readline(proc: subprocess.Popen, timeout: float) -> str:
    """Read one line of the child's stdout, or fail after ``timeout`` seconds."""
    with selectors.DefaultSelector() as sel:
        sel.register(proc.stdout, selectors.EVENT_READ)
        if not sel.select(timeout):
            proc.kill()
            pytest.fail(f"child printed nothing within {timeout} s")
    return proc.stdout.readline().strip()


def _spawn(code: str, *args: str) -> subprocess.Popen:
    return subprocess.Popen([sys.executable, "-c", code, *map(str, args)],
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)


LOCK_CHILD = textwrap.dedent(f"""
    import sys, time
    from samm.io.store import RunStore
    store = RunStore.open(sys.argv[1], study={STUDY!r})
    with store.lock():
        print("locked", flush=True)
        time.sleep(60)
""")


def test_lock_held_by_another_process(tmp_path):
    store = new_run(tmp_path / "run")
    with _spawn(LOCK_CHILD, tmp_path / "run") as proc:
        try:
            assert _readline(proc, 30) == "locked", proc.stderr.read()
            in_use = rf"in use by another samm process \(pid {proc.pid}\)"
            with pytest.raises(RunDirectoryError, match=in_use), store.lock():
                pass  # pragma: no cover
        finally:
            proc.kill()
            proc.wait(10)
    assert proc.returncode == -signal.SIGKILL
    with store.lock():
        assert (tmp_path / "run" / ".lock").read_text() == f"{os.getpid()}\n"
        with (pytest.raises(RunDirectoryError, match="already locked by this process"),
              store.lock()):
            pass  # pragma: no cover
        store.write_chunk(0, make_chunk(0, 0, 5))
    assert (tmp_path / "run" / ".lock").read_text() == ""
    with store.lock():
        pass


N_DESIGNS, CHUNK_SIZE = 500, 5  # 100 chunks

WRITER_CHILD = CHUNK_SRC + textwrap.dedent(f"""
    import random, sys, time
    from samm.io.store import RunDirectoryError, RunStore
    path, seed = sys.argv[1], int(sys.argv[2])
    rng = random.Random(seed)
    try:
        store = RunStore.create(path, study={STUDY!r}, n_designs={N_DESIGNS},
                                chunk_size={CHUNK_SIZE}, columns={COLUMNS!r})
    except RunDirectoryError:
        store = RunStore.open(path, study={STUDY!r})
    with store.lock():
        print("ready", flush=True)
        pending = store.pending()
        rng.shuffle(pending)
        for i in pending:
            store.write_chunk(i, make_chunk(i, *store.chunk_range(i)))
            time.sleep(rng.uniform(0, 0.008))
    print("done", flush=True)
""")


def _check_after_kill(run: Path) -> RunStore | None:
    """Everything a killed writer leaves must be consistent; return the reopened store."""
    if not (run / "manifest.json").exists():
        return None  # killed before create() wrote the manifest
    manifest = json.loads((run / "manifest.json").read_text())
    assert manifest["format"] == "samm-run/1"
    store = RunStore.open(run, study=STUDY)
    assert sorted(store.finished) == manifest["finished"]
    assert tmp_files(run) == []  # open() removed the dead writer's temporary files
    for i in store.finished:
        part = pq.read_table(store.part_path(i))
        want = pa.table(make_chunk(i, *store.chunk_range(i)))
        assert part.num_rows == want.num_rows
        assert part.equals(want)
    with store.lock():  # the kill released the lock
        pass
    return store


@pytest.mark.xdist_group("signals")  # timed signals: one at a time
@pytest.mark.slow
def test_sigkill_at_random_moments_then_resume(tmp_path):
    rng = random.Random(1234)
    run = tmp_path / "run"
    partial = 0
    # at least 6 kills; more (up to 30) until one lands in the middle of the run, which a
    # loaded machine's slow start-up can delay past every window of the first six
    for attempt in range(30):
        if attempt >= 6 and partial:
            break
        with _spawn(WRITER_CHILD, run, attempt) as proc:
            try:
                if attempt % 2:  # kill anywhere: during start-up, create/open or writing
                    delay = rng.uniform(0.0, 0.8)
                else:  # kill while writing chunks: once a first part is on disk
                    assert _readline(proc, 30) == "ready", proc.stderr.read()
                    deadline = time.monotonic() + 30
                    while (proc.poll() is None and time.monotonic() < deadline
                           and not any(run.rglob("*.parquet"))):
                        time.sleep(0.002)
                    delay = rng.uniform(0.0, 0.12)
                try:
                    proc.wait(delay)
                except subprocess.TimeoutExpired:
                    proc.send_signal(signal.SIGKILL)
                proc.wait(10)
            finally:
                proc.kill()
            err = proc.stderr.read()
        assert proc.returncode in (0, -signal.SIGKILL), err
        store = _check_after_kill(run)
        if store is not None and 0 < len(store.finished) < store.n_chunks:
            partial += 1
        elif store is not None and not partial and len(store.finished) == store.n_chunks:
            shutil.rmtree(run)  # finished before any kill landed mid-run: kill a new run
    assert partial >= 1  # some kill did land in the middle of the run

    store = RunStore.open(run, study=STUDY)
    with store.lock():
        fill(store)
        store.finalize()
    resumed = store.read_candidates()

    ref = RunStore.create(tmp_path / "ref", study=STUDY, n_designs=N_DESIGNS,
                          chunk_size=CHUNK_SIZE, columns=COLUMNS)
    fill(ref)
    reference = pq.read_table(ref.finalize())
    assert reference.num_rows > 0
    assert resumed.equals(reference)
    assert resumed.schema.equals(reference.schema)
