"""The 3-PRR kernels' parameter layout and codes, without the kernels (no Numba).

The packed parameter vector's indices (:data:`PARAMS`; :attr:`samm.mechanisms.prr3.Prr3.params`
describes them) and the hanging-plate solver's bound and status code (the 3-RPR's,
:mod:`samm.mechanisms.rpr3.hanging`): :mod:`samm.mechanisms.prr3._kernels` reads them (compiled
in as constants), and the class reads them without importing a kernel.
"""

from __future__ import annotations

from ..rpr3.hanging import MAX_SOLUTIONS, TRACK_INVALID_LENGTHS

# in the kernel cache stamp (samm._jit): the kernels read these names
__kernel_constants__ = True

__all__ = ["GAMMA", "MAX_SOLUTIONS", "N_PARAMS", "PARAMS", "RB", "RHO_MAX", "RHO_MIN", "RP", "S1",
           "S2", "S3", "SA", "T1", "TRACK_INVALID_LENGTHS", "L"]

RB, RP, L, GAMMA, RHO_MIN, RHO_MAX, S1, S2, S3, SA, T1 = range(11)
N_PARAMS = 11
PARAMS = ("base_radius", "plate_radius", "l", "rail_angle", "rho_min", "rho_max", "s1", "s2",
          "s3", "sa", "min_transmission")
