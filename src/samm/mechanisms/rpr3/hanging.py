"""The hanging-plate solver: the 3-RPR's forward kinematics as a public kernel API.

A plate hung from three points by three links of given lengths is a 3-RPR: the 3-RRR's plate
hangs from its elbows by the distal links, the 3-PRR's from its sliders. Those mechanisms build
the equivalent 3-RPR's packed parameter vector (:data:`PARAMS`, :data:`N_PARAMS` values: the
three base points, then the plate's h1, h2, beta, e, alpha and the stroke [d_min, d_max]) and
call these kernels, which are the 3-RPR's own (defined in its private kernel module, so the
3-RPR's results are the same code, bit for bit):

- :func:`fk_all` ``(params, d1, d2, d3, out_poses, out_det)``: every real assembly mode of leg
  lengths (d1, d2, d3), at most :data:`MAX_SOLUTIONS`, by the polynomial in tan(phi / 2), each
  verified by inverse kinematics; the number of poses, -1 for a continuum.
- :func:`track` ``(params, lengths, previous, out, max_iter)``: the pose nearest ``previous``
  by Newton's method, with a ``TRACK_*`` status.
"""

from __future__ import annotations

from typing import TYPE_CHECKING

from ..._lazy import lazy_exports
from ._params import (
    MAX_SOLUTIONS,
    N_PARAMS,
    PARAMS,
    TRACK_INVALID_LENGTHS,
    TRACK_MODE_CHANGE,
    TRACK_NO_CONVERGENCE,
    TRACK_OK,
    TRACK_SINGULAR,
)

# in the kernel cache stamp (samm._jit): the 3-RRR's and 3-PRR's kernels read these names
__kernel_constants__ = True

# The kernels themselves are imported on first use (the constants above need no Numba: the
# 3-RRR's and 3-PRR's kernel-free _params modules read them here); Numba's compiler reads
# ``hanging.fk_all`` through the same getattr.
__getattr__, __dir__ = lazy_exports(__name__, {"fk_all": "samm.mechanisms.rpr3._kernels",
                                                "track": "samm.mechanisms.rpr3._kernels"})
if TYPE_CHECKING:  # the lazy names, for type checkers and linters
    from ._kernels import fk_all, track

__all__ = ["MAX_SOLUTIONS", "N_PARAMS", "PARAMS", "TRACK_INVALID_LENGTHS", "TRACK_MODE_CHANGE",
           "TRACK_NO_CONVERGENCE", "TRACK_OK", "TRACK_SINGULAR", "fk_all", "track"]
