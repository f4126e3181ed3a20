"""The base circle of the symmetric 3-RRR and 3-PRR: the cosines and sines of the joints'
angles a_i = 210, 330, 90 degrees, exact, without Numba (the kernels of
:mod:`samm.mechanisms._planar._kernels` read them as constants; the generated C code of
:mod:`samm.exports.ccode` writes them without loading any kernel)."""

from __future__ import annotations

import math

__all__ = ["CA", "SNA"]
__kernel_constants__ = True  # read by compiled kernels: covered by samm._jit's cache stamp

_R3 = math.sqrt(3.0)
CA = (-0.5 * _R3, 0.5 * _R3, 0.0)
SNA = (-0.5, -0.5, 1.0)
