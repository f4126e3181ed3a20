"""The 3-RRR kernels' parameter layout and codes, without the kernels (no Numba).

The packed parameter vector's indices (:data:`PARAMS`; :attr:`samm.mechanisms.rrr3.Rrr3.params`
describes them) and the hanging-plate solver's bound and status codes (the 3-RPR's,
:mod:`samm.mechanisms.rpr3.hanging`): :mod:`samm.mechanisms.rrr3._kernels` reads them (compiled
in as constants), and the class reads them without importing a kernel.
"""

from __future__ import annotations

from ..rpr3.hanging import (
    MAX_SOLUTIONS,
    TRACK_INVALID_LENGTHS,
    TRACK_MODE_CHANGE,
    TRACK_NO_CONVERGENCE,
    TRACK_OK,
    TRACK_SINGULAR,
)

# in the kernel cache stamp (samm._jit): the kernels read these names
__kernel_constants__ = True

__all__ = ["L1", "L2", "MAX_SOLUTIONS", "MOTOR_LIMITED", "N_PARAMS", "PARAMS", "Q1_LO", "Q1_WIDTH",
           "Q2_LO", "Q2_WIDTH", "Q3_LO", "Q3_WIDTH", "RB", "RP", "S1", "S2", "S3", "SA", "T2",
           "TRACK_INVALID_LENGTHS", "TRACK_MODE_CHANGE", "TRACK_NO_CONVERGENCE", "TRACK_OK",
           "TRACK_SINGULAR"]

RB, RP, L1, L2, S1, S2, S3, SA, T2 = range(9)
Q1_LO, Q1_WIDTH, Q2_LO, Q2_WIDTH, Q3_LO, Q3_WIDTH, MOTOR_LIMITED = range(9, 16)
N_PARAMS = 16
PARAMS = ("base_radius", "plate_radius", "l1", "l2", "s1", "s2", "s3", "sa", "min_transmission",
          "q1_lo", "q1_width", "q2_lo", "q2_width", "q3_lo", "q3_width", "motor_limited")
