"""A notebook is not a foreign place (issue 33, item 2): mechanisms, evaluations and finished
runs display themselves (``_repr_html_``) and draw themselves (``.plot()`` returns the axes);
reprs speak degrees; ``run_study`` takes a progress callback and no output directory; the
example notebook runs."""

from __future__ import annotations

import itertools
import math
import os
import re
import subprocess
import sys
import tempfile
from pathlib import Path

import numpy as np
import pytest

import samm

ROOT = Path(__file__).resolve().parents[1]


@pytest.fixture(autouse=True)
def _close_pyplot_figures():
    """``.plot()`` without axes draws on pyplot's figures where pyplot is imported (by another
    test): close them, so that none accumulates."""
    yield
    if "matplotlib.pyplot" in sys.modules:
        sys.modules["matplotlib.pyplot"].close("all")
PRESETS = {"rpr3": "harris2010", "fivebar": "desktop-pantograph", "rrr3": "rrr3-demo",
           "prr3": "prr3-demo", "serial2r": "serial2r-demo"}


# ------------------------------------------------------------------------ reprs in degrees
def test_the_reprs_speak_degrees_where_the_study_files_do():
    mech = samm.load_study(preset="harris2010").mechanism
    text = repr(mech)
    assert "beta=60°" in text, text
    assert "alpha=30°" in text, text
    assert "1.047" not in text
    assert "0.5235" not in text
    assert "h1=2.0" in text
    assert "base_q=(2.2, 0.0)" in text
    bar = samm.load_study(preset="desktop-pantograph").mechanism
    assert "elbow_limits=(15°, 165°)" in repr(bar)
    assert "q1_limits=None" in repr(bar)
    rail = samm.load_study(preset="prr3-demo").mechanism
    assert "rail_angle=90°" in repr(rail)
    assert repr(samm.Serial2R(a1=2.0, a2=1.0)) == "Serial2R(a1=2.0, a2=1.0, elbow='up')"


@pytest.mark.parametrize("kind", sorted(PRESETS))
def test_every_angle_of_a_repr_is_the_tables_degrees(kind):
    """Oracle: ``to_table()`` (the study file's degrees) holds the same angles as the repr,
    for an angle that is not a round number of degrees too."""
    mech = samm.load_study(preset=PRESETS[kind]).mechanism
    angles = {k.name for k in mech.table_keys if k.dimension == "angle"}
    table = mech.to_table()
    text = repr(mech)
    for name in angles:
        value = table.get(name)
        if value is None:
            assert f"{name}=None" in text
            continue
        shown = re.search(rf"\b{name}=(\([^)]*\)|[^,)]+)", text).group(1)
        numbers = [float(x) for x in re.findall(r"-?[\d.]+(?:e-?\d+)?(?=°)", shown)]
        assert numbers == pytest.approx(np.atleast_1d(value).tolist(), rel=1e-11), (name, shown)
    odd = samm.Rpr3(base_q=(10.0, 0.0), base_r=(5.0, 8.0), beta=1.0)
    deg = float(re.search(r"beta=([\d.]+)°", repr(odd)).group(1))
    assert math.radians(deg) == pytest.approx(1.0, rel=1e-11)


# ------------------------------------------------------------------ a mechanism displayed
@pytest.mark.parametrize("kind", sorted(PRESETS))
def test_a_mechanism_is_drawn_at_a_pose_inside_its_reach(kind):
    pytest.importorskip("matplotlib")
    study = samm.load_study(preset=PRESETS[kind])
    mech = study.mechanism
    pose = mech.default_pose()
    assert pose.shape == (len(mech.pose),)
    # inside the reach: usable by the map's own test, and the inverse kinematics within limits
    ok, w = mech.reachable_manipulability(np.r_[pose, [0.0] * (3 - pose.size)][None, :])
    assert bool(ok[0])
    assert abs(float(w[0])) > 0
    q = mech.ik(pose)
    assert np.all(np.isfinite(q))
    assert bool(np.all(mech.actuators_within_limits(q)))
    ax = study.plot()
    assert ax.get_xlabel() == f"x ({study.unit})"
    assert ax.get_ylabel() == f"y ({study.unit})"
    handle = mech.drawing(pose).handle
    stars = [ln for ln in ax.lines if ln.get_marker() == "*"]
    assert stars
    assert np.allclose(np.c_[stars[0].get_data()].ravel(), handle)
    html = study._repr_html_()
    assert "<table" in html
    assert "data:image/png;base64," in html
    rows = re.findall(r"<tr>(.*?)</tr>", html)
    lengths = [k for k in mech.table_keys if k.dimension == "length" and k.name in
               mech.to_table()]
    assert sum(f">{study.unit}</td>" in r for r in rows) == len(lengths)
    assert "(length)" in mech._repr_html_() or not lengths  # a bare mechanism has no unit


@pytest.mark.parametrize("kind", sorted(PRESETS))
def test_a_mechanism_moves_along_a_usable_loop_drawn_frame_by_frame(kind):
    """``animate()``: a closed loop of usable poses about the default pose, ω at each the
    mechanism's own, each frame the linkage at its pose (the handle's star where the drawing
    puts it), and the notebook's display the JavaScript player with every frame embedded."""
    pytest.importorskip("matplotlib")
    study = samm.load_study(preset=PRESETS[kind])
    mech = study.mechanism
    motion = mech.animate(unit=study.unit, frames=10)
    assert motion.poses.shape == (10, len(mech.pose))
    full = np.c_[motion.poses, np.zeros((10, 3 - len(mech.pose)))]
    ok, w = mech.reachable_manipulability(full)
    assert ok.all()
    np.testing.assert_array_equal(motion.manipulability, w)
    centre = mech.default_pose()
    radius = np.hypot(*(motion.poses[:, :2] - centre[:2]).T)
    assert radius.min() > 0
    np.testing.assert_allclose(radius, radius[0], rtol=1e-12)  # a circle about the pose
    from samm._display import _figure_axes

    ax = _figure_axes((4, 4))
    for k in (0, 3, 7):
        motion.frame(ax, k)
        stars = [ln for ln in ax.lines if ln.get_marker() == "*"]
        assert len(stars) == 1
        handle = mech.drawing(motion.poses[k]).handle
        assert np.allclose(np.c_[stars[0].get_data()].ravel(), handle)
        assert ax.get_xlabel() == f"x ({study.unit})"
        assert "ω = " in ax.get_title()
    html = motion._repr_html_()
    assert html.count("data:image/png;base64,") == 10
    assert "<script" in html
    assert "http" not in html  # offline: no icon font from a CDN
    assert 'class="fa ' not in html  # the player's icons as text
    with pytest.raises(ValueError, match="finite rows"):
        mech.animate(np.full((3, len(mech.pose)), np.nan))


def test_a_mechanism_plots_on_given_axes_and_at_a_given_pose():
    pytest.importorskip("matplotlib")
    from matplotlib.figure import Figure

    mech = samm.load_study(preset="serial2r-demo").mechanism
    ax = Figure().add_subplot()
    assert mech.plot(ax, [1.5, 1.0], unit="in") is ax
    stars = [ln for ln in ax.lines if ln.get_marker() == "*"]
    assert np.allclose(np.c_[stars[0].get_data()].ravel(), [1.5, 1.0])
    assert ax.get_xlabel() == "x (in)"
    assert mech.plot(Figure().add_subplot()).get_xlabel() == "x"


# ---------------------------------------------------------------- an evaluation displayed
def test_an_evaluation_displays_its_workspaces_in_the_studys_units():
    pytest.importorskip("matplotlib")
    from samm._units import format_quantity

    study = samm.load_study(ROOT / "examples" / "desktop-mm.toml",
                            overrides=["workspace.h_step=15.24"])
    ev = samm.evaluate(study)
    html = ev._repr_html_()
    assert "area (mm²)" in html
    assert "mean (mm)" in html
    assert "in²" not in html
    assert f">{format_quantity(float(ev.workspaces.area[0]))}</td>" in html
    assert f"step {ev.map.step:g} mm" in html
    assert "data:image/png;base64," in html
    assert html.count("<tr>") == 1 + min(len(ev.workspaces), 8)
    ax = ev.plot()
    assert ax.get_xlabel() == "x (mm)"
    assert "workspace" in ax.get_title()
    assert "mm" in repr(ev)
    assert "Evaluation(Rpr3" in repr(ev)


# ------------------------------------------------- run_study: progress, no output directory
@pytest.fixture(scope="module")
def small_run():
    study = samm.load_study(preset="serial2r-demo")
    calls: list[tuple[str, int, int]] = []
    result = samm.run_study(study, progress=lambda *a: calls.append(a), chunk_size=2)
    return study, result, calls


def _check_stages(calls, expected):
    stages = list(dict.fromkeys(c[0] for c in calls))
    assert stages == list(expected), calls
    for stage, total in expected.items():
        got = [(d, t) for s, d, t in calls if s == stage]
        done = [d for d, _ in got]
        assert all(t == total for _, t in got), (stage, got)
        assert all(b > a for a, b in itertools.pairwise(done)), (stage, done)
        assert done[-1] == total, (stage, done)
        assert done[0] >= 0, (stage, done)


def test_run_study_reports_progress_and_needs_no_output_directory(small_run):
    _, result, calls = small_run
    c = result.summary.counts
    _check_stages(calls, {"sweep": c.designs, "final": c.smart})
    sweep = [d for s, d, _ in calls if s == "sweep"]
    assert sweep == [0, 2, 4, 6, 8, 9]  # one call a chunk of 2 (of 9 designs)
    path = Path(result.path)
    assert path.parent == Path(tempfile.gettempdir())
    assert path.name.startswith("samm-run-")
    assert samm.FinishedRun(path).summary.counts == c


def test_the_temporary_run_directory_is_removed_at_exit(tmp_path):
    code = ("import samm; r = samm.run_study(samm.load_study(preset='serial2r-demo',"
            " overrides=['workspace.h_step=0.5', 'workspace.final_h_step=0.5']),"
            " progress=False); print(r.path)")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                         check=True, timeout=600,
                         env={**os.environ, "PYTHONPATH": str(ROOT / "src")})
    path = Path(out.stdout.strip().splitlines()[-1])
    assert path.name.startswith("samm-run-")
    assert not path.exists()


def test_run_study_refuses_a_bad_progress_and_a_resume_without_directory():
    study = samm.load_study(preset="serial2r-demo")
    with pytest.raises(TypeError, match="progress must be"):
        samm.run_study(study, progress="yes")
    with pytest.raises(ValueError, match="resume needs the run directory"):
        samm.run_study(study, resume=True)


@pytest.mark.slow
def test_a_search_reports_its_evaluations(tmp_path):
    pytest.importorskip("pymoo")
    study = samm.load_study(preset="serial2r-demo", overrides=[
        'design.strategy="nsga2"', "design.population=6", "design.evaluations=18",
        "design.bounds={a1=[1.0,2.0],a2=[0.5,1.5]}", "workspace.h_step=0.5",
        "workspace.final_h_step=0.5"])
    calls: list = []
    result = samm.run_study(study, tmp_path / "run", progress=lambda *a: calls.append(a))
    _check_stages(calls, {"search": 18, "final": result.summary.counts.smart})
    assert [d for s, d, _ in calls if s == "search"] == [0, 6, 12, 18]


# ------------------------------------------------------------------- a finished run displayed
def test_a_finished_run_displays_its_ranked_designs_and_pareto_plots(small_run):
    pytest.importorskip("matplotlib")
    _, result, _ = small_run
    run = samm.FinishedRun(result.path)
    html = run._repr_html_()
    assert "ranked designs" in html
    assert "area (in²)" in html
    assert "lengths in inches" in html
    rows = re.findall(r"<tr>(.*?)</tr>", html)
    assert len(rows) == 1 + min(result.summary.counts.smart, 10)
    first = re.findall(r"<td[^>]*>(.*?)</td>", rows[1])
    assert first[0] == "1"
    assert first[2] == str(int(result.smart["design_id"][0]))
    assert "a1 = " in first[3]
    assert first[3].endswith(" in")
    assert "data:image/png;base64," in html
    assert result._repr_html_() == html  # the result of run_study shows the same
    ax = run.plot()
    assert "in²" in ax.get_xlabel()
    assert "compactness" in ax.get_ylabel()
    assert result.plot(y="mean").get_ylabel().startswith("mean")
    with pytest.raises(ValueError, match="y: 'volume' is not an objective"):
        run.plot(y="volume")
    pd = pytest.importorskip("pandas")
    frame = result.to_pandas()
    assert isinstance(frame, pd.DataFrame)
    assert frame["design_id"].tolist() == result.smart["design_id"].tolist()
    assert frame["rank"].tolist() == sorted(frame["rank"].tolist())


# ------------------------------------------------------------------------ the notebook runs
@pytest.mark.slow
def test_the_quickstart_notebook_runs():
    nbformat = pytest.importorskip("nbformat", reason="nbformat is not installed (dev extra)")
    nbclient = pytest.importorskip("nbclient", reason="nbclient is not installed (dev extra)")
    pytest.importorskip("ipykernel", reason="ipykernel is not installed (dev extra)")
    pytest.importorskip("matplotlib")
    pytest.importorskip("pandas")
    path = ROOT / "docs" / "notebooks" / "quickstart.ipynb"
    nb = nbformat.read(path, as_version=4)
    env_before = os.environ.get("PYTHONPATH")
    os.environ["PYTHONPATH"] = os.pathsep.join(p for p in (str(ROOT / "src"), env_before) if p)
    try:
        client = nbclient.NotebookClient(nb, timeout=600, kernel_name="python3",
                                         resources={"metadata": {"path": str(ROOT)}})
        client.execute()
    finally:
        if env_before is None:
            os.environ.pop("PYTHONPATH", None)
        else:
            os.environ["PYTHONPATH"] = env_before
    outputs = [o for c in nb.cells if c.cell_type == "code" for o in c.outputs]
    assert not [o for o in outputs if o.output_type == "error"]
    html = [o["data"]["text/html"] for o in outputs if "text/html" in o.get("data", {})]
    assert any("Evaluation of" in h for h in html)
    assert any("ranked designs" in h for h in html)
    assert any(h.count("data:image/png;base64,") >= 12 and "<script" in h for h in html)
    text = "".join(o.get("text", "") for o in outputs if o.output_type == "stream")
    assert "final" in text
    assert "sweep" in text
