"""A study converted to another length unit (samm.study.convert_study, Study.to_unit,
``samm preset show NAME --unit UNIT``): every length-carrying key scaled by its power of the
exact factor, the converted TOML re-loading to the same study, the way back giving the
original, and a converted run giving the same designs (ids, workspaces, ranks) with every
characteristic scaled by its dimension."""

from __future__ import annotations

import json
import math
import tomllib

import numpy as np
import pytest

from samm.cli import main
from samm.errors import ConfigError
from samm.study import (
    convert_study,
    load_study,
    preset_names,
    preset_text,
    study_from_tables,
    study_to_toml,
)
from samm.study.convert import length_factor, scale_length
from samm.workspaces.characteristics import by_name

IN_MM = 25.4  # the oracle: the inch is 25.4 mm by definition


def _close(a, b, rel=1e-12, path=""):
    """``a`` and ``b`` equal, numbers to ``rel`` (recursively through dicts and lists)."""
    if isinstance(a, dict) or isinstance(b, dict):
        assert isinstance(a, dict), path
        assert isinstance(b, dict), path
        assert set(a) == set(b), f"{path}: {sorted(a)} != {sorted(b)}"
        for key in a:
            _close(a[key], b[key], rel, f"{path}.{key}")
    elif isinstance(a, list | tuple) and isinstance(b, list | tuple):
        assert len(a) == len(b), path
        for i, (x, y) in enumerate(zip(a, b, strict=True)):
            _close(x, y, rel, f"{path}[{i}]")
    elif isinstance(a, float | int) and not isinstance(a, bool) and isinstance(b, float | int):
        assert a == pytest.approx(b, rel=rel, abs=0), f"{path}: {a!r} != {b!r}"
    else:
        assert a == b, f"{path}: {a!r} != {b!r}"


def _resolved(study) -> dict:
    """What a study means, as numbers: each table resolved (defaults filled in, one value per
    objective, the actuators' joint-side limits, 1 where none is given), so that two ways of
    writing one study compare equal."""
    s = study.selection
    act = study.actuators
    limits = (act.pairs() if act is not None else
              [[-v, v] for v in ((study.workspace.actuator_limit or 1.0),)
               * len(study.mechanism.actuators)])
    return {
        "unit": study.unit,
        "mechanism": study.mechanism.to_table(),
        "workspace": {k: v for k, v in study.workspace.to_table().items()
                      if k != "actuator_limit"},
        "limits": limits,
        "haptics": {k: act.per_actuator(k) if act is not None else None
                    for k in ("encoder_cpr", "rotor_inertia", "torque_constant", "current_step")},
        "links": study.links.to_table() if study.links is not None else None,
        "build": study.build.to_table() if study.build is not None else None,
        "design": {"space": study.design.space, "options": study.design.options,
                   "vary": study.design.vary, "bounds": study.search.bounds,
                   "constraints": study.search.constraints},
        "selection": {**{k: v for k, v in s.to_table().items()
                         if k not in ("delta_t", "delta_r", "eps")},
                      **{k: list(s.per_objective(k)) for k in ("delta_t", "delta_r", "eps")}},
    }


# ----------------------------------------------------------------------------------------------
# The factor and one value
# ----------------------------------------------------------------------------------------------
def test_the_factor_is_exact_and_one_value_is_rounded_once():
    assert float(length_factor("in", "mm")) == IN_MM
    assert float(length_factor("m", "mm")) == 1000.0
    assert float(length_factor("in", "m")) == 0.0254
    assert length_factor("in", "cm") * length_factor("cm", "in") == 1
    k = length_factor("in", "mm")
    assert scale_length(0.6, k) == 15.24  # the decimal a person writes, not 15.239999999999998
    assert scale_length(17.28, k, 2) == 11148.3648
    assert scale_length(0.1, k, -1) == pytest.approx(0.1 / IN_MM, rel=1e-15)
    assert scale_length([1.0, [2.0, -3.0]], k) == [25.4, [50.8, -76.2]]
    assert scale_length("up", k) == "up"
    assert scale_length(True, k) is True
    assert scale_length(5.0, k, 0) == 5.0
    rng = np.random.default_rng(7)
    for x in rng.uniform(1e-6, 1e6, 200).tolist():
        for a, b in (("in", "mm"), ("m", "mm"), ("mm", "cm"), ("in", "m")):
            for p in (-1, 1, 2):
                there = scale_length(x, length_factor(a, b), p)
                assert there == pytest.approx(x * float(length_factor(a, b)) ** p, rel=1e-15)
                assert scale_length(there, length_factor(b, a), p) == pytest.approx(x, rel=1e-15)


# ----------------------------------------------------------------------------------------------
# Every key that carries a length, against hand-written values
# ----------------------------------------------------------------------------------------------
_RRR3 = {
    "name": "every-length", "unit": "in",
    "mechanism": {"type": "rrr3", "base_radius": 6.0, "plate_radius": 1.1547005383792515,
                  "l1": 4.0, "l2": 4.0, "working_mode": "+++", "assembly_mode": "-",
                  "min_transmission": 0.1, "q1_limits": [-170.0, 170.0]},
    "workspace": {"h_step": 0.6, "final_h_step": 0.3, "phi_min": -14.9, "phi_max": 15.1,
                  "phi_step": 1.0, "threshold": 0.1, "characteristic_length": 1.5,
                  "layers": ["conditioning", "torque", "wrench", "resolution", "inertia",
                             "force_resolution"],
                  "required_force": 2.0, "required_torque": 3.0},
    "actuators": {"limit": [[-2.0, 4.0], [-3.0, 1.0], [-5.0, 5.0]], "transmission": 2.0,
                  "encoder_cpr": 4096, "rotor_inertia": [1e-5, 2e-5, 0.0],
                  "torque_constant": 0.03, "current_step": 0.001},
    "links": {"mass_per_length": 0.1, "handle_mass": 0.02},
    "build": {"joint_diameter": 0.87, "link_width": 0.5},
    "design": {"strategy": "nsga2", "evaluations": 200, "population": 20, "seed": 3,
               "bounds": {"base_radius": [4.0, 8.0], "l1": [3.0, 5.0]},
               "constraints": {"workspace_disc": 0.5, "workspace_rect": [1.0, 2.0]}},
    "selection": {"thresholds": {"area": {"min": 2.0}, "mean": {"min": 0.2, "max": 3.0},
                                 "inscribed_radius": {"min": 0.25}, "torque_min": {"min": 0.1},
                                 "area_points": {"min": 3}, "conditioning_min": {"min": 0.1},
                                 "force_resolution_max": {"max": 0.5},
                                 "inertia_min": {"min": 0.001},
                                 "resolution_max": {"max": 0.01}},
                  "objectives": ["area:max", "compactness:min", "mean:max", "torque_min:max"],
                  "normalize": False, "delta_t": 0.0245, "delta_r": [10.0, 10.0, 1.0, 2.0],
                  "method": "smart"},
}


def test_every_length_carrying_key_is_scaled_by_its_power():
    study = study_from_tables(_RRR3)
    mm = convert_study(study, "mm")
    k = IN_MM
    t = mm.to_dict()
    assert t["unit"] == "mm"
    assert t["name"] == "every-length"
    m = t["mechanism"]
    assert (m["base_radius"], m["l1"], m["l2"]) == pytest.approx((6 * k, 4 * k, 4 * k))
    assert m["plate_radius"] == pytest.approx(1.1547005383792515 * k, rel=1e-15)
    assert (m["min_transmission"], m["q1_limits"]) == (0.1, [-170.0, 170.0])  # untouched
    w = t["workspace"]
    assert (w["h_step"], w["final_h_step"], w["characteristic_length"]) == pytest.approx(
        (0.6 * k, 0.3 * k, 1.5 * k))
    assert w["threshold"] == pytest.approx(0.1 * k)  # the 3-RRR's omega is a length
    assert (w["required_force"], w["required_torque"]) == pytest.approx((2.0, 3.0 * k))
    assert (w["phi_min"], w["phi_max"], w["phi_step"]) == (-14.9, 15.1, 1.0)
    a = t["actuators"]  # revolute: N·length, N·length/A, kg·length²; counts per revolution
    _close(a["limit"], [[-2 * k, 4 * k], [-3 * k, 1 * k], [-5 * k, 5 * k]], rel=1e-15)
    assert a["torque_constant"] == pytest.approx(0.03 * k)
    _close(a["rotor_inertia"], [1e-5 * k * k, 2e-5 * k * k, 0.0], rel=1e-15)
    assert (a["encoder_cpr"], a["current_step"], a["transmission"]) == (4096, 0.001, 2.0)
    assert t["links"] == pytest.approx({"mass_per_length": 0.1 / k, "handle_mass": 0.02})
    assert t["build"] == pytest.approx({"joint_diameter": 0.87 * k, "link_width": 0.5 * k})
    d = t["design"]
    _close(d["bounds"], {"base_radius": [4 * k, 8 * k], "l1": [3 * k, 5 * k]}, rel=1e-15)
    _close(d["constraints"], {"workspace_disc": 0.5 * k, "workspace_rect": [k, 2 * k]},
           rel=1e-15)
    assert (d["evaluations"], d["population"], d["seed"]) == (200, 20, 3)
    s = t["selection"]
    _close(s["thresholds"], {"area": {"min": 2 * k * k},
                             "mean": {"min": 0.2 * k, "max": 3 * k},
                             "inscribed_radius": {"min": 0.25 * k},
                             "torque_min": {"min": 0.1 * k},  # N·length
                             "area_points": {"min": 3}, "conditioning_min": {"min": 0.1},
                             "force_resolution_max": {"max": 0.5},  # N
                             "inertia_min": {"min": 0.001},  # kg
                             "resolution_max": {"max": 0.01 * k}}, rel=1e-15)
    # normalize = false: the deltas are in the objectives' units (area², -, length, N·length)
    _close(s["delta_t"], [0.0245 * k * k, 0.0245, 0.0245 * k, 0.0245 * k], rel=1e-15)
    _close(s["delta_r"], [10 * k * k, 10.0, 1.0 * k, 2.0 * k], rel=1e-15)
    assert mm.workspace.rectangle == pytest.approx((k, 2 * k))


def test_prismatic_actuators_and_a_named_space_and_the_implied_limit():
    # The 3-RPR: prismatic legs (N, kg; counts per length unit), the thesis space's options
    # left at their defaults (stated in the new unit), no limit given (1 N: stays 1 N).
    study = load_study(overrides=["actuators.encoder_cpr=100", "actuators.rotor_inertia=0.5",
                                  "actuators.torque_constant=2.0", "actuators.limit=[3, 4, 5]",
                                  "workspace.layers=['resolution']"])
    assert "q_step" in study.design.options
    mm = study.to_unit("mm").to_dict()
    assert mm["actuators"]["limit"] == [3, 4, 5]
    assert mm["actuators"]["encoder_cpr"] == pytest.approx(100 / IN_MM)
    assert (mm["actuators"]["rotor_inertia"], mm["actuators"]["torque_constant"]) == (0.5, 2.0)
    assert (mm["design"]["q_step"], mm["design"]["r_step"]) == pytest.approx(
        (1.1 * IN_MM, 2.2 * IN_MM))
    thesis = load_study(preset="harris2010")
    assert "actuators" not in thesis.to_unit("m").to_dict()  # prismatic: 1 N in any unit
    # Revolute actuators with no limit: 1 N·in is 25.4 N·mm, stated.
    arm = load_study(preset="serial2r-demo").to_unit("mm")
    assert arm.actuators.symmetric() == (IN_MM, IN_MM)
    # A deprecated workspace.actuator_limit is written as [actuators] limit.
    old = load_study(preset="serial2r-demo", overrides=["workspace.actuator_limit=2.0"])
    assert old.to_unit("mm").to_dict()["actuators"] == {"limit": 2 * IN_MM}


def test_a_unit_that_is_no_study_unit_is_named():
    study = load_study(preset="serial2r-demo")
    for bad in ("inch", "", "MM", 25.4, None):
        with pytest.raises(ConfigError, match=r"^unit = .*must be one of in, mm, cm, m") as e:
            convert_study(study, bad)
        assert e.value.value == bad
    with pytest.raises(ConfigError, match="unit = 'ft'"):
        study.to_unit("ft")
    assert study.to_unit("in") is study


@pytest.mark.parametrize("preset", preset_names())
def test_every_preset_converts_reloads_and_comes_back(preset):
    study = load_study(preset=preset)
    for unit in ("in", "mm", "cm", "m"):
        converted = study.to_unit(unit)
        # the TOML written re-loads to the API's conversion
        again = study_from_tables(tomllib.loads(study_to_toml(converted)))
        assert again.to_dict() == converted.to_dict()
        assert _resolved(again) == _resolved(converted)
        # and the way back is the original, to 1e-12 (each step rounded once)
        back = converted.to_unit(study.unit)
        _close(_resolved(back), _resolved(study), rel=1e-12, path=f"{preset} via {unit}")
        if unit != study.unit:
            k = float(length_factor(study.unit, unit))
            assert converted.workspace.h_step == pytest.approx(study.workspace.h_step * k)
            p = study.mechanism.det_j_length_power
            assert converted.workspace.threshold == pytest.approx(study.workspace.threshold
                                                                  * k ** p)


def test_preset_show_unit_prints_the_converted_study(capsys):
    assert main(["preset", "show", "harris2010", "--unit", "mm"]) == 0
    text = capsys.readouterr().out
    assert text.startswith("# The preset harris2010, converted by samm from in to mm")
    printed = study_from_tables(tomllib.loads(text))
    assert printed.to_dict() == load_study(preset="harris2010").to_unit("mm").to_dict()
    assert printed.selection.thresholds[0].lo == pytest.approx(17.28 * IN_MM ** 2)
    # its own unit: the preset's text as it is, comments and all
    assert main(["preset", "show", "harris2010", "--unit", "in"]) == 0
    assert capsys.readouterr().out == preset_text("harris2010")
    assert main(["preset", "show", "harris2010", "--unit", "inch"]) == 2
    assert "invalid choice: 'inch'" in capsys.readouterr().err


# ----------------------------------------------------------------------------------------------
# A converted run gives the same designs
# ----------------------------------------------------------------------------------------------
def _power(study, name: str) -> int:
    """The length power of a candidate column: a design variable's or a characteristic's."""
    cls = type(study.mechanism)
    if name in cls.variable_names():
        return 1 if cls.variable(name).dimension == "length" else 0
    return by_name(name).dimension.length_power(study.mechanism.det_j_length_power)


def _column_power(study, col: str) -> int:
    """The length power of a column of a run's tables."""
    if col in ("design_id", "workspace", "rank", "score", "pareto_at_final",
               "passes_thresholds_at_final", "buildable_at_final") \
            or col.startswith(("ratio_", "change_")):
        return 0  # ids, ranks, flags, ratios to the best and relative changes
    if col == "pivot_spacing":  # the [build] check's smallest distance between two pivots
        return 1
    return _power(study, col.removeprefix("final_"))


def _optimize(capsys, tmp_path, name, *argv):
    out = tmp_path / name
    assert main(["optimize", *argv, "--out", str(out), "--no-report", "--no-progress",
                 "--json"]) == 0
    return json.loads(capsys.readouterr().out), out


def _same_run(study, k, a, b):
    """Runs ``a`` and ``b`` (summary, directory) of ``study`` and of it converted by ``k``."""
    import pyarrow.parquet as pq

    (sa, da), (sb, db) = a, b
    assert sa["counts"] == sb["counts"]
    assert len(sa["smart"]) == len(sb["smart"]) > 0
    for ra, rb in zip(sa["smart"], sb["smart"], strict=True):
        assert (ra["rank"], ra["design_id"], ra["workspace"]) == \
            (rb["rank"], rb["design_id"], rb["workspace"])
        if ra["score"] is None:  # not scored: unbuildable, or vanished, at the final step
            assert rb["score"] is None
        else:
            assert rb["score"] == pytest.approx(ra["score"], rel=1e-9)
        for key, value in ra.items():
            if key in ("rank", "design_id", "workspace", "score"):
                continue
            name = key.removeprefix("final_")
            p = _power(study, name)
            atol = 1e-12 * (1000 * study.workspace.h_step * k) ** p if p else 1e-12
            assert rb[key] == pytest.approx(value * k ** p, rel=1e-9, abs=atol), key
    for table in ("candidates", "pareto", "smart"):
        ta, tb = (pq.read_table(d / f"{table}.parquet").to_pydict() for d in (da, db))
        assert list(ta) == list(tb)
        for col in ta:
            x, y = np.asarray(ta[col], dtype=float), np.asarray(tb[col], dtype=float)
            p = _column_power(study, col)
            # a value that is 0 in one unit (a centroid on the axis) is rounding in the other:
            # an absolute tolerance for a length of 1000 handle steps
            atol = 1e-12 * (1000 * study.workspace.h_step * k) ** p if p else 1e-12
            np.testing.assert_allclose(y, x * k ** p, rtol=1e-9, atol=atol,
                                       err_msg=f"{table}.{col}")


@pytest.mark.parametrize(("preset", "unit", "tiny"), [
    # in -> mm. Not the preset's own a2 range: it holds mirror designs (a1, a2) = (1, 1.5) and
    # (1.5, 1) whose workspaces are the same ring, a tie that rounding breaks either way (the
    # test below runs the preset itself and compares what a tie leaves alone).
    ("serial2r-demo", "mm", ["design.vary={a1 = {start = 1.0, stop = 2.0, step = 0.5},"
                             " a2 = {start = 0.5, stop = 1.25, step = 0.25}}"]),
    # m -> mm: a named space, a layer, [build]. Not the preset's handle_y_min = 0: it lies on
    # a row of the handle grid, which rounding puts at -6.9e-18 m in metres (the row is left
    # out) and at 0 exactly in mm (kept): a sample on a boundary is decided by rounding.
    ("desktop-pantograph", "mm", ["mechanism.handle_y_min=-0.001"]),
    ("rrr3-demo", "mm", []),  # the preset as `samm preset show --unit` prints it
    # the thesis's study, smaller: normalize = false (the deltas scaled), an area threshold
    ("harris2010", "mm", ["workspace.h_step=0.8", "workspace.final_h_step=0.8",
                          "design.q_step=4.4", "design.r_step=4.4"]),
])
def test_a_converted_run_gives_the_same_designs(capsys, tmp_path, preset, unit, tiny):
    study = load_study(preset=preset, overrides=tiny)
    k = float(length_factor(study.unit, unit))
    assert not math.isclose(k, 1.0)
    if tiny:  # the study as run, and the API's conversion of it
        text = study_to_toml(study.to_unit(unit))
        argv = ["--preset", preset, *(a for o in tiny for a in ("--set", o))]
    else:  # the preset, and the command line's conversion of it
        assert main(["preset", "show", preset, "--unit", unit]) == 0
        text = capsys.readouterr().out
        argv = ["--preset", preset]
    path = tmp_path / f"{preset}-{unit}.toml"
    path.write_text(text, encoding="utf-8")
    a = _optimize(capsys, tmp_path, "original", *argv)
    b = _optimize(capsys, tmp_path, "converted", str(path))
    assert a[0]["unit"] == study.unit
    assert b[0]["unit"] == unit
    _same_run(study, k, a, b)
