"""Certified workspaces (issue 34): prove by interval arithmetic and branch-and-bound that a
design's workspace holds its conditions between the grid points (method.md §3.5).

- :mod:`.interval`: vectorized intervals with outward rounding, interval gradients and the
  centred (mean-value) form;
- :mod:`.expressions`: each mechanism's conditions (the mapped manipulability's sign and
  threshold, the actuator limits, the type-2 margin), written once for point and interval
  evaluation;
- :mod:`.search`: the branch-and-bound over boxes;
- :mod:`.workspace`: the region of one workspace (its grid cells x the orientation range) and
  the workspace a finished run chose for a design (``samm certify``).
"""

from __future__ import annotations

from .expressions import supported
from .search import SearchResult, branch_and_bound
from .workspace import REGIONS, certify_design, certify_workspace, region_boxes

__all__ = ["REGIONS", "SearchResult", "branch_and_bound", "certify_design", "certify_workspace",
           "region_boxes", "supported"]
