"""Run-store integrity (issue 13, items 2 and 3): part checksums and design-id ranges verified
on resume and on finalize, the manifest's study hash verified, and a finished sweep selected
again with changed [selection] settings without sweeping again. All on real run directories."""

from __future__ import annotations

import json
import shutil

import numpy as np
import pytest

pa = pytest.importorskip("pyarrow")
pq = pytest.importorskip("pyarrow.parquet")

from samm.cli import main  # noqa: E402
from samm.io.run import FinishedRun  # noqa: E402
from samm.io.store import RunDirectoryError, RunStore  # noqa: E402
from samm.runs import run_study  # noqa: E402
from samm.study import load_study  # noqa: E402

PRESET = "serial2r-demo"  # 9 designs
CHUNK = 2                 # 5 chunks


def _study(*overrides):
    return load_study(preset=PRESET, overrides=list(overrides))


def _run(study, out, **kw):
    return run_study(study, out, chunk_size=CHUNK, progress=False, **kw)


def _table(path):
    return pq.read_table(path)


def _bytes_of_parts(run):
    return {p.name: p.read_bytes() for p in sorted((run / "parts").iterdir())}


@pytest.fixture(scope="module")
def fresh(tmp_path_factory):
    """A finished run of the study, never touched by the tests (copy it first)."""
    out = tmp_path_factory.mktemp("fresh") / "run"
    _run(_study(), out)
    return out


@pytest.fixture
def run(fresh, tmp_path):
    out = tmp_path / "run"
    shutil.copytree(fresh, out)
    return out


def _manifest(run):
    return json.loads((run / "manifest.json").read_text())


def test_the_manifest_records_each_parts_checksum_and_design_ids(run):
    import hashlib

    m = _manifest(run)
    assert m["n_chunks"] == 5
    assert sorted(m["parts"], key=int) == [str(i) for i in range(5)]
    for i in range(5):
        part = run / "parts" / f"chunk-{i:06d}.parquet"
        data = part.read_bytes()
        entry = m["parts"][str(i)]
        assert entry["sha256"] == hashlib.sha256(data).hexdigest()
        assert entry["bytes"] == len(data)
        ids = _table(part).column("design_id").to_numpy()
        assert entry["rows"] == len(ids)
        if len(ids):
            assert entry["design_ids"] == [int(ids[0]), int(ids[-1])]
            assert CHUNK * i <= ids[0] <= ids[-1] < CHUNK * (i + 1)


def _swap(run, a=1, b=2):
    pa_, pb = (run / "parts" / f"chunk-{i:06d}.parquet" for i in (a, b))
    shutil.copyfile(pa_, pb)  # a part copied over another


def _truncate(run, i=3):
    part = run / "parts" / f"chunk-{i:06d}.parquet"
    data = part.read_bytes()
    part.write_bytes(data[: len(data) // 2])


@pytest.mark.parametrize("damage", [_swap, _truncate])
def test_finalize_refuses_a_damaged_part_naming_it(run, damage):
    study = _study().to_dict()
    store = RunStore.open(run, study=study)
    assert store.redone == ()
    damage(run)
    which = "chunk-000002" if damage is _swap else "chunk-000003"
    with store.lock(), pytest.raises(RunDirectoryError, match=rf"parts/{which}\.parquet of chunk"
                                                              r" \d .*--resume"):
        store.finalize()


def _delete(run, i=3):
    (run / "parts" / f"chunk-{i:06d}.parquet").unlink()  # issue 30: was "damaged, start anew"


def _edit_entry(key, value, i=3):
    def damage(run):  # issue 30: an edited rows made --resume advise "--resume" forever
        m = _manifest(run)
        m["parts"][str(i)][key] = value
        (run / "manifest.json").write_text(json.dumps(m))
    damage.__name__ = f"edit_{key}"
    return damage


_EDIT_ROWS, _EDIT_IDS = _edit_entry("rows", 1), _edit_entry("design_ids", [6, 6])
_MANIFEST_EDITS = (_EDIT_ROWS, _EDIT_IDS)


@pytest.mark.parametrize("damage", [_swap, _truncate, _delete, *_MANIFEST_EDITS],
                         ids=lambda d: d.__name__)
def test_resume_redoes_a_damaged_part_and_gives_the_fresh_tables(fresh, run, damage, capsys):
    damage(run)
    before = _bytes_of_parts(run)
    store = RunStore.open(run, study=_study().to_dict())
    assert store.redone == ((2,) if damage is _swap else (3,))
    assert store.pending() == list(store.redone)
    code = main(["optimize", "--preset", PRESET, "--out", str(run), "--resume",
                 "--chunk-size", str(CHUNK), "--no-progress", "--no-report"])
    err = capsys.readouterr().err
    assert code == 0
    assert (f"warning: the part(s) of chunk(s) {store.redone[0]} in {run} did not match the"
            " manifest (damaged or replaced) and were computed again") in err
    after = _bytes_of_parts(run)
    redone = f"chunk-{store.redone[0]:06d}.parquet"
    assert after == _bytes_of_parts(fresh)  # the damaged part written again, the same bytes
    # the part written again (the same bytes as the part of a manifest edit)
    assert {k for k in after if after[k] != before.get(k)} == (
        set() if damage in _MANIFEST_EDITS else {redone})
    assert _manifest(run)["parts"] == _manifest(fresh)["parts"]
    for name in ("candidates.parquet", "pareto.parquet", "smart.parquet"):
        assert _table(run / name).equals(_table(fresh / name)), name
    ids = _table(run / "candidates.parquet").column("design_id").to_numpy()
    assert np.array_equal(np.unique(ids), np.arange(9))
    summary = json.loads((run / "summary.json").read_text())
    assert summary["resumed_chunks"] == 4
    assert summary["redone_chunks"] == list(store.redone)


def test_an_edited_study_in_the_manifest_is_refused(run):
    m = _manifest(run)
    m["study"]["workspace"]["threshold"] = 0.2  # hash left as it was
    (run / "manifest.json").write_text(json.dumps(m))
    with pytest.raises(RunDirectoryError, match="study does not match its study_hash"):
        RunStore.open(run, study=_study().to_dict())
    with pytest.raises(RunDirectoryError, match="study_hash"):
        FinishedRun(run)
    # Also when the edited study is the one given: the run's rows are not that study's.
    with pytest.raises(RunDirectoryError, match="study does not match its study_hash"):
        RunStore.open(run, study=m["study"])


def test_a_manifest_without_checksums_resumes_and_its_parts_are_checked_by_design_ids(
        fresh, run, capsys):
    m = _manifest(run)
    del m["parts"]  # as an older samm wrote it
    (run / "manifest.json").write_text(json.dumps(m))
    assert FinishedRun(run).manifest["n_chunks"] == 5  # still readable
    assert RunStore.open(run, study=_study().to_dict()).redone == ()
    _swap(run, 0, 4)
    assert RunStore.open(run, study=_study().to_dict()).redone == (4,)
    assert main(["optimize", "--preset", PRESET, "--out", str(run), "--resume",
                 "--chunk-size", str(CHUNK), "--no-progress", "--no-report"]) == 0
    capsys.readouterr()
    for name in ("candidates.parquet", "pareto.parquet", "smart.parquet"):
        assert _table(run / name).equals(_table(fresh / name)), name


def test_a_normal_resume_of_a_finished_run_rewrites_no_part(fresh, run):
    before = _bytes_of_parts(run)
    store = RunStore.open(run, study=_study().to_dict())
    assert store.redone == ()
    assert store.pending() == []
    result = _run(_study(), run, resume=True)
    assert result.summary.to_json()["resumed_chunks"] == 5
    assert result.summary.to_json()["redone_chunks"] == []
    assert _bytes_of_parts(run) == before
    assert _table(run / "smart.parquet").equals(_table(fresh / "smart.parquet"))


# --------------------------------------------------------------------------------------------
# Re-selection of a finished sweep (item 3)
# --------------------------------------------------------------------------------------------

RESELECT = ('selection.method="farthest_point"', "selection.k=3",
            "selection.weights={area=2.0}", 'selection.thresholds={area={min=1.0}}')


def test_a_finished_sweep_is_selected_again_with_changed_selection(run, tmp_path, capsys):
    changed = _study(*RESELECT)
    expected = tmp_path / "expected"
    _run(changed, expected)  # a fresh run with those settings
    before = _bytes_of_parts(run)
    args = ["optimize", "--preset", PRESET, "--out", str(run), "--resume", "--chunk-size",
            str(CHUNK), "--no-progress", "--no-report"]
    for s in RESELECT:
        args += ["--set", s]
    assert main(args) == 0
    capsys.readouterr()
    assert _bytes_of_parts(run) == before  # not swept again
    for name in ("candidates.parquet", "pareto.parquet", "smart.parquet"):
        assert _table(run / name).equals(_table(expected / name)), name
    got = json.loads((run / "summary.json").read_text())
    want = json.loads((expected / "summary.json").read_text())
    assert got["resumed_chunks"] == 5
    for key in ("counts", "selection", "smart", "convergence", "warnings"):
        assert got[key] == want[key], key
    # The run now records the new study (the report and the explorer read it), consistently.
    finished = FinishedRun(run)
    assert finished.manifest["study"] == changed.to_dict()
    assert finished.manifest["study_hash"] == _manifest(expected)["study_hash"]
    # And the old selection can be had back the same way.
    assert main(["optimize", "--preset", PRESET, "--out", str(run), "--resume",
                 "--chunk-size", str(CHUNK), "--no-progress", "--no-report"]) == 0
    capsys.readouterr()
    assert FinishedRun(run).manifest["study"] == _study().to_dict()


def test_a_change_outside_selection_is_still_a_different_study(run, capsys):
    before = _bytes_of_parts(run)
    manifest = (run / "manifest.json").read_bytes()
    code = main(["optimize", "--preset", PRESET, "--out", str(run), "--resume",
                 "--chunk-size", str(CHUNK), "--no-progress", "--no-report",
                 "--set", "selection.k=3", "--set", "workspace.threshold=0.2"])
    err = capsys.readouterr().err
    assert code == 1
    assert "different study (differs in: workspace, selection)" in err
    assert _bytes_of_parts(run) == before
    assert (run / "manifest.json").read_bytes() == manifest


def test_a_run_whose_selection_failed_is_fixed_by_resuming_with_a_changed_selection(
        tmp_path, monkeypatch):
    import samm.runs.finish as finish  # where run_study's selection calls select_sets

    broken = _study("selection.k=4", 'selection.method="farthest_point"')
    fixed = _study("selection.k=3", 'selection.method="farthest_point"')
    expected = tmp_path / "expected"
    _run(fixed, expected)

    real = finish.select_sets

    def failing(*args, **kwargs):
        raise ValueError("the selection failed after the sweep")

    out = tmp_path / "run"
    monkeypatch.setattr(finish, "select_sets", failing)
    with pytest.raises(ValueError, match="failed after the sweep"):
        _run(broken, out)
    monkeypatch.setattr(finish, "select_sets", real)
    assert (out / "candidates.parquet").is_file()  # the sweep is done ...
    assert not (out / "summary.json").exists()     # ... the selection is not
    before = _bytes_of_parts(out)
    result = _run(fixed, out, resume=True)          # not "a different study"
    assert result.summary.to_json()["resumed_chunks"] == 5
    assert _bytes_of_parts(out) == before
    for name in ("candidates.parquet", "pareto.parquet", "smart.parquet"):
        assert _table(out / name).equals(_table(expected / name)), name


def test_an_epsilon_that_would_overflow_the_boxes_is_refused_at_load():
    from samm.errors import ConfigError

    with pytest.raises(ConfigError, match=r"^selection\.eps = 1e-310: must be at least 1e-300"):
        _study('selection.method="epsilon_box"', "selection.eps=1e-310")
    with pytest.raises(ConfigError, match=r"^selection\.eps = \[0\.1, 1e-320, 0\.1, 0\.1\]: "):
        _study('selection.method="epsilon_box"', "selection.eps=[0.1, 1e-320, 0.1, 0.1]")
    assert _study('selection.method="epsilon_box"', "selection.eps=1e-300")


def test_the_store_accepts_a_study_differing_only_in_the_allowed_keys(run):
    old = _study().to_dict()
    new = _study("selection.k=3").to_dict()
    with pytest.raises(RunDirectoryError, match=r"different study \(differs in: selection\)"):
        RunStore.open(run, study=new)
    manifest = (run / "manifest.json").read_bytes()
    store = RunStore.open(run, study=new, may_differ_in=("selection",))
    assert (run / "manifest.json").read_bytes() == manifest  # nothing written before the lock
    assert store.study == old
    with store.lock():
        assert store.study == new
    m = _manifest(run)
    assert m["study"] == new
    from samm.io.store import study_hash

    assert m["study_hash"] == study_hash(new)
    assert m["finished"] == [0, 1, 2, 3, 4]
    with pytest.raises(RunDirectoryError, match=r"differs in: workspace"):
        RunStore.open(run, study={**new, "workspace": {**new["workspace"], "h_step": 0.5}},
                      may_differ_in=("selection",))


def test_an_edited_manifest_columns_is_refused_at_resume_not_at_the_first_write(tmp_path):
    """Issue 30, item 5: an edited manifest's ``columns`` was a ValueError traceback when the
    resumed sweep wrote its first chunk; it is a one-line RunDirectoryError at open."""
    import json

    from samm.io.store import RunDirectoryError
    from samm.runs import run_study
    from samm.study import load_study

    study = load_study(overrides=["workspace.h_step=1.76", "design.q_step=2.2",
                                  "design.r_step=4.4"])
    out = tmp_path / "run"
    run_study(study, out, progress=False)
    manifest = json.loads((out / "manifest.json").read_text("utf-8"))
    manifest["columns"] = list(reversed(manifest["columns"]))
    manifest["finished"] = manifest["finished"][:-1]  # a chunk left to write
    (out / "manifest.json").write_text(json.dumps(manifest), "utf-8")
    with pytest.raises(RunDirectoryError, match=r"manifest\.json's columns are not the ones"):
        run_study(study, out, resume=True, progress=False)
