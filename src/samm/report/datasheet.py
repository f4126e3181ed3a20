"""The report's datasheet section: the device datasheet of the top-ranked design
(:func:`samm.exports.datasheet.design_datasheet`, the figures ``samm datasheet`` prints), as
tables."""

from __future__ import annotations

from ..errors import SammError
from ._data import RunData
from .page import esc as _e
from .page import kv as _kv

__all__ = ["datasheet_section"]


def datasheet_section(run: RunData) -> str:
    """The ``datasheet`` section: the top design's datasheet, or why there is none."""
    from ..exports.datasheet import datasheet_rows, design_datasheet

    head = '<section id="datasheet"><h2>8. Datasheet of the top design</h2>'
    usable = run.usable_smart()
    if not len(usable):
        return (f'{head}<p class="note">No kept design has a workspace at the final step:'
                " no datasheet.</p></section>")
    design = int(run.smart["design_id"][int(usable[0])])
    try:
        ds = design_datasheet(run.path, design)
    except SammError as exc:
        return f'{head}<p class="note">No datasheet for design {design}: {_e(exc)}</p></section>'
    tables = "".join(_kv([(_e(k), _e(v)) for k, v in rows], caption=_e(title))
                     for title, rows in datasheet_rows(ds) if rows)
    return (f'{head}<p class="note">Design {design} ({_e(ds["description"])}): the figures a'
            " device maker publishes (Hayward &amp; Astley 1996), over the workspace the run"
            " ranked, re-mapped at the final step; a figure whose inputs the study does not"
            " give is named as not available (method.md §2.12). <code>samm datasheet DIR"
            f" --design {design}</code> prints the same, <code>samm export</code> writes it"
            f' as design-{design}-datasheet.json and .md.</p><div class="grid2">{tables}</div>'
            "</section>")
