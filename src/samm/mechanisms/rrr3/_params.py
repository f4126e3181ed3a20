"""The 3-RRR kernels' parameter layout and codes, without the kernels (no Numba).

The packed parameter vector's indices (:data:`PARAMS`; :attr:`samm.mechanisms.rrr3.Rrr3.params`
describes them) and the hanging-plate solver's bound and status codes (the 3-RPR's,
:mod:`samm.mechanisms.rpr3.hanging`): :mod:`samm.mechanisms.rrr3._kernels` reads them (compiled
in as constants), and the class reads them without importing a kernel.

The layout is the general geometry only: the base joints A_i (the motors' axes), the plate
joints c_i in the plate frame, each leg's proximal and distal lengths, the working and
assembly modes, the type-2 margin, the motor limits.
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

__all__ = ["A1X", "A1Y", "A2X", "A2Y", "A3X", "A3Y", "C1X", "C1Y", "C2X", "C2Y", "C3X", "C3Y",
           "L1A", "L1B", "L1C", "L2A", "L2B", "L2C", "MAX_SOLUTIONS", "MOTOR_LIMITED",
           "N_PARAMS", "PARAMS", "Q1_LO", "Q1_WIDTH", "Q2_LO", "Q2_WIDTH", "Q3_LO", "Q3_WIDTH",
           "S1", "S2", "S3", "SA", "T2", "TRACK_INVALID_LENGTHS", "TRACK_MODE_CHANGE",
           "TRACK_NO_CONVERGENCE", "TRACK_OK", "TRACK_SINGULAR"]

A1X, A1Y, A2X, A2Y, A3X, A3Y = range(6)  # base joints A_i (x_i at 2 i, y_i at 2 i + 1)
C1X, C1Y, C2X, C2Y, C3X, C3Y = range(6, 12)  # plate joints c_i in the plate frame
L1A, L1B, L1C = range(12, 15)  # proximal lengths l1_i (leg i at L1A + i)
L2A, L2B, L2C = range(15, 18)  # distal lengths l2_i
S1, S2, S3, SA, T2 = range(18, 23)
Q1_LO, Q1_WIDTH, Q2_LO, Q2_WIDTH, Q3_LO, Q3_WIDTH, MOTOR_LIMITED = range(23, 30)
N_PARAMS = 30
PARAMS = ("a1_x", "a1_y", "a2_x", "a2_y", "a3_x", "a3_y", "c1_x", "c1_y", "c2_x", "c2_y",
          "c3_x", "c3_y", "l1_1", "l1_2", "l1_3", "l2_1", "l2_2", "l2_3", "s1", "s2", "s3", "sa",
          "min_transmission", "q1_lo", "q1_width", "q2_lo", "q2_width", "q3_lo", "q3_width",
          "motor_limited")
