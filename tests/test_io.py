"""samm.io: the one atomic write, strict JSON, and the one reader of a finished run."""

from __future__ import annotations

import argparse
import json
import math
import os
import shutil
import stat
import sys

import numpy as np
import pytest

from samm.io.atomic import atomic_write, atomic_write_bytes
from samm.io.jsonio import atomic_write_json, dumps, jsonable, loads
from samm.io.store import RunDirectoryError

pq = pytest.importorskip("pyarrow.parquet")

SMALL = ["workspace.h_step=0.8", "design.q_step=2.2", "design.r_step=4.4"]


def _leftovers(folder) -> list[str]:
    return sorted(p.name for p in folder.iterdir() if p.name.endswith(".tmp"))


def _no_constants(word):
    raise AssertionError(f"the JSON holds {word}")


def _strict(text: str):
    """Parse as a browser would: NaN and Infinity are not JSON."""
    return json.loads(text, parse_constant=_no_constants)


# ------------------------------------------------------------------------------ atomic write
def test_atomic_write_writes_a_real_file(tmp_path):
    path = tmp_path / "a.bin"
    assert atomic_write(path, lambda f: f.write(b"first")) == path
    assert path.read_bytes() == b"first"
    atomic_write_bytes(path, b"second", durable=False)
    assert path.read_bytes() == b"second"
    atomic_write_bytes(path, b"third", mode=0o640)
    assert stat.S_IMODE(os.stat(path).st_mode) == 0o640
    assert _leftovers(tmp_path) == []
    assert sorted(p.name for p in tmp_path.iterdir()) == ["a.bin"]


def test_a_failing_writer_leaves_the_old_file_and_no_temporary_file(tmp_path):
    path = tmp_path / "keep.txt"
    path.write_bytes(b"old content")

    def half_then_fail(f):
        f.write(b"new, but only half")
        f.flush()
        assert _leftovers(tmp_path), "the writer writes a temporary file, not the file"
        raise RuntimeError("disk on fire")

    with pytest.raises(RuntimeError, match="disk on fire"):
        atomic_write(path, half_then_fail)
    assert path.read_bytes() == b"old content"
    assert _leftovers(tmp_path) == []
    with pytest.raises(TypeError):  # JSON that cannot be written: same guarantee
        atomic_write_json(path, {"x": object()})
    assert path.read_bytes() == b"old content"
    assert _leftovers(tmp_path) == []
    missing = tmp_path / "new.txt"
    with pytest.raises(KeyboardInterrupt):
        atomic_write(missing, lambda f: (_ for _ in ()).throw(KeyboardInterrupt))
    assert not missing.exists()
    assert _leftovers(tmp_path) == []


def test_exclusive_never_replaces(tmp_path):
    path = tmp_path / "once"
    atomic_write_bytes(path, b"1", exclusive=True)
    with pytest.raises(FileExistsError):
        atomic_write_bytes(path, b"2", exclusive=True)
    assert path.read_bytes() == b"1"
    assert _leftovers(tmp_path) == []


def test_save_figure_goes_through_the_atomic_write(tmp_path):
    from samm.plotting import save_figure

    class Broken:
        def savefig(self, f, **kwargs):
            f.write(b"partial PNG")
            raise ValueError("renderer failed")

    class Fine:
        def savefig(self, f, *, format, dpi):
            f.write(f"{format} at {dpi}".encode())

    path = tmp_path / "fig.png"
    path.write_bytes(b"the old figure")
    with pytest.raises(ValueError, match="renderer failed"):
        save_figure(Broken(), path)
    assert path.read_bytes() == b"the old figure"
    assert _leftovers(tmp_path) == []
    save_figure(Fine(), path, dpi=72)
    assert path.read_bytes() == b"png at 72"


def test_report_files_are_atomic_and_readable_by_all(tmp_path):
    from samm.report._render import _write_file

    path = tmp_path / "page.svg"
    _write_file(path, b"<svg/>")
    assert path.read_bytes() == b"<svg/>"
    assert stat.S_IMODE(os.stat(path).st_mode) == 0o644
    assert _leftovers(tmp_path) == []


# ----------------------------------------------------------------------------- strict JSON
def test_dumps_is_strict_json():
    obj = {"nan": math.nan, "inf": math.inf, "-inf": -math.inf, "f32": np.float32(0.5),
           "i64": np.int64(7), "bool": np.bool_(True), "tuple": (1, 2.5),
           "array": np.array([[1.0, np.nan], [np.inf, -2.0]]), "ints": np.arange(3),
           "nested": [{"x": np.float64("nan")}], 3: "int key", "text": "ok"}
    for text in (dumps(obj), dumps(obj, indent=2), dumps(obj, compact=True)):
        back = _strict(text)
        assert back == {"nan": None, "inf": None, "-inf": None, "f32": 0.5, "i64": 7,
                        "bool": True, "tuple": [1, 2.5], "array": [[1.0, None], [None, -2.0]],
                        "ints": [0, 1, 2], "nested": [{"x": None}], "3": "int key",
                        "text": "ok"}
    assert " " not in dumps(obj, compact=True).replace("int key", "")
    assert jsonable(np.array([1.5, 2.5])) == [1.5, 2.5]
    assert type(jsonable(np.float64(1.5))) is float
    with pytest.raises(TypeError):
        dumps({"x": {1, 2}})


def test_loads_refuses_nan_and_infinity():
    assert loads('{"a": [1, null, 2.5]}') == {"a": [1, None, 2.5]}
    assert loads(b'{"a": 1}') == {"a": 1}
    for word in ("NaN", "Infinity", "-Infinity"):
        with pytest.raises(ValueError, match=f"{word} is not a JSON value"):
            loads(f'{{"a": {word}}}')
    with pytest.raises(json.JSONDecodeError):
        loads("{not json")


def test_atomic_write_json(tmp_path):
    path = atomic_write_json(tmp_path / "s.json", {"b": np.nan, "a": np.arange(2)})
    text = path.read_text("utf-8")
    assert text == '{\n  "b": null,\n  "a": [\n    0,\n    1\n  ]\n}\n'
    assert _strict(text) == {"b": None, "a": [0, 1]}


def test_the_cli_json_is_strict(capsys):
    from samm.cli._common import emit

    emit(argparse.Namespace(json=True), {"score": math.nan, "area": np.float64(2.0),
                                          "rows": np.array([np.inf, 1.0])}, "text")
    assert _strict(capsys.readouterr().out) == {"score": None, "area": 2.0,
                                                "rows": [None, 1.0]}
    emit(argparse.Namespace(json=False), {}, "as text")
    assert capsys.readouterr().out == "as text\n"


def test_the_explorer_json_is_strict():
    from samm.explorer.server import dumps as explorer_dumps

    raw = explorer_dumps({"v": np.array([np.nan, 1.0]), "w": -math.inf})
    assert isinstance(raw, bytes)
    assert _strict(raw.decode()) == {"v": [None, 1.0], "w": None}


# ------------------------------------------------------------------------ the finished run
@pytest.fixture(scope="module")
def run_dir(tmp_path_factory):
    from samm.runs import run_study
    from samm.study import load_study

    out = tmp_path_factory.mktemp("io") / "run"
    run_study(load_study(overrides=SMALL), out, progress=False)
    return out


@pytest.fixture
def copy(run_dir, tmp_path):
    target = tmp_path / "copy"
    shutil.copytree(run_dir, target)
    return target


def test_finished_run_reads_a_real_run(run_dir):
    from samm.io.run import TABLES, FinishedRun
    from samm.study import load_study

    run = FinishedRun(run_dir)
    assert run.path == run_dir
    assert run.manifest == json.loads((run_dir / "manifest.json").read_text())
    assert run.summary.to_json() == json.loads((run_dir / "summary.json").read_text())
    assert run.study_tables == load_study(overrides=SMALL).to_dict()
    assert set(TABLES) == {"candidates", "pareto", "smart"}
    for name, file in TABLES.items():
        table = pq.read_table(run_dir / file)
        assert run.column_names(name) == tuple(table.column_names)
        got = run.table(name)
        assert list(got) == table.column_names
        for column in table.column_names:
            np.testing.assert_array_equal(got[column], table.column(column).to_numpy())
    assert run.summary.to_json()["counts"]["pareto"] == len(run.table("pareto")["design_id"])
    # column selection: what the table lacks is left out, unless it is required
    some = run.table("candidates", ["area", "design_id", "no_such_column"])
    assert set(some) == {"area", "design_id"}
    assert set(run.table("smart", ["rank"], required=["score"])) == {"rank", "score"}
    with pytest.raises(RunDirectoryError, match=r"candidates\.parquet has no column 'nope'"):
        run.table("candidates", ["area"], required=["nope"])
    with pytest.raises(ValueError, match="no table 'other'"):
        run.table("other")


def test_to_pandas_is_the_table_as_a_data_frame(run_dir):
    pandas = pytest.importorskip("pandas", reason="pandas is the 'pandas' extra"
                                 " (pip install 'samm[pandas]'); the wheel test installs it")
    from samm.io.run import TABLES, FinishedRun

    run = FinishedRun(run_dir)
    for name in TABLES:
        frame = run.to_pandas(name)
        assert isinstance(frame, pandas.DataFrame)
        table = run.table(name)
        assert list(frame.columns) == list(table)
        for column, values in table.items():
            np.testing.assert_array_equal(frame[column].to_numpy(), values)
    assert list(run.to_pandas("smart", ["rank", "score"]).columns) == ["rank", "score"]


def test_to_pandas_without_pandas_says_which_extra(run_dir, monkeypatch):
    import builtins

    from samm.errors import SammError
    from samm.io.run import FinishedRun

    real_import = builtins.__import__

    def no_pandas(name, *args, **kwargs):
        if name == "pandas" or name.startswith("pandas."):
            raise ImportError("No module named 'pandas'")
        return real_import(name, *args, **kwargs)

    monkeypatch.delitem(sys.modules, "pandas", raising=False)
    monkeypatch.setattr(builtins, "__import__", no_pandas)
    with pytest.raises(SammError, match=r"pip install 'samm\[pandas\]'"):
        FinishedRun(run_dir).to_pandas("smart")


@pytest.mark.parametrize("name", ["manifest.json", "summary.json", "candidates.parquet",
                                  "pareto.parquet", "smart.parquet"])
def test_a_missing_file_is_named(copy, name):
    from samm.io.run import FinishedRun

    (copy / name).unlink()
    with pytest.raises(RunDirectoryError) as info:
        FinishedRun(copy)
    assert info.value.path == copy
    assert f"no {name}" in str(info.value)
    assert "not a finished samm run" in str(info.value)


@pytest.mark.parametrize("name", ["manifest.json", "summary.json"])
def test_damaged_json_is_named(copy, name):
    from samm.io.run import FinishedRun

    (copy / name).write_text('{"truncated": ')
    with pytest.raises(RunDirectoryError, match=rf"{name.replace('.', r'[.]')} is not valid"
                                                " JSON"):
        FinishedRun(copy)
    (copy / name).write_text('{"counts": NaN}')
    with pytest.raises(RunDirectoryError, match=f"{name}.*NaN is not a JSON value"):
        FinishedRun(copy)


def test_an_inconsistent_manifest_or_summary_is_named(copy):
    from samm.io.run import FinishedRun

    manifest = json.loads((copy / "manifest.json").read_text())
    (copy / "manifest.json").write_text(json.dumps({**manifest, "finished": [0][:0]}))
    with pytest.raises(RunDirectoryError, match=r"the sweep is not finished \(manifest\.json"
                                                r" lists 0 of 1 chunks"):
        FinishedRun(copy)
    other = {**manifest["study"], "name": "someone-else"}
    (copy / "manifest.json").write_text(json.dumps({**manifest, "study": other}))
    with pytest.raises(RunDirectoryError, match=r"manifest\.json: its study does not match"):
        FinishedRun(copy)
    (copy / "manifest.json").write_text(json.dumps({**manifest, "format": "other/9"}))
    with pytest.raises(RunDirectoryError, match=r"manifest\.json has format 'other/9'"):
        FinishedRun(copy)
    (copy / "manifest.json").write_text(json.dumps(manifest))
    (copy / "summary.json").write_text(json.dumps({"counts": {"designs": 3}}))
    with pytest.raises(RunDirectoryError, match=r"summary\.json is not the summary of a"
                                                " finished study"):
        FinishedRun(copy)


def test_a_damaged_table_is_named_when_read(copy):
    from samm.io.run import FinishedRun

    (copy / "pareto.parquet").write_bytes(b"PAR1 this is not parquet")
    # summary.json records each table's checksum: the run is refused when opened, naming it
    with pytest.raises(RunDirectoryError, match=r"pareto\.parquet does not match its checksum"
                                                r" in summary\.json"):
        FinishedRun(copy)
    summary = json.loads((copy / "summary.json").read_text())
    del summary["tables"]  # as an older samm wrote it: its tables checked when read
    (copy / "summary.json").write_text(json.dumps(summary))
    run = FinishedRun(copy)  # the tables are read only when asked for
    with pytest.raises(RunDirectoryError, match=r"pareto\.parquet does not read"):
        run.table("pareto")
    with pytest.raises(RunDirectoryError, match=r"pareto\.parquet does not read"):
        run.column_names("pareto")
    assert len(run.table("smart")["rank"]) == run.summary.to_json()["counts"]["smart"]


def test_not_a_directory(tmp_path):
    from samm.io.run import FinishedRun

    with pytest.raises(RunDirectoryError, match="does not exist"):
        FinishedRun(tmp_path / "missing")
    (tmp_path / "file").write_text("x")
    with pytest.raises(RunDirectoryError, match="is not a directory"):
        FinishedRun(tmp_path / "file")
    with pytest.raises(RunDirectoryError, match=r"no manifest\.json, summary\.json,"
                                                r" candidates\.parquet"):
        FinishedRun(tmp_path)


def test_a_sweep_without_selection(tmp_path):
    from samm.io.run import FinishedRun
    from samm.study import load_study
    from samm.sweep import run_sweep

    run_sweep(load_study(overrides=SMALL), tmp_path / "sweep", progress=False)
    with pytest.raises(RunDirectoryError, match=r"holds a finished sweep but no selection \(no"
                                                r" pareto\.parquet, smart\.parquet\)"):
        FinishedRun(tmp_path / "sweep")


def test_report_and_explorer_read_through_the_same_reader(copy):
    """The same damage gives the same message from the report and from the explorer."""
    from samm.explorer import ExplorerRun
    from samm.report import load_run

    data = load_run(copy)
    assert data.settings == data.study.selection_settings
    assert data.selection == data.settings.to_table() == data.summary.to_json()["selection"]
    (copy / "smart.parquet").unlink()
    with pytest.raises(RunDirectoryError) as from_report:
        load_run(copy)
    with pytest.raises(RunDirectoryError) as from_explorer:
        ExplorerRun(copy)
    assert str(from_report.value) == str(from_explorer.value)
    assert "no smart.parquet" in str(from_report.value)


def test_an_atomic_write_error_names_the_file_not_its_temporary(tmp_path):
    """Issue 30, item 8: a disk full in write() named no file, an unwritable folder the
    temporary ``.NAME.PID….tmp``; both name the file asked for, and leave nothing behind."""
    import errno

    target = tmp_path / "design-8.json"

    def full(f):
        f.write(b"{")
        raise OSError(errno.ENOSPC, "No space left on device")

    with pytest.raises(OSError, match="No space left on device") as info:
        atomic_write(target, full)
    assert info.value.errno == errno.ENOSPC
    assert info.value.filename == str(target)
    assert list(tmp_path.iterdir()) == []
    if os.geteuid() != 0:  # root writes into a read-only folder anyway
        ro = tmp_path / "ro"
        ro.mkdir(mode=0o555)
        with pytest.raises(PermissionError) as info:
            atomic_write_bytes(ro / "x.json", b"{}")
        assert info.value.filename == str(ro / "x.json")
