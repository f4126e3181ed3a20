"""The command line's numbers read right (issue 33, items 4 and 5): the tables of ``evaluate``
and ``optimize`` to 4 significant digits for their size (format_quantity: ``17,540`` mm², never
``1.754e+04``; ``5.787e-04`` m², never ``0.0006``), lengths with their unit in ``ik``, the
``total`` of ``optimize`` counting its report, and a second run into one ``--out`` told how to
go on."""

from __future__ import annotations

import json
import re

import pytest

from samm._units import format_quantity
from samm.cli import main
from samm.study import load_study, study_to_toml


def _table(text: str, head: str) -> tuple[list[str], list[list[str]]]:
    """The headers (split on two spaces or more) and rows of the table under line ``head``."""
    lines = text.splitlines()
    i = next(n for n, line in enumerate(lines) if line.startswith(head))
    heads = re.split(r"\s{2,}", lines[i + 1].strip())
    rows = []
    for line in lines[i + 2:]:
        if not line.startswith("  ") or not line.strip():
            break
        rows.append(line.split())
    return heads, rows


@pytest.fixture
def mm_study(tmp_path):
    """The desktop pantograph in millimetres (its areas are tens of thousands of mm²)."""
    path = tmp_path / "desktop-mm.toml"
    path.write_text(study_to_toml(load_study(preset="desktop-pantograph").to_unit("mm")),
                    encoding="utf-8")
    return path


def test_evaluate_prints_significant_digits_in_every_unit(capsys, mm_study):
    for argv, unit in ((["--preset", "desktop-pantograph"], "m"), ([str(mm_study)], "mm")):
        assert main(["evaluate", *argv, "--json"]) == 0
        payload = json.loads(capsys.readouterr().out)
        assert main(["evaluate", *argv]) == 0
        text = capsys.readouterr().out
        heads, rows = _table(text, "1 workspace(s)")
        assert f"area ({unit}²)" in heads
        w = payload["workspaces"][0]
        cells = dict(zip(heads[1:], rows[0][1:], strict=True))  # after "#"
        assert cells[f"area ({unit}²)"] == format_quantity(w["area"])
        assert cells[f"std ({unit}²)"] == format_quantity(w["std"])
        assert cells["area pts"] == str(w["area_points"])  # a count, whole
        assert "e+0" not in text  # no 1.754e+04
    assert cells["area (mm²)"] == "17,540"  # the m study's 0.01754 m²


def test_optimize_ranked_table_and_total(capsys, tmp_path, mm_study):
    out = tmp_path / "run"
    assert main(["optimize", str(mm_study), "--out", str(out), "--no-progress"]) == 0
    text = capsys.readouterr().out
    heads, rows = _table(text, "ranked designs")
    head = " ".join(heads).split()  # rank score design area (mm²) compact mean (mm²) std ...
    assert head[:10] == ["rank", "score", "design", "area", "(mm²)", "compact", "mean", "(mm²)",
                         "std", "(mm²)"]
    summary = json.loads((out / "summary.json").read_text())
    first = summary["smart"][0]
    assert rows[0][3] == format_quantity(first["final_area"])  # 23,290: not 23290.000
    assert rows[0][5] == format_quantity(first["final_mean"])
    assert rows[0][6] == format_quantity(first["final_std"])
    assert "," in rows[0][3]
    line = next(t for t in text.splitlines() if t.startswith("time: "))
    m = re.search(r"report ([\d.]+) s, total ([\d.]+) s \(the command since it started, its"
                  r" report included; of which", line)
    assert m, line
    report_s, total_s = float(m[1]), float(m[2])
    run = summary["timings"]
    assert report_s > 0
    assert total_s >= run["total_s"] + report_s  # the run, its report and what came before
    # a second run into the same --out: told how to go on
    code = main(["optimize", str(mm_study), "--out", str(out), "--no-progress", "--no-report"])
    err = capsys.readouterr().err
    assert code != 0
    assert "holds a run already: add --resume to continue it" in err
    assert "or give another --out for a new run" in err


def test_ik_and_fk_state_the_unit_of_lengths(capsys):
    assert main(["ik", "--pose", "5", "3", "30"]) == 0
    text = capsys.readouterr().out
    assert "pose x=5 in, y=3 in, phi=30 deg" in text
    assert re.search(r"d1 = [\d.]+ in", text)
    assert main(["fk", "--lengths", "5", "5", "5"]) == 0
    text = capsys.readouterr().out
    assert re.search(r"x \(in\)\s+y \(in\)\s+phi \(deg\)", text)
    assert main(["ik", "--preset", "desktop-pantograph", "--pose", "0.01", "0.08"]) == 0
    assert "pose x=0.01 m, y=0.08 m" in capsys.readouterr().out
