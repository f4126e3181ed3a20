"""The documentation site: the CLI reference in sync with the parsers, and a strict MkDocs build."""

from __future__ import annotations

import importlib.util
import re
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
DOCS = ROOT / "docs"


def _load(name: str):
    spec = importlib.util.spec_from_file_location(f"samm_docs_{name}", DOCS / f"{name}.py")
    module = importlib.util.module_from_spec(spec)
    sys.modules[spec.name] = module  # dataclasses look their module up
    spec.loader.exec_module(module)
    return module


def _gen_cli():
    return _load("gen_cli")


# each mechanism's page, class and figure
MECHANISMS = {"rpr3": "Rpr3", "fivebar": "FiveBar", "rrr3": "Rrr3", "prr3": "Prr3",
              "serial2r": "Serial2R"}
RAW_ROLE = re.compile(r":(class|func|mod|meth|data|attr|obj|exc):|\.\. \[|\[\d+\]_")


def test_cli_reference_is_generated_from_the_parsers():
    from samm.cli import build_parser

    gen = _gen_cli()
    text = gen.render()
    assert (DOCS / "cli.md").read_text(encoding="utf-8") == text, (
        "docs/cli.md is out of date: run 'python docs/gen_cli.py'")
    names = [name for name, _ in gen._sections(build_parser(), "samm")]
    commands = {name.split()[1] for name in names if " " in name}
    assert {"optimize", "evaluate", "map", "ik", "fk", "jacobian", "report", "explore",
            "preset"} <= commands
    for name in names:  # every command's usage line is on the page
        assert f"## `{name}`" in text
        assert f"usage: {name}" in text


def test_check_mode_reports_a_stale_page(tmp_path, monkeypatch):
    gen = _gen_cli()
    monkeypatch.setattr(gen, "PAGE", tmp_path / "cli.md")
    assert gen.main(["--check"]) == 1  # missing
    (tmp_path / "cli.md").write_text(gen.render() + "edited by hand\n", encoding="utf-8")
    assert gen.main(["--check"]) == 1
    assert gen.main([]) == 0
    assert gen.main(["--check"]) == 0


def test_every_page_of_docs_is_in_the_navigation():
    text = (ROOT / "mkdocs.yml").read_text(encoding="utf-8")
    nav = set(re.findall(r"^ +- [^:]+: (\S+\.md)$", text, flags=re.MULTILINE))
    assert nav == {p.relative_to(DOCS).as_posix() for p in DOCS.rglob("*.md")}
    assert {f"mechanisms/{name}.md" for name in MECHANISMS} | {"tutorial.md"} <= nav


def test_sphinx_roles_become_markdown():
    roles = _load("sphinx_roles")
    text = ("See :class:`Rpr3` and :func:`~samm.maps.compute_map`, :mod:`samm.maps.layers`,\n"
            ":meth:`the method <samm.Rpr3.from_degrees>`, :data:`WORKING_MODES` [1]_ and"
            " [2]_.\n\nReferences\n----------\n.. [1] W. K. Harris, \"Optimal Design\",\n"
            "   BYU, 2010.\n.. [2] Another.\nAfter.\n")
    out = roles.convert(text, lambda name: {"Rpr3": "samm.mechanisms.rpr3.Rpr3"}.get(name))
    assert not RAW_ROLE.search(out), out
    assert ('<autoref identifier="samm.mechanisms.rpr3.Rpr3" optional><code>Rpr3</code>'
            "</autoref>") in out
    assert '<autoref identifier="samm.maps.compute_map" optional><code>compute_map()' in out
    assert '<autoref identifier="samm.maps.layers" optional><code>samm.maps.layers<' in out
    assert ('<autoref identifier="samm.Rpr3.from_degrees" optional><code>the method()'
            "</code>") in out
    assert '<autoref identifier="WORKING_MODES" optional>' in out  # unresolved: as written
    assert "[1] and [2]." in out
    assert '- [1] W. K. Harris, "Optimal Design",\n  BYU, 2010.\n- [2] Another.\nAfter.' in out
    assert roles.convert(out) == out  # idempotent: a converted docstring holds no role
    assert roles.convert("no roles, `code` and [x][y]\n") == "no roles, `code` and [x][y]\n"


def test_each_mechanism_page_names_its_study_keys_and_figure():
    import samm

    for name, cls in MECHANISMS.items():
        page = (DOCS / "mechanisms" / f"{name}.md").read_text(encoding="utf-8")
        keys = [k.name for k in getattr(samm, cls).table_keys]
        missing = [k for k in keys if f"`{k}`" not in page]
        assert not missing, (name, missing)
        assert f"](../figures/{name}.svg)" in page, name


def test_the_figures_are_drawn_and_labelled(tmp_path):
    pytest.importorskip("matplotlib")
    gen = _load("gen_figures")
    drawn = {}
    for fig, annotate in gen.figures():
        path = gen.draw(fig, annotate, tmp_path / f"{fig.name}.svg")
        svg = path.read_text(encoding="utf-8")
        assert svg.startswith("<?xml"), fig.name
        assert "<svg" in svg, fig.name
        assert len(fig.labels) == len(set(fig.labels)) >= 7, (fig.name, fig.labels)
        for label in fig.labels:  # every label is text of the SVG (svg.fonttype none)
            assert f">{label.replace('&', '&amp;')}<" in svg, (fig.name, label)
        drawn[fig.name] = set(fig.labels)
    assert set(drawn) == set(MECHANISMS)
    # the parameters each figure names
    assert {"P", "Q", "R", "A", "B", "C", "H", "d1", "d2", "d3", "h1", "h2", "e", "β", "α",
            "φ"} <= drawn["rpr3"]
    assert {"O1", "O2", "d", "l1", "l2", "L1", "L2", "q1", "q2"} <= drawn["fivebar"]
    assert {"R_b", "R_p", "l1", "l2", "φ"} <= drawn["rrr3"]
    assert {"R_b", "R_p", "l", "γ", "ρ1"} <= drawn["prr3"]
    assert {"a1", "a2", "θ1", "θ2"} <= drawn["serial2r"]
    # a pose the design cannot reach is refused, not drawn
    fig, annotate = gen.figures()[-1]
    fig.pose = (10.0, 10.0)
    with pytest.raises(ValueError, match="not reachable"):
        gen.draw(fig, annotate, tmp_path / "unreachable.svg")


# both read or write docs/figures/: never at once (under xdist, one worker runs them)
@pytest.mark.xdist_group("docs-figures")
@pytest.mark.slow
def test_the_site_builds_strict_and_offline(tmp_path):
    missing = [m for m in ("mkdocs", "mkdocstrings", "mkdocstrings_handlers.python",
                           "mkdocs_jupyter")
               if importlib.util.find_spec(m.split(".")[0]) is None
               or importlib.util.find_spec(m) is None]
    if missing:
        pytest.skip(f"the docs extra is not installed (no {', '.join(missing)}):"
                    " pip install '.[docs]'")
    site = tmp_path / "site"
    done = subprocess.run([sys.executable, "-m", "mkdocs", "build", "--strict", "-q",
                           "-f", str(ROOT / "mkdocs.yml"), "-d", str(site)],
                          capture_output=True, text=True, cwd=ROOT, timeout=600, check=False)
    assert done.returncode == 0, done.stderr
    api = (site / "api.html").read_text(encoding="utf-8")
    for name in ("samm.mechanisms.rpr3.inverse_kinematics", "samm.study.load_study",
                 "samm.analysis.evaluation.evaluate", "samm.runs.run_study",
                 "samm.io.run.FinishedRun.to_pandas"):
        assert f'id="{name}"' in api, name
    assert "usage: samm optimize" in (site / "cli.html").read_text(encoding="utf-8")
    # numpydoc rendered: no Sphinx role or citation left raw; every mechanism and the
    # root's run names documented
    raw = RAW_ROLE.findall(re.sub(r"<code>.*?</code>", "", api, flags=re.DOTALL))
    assert not raw, raw[:10]
    for name, cls in MECHANISMS.items():
        assert f'id="samm.mechanisms.{name}.{cls}"' in api, cls
    for name in ("samm.evaluate", "samm.run_study", "samm.FinishedRun", "samm.plotting",
                 "samm.exports", "samm.certify", "samm.plotting.plot_evaluation",
                 "samm.exports.export_design", "samm.certify.certify_design"):
        assert f'id="{name}"' in api, name
    assert 'class="autorefs autorefs-internal"' in api  # roles became links where they can
    # each mechanism's page shows its figure, drawn at the build
    for name in MECHANISMS:
        html = (site / "mechanisms" / f"{name}.html").read_text(encoding="utf-8")
        assert f'src="../figures/{name}.svg"' in html, name
        assert (site / "figures" / f"{name}.svg").stat().st_size > 1000, name
    tutorial = (site / "tutorial.html").read_text(encoding="utf-8")
    assert "samm export runs/pantograph --design 85 --code c" in tutorial
    # the report and explorer screenshots: shown where taken, a note where not (no Chromium)
    for name in ("report", "explorer"):
        if (site / "figures" / f"{name}.png").is_file():
            assert f'src="figures/{name}.png"' in tutorial, name
        else:
            assert "was not taken when this site was built" in tutorial, name
    # the example notebook rendered as a page (mkdocs-jupyter), executed at the build: every
    # code cell's text and the outputs (the progress callback's lines, the figures) on it
    import html as html_lib
    import json

    notebook = json.loads((DOCS / "notebooks" / "quickstart.ipynb").read_text(encoding="utf-8"))
    page = (site / "notebooks" / "quickstart.html").read_text(encoding="utf-8")
    text = html_lib.unescape(re.sub(r"<[^>]+>", "", page))
    codes = ["".join(c["source"]) for c in notebook["cells"] if c["cell_type"] == "code"]
    assert len(codes) >= 5
    for code in codes:
        for line in code.splitlines():
            assert line.strip() in text, line
    assert re.search(r"sweep: (\d+) of \1 done", text)  # run at the build: its output
    assert page.count('src="data:image/png;base64,') >= 2  # the plots, inline
    assert "samm in a notebook: a quick start" in text
    for page in site.rglob("*.html"):
        html = page.read_text(encoding="utf-8")
        remote = re.findall(r'<(?:script|link)[^>]+(?:src|href)="(https?://[^"]+)"', html)
        assert not remote, (page.name, remote)
