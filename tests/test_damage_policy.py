"""One damage policy for a run directory (issue 30, item 7), table-driven over every entry
point that reads a run: ``samm optimize --resume`` recomputes what it can (a part, the tables)
and refuses the rest with the path and an advice that works; ``samm report``, the explorer,
``samm export`` and ``samm datasheet`` read only the tables, check them the same way
(:class:`samm.io.run.FinishedRun`: summary.json's checksums, the manifest's columns), and refuse
with the same one line (``samm: error: DIR: ...``, exit status 1). Real run directories, really
damaged."""

from __future__ import annotations

import json
import re
import shutil

import pytest

pa = pytest.importorskip("pyarrow")
pq = pytest.importorskip("pyarrow.parquet")

from samm.cli import main  # noqa: E402
from samm.io.errors import RunDirectoryError  # noqa: E402
from samm.runs import run_study  # noqa: E402
from samm.study import load_study  # noqa: E402

PRESET = "serial2r-demo"  # 9 designs
CHUNK = 2                 # 5 chunks
TABLES = ("candidates.parquet", "pareto.parquet", "smart.parquet")


@pytest.fixture(scope="module")
def fresh(tmp_path_factory):
    """A finished run, never touched by the tests (copied first)."""
    out = tmp_path_factory.mktemp("damage") / "run"
    run_study(load_study(preset=PRESET), out, chunk_size=CHUNK, progress=False)
    return out


@pytest.fixture(scope="module")
def other(tmp_path_factory):
    """A finished run of another selection (its tables are another run's)."""
    out = tmp_path_factory.mktemp("damage-other") / "run"
    run_study(load_study(preset=PRESET, overrides=['selection.method="farthest_point"',
                                                   "selection.k=2"]),
              out, chunk_size=CHUNK, progress=False)
    return out


@pytest.fixture
def run(fresh, tmp_path):
    out = tmp_path / "run"
    shutil.copytree(fresh, out)
    return out


def _part(run, i=3):
    return run / "parts" / f"chunk-{i:06d}.parquet"


def _edit_manifest(run, edit):
    m = json.loads((run / "manifest.json").read_text())
    edit(m)
    (run / "manifest.json").write_text(json.dumps(m))


def _truncate(path):
    path.write_bytes(path.read_bytes()[: path.stat().st_size // 2])


# What each damage does; what a resume does with it ("redo": the run is whole again, its
# tables those of the fresh run; else the message the refusal must hold), and what the readers
# do before that resume (None: they read the run, whose tables are intact; else the message).
CASES = {
    "part missing": (lambda r, o: _part(r).unlink(), "redo", None),
    "part truncated": (lambda r, o: _truncate(_part(r)), "redo", None),
    "part empty": (lambda r, o: _part(r).write_bytes(b""), "redo", None),
    "part replaced": (lambda r, o: shutil.copyfile(_part(r, 1), _part(r)), "redo", None),
    "manifest rows edited": (
        lambda r, o: _edit_manifest(r, lambda m: m["parts"]["3"].update(rows=1)), "redo", None),
    "manifest design ids edited": (
        lambda r, o: _edit_manifest(r, lambda m: m["parts"]["1"].update(design_ids=[2, 2])),
        "redo", None),
    "manifest columns edited": (
        lambda r, o: _edit_manifest(r, lambda m: m["columns"].__setitem__(0, "zzz")),
        "manifest.json's columns are not .*start a new run",
        "manifest.json's columns are not those of candidates.parquet.*start a new run"),
    "manifest study edited": (
        lambda r, o: _edit_manifest(r, lambda m: m["study"]["workspace"].update(threshold=0.3)),
        "study does not match its study_hash", "study does not match its study_hash"),
    "manifest truncated": (lambda r, o: _truncate(r / "manifest.json"),
                           "manifest.json is not valid JSON", "manifest.json is not valid JSON"),
    "smart replaced by pareto": (
        lambda r, o: shutil.copyfile(r / "pareto.parquet", r / "smart.parquet"), "redo",
        r"smart.parquet does not match its checksum in summary.json .*--resume"),
    "smart from another run": (
        lambda r, o: shutil.copyfile(o / "smart.parquet", r / "smart.parquet"), "redo",
        r"smart.parquet does not match its checksum in summary.json .*--resume"),
    "smart garbage": (lambda r, o: (r / "smart.parquet").write_bytes(b"PAR1 not a table"),
                      "redo", r"smart.parquet does not match its checksum"),
    "candidates truncated": (lambda r, o: _truncate(r / "candidates.parquet"), "redo",
                             r"candidates.parquet does not match its checksum"),
    "pareto missing": (lambda r, o: (r / "pareto.parquet").unlink(), "redo",
                       r"no pareto.parquet.*--resume"),
    "summary garbage": (lambda r, o: (r / "summary.json").write_text("{"), "redo",
                        "summary.json is not valid JSON"),
}


def _one_line_error(err: str, run) -> str:
    assert "Traceback" not in err
    lines = [ln for ln in err.splitlines() if ln.startswith("samm: error:")]
    assert len(lines) == 1, err
    assert lines[0].startswith(f"samm: error: {run}: "), lines[0]
    return lines[0]


def _readers(run, capsys) -> list[tuple[str, int, str]]:
    """Each reader's exit status and stderr on ``run``: report, explorer, datasheet, export."""
    from samm.explorer import ExplorerRun

    out = []
    for name, argv in (("report", ["report", str(run), "--no-figures"]),
                       ("datasheet", ["datasheet", str(run), "--design", "0", "--json"]),
                       ("export", ["export", str(run), "--design", "0", "--no-dxf", "--out",
                                   str(run.parent / "export")])):
        code = main(argv)
        out.append((name, code, capsys.readouterr().err))
        shutil.rmtree(run.parent / "export", ignore_errors=True)
    try:  # the explorer's startup (main would serve on success)
        ExplorerRun(run)
        out.append(("explorer", 0, ""))
    except RunDirectoryError as exc:
        out.append(("explorer", 1, f"samm: error: {exc}\n"))
    return out


@pytest.mark.parametrize("case", list(CASES))
def test_one_damage_policy_in_resume_report_explorer_export_and_datasheet(case, fresh, other,
                                                                          run, capsys):
    damage, on_resume, on_read = CASES[case]
    damage(run, other)
    for name, code, err in _readers(run, capsys):
        if on_read is None:
            assert code == 0, (name, err)
        else:
            assert code == 1, (name, err)
            line = _one_line_error(err, run)
            assert re.search(on_read, line), (name, line)
    code = main(["optimize", "--preset", PRESET, "--out", str(run), "--resume", "--chunk-size",
                 str(CHUNK), "--no-progress", "--no-report"])
    err = capsys.readouterr().err
    if on_resume != "redo":
        assert code == 1, err
        line = _one_line_error(err, run)
        assert "--resume" not in line.split(";")[-1]  # never an advice to do it again
        assert re.search(on_resume, line), line
        return
    assert code == 0, err
    assert "Traceback" not in err
    for name in TABLES:
        assert pq.read_table(run / name).equals(pq.read_table(fresh / name)), name
    for name, code, err in _readers(run, capsys):
        assert code == 0, (name, err)
    # and a second resume finds nothing to redo: no loop
    assert main(["optimize", "--preset", PRESET, "--out", str(run), "--resume", "--chunk-size",
                 str(CHUNK), "--no-progress", "--no-report"]) == 0
    assert "computed again" not in capsys.readouterr().err


def test_the_explore_command_refuses_a_damaged_run_as_report_does(run, capsys):
    shutil.copyfile(run / "pareto.parquet", run / "smart.parquet")
    assert main(["report", str(run), "--no-figures"]) == 1
    report = _one_line_error(capsys.readouterr().err, run)
    assert main(["explore", str(run), "--port", "0"]) == 1
    assert _one_line_error(capsys.readouterr().err, run) == report


def test_a_running_explorer_refuses_once_a_table_is_replaced(run, other):
    pytest.importorskip("fastapi")
    pytest.importorskip("httpx")
    import warnings

    from samm.explorer.server import create_app

    with warnings.catch_warnings():  # starlette 1.x asks for httpx2 over httpx; either works
        warnings.filterwarnings("ignore", message=".*httpx")
        from fastapi.testclient import TestClient

    client = TestClient(create_app(run))
    assert client.get("/api/run").status_code == 200
    same = (run / "smart.parquet").read_bytes()
    (run / "smart.parquet").write_bytes(same)  # rewritten with the same bytes: still served
    assert client.get("/api/run").status_code == 200
    shutil.copyfile(run / "pareto.parquet", run / "smart.parquet")
    r = client.get("/api/candidates")
    assert r.status_code == 503
    assert r.json()["error"].startswith(f"{run}: smart.parquet does not match its checksum")
    assert client.get("/").status_code == 200  # the page itself, not the run's data
