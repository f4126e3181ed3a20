"""The explorer's downloads of one design: a study file of it, and its engineering export.

:class:`DesignExports`, a base of :class:`samm.explorer.state.ExplorerRun`, makes what the
design card's buttons download: ``GET /api/design/{id}/study.toml`` (the run's study with
``[mechanism]`` = the design, and optionally the selection as tuned in the page: a file that
``samm evaluate`` and ``samm fk`` read) and ``GET /api/design/{id}/export.zip`` (the design
sheet and drawing of :func:`samm.exports.export_files`, zipped in memory), with their file
names.
"""

import io
from pathlib import Path

from ..io.names import safe_name
from ..selection import SelectionSettings
from .guard import ClientError

__all__ = ["DesignExports"]


class DesignExports:
    """The downloads of one design of a run (the base of
    :class:`~samm.explorer.state.ExplorerRun`, whose ``path``, ``study`` and ``space`` it
    uses)."""

    path: Path

    def study_tables(self, i: int, selection: SelectionSettings | None = None) -> dict:
        """The run's study with ``[mechanism]`` = design ``i`` and no ``[design]`` table;
        with ``selection`` (the settings the user tuned), its ``[selection]`` table."""
        tables = self.study.to_dict()
        tables.pop("design", None)
        if selection is not None:
            tables["selection"] = selection.to_table()
        tables["name"] = f"{self.study.name}-design-{i}"
        tables["description"] = (f"design {i} of the run {self.path.name} (study"
                                 f" {self.study.name}), exported by samm explore")
        tables["mechanism"] = self.space.table(i)
        return tables

    def study_toml(self, i: int, selection: SelectionSettings | None = None) -> str:
        """Design ``i`` as a study file (TOML) that ``samm evaluate FILE`` reads; with
        ``selection``, carrying those selection settings (the explorer's, as tuned)."""
        from ..study import study_from_tables, study_to_toml

        tables = self.study_tables(i, selection)
        study_from_tables(tables)  # it must read back
        tuned = ("" if selection is None else
                 "# [selection] is the one set in the explorer when it was exported.\n")
        header = (f"# Design {i} exported by 'samm explore' from {self.path.name}.\n{tuned}"
                  f"# samm evaluate FILE --step {self.study.workspace.final_h_step:g}"
                  " re-maps it at the run's final step.\n")
        return header + study_to_toml(tables)

    def study_filename(self, i: int) -> str:
        return f"{safe_name(self.study.name)}-design-{i}.toml"

    def export_zip(self, i: int) -> bytes:
        """Design ``i``'s engineering export (:func:`samm.exports.export_files`: the design
        sheet as JSON and CSV, the drawing as SVG and, with ezdxf and matplotlib installed, DXF
        and PDF, the parts
        list and hole table as CSV and JSON, the design's kinematics as C code) as one zip,
        built in memory: the browser saves it where the user says."""
        import importlib.util
        import zipfile

        from ..exports import ExportError, export_files

        try:
            _, files = export_files(self.path, i,
                                    dxf=importlib.util.find_spec("ezdxf") is not None,
                                    pdf=importlib.util.find_spec("matplotlib") is not None,
                                    code="c")
        except ExportError as exc:
            raise ClientError(422, str(exc)) from None
        buf = io.BytesIO()
        with zipfile.ZipFile(buf, "w", zipfile.ZIP_DEFLATED) as z:
            for name, data in files.values():
                z.writestr(name, data)
        return buf.getvalue()

    def export_filename(self, i: int) -> str:
        return f"{safe_name(self.study.name)}-design-{i}-export.zip"
