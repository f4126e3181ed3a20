"""The typed run: summary.json through RunSummary (unchanged both ways), the run directory's
names (io/layout.py), the manifest's format version, and the strategy names on the command
line.

``tests/data/summary-main-*.json`` were written by ``samm optimize`` of the main branch before
RunSummary existed (a grid study with ``--convergence 0.8`` and the harris2010 reference, and an
NSGA-III search): what older runs and external tools hold.
"""

from __future__ import annotations

import json
import re
from pathlib import Path

import pytest

from samm.cli import main
from samm.io import layout
from samm.io.jsonio import dumps, loads
from samm.io.run import FinishedRun
from samm.io.store import FORMAT, RunDirectoryError, format_version
from samm.io.summary import RunSummary, SummaryError
from samm.optimizers import STRATEGIES, STRATEGY_NAMES, strategy_name

DATA = Path(__file__).parent / "data"
MAIN_SUMMARIES = sorted(DATA.glob("summary-main-*.json"))
SMALL_NSGA3 = ['design.strategy="nsga3"', "design.population=20", "design.evaluations=60"]


def _round_trip(data: dict) -> dict:
    """``data`` through RunSummary and back, as strict JSON text and parsed again."""
    return loads(dumps(RunSummary.from_json(data).to_json()))


@pytest.mark.parametrize("path", MAIN_SUMMARIES, ids=lambda p: p.stem)
def test_a_summary_written_by_main_reads_and_round_trips_unchanged(path):
    text = path.read_text("utf-8")
    data = json.loads(text)
    s = RunSummary.from_json(data)
    assert _round_trip(data) == data
    assert list(s.to_json()) == list(data)  # the same keys in the same order, nested too
    assert json.dumps(loads(dumps(s.to_json())), indent=2) == json.dumps(data, indent=2)
    assert s.counts.pareto == data["counts"]["pareto"]
    assert s.counts.smart == len(s.smart) == len(data["smart"])
    assert s.timings.total_s == data["timings"]["total_s"]


def test_the_main_fixtures_cover_a_reference_a_second_sweep_and_a_search():
    grid = RunSummary.from_json(json.loads((DATA / "summary-main-grid.json").read_text()))
    assert grid.reference is not None
    assert grid.reference.counts.smart == 8
    assert grid.convergence.second_sweep is not None
    assert grid.timings.convergence_s > 0
    assert grid.search is None
    search = RunSummary.from_json(json.loads((DATA / "summary-main-nsga3.json").read_text()))
    assert search.search.strategy == "nsga3"
    assert search.search.hypervolume
    assert len(search.search.hypervolume) == 3


def test_an_older_summary_without_the_later_keys_still_reads():
    data = json.loads((DATA / "summary-main-grid.json").read_text())
    for key in ("unit", "uniqueness", "reference", "convergence", "idle_thresholds",
                "redone_chunks", "warnings"):
        del data[key]
    del data["timings"]["uniqueness_s"]
    s = RunSummary.from_json(data)
    assert (s.unit, s.uniqueness, s.reference, s.convergence) == (None, None, None, None)
    assert s.idle_thresholds == s.redone_chunks == s.warnings == ()
    assert s.timings.uniqueness_s is None
    assert "uniqueness_s" not in s.to_json()["timings"]


@pytest.mark.parametrize(("edit", "message"), [
    (lambda d: d["counts"].update(pareto="7"), r"counts\.pareto = '7': must be an integer"),
    (lambda d: d["counts"].pop("pareto"), r"counts: has no Pareto count: it is the summary of"
                                          r" a sweep alone"),
    (lambda d: d["timings"].pop("sweep_s"), r"timings\.sweep_s: missing"),
    (lambda d: d["convergence"]["designs"][0].update(pareto_at_final=1),
     r"convergence\.designs\[0\]\.pareto_at_final = 1: must be true or false"),
    (lambda d: d["reference"].update(counts=[]), r"reference\.counts = \[\]: must be an object"),
])
def test_a_bad_summary_is_refused_naming_the_key_and_the_value(edit, message):
    data = json.loads((DATA / "summary-main-grid.json").read_text())
    edit(data)
    with pytest.raises(SummaryError, match=message):
        RunSummary.from_json(data)


def test_the_strategies_are_named_in_one_place():
    assert STRATEGIES == tuple(STRATEGY_NAMES) == ("grid", "nsga2", "nsga3")
    assert [strategy_name(s) for s in STRATEGIES] == ["grid", "NSGA-II", "NSGA-III"]


def test_the_run_layout_names_every_file():
    run = layout.RunLayout("r")
    assert run.manifest == Path("r/manifest.json")
    assert run.summary == Path("r/summary.json")
    assert [run.table(n).name for n in layout.TABLES] == [
        "candidates.parquet", "pareto.parquet", "smart.parquet"]
    assert run.figure_manifest == Path("r/figures/.samm-figures.json")
    assert run.part(12) == Path("r/parts/chunk-000012.parquet")
    assert run.convergence == Path("r/convergence")
    assert run.lock == Path("r/.lock")
    with pytest.raises(ValueError, match="no table 'other'"):
        run.table("other")


def test_no_other_module_spells_a_run_file_name():
    src = Path(__file__).resolve().parents[1] / "src" / "samm"
    names = [layout.MANIFEST, layout.SUMMARY, layout.CANDIDATES, layout.PARETO, layout.SMART,
             layout.REPORT, layout.FIGURE_MANIFEST, layout.LOCK]
    for name in names:
        hits = [f"{p.relative_to(src)}:{i}" for p in src.rglob("*.py")
                for i, line in enumerate(p.read_text("utf-8").splitlines(), 1)
                if f'"{name}"' in line]
        assert len(hits) == 1, (name, hits)
        assert hits[0].startswith("io/layout.py:"), (name, hits)


# -- a tiny NSGA-III study on the command line ---------------------------------------------------
@pytest.fixture(scope="module")
def nsga3_cli(tmp_path_factory):
    """A tiny NSGA-III study run by ``samm optimize``: its run directory and what it printed."""
    import contextlib
    import io

    out = tmp_path_factory.mktemp("nsga3-cli") / "run"
    sets = [x for o in SMALL_NSGA3 for x in ("--set", o)]
    printed = io.StringIO()
    with contextlib.redirect_stdout(printed):
        code = main(["optimize", "--preset", "harris2010", *sets, "--out", str(out),
                     "--no-report"])
    assert code == 0
    return out, printed.getvalue()


def test_the_cli_names_an_nsga3_search_nsga3_and_its_summary_round_trips(nsga3_cli):
    out, text = nsga3_cli
    line = next(x for x in text.splitlines() if x.startswith("search:"))
    assert re.match(r"search: NSGA-III, 60 evaluations in 3 generations of 20 \(seed 1\),"
                    r" \d+ feasible designs$", line), line
    assert "NSGA-II," not in text
    data = json.loads((out / layout.SUMMARY).read_text("utf-8"))
    assert _round_trip(data) == data
    run = FinishedRun(out)
    assert run.summary == RunSummary.from_json(data)
    assert run.summary.search.strategy == "nsga3"
    assert run.unit == "in"


def test_a_manifest_of_a_newer_format_is_refused_naming_both_versions(nsga3_cli, tmp_path):
    import shutil

    out, _ = nsga3_cli
    copy = tmp_path / "copy"
    shutil.copytree(out, copy)
    manifest = json.loads((copy / layout.MANIFEST).read_text())
    assert manifest["format"] == FORMAT == "samm-run/1"
    assert format_version(FORMAT) == 1
    manifest["format"] = "samm-run/2"
    (copy / layout.MANIFEST).write_text(json.dumps(manifest))
    with pytest.raises(RunDirectoryError, match=r"has format 'samm-run/2' \(was written by a"
                                                r" newer samm; upgrade samm to read it\); this"
                                                r" samm reads 'samm-run/1'"):
        FinishedRun(copy)


def test_a_sweep_alone_is_refused_as_a_finished_study(tmp_path, nsga3_cli):
    import shutil

    out, _ = nsga3_cli
    copy = tmp_path / "copy"
    shutil.copytree(out, copy)
    data = json.loads((copy / layout.SUMMARY).read_text())
    (copy / layout.SUMMARY).write_text(json.dumps(
        {"study": data["study"], "counts": {"designs": 60, "workspaces": 3}}))
    with pytest.raises(RunDirectoryError, match="summary of a sweep alone"):
        FinishedRun(copy)
