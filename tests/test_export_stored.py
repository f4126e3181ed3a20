"""The kept designs' final evaluations a run stores (RUN/final/design-ID.npz), and the export
that reads them instead of mapping the design again (issue 29's last target, issue 32).

Oracles: a fresh :func:`samm.analysis.evaluation.evaluate` of the design at the final step
(every array bit for bit), and the export of the same design with the stored file removed
(every file's bytes, but the DXF's and PDF's creation stamps).
"""

from __future__ import annotations

import json
from dataclasses import fields

import numpy as np
import pyarrow.parquet as pq
import pytest

from samm.analysis import stored
from samm.analysis.evaluation import evaluate
from samm.designs import design_space
from samm.exports import export_files
from samm.runs import run_study
from samm.study import load_study
from samm.workspaces import Workspaces

SMALL = {"harris2010": ["workspace.h_step=0.8", "workspace.final_h_step=0.4",
                        "design.q_step=2.2", "design.r_step=4.4"],
         "rrr3-demo": ["workspace.h_step=2.0", "workspace.final_h_step=1.0"]}


@pytest.fixture(scope="module", params=sorted(SMALL))
def run(request, tmp_path_factory):
    study = load_study(preset=request.param, overrides=SMALL[request.param])
    out = tmp_path_factory.mktemp("stored") / request.param
    run_study(study, out, progress=False)
    kept = sorted({int(d) for d in pq.read_table(out / "smart.parquet")
                   .column("design_id").to_pylist()})
    return study, out, kept, request.param


def _assert_same_evaluation(a, b):
    np.testing.assert_array_equal(a.labels, b.labels)
    assert a.labels.dtype == b.labels.dtype
    for name in ("values", "xs", "ys", "phis"):
        x, y = getattr(a.map, name), getattr(b.map, name)
        assert x.dtype == y.dtype
        np.testing.assert_array_equal(x, y)
    assert (a.map.step, a.map.threshold, a.map.origin) == (b.map.step, b.map.threshold,
                                                         b.map.origin)
    assert list(a.map.layers) == list(b.map.layers)
    for name in a.map.layers:
        np.testing.assert_array_equal(a.map.layers[name], b.map.layers[name])
    for f in fields(Workspaces):
        x, y = getattr(a.workspaces, f.name), getattr(b.workspaces, f.name)
        assert x.dtype == y.dtype, f.name
        np.testing.assert_array_equal(x, y, err_msg=f.name)
    assert list(a.layer_characteristics) == list(b.layer_characteristics)
    for name in a.layer_characteristics:
        np.testing.assert_array_equal(a.layer_characteristics[name],
                                      b.layer_characteristics[name])


def test_the_run_stores_every_kept_designs_final_evaluation(run):
    study, out, kept, _ = run
    assert sorted(p.name for p in (out / "final").iterdir()) == sorted(
        f"design-{d}.npz" for d in kept)
    space = design_space(study)
    step = study.workspace.final_h_step
    for d in kept[:3]:
        mech = space.mechanism(d)
        ev = stored.load_evaluation(stored.evaluation_path(out, d), mech, study.workspace, step)
        assert ev is not None
        _assert_same_evaluation(ev, evaluate(mech, study.workspace, step=step))


def test_a_stored_evaluation_of_other_settings_or_geometry_is_not_used(run, tmp_path):
    study, out, kept, preset = run
    space = design_space(study)
    d = kept[0]
    path = stored.evaluation_path(out, d)
    mech, other = space.mechanism(d), space.mechanism(kept[-1] if kept[-1] != d else d + 1)
    step = study.workspace.final_h_step
    assert stored.load_evaluation(path, mech, study.workspace, step) is not None
    assert stored.load_evaluation(path, mech, study.workspace, step / 2) is None
    assert stored.load_evaluation(path, other, study.workspace, step) is None
    changed = load_study(preset=preset, overrides=[*SMALL[preset],
                                                   "workspace.threshold=0.123"]).workspace
    assert stored.load_evaluation(path, mech, changed, step) is None
    assert stored.load_evaluation(tmp_path / "missing.npz", mech, study.workspace,
                                  step) is None
    broken = tmp_path / "broken.npz"
    broken.write_bytes(b"not an npz")
    assert stored.load_evaluation(broken, mech, study.workspace, step) is None


def test_the_export_reads_the_stored_map_and_writes_the_same_files(run, monkeypatch):
    _, out, kept, _ = run
    d = kept[0]

    def no_remap(*args, **kwargs):
        raise AssertionError("the export mapped a design the run stored")

    with monkeypatch.context() as m:
        m.setattr("samm.analysis.evaluation.evaluate", no_remap)
        sheet_a, files_a = export_files(out, d, code="c")
    # the oracle: the same export with the stored file moved away, so it maps the design
    path = stored.evaluation_path(out, d)
    aside = path.with_suffix(".aside")
    path.rename(aside)
    try:
        sheet_b, files_b = export_files(out, d, code="c")
    finally:
        aside.rename(path)
    assert json.dumps(sheet_a, sort_keys=True) == json.dumps(sheet_b, sort_keys=True)
    assert set(files_a) == set(files_b)
    for kind, (name, data) in files_a.items():
        assert name == files_b[kind][0]
        if kind in ("dxf", "pdf"):  # creation stamps and ezdxf's GUIDs differ per call
            continue
        assert data == files_b[kind][1], kind


def test_run_table_columns_are_what_to_numpy_gives():
    """FinishedRun.table's columns (samm.io._arrow.to_numpy) against pyarrow's to_numpy, the
    oracle: dtype, values and writeability, for null-free, null-holding, sliced and chunked
    columns of every type a run table holds."""
    import pyarrow as pa

    from samm.io._arrow import to_numpy as column_numpy

    rng = np.random.default_rng(5)
    x = rng.normal(size=50)
    columns = [pa.chunked_array([pa.array(x)]), pa.chunked_array([pa.array(x)[7:31]]),
               pa.chunked_array([pa.array(x[:20]), pa.array(x[20:])]),
               pa.chunked_array([pa.array([1.0, None, 3.0])]),
               pa.chunked_array([pa.array(np.arange(9, dtype=np.int64))[2:]]),
               pa.chunked_array([pa.array([1, None, 3], type=pa.int64())]),
               pa.chunked_array([pa.array(np.arange(4, dtype=np.int32))]),
               pa.chunked_array([pa.array(x.astype(np.float32))]),
               pa.chunked_array([pa.array([True, False, True])[1:]]),
               pa.chunked_array([pa.array([True, None])]),
               pa.chunked_array([pa.array(["a", "bc", ""])]),
               pa.chunked_array([pa.array(["a", None])])]
    for col in columns:
        got, want = column_numpy(col), col.to_numpy()
        assert got.dtype == want.dtype, col.type
        assert got.flags.writeable == want.flags.writeable, col.type
        if want.dtype == object:
            assert list(got) == list(want)
        else:
            np.testing.assert_array_equal(got, want)
