"""The design explorer: ``samm explore DIR`` serves a finished run to a local web app.

The designer sets thresholds, objectives, the reduction method and its deltas, and trade-off
weights; the server recomputes the post-threshold, Pareto and reduced sets and the ranking with
:mod:`samm.selection` (the same chain as ``samm optimize``) on the run's candidate table, and
renders each design's map with :func:`samm.plotting.plot_evaluation`. A chosen design can be
exported as a study file that ``samm evaluate`` and ``samm fk`` read (carrying the selection
as tuned in the page) or as its engineering drawing (:mod:`samm.exports`), the ranked reduced
set as CSV.

The page (``static/``: plain JS drawing SVG, nothing fetched from elsewhere) plots any two
characteristics against each other (zoom with the wheel, pan by dragging), the objectives in
parallel coordinates (brushing an axis dims the designs outside its range), a search's
hypervolume per generation, and keeps its state in the address's fragment so that a reload or
a shared link restores it; labels, units and explanations come from the characteristics
registry (:mod:`samm.workspaces.characteristics`) through ``/api/run``.

FastAPI and uvicorn (``pip install samm[explore]``) are imported only by :func:`create_app` and
:func:`serve`; the run-reading and selection parts (:class:`ExplorerRun`) need neither.

- :mod:`.server`: the FastAPI app and its routes, and serving it (:func:`serve`);
- :mod:`.state`: :class:`ExplorerRun`, the run read once and the answers computed on it;
- :mod:`.request`: a ``/api/select`` body validated into selection settings;
- :mod:`.exports`: a design's downloads (its study file, its engineering export as a zip);
- :mod:`.guard`: what the server accepts and how it answers (:class:`ClientError`, the body
  limit, the allowed Host names, the security headers).
"""

from __future__ import annotations

from typing import TYPE_CHECKING

from .._lazy import lazy_exports
from .guard import ClientError

if TYPE_CHECKING:  # the same names for type checkers and the API reference (never run)
    from .server import ExplorerRun, create_app, serve

# The server and the run state reach the sweep's and the selection's kernels (and so Numba):
# they are imported on first use (PEP 562, :mod:`samm._lazy`), so that ``samm explore --help``
# and the other study commands' parsers, which read this package's defaults, import none.
_WHERE = {"ExplorerRun": ".server", "create_app": ".server", "serve": ".server"}
__getattr__, __dir__ = lazy_exports(__name__, _WHERE)

__all__ = ["ClientError", "ExplorerRun", "create_app", "serve"]
