"""The characteristics registry (samm.workspaces.characteristics): it is the Workspaces fields,
the kernel's row layout, the candidate table's columns and the labels, and nothing lists them
beside it."""

from __future__ import annotations

import re
from dataclasses import fields
from pathlib import Path

import numpy as np
import pytest
from numpy.testing import assert_allclose, assert_array_equal
from scipy import ndimage

import samm
from samm._jit import _kernel_sources
from samm.designs import design_space
from samm.mechanisms.rpr3 import Rpr3
from samm.mechanisms.serial2r import Serial2R
from samm.study import load_study
from samm.sweep import CHARACTERISTICS as TABLE_NAMES
from samm.sweep import candidate_columns, sweep_designs
from samm.workspaces import (
    Workspaces,
    _characterize_kernel,
    _characterize_reference,
    _label_kernel,
)
from samm.workspaces import characteristics as reg
from samm.workspaces.characteristics import (
    AREA,
    CHARACTERISTICS,
    COL,
    COLUMNS,
    DET_J,
    DIMENSIONLESS,
    N_COLUMNS,
    TABLE_CHARACTERISTICS,
    Characteristic,
    Units,
    by_name,
    layer_summaries,
)

SRC = Path(samm.__file__).resolve().parent


def test_every_workspaces_field_is_in_the_registry_and_back():
    names = [f.name for f in fields(Workspaces)]
    assert names == list(COLUMNS)
    assert len(names) == N_COLUMNS == len(CHARACTERISTICS)
    ws = Workspaces(**{name: np.zeros(2) for name in names})
    for c in CHARACTERISTICS:
        assert getattr(ws, c.name).dtype == np.dtype(c.dtype), c.name
    # the dtypes the thesis's counts need: integer counts, an int8 sign, an int32 label
    assert by_name("label").dtype == "int32"
    assert by_name("sign").dtype == "int8"
    assert by_name("area_points").dtype == by_name("perimeter_points").dtype == "int64"
    assert {c.dtype for c in CHARACTERISTICS if c.name not in
            ("label", "sign", "area_points", "perimeter_points")} == {"float64"}


def test_the_workspaces_docstring_documents_every_field_from_the_registry():
    doc = Workspaces.__doc__
    for c in CHARACTERISTICS:
        assert f"    {c.name} : ndarray of shape (k,), {c.dtype}" in doc
    assert "{attributes}" not in doc


def test_column_indices_are_the_registry_order():
    assert COL._fields == COLUMNS
    assert list(COL) == list(range(N_COLUMNS))
    assert COL.area == COLUMNS.index("area")


def _maps(seed: int, n: int = 12):
    rng = np.random.default_rng(seed)
    for _ in range(n):
        shape = tuple(rng.integers(5, 60, size=2))
        field = ndimage.gaussian_filter(rng.standard_normal(shape), rng.uniform(0.8, 3.0))
        values = np.where(np.abs(field) > 0.3 * np.abs(field).max(), field, 0.0)
        yield values, float(rng.uniform(0.1, 2.0)), tuple(rng.uniform(-10, 10, size=2))


def test_kernel_rows_equal_the_reference_by_name():
    """Each column COL.<name> of the kernel's rows is characteristic <name> of the reference."""
    seen = 0
    for values, step, origin in _maps(20240611):
        labels, signs = _label_kernel(values)
        if len(signs) == 0:
            continue
        rows = _characterize_kernel(values, labels, signs, step, *origin)
        ref = _characterize_reference(values, labels, signs, step=step, origin=origin)
        assert rows.shape == (len(signs), N_COLUMNS)
        scale = abs(origin[0]) + abs(origin[1]) + step * max(values.shape)
        for c in CHARACTERISTICS:
            got = rows[:, getattr(COL, c.name)]
            want = getattr(ref, c.name)
            if c.is_integer:
                assert_array_equal(got, want, err_msg=c.name)
            else:
                assert_allclose(got, want, rtol=1e-12, atol=1e-12 * scale, err_msg=c.name)
        seen += len(signs)
    assert seen > 50


def test_no_literal_row_index_in_the_kernels():
    text = (SRC / "workspaces" / "_kernels.py").read_text()
    assert not re.search(r"rows\[r, \d+\]", text)
    assert "rows[r, COL.area]" in text


def test_the_candidate_table_follows_the_registry():
    assert tuple(c.name for c in TABLE_CHARACTERISTICS) == TABLE_NAMES
    assert "label" not in TABLE_NAMES  # a candidate's `workspace` ranks it instead
    assert candidate_columns()[-len(TABLE_NAMES):] == list(TABLE_NAMES)
    study = load_study(overrides=["workspace.h_step=0.8"])
    space = design_space(study)
    cols = sweep_designs(space, 0, 40, study.workspace)
    assert len(cols["design_id"]) > 0
    for c in TABLE_CHARACTERISTICS:
        assert cols[c.name].dtype == np.dtype(c.table_dtype), c.name
    # the sweep's rows are the one-design characterization's, by name
    d = int(cols["design_id"][0])
    from samm.analysis.evaluation import evaluate

    ws = evaluate(space.mechanism(d), study.workspace).workspaces
    rows = np.flatnonzero(cols["design_id"] == d)
    for c in TABLE_CHARACTERISTICS:
        assert_allclose(cols[c.name][rows], getattr(ws, c.name), rtol=1e-12, atol=1e-12,
                        err_msg=c.name)


def test_the_cache_stamp_covers_the_registry():
    sources = {p.name for p in _kernel_sources(SRC)}
    assert "characteristics.py" in sources
    assert "_kernels.py" in sources  # workspaces/_kernels.py (and the other kernel modules)


def test_units_of_the_3rpr_and_of_the_serial_arm():
    rpr3 = Units("mm", Rpr3.det_j_length_power)
    arm = Units("mm", Serial2R.det_j_length_power)
    assert (rpr3.of("area"), rpr3.of("mean"), rpr3.of("std"), rpr3.of("centroid_x")) == (
        "mm²", "mm", "mm", "mm")
    assert (arm.of("mean"), arm.det_j) == ("mm²", "mm²")
    assert rpr3.of("area_points") == rpr3.of("perimeter_points") == "pts"
    assert rpr3.of("compactness") == rpr3.of("sign") == ""
    assert rpr3.of("base_q_x") == ""  # not a characteristic: no unit from here
    assert rpr3.label("area", "max") == "area λ·s² (mm²; higher is better)"
    assert rpr3.label("compactness", "min") == "compactness ζ = ρ²/λ (lower is better)"
    assert Units("in").label("mean") == "mean |ω| (in)"
    assert rpr3.header("area") == "area (mm²)"
    assert rpr3.header("area_points") == "area pts"
    assert Units.of_study(load_study()) == Units("in", 1)


def test_table_description_and_metadata():
    units = Units("m", 1)
    table = units.table()
    assert list(table) == list(COLUMNS)
    assert table["area"]["unit"] == "m²"
    assert table["area"]["axis_label"] == "area λ·s² (m²)"
    assert table["perimeter_points"]["dimension"] == "count"
    assert table["mean"]["dimension"] == "det J"
    assert table["compactness"]["symbol"] == "ζ"
    assert units.column_units(["design_id", "area", "final_mean", "ratio_area"]) == {
        "area": "m²", "final_mean": "m"}
    meta = units.table_metadata(["design_id", "area"])
    assert meta["samm.unit"] == "m"
    assert meta["samm.units"] == '{"area": "m²"}'


def test_dimensions():
    assert AREA.unit("in", 1) == "in²"
    assert DET_J.unit("mm", 2) == "mm²"
    assert DET_J.length_power(1) == 1
    assert DIMENSIONLESS.unit("in", 1) == ""
    assert (AREA.describe(), DET_J.describe(), DIMENSIONLESS.describe()) == (
        "length^2", "det J", "dimensionless")


def test_a_layer_is_a_few_registry_entries():
    entries = layer_summaries("inv_cond", quantity="1/κ", dimension=DIMENSIONLESS,
                              stats=("min", "mean", "std"))
    assert [c.name for c in entries] == ["inv_cond_min", "inv_cond_mean", "inv_cond_std"]
    assert all(c.dtype == "float64" and c.dimension == DIMENSIONLESS for c in entries)
    assert entries[1].label == "mean 1/κ"
    # det J's own summaries are such entries, under their historical names
    assert [c.name for c in CHARACTERISTICS if c.dimension == DET_J] == ["mean", "std", "median"]
    assert by_name("std").label == "std of |ω|"
    with pytest.raises(ValueError, match="'mode' is not one of"):
        layer_summaries("x", quantity="x", dimension=DIMENSIONLESS, stats=("mode",))


def test_bad_entries_are_refused():
    with pytest.raises(ValueError, match="dtype = 'float32'"):
        Characteristic("x", "float32", DIMENSIONLESS, "", "x", "x", "x")
    with pytest.raises(ValueError, match="at most 9"):
        Characteristic("x", "float64", DIMENSIONLESS, "", "x", "much too long", "x")
    with pytest.raises(KeyError, match="unknown characteristic 'nope'"):
        by_name("nope")


def test_nothing_else_lists_the_labels():
    """The labels live in the registry only: not in the report, the CLI or the explorer's page."""
    labels = [c.label for c in CHARACTERISTICS
              if c.symbol or "|ω|" in c.label or c.name == "inscribed_radius"]
    assert "compactness ζ = ρ²/λ" in labels
    for path in (SRC / "report" / "_format.py", SRC / "report" / "html.py",
                 *sorted((SRC / "cli").glob("*.py")),
                 SRC / "explorer" / "static" / "app.js", SRC / "explorer" / "server.py"):
        text = path.read_text("utf-8")
        for label in labels:
            assert label not in text, (path.name, label)
    js = (SRC / "explorer" / "static" / "app.js").read_text("utf-8")
    assert not re.search(r"\b(LABELS|SHORT)\b", js)
    assert reg.__kernel_constants__ is True


def test_the_printed_tables_take_their_columns_from_the_registry():
    """samm evaluate's and samm optimize's tables: their columns, in registry order, with the
    formats the registry gives (derived from the dtype where an entry states none)."""
    from samm.workspaces.characteristics import table_columns

    got = [(c.name, c.cell_format) for c in table_columns("workspaces", ["conditioning"])]
    assert got == [("sign", "+d"), ("area_points", "d"), ("area", ".4g"),
                   ("perimeter_points", "d"), ("compactness", ".4g"), ("mean", ".4g"),
                   ("std", ".4g"), ("median", ".4g"), ("inscribed_radius", ".4g"),
                   ("conditioning_min", ".4g"), ("conditioning_mean", ".4g")]
    got = [(c.name, c.rank_cell_format) for c in table_columns("ranked", ["force"])]
    assert got == [("area", "8.3f"), ("compactness", "8.3f"), ("mean", "7.4f"),
                   ("std", "7.4f"), ("force_min", "7.4f"), ("force_mean", "7.4f"),
                   ("force_p05", "7.4f")]
    with pytest.raises(ValueError, match="table = 'nope'"):
        table_columns("nope")
    with pytest.raises(ValueError, match="tables = \\('nope',\\)"):
        Characteristic("x", "float64", DIMENSIONLESS, "", "x", "x", "x", tables=("nope",))
