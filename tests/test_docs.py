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


def _gen_cli():
    spec = importlib.util.spec_from_file_location("samm_docs_gen_cli", DOCS / "gen_cli.py")
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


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
    nav = set(re.findall(r"^  - [^:]+: (\S+\.md)$", text, flags=re.MULTILINE))
    assert nav == {p.name for p in DOCS.glob("*.md")}


@pytest.mark.slow
def test_the_site_builds_strict_and_offline(tmp_path):
    missing = [m for m in ("mkdocs", "mkdocstrings", "mkdocstrings_handlers.python")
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
    for page in site.glob("*.html"):
        html = page.read_text(encoding="utf-8")
        remote = re.findall(r'<(?:script|link)[^>]+(?:src|href)="(https?://[^"]+)"', html)
        assert not remote, (page.name, remote)
