"""A Griffe extension for the API reference: samm's numpydoc docstrings in Markdown.

samm's docstrings are numpydoc with Sphinx's cross-reference roles (``:class:`Rpr3```,
``:func:`~samm.maps.compute_map```, ``:mod:`samm.maps.layers```, ``:meth:``, ``:data:``,
``:attr:``) and citations (``[1]_`` in the text, ``.. [1] W. K. Harris, ...`` under References).
mkdocstrings-python renders docstrings as Markdown and interprets none of them, so they would
reach the page raw. This extension rewrites each docstring once, before it is parsed:

- a role becomes an *optional* cross-reference, ``<autoref identifier="samm.x.y" optional>
  <code>y</code></autoref>``: a link where the object is documented on the site, inline code
  where it is not (mkdocs-autorefs resolves it; an optional reference never fails a strict
  build). The name is resolved from the docstring's scope as Python would (``Rpr3`` inside
  ``samm.mechanisms.rpr3`` is ``samm.mechanisms.rpr3.Rpr3``); ``~`` shows the last component
  only, as in Sphinx;
- ``[1]_`` becomes ``[1]``, and a ``.. [1] text`` citation (with its indented continuation
  lines) a list item ``- [1] text``.

mkdocs.yml loads it (``extensions: [docs/sphinx_roles.py:SphinxRoles]``); tests/test_docs.py
tests :func:`convert` and checks the built page for raw roles.
"""

from __future__ import annotations

import html
import re

try:  # griffe is there where mkdocstrings-python is; convert() alone needs nothing
    from griffe import Extension
except ImportError:  # pragma: no cover - the docs extra is not installed
    Extension = object

ROLE = re.compile(r":(?:py:)?(class|func|mod|meth|data|attr|obj|exc|const):`(?P<body>[^`]+)`")
CITATION = re.compile(r"^(?P<indent>[ \t]*)\.\. \[(?P<label>[^\]]+)\][ \t]*(?P<text>.*)$")
CITED = re.compile(r"\[(?P<label>[0-9]+|#?[A-Za-z][\w-]*)\]_")


def _title_and_name(body: str) -> tuple[str, str]:
    """Sphinx's ``title <name>``, ``~a.b.c`` (shown ``c``) and ``.name`` forms."""
    m = re.fullmatch(r"\s*(?P<title>.+?)\s*<(?P<name>[^>]+)>\s*", body)
    if m:
        return m["title"], m["name"].strip().lstrip("~.")
    name = body.strip()
    if name.startswith("~"):
        name = name[1:].lstrip(".")
        return name.rsplit(".", 1)[-1], name
    name = name.lstrip(".")
    return name, name


def convert(text: str, resolve=None) -> str:
    """``text`` (a docstring) with its Sphinx roles and citations in Markdown.

    Parameters
    ----------
    text : str
        The docstring.
    resolve : callable or None
        ``resolve(name) -> str``: the full path of a name in the docstring's scope (raises
        or returns None where it cannot); None: names are kept as written.

    Returns
    -------
    str
        The docstring, every role an optional autoref (see the module docstring), every
        citation a list item.
    """
    def role(m: re.Match) -> str:
        title, name = _title_and_name(m["body"])
        target = name
        if resolve is not None:
            try:
                target = resolve(name) or name
            except Exception:  # an unresolvable name stays as written: an unlinked name
                target = name
        if m.group(1) in ("func", "meth") and not title.endswith(")"):
            title += "()"
        return (f'<autoref identifier="{html.escape(target, quote=True)}" optional>'
                f"<code>{html.escape(title, quote=False)}</code></autoref>")

    lines, out, citing = text.splitlines(), [], None
    for line in lines:
        m = CITATION.match(line)
        if m:
            citing = len(m["indent"])
            out.append(f"{m['indent']}- [{m['label']}] {m['text']}")
            continue
        if citing is not None:
            stripped = line.strip()
            width = len(line) - len(line.lstrip())
            if stripped and width > citing:  # the citation's continuation
                out.append(" " * (citing + 2) + stripped)
                continue
            citing = None
        out.append(line)
    joined = "\n".join(out) + ("\n" if text.endswith("\n") else "")
    joined = CITED.sub(lambda m: f"[{m['label']}]", joined)
    return ROLE.sub(role, joined)


def _resolver(obj):
    """``resolve(name)`` in ``obj``'s scope: its first component resolved as Griffe resolves
    a name (members, then imports, then the parents'), the rest appended."""
    def resolve(name: str) -> str | None:
        head, _, rest = name.partition(".")
        if head == "samm":
            return name
        scope = obj
        while scope is not None:
            try:
                found = scope.resolve(head)
            except Exception:  # not in this scope: try the parent's
                scope = scope.parent
                continue
            return f"{found}.{rest}" if rest else found
        return None
    return resolve


class SphinxRoles(Extension):
    """Rewrite every docstring's Sphinx roles and citations (see the module docstring)."""

    def on_object(self, *, obj, **kwargs) -> None:
        if getattr(obj, "is_alias", False) or obj.docstring is None:
            return
        obj.docstring.value = convert(obj.docstring.value, _resolver(obj))

    def on_package(self, *, pkg, **kwargs) -> None:
        # the package's own docstring (on_object does not see the root module); converting
        # twice is harmless: a converted docstring holds no role
        self.on_object(obj=pkg)
