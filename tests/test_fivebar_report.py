"""The report of a five-bar study with its figures (the 3-D surface of a workspace with NaN
around it once overflowed in matplotlib's projection), and the surface's faces."""

from __future__ import annotations

import itertools

import numpy as np
import pytest

pytest.importorskip("matplotlib")

from samm.plotting import surface_faces


def test_surface_faces_are_the_cells_with_three_or_four_corners():
    rng = np.random.default_rng(5)
    xs, ys = np.linspace(0.0, 1.0, 9), np.linspace(-1.0, 0.5, 7)
    X, Y = np.meshgrid(xs, ys)
    Z = rng.uniform(1.0, 2.0, X.shape)
    Z[rng.uniform(size=Z.shape) < 0.3] = np.nan
    faces, avg = surface_faces(X, Y, Z)
    assert faces.dtype == np.float64
    assert faces.ndim == 3
    assert faces.shape[1:] == (4, 3)
    assert np.all(np.isfinite(faces))
    # brute force over the cells, in row-major order
    expected = []
    for i, j in itertools.product(range(len(ys) - 1), range(len(xs) - 1)):
        corners = [(i, j), (i, j + 1), (i + 1, j + 1), (i + 1, j)]
        pts = [(X[c], Y[c], Z[c]) for c in corners if np.isfinite(Z[c])]
        if len(pts) >= 3:
            expected.append(pts)
    assert len(faces) == len(expected) > 0
    for f, pts, a in zip(faces, expected, avg, strict=True):
        # the face's vertices are the cell's finite corners (a triangle repeats one)
        assert {tuple(v) for v in f} == {tuple(p) for p in pts}
        assert a == pytest.approx(np.mean([p[2] for p in pts]), rel=1e-15)


def test_the_design_figure_surface_has_regular_faces():
    # matplotlib pads a ragged face list with np.empty and projects the padding: the cause of
    # the overflow; every face of the figure's surface must be a full, finite quad
    from mpl_toolkits.mplot3d.art3d import Poly3DCollection

    from samm.analysis.evaluation import evaluate
    from samm.designs import design_space
    from samm.plotting import design_figure
    from samm.report.figures import style
    from samm.study import load_study
    from samm.workspaces.characteristics import Units

    study = load_study(preset="haply-2diy")
    ev = evaluate(design_space(study).mechanism(1), study.workspace)
    with style():
        fig = design_figure(ev, 0, units=Units(length="m", det_j_length_power=2))
    surfaces = [c for ax in fig.axes for c in ax.collections if isinstance(c, Poly3DCollection)]
    assert len(surfaces) == 1
    faces = surfaces[0]._faces
    assert isinstance(faces, np.ndarray)
    assert faces.shape[1:] == (4, 3)
    assert np.all(np.isfinite(faces))
    assert not np.any(surfaces[0]._invalid_vertices)  # no padded vertex
    import matplotlib.pyplot as plt

    plt.close(fig)


@pytest.mark.slow
def test_the_five_bar_report_draws_its_figures(tmp_path):
    from samm.cli import main
    from samm.report import write_report

    out = tmp_path / "run"
    assert main(["optimize", "--preset", "haply-2diy", "--out", str(out), "--json",
                 "--no-progress", "--no-report",
                 "--set", "design.vary={d={start=0.0,stop=0.02,step=0.02},L1=[0.06,0.07]}"]) == 0
    # every figure in this process (warnings are errors here)
    page = write_report(out, workers=0)
    text = page.read_text("utf-8")
    assert "distal link 1, L1" in text
    # the device has no orientation: the page names no φ (no range, no fixed-φ map), and says
    # what its map shows, the manipulability ω
    body = text[text.index("<body"):]
    assert "φ" not in body
    assert "phi =" not in body
    assert "Manipulability map of the top design" in body
    assert "|ω| ≥" in body
    pngs = sorted((out / "figures").glob("*.png"))
    designs = [p for p in pngs if p.name.startswith("design")]
    assert designs, [p.name for p in pngs]
    assert all(p.read_bytes().startswith(b"\x89PNG") for p in pngs)
