"""A spatial study through `samm optimize` (issue 35): the 3-D sweep chunk by chunk into the run
store, the selection on the 3-D characteristics, the final re-mapping and the ranks, checked
against their parts run alone; resumption after an interruption; the command's text; the
refusals (options a spatial run does not have yet, the report of a spatial run, an over-budget
sweep), each before anything is written."""

from __future__ import annotations

import json
import math

import numpy as np
import pytest

from samm.cli import main
from samm.designs import design_space
from samm.errors import ConfigError
from samm.io.run import FinishedRun
from samm.selection import select_sets, tradeoff_scores
from samm.study import load_study
from samm.sweep.spatial import sweep_spatial

pq = pytest.importorskip("pyarrow.parquet")

OVERRIDES = ["workspace.h_step=0.012", "workspace.final_h_step=0.009",
             "design.vary={a = [0.05, 0.06, 0.07], b = [0.095, 0.1025]}"]


def _study(extra=()):
    return load_study(preset="novint-falcon", overrides=[*OVERRIDES, *extra])


def _columns(path):
    t = pq.read_table(path)
    return {name: t.column(name).to_numpy() for name in t.column_names}


@pytest.fixture(scope="module")
def finished(tmp_path_factory):
    from samm.runs import run_study

    out = tmp_path_factory.mktemp("spatial") / "run"
    study = _study()
    return study, run_study(study, out, chunk_size=4)


def test_the_candidates_are_the_sweep_of_every_design(finished):
    study, result = finished
    space = design_space(study)
    assert len(space) == 6
    got = _columns(result.path / "candidates.parquet")
    ref = sweep_spatial(space.base, space.names, space.values, study.workspace.h_step,
                        study.workspace.threshold, max_workspaces=16)
    for name, column in ref.items():
        np.testing.assert_array_equal(got[name], column, err_msg=name)
    # every design variable is a column, the unvaried ones at the base design's value
    assert got["c"].tolist() == [0.01443] * len(got["c"])
    assert list(got)[:11] == list(space.base.variable_names())
    meta = pq.read_schema(result.path / "candidates.parquet").metadata
    units = json.loads(meta[b"samm.units"])
    assert units["volume"] == "m³"
    assert units["mean"] == "m³"
    assert units["inscribed_radius"] == "m"


def test_selection_final_values_and_ranks_are_their_parts(finished):
    from samm.analysis.spatial import evaluate_spatial

    study, result = finished
    cols = _columns(result.path / "candidates.parquet")
    post, front, kept, objectives = select_sets(cols, study.selection)
    assert [o.name for o in objectives] == ["volume", "compactness", "mean", "std"]
    smart = _columns(result.path / "smart.parquet")
    assert sorted(zip(smart["design_id"], smart["workspace"], strict=True)) == sorted(
        zip(cols["design_id"][kept], cols["workspace"][kept], strict=True))
    assert result.summary.counts.pareto == len(front)
    assert result.summary.counts.post_threshold == len(post)
    space = design_space(study)
    for i in range(len(smart["rank"])):  # each final workspace: its design's final map's
        ev = evaluate_spatial(space.mechanism(int(smart["design_id"][i])), study.workspace,
                              step=study.workspace.final_h_step, box=True)
        ws = ev.workspaces
        j = int(np.flatnonzero(np.isclose(ws.volume, smart["final_volume"][i], rtol=0,
                                          atol=0))[0])
        assert ws.sign[j] == smart["sign"][i]
        assert ws.box_volume[j] == smart["final_box_volume"][i]
    usable = np.isfinite(smart["final_volume"])
    _, score, rank = tradeoff_scores({o.name: smart[f"final_{o.name}"][usable]
                                      for o in objectives}, objectives)
    np.testing.assert_allclose(smart["score"][usable], score)
    np.testing.assert_array_equal(smart["rank"][usable], rank)
    assert smart["rank"].tolist() == sorted(smart["rank"].tolist())
    # summary.json: strict JSON, read back by the one reader of a run
    text = (result.path / "summary.json").read_text(encoding="utf-8")
    json.loads(text, parse_constant=lambda c: pytest.fail(f"non-strict JSON {c}"))
    run = FinishedRun(result.path)
    assert run.summary.smart[0]["rank"] == 1
    assert run.summary.smart[0]["final_volume"] == pytest.approx(float(smart["final_volume"][0]))


def test_an_interrupted_run_resumes_to_the_same_tables(tmp_path, monkeypatch, finished):
    from samm.runs import run_study, spatial

    _, whole = finished
    calls = {"n": 0}
    real = spatial._chunk_rows

    def interrupted(*args, **kwargs):
        calls["n"] += 1
        if calls["n"] == 3:  # the compile call, chunk 0, then Ctrl-C in chunk 1
            raise KeyboardInterrupt
        return real(*args, **kwargs)

    monkeypatch.setattr(spatial, "_chunk_rows", interrupted)
    with pytest.raises(KeyboardInterrupt):
        run_study(_study(), tmp_path / "run", chunk_size=4)
    assert not (tmp_path / "run" / "candidates.parquet").exists()
    monkeypatch.setattr(spatial, "_chunk_rows", real)
    again = run_study(_study(), tmp_path / "run", chunk_size=4, resume=True)
    assert again.summary.resumed_chunks == 1
    for table in ("candidates", "pareto", "smart"):
        a = _columns(whole.path / f"{table}.parquet")
        b = _columns(again.path / f"{table}.parquet")
        assert a.keys() == b.keys()
        for k in a:
            np.testing.assert_array_equal(a[k], b[k], err_msg=f"{table}.{k}")


def test_samm_optimize_prints_the_ranked_spatial_designs(capsys, tmp_path):
    out = tmp_path / "run"
    argv = ["optimize", "--preset", "novint-falcon", "--out", str(out)]
    argv += [x for o in OVERRIDES for x in ("--set", o)]
    assert main(argv) == 0
    text = capsys.readouterr().out
    assert "novint-falcon: 6 designs ->" in text
    head = next(line for line in text.splitlines() if line.strip().startswith("rank "))
    for column in ("volume (m³)", "compact", "mean (m³)", "std (m³)", "sphere r (m)",
                   "a (m)", "b (m)"):
        assert column in head
    smart = _columns(out / "smart.parquet")
    first = next(line for line in text.splitlines() if line.split()[:1] == ["1"])
    assert first.split()[2] == str(int(smart["design_id"][0]))
    assert f"report: {out / 'report.html'}" in text
    _check_report(out, smart)


def _check_report(out, smart):
    """The page a designer reads: its ranked table, each drawn design's figures and their
    text (the SVGs' titles and axis labels), nothing else written."""
    from html.parser import HTMLParser

    class Cells(HTMLParser):
        def __init__(self):
            super().__init__()
            self.cells, self.heads, self.alts, self._tag = [], [], [], None

        def handle_starttag(self, tag, attrs):
            self._tag = tag
            if tag == "img":
                self.alts.append(dict(attrs)["alt"])

        def handle_data(self, data):
            if self._tag == "td":
                self.cells.append(data)
            elif self._tag == "th":
                self.heads.append(data)

        def handle_endtag(self, tag):
            self._tag = None

    page = Cells()
    page.feed((out / "report.html").read_text(encoding="utf-8"))
    for head in ("volume (m³)", "compact", "mean (m³)", "sphere r (m)", "box x (m)"):
        assert head in page.heads
    n = len(smart["rank"])
    assert "6 designs → " in " ".join(page.cells)
    drawn = [int(d) for d in smart["design_id"][:3]]
    assert page.alts == [x for d in drawn for x in (f"design {d}: |ω| on planes z",
                                                    f"design {d}: its workspace in 3-D")]
    files = sorted(p.name for p in (out / "figures").iterdir())
    assert files == sorted(f"spatial-design-{d}-{k}.{e}" for d in drawn
                           for k in ("slices", "3d") for e in ("png", "svg"))
    svg = (out / "figures" / f"spatial-design-{drawn[0]}-slices.svg").read_text()
    for text in ("z = ", "x (m)", "|ω| (m³)"):
        assert text in svg
    view = (out / "figures" / f"spatial-design-{drawn[0]}-3d.svg").read_text()
    assert f"volume {float(smart['final_volume'][0]):.4g} m³" in view
    assert n >= 3
    assert main(["report", str(out), "--no-figures"]) == 0


@pytest.mark.parametrize(("extra", "flags", "message"), [
    (["design.strategy=\"nsga2\""], [], "design.strategy = 'nsga2': a spatial study"),
    ([], ["--convergence", "0.02"], "convergence"),
    (["workspace.h_step=1e-5"], [], "workspace.h_step = 1e-05: the sweep"),
    (["workspace.final_h_step=1e-5"], [], "workspace.final_h_step = 1e-05"),
    (["build.joint_diameter=0.01"], [], "a spatial study has no build rule yet"),
    (["design.constraints={workspace_rect=[0.05, 0.05]}"], [],
     "design.constraints = {'workspace_rect': (0.05, 0.05)}: are not available for a spatial"),
    ([], ["--certify"], "--certify is not available for a spatial study"),
])
def test_what_a_spatial_run_cannot_do_is_refused_before_anything_is_written(
        capsys, tmp_path, extra, flags, message):
    out = tmp_path / "run"
    argv = ["optimize", "--preset", "novint-falcon", "--out", str(out), *flags]
    argv += [x for o in [*OVERRIDES, *extra] for x in ("--set", o)]
    code = main(argv)
    err = capsys.readouterr().err
    assert code == 2, err
    assert message in err
    assert not out.exists()


def test_the_selection_names_the_3d_characteristics():
    with pytest.raises(ConfigError, match=r"selection\.objectives = 'area:max'.* volume"):
        _study(['selection.objectives=["area:max"]'])
    with pytest.raises(ConfigError, match=r"selection\.objectives = 'volume:max'"):
        load_study(preset="haply-2diy", overrides=['selection.objectives=["volume:max"]'])
    study = _study(['selection.objectives=["box_volume:max", "mean:max"]'])
    from samm.runs.spatial import _needs_box, spatial_candidate_columns

    assert _needs_box(study.selection)
    assert "box_volume" in spatial_candidate_columns(type(study.mechanism), True)
    assert "box_volume" not in spatial_candidate_columns(type(study.mechanism), False)
    assert not math.isnan(study.workspace.threshold)


def test_the_explorer_and_the_exports_refuse_a_spatial_run_in_one_line(capsys, finished):
    from samm.errors import NotAvailableError
    from samm.explorer.state import ExplorerRun

    _, result = finished
    with pytest.raises(NotAvailableError, match="the explorer: not available yet for a run of"
                                                " a spatial study"):
        ExplorerRun(result.path)
    before = sorted(p.name for p in result.path.iterdir())
    d = str(result.summary.smart[0]["design_id"])
    for argv in (["export", str(result.path), "--design", d],
                 ["datasheet", str(result.path), "--design", d]):
        assert main(argv) == 2
        assert "not available yet for a run of a spatial study" in capsys.readouterr().err
    assert sorted(p.name for p in result.path.iterdir()) == before


def test_the_conditioning_layer_runs_through_the_spatial_study(tmp_path, capsys):
    """workspace.layers = ["conditioning"]: its per-workspace columns in the candidates (the
    sweep's), an objective on them, their final values (the final map's), the printed table."""
    from samm.analysis.spatial import evaluate_spatial
    from samm.runs import run_study

    extra = ['workspace.layers=["conditioning"]',
             'selection.objectives=["volume:max", "conditioning_mean:max"]']
    study = _study(extra)
    result = run_study(study, tmp_path / "run", chunk_size=4)
    space = design_space(study)
    got = _columns(result.path / "candidates.parquet")
    ref = sweep_spatial(space.base, space.names, space.values, study.workspace.h_step,
                        study.workspace.threshold, layers=["conditioning"])
    for name in ("conditioning_mean", "conditioning_min", "gci_integral"):
        np.testing.assert_array_equal(got[name], ref[name], err_msg=name)
    smart = _columns(result.path / "smart.parquet")
    d = int(smart["design_id"][0])
    ev = evaluate_spatial(space.mechanism(d), study.workspace, box=True,
                          step=study.workspace.final_h_step, layers=["conditioning"])
    j = int(np.flatnonzero(ev.workspaces.volume == smart["final_volume"][0])[0])
    assert ev.layer_columns["conditioning_mean"][j] == smart["final_conditioning_mean"][0]
    assert ev.layer_columns["gci_integral"][j] == smart["final_gci_integral"][0]
    assert result.summary.selection["objectives"] == ["volume:max", "conditioning_mean:max"]
    argv = ["evaluate", "--preset", "novint-falcon"]
    argv += [x for o in [*OVERRIDES, *extra] for x in ("--set", o)]
    assert main(argv) == 0
    head = next(line for line in capsys.readouterr().out.splitlines()
                if line.strip().startswith("#"))
    assert "1/κ mean" in head
    assert "∫1/κ dV (m³)" in head
    with pytest.raises(ConfigError, match=r"add 'conditioning' to workspace\.layers"):
        _study(['selection.objectives=["conditioning_mean:max"]'])
    argv = ["optimize", "--preset", "novint-falcon", "--out", str(tmp_path / "other")]
    argv += [x for o in [*OVERRIDES, 'workspace.layers=["force"]'] for x in ("--set", o)]
    assert main(argv) == 2
    assert "'force' is not available for a spatial study" in capsys.readouterr().err
    assert not (tmp_path / "other").exists()
