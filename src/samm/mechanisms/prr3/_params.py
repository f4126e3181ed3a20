"""The 3-PRR kernels' parameter layout and codes, without the kernels (no Numba).

The packed parameter vector (:data:`PARAMS`; :attr:`samm.mechanisms.prr3.Prr3.params`
describes it) holds the general geometry only: the rails' origins A_i (``A1_X`` .. ``A3_Y``),
their absolute direction angles theta_i (``TH1`` .. ``TH3``, radians from +x), the plate joints
c_i in the plate frame (``C1_X`` .. ``C3_Y``), the distal links l_i (``L1`` .. ``L3``), the
stroke, the working mode's signs, the assembly mode's sign and the type-1 margin. The
hanging-plate solver's bound and status code are the 3-RPR's
(:mod:`samm.mechanisms.rpr3.hanging`). :mod:`samm.mechanisms.prr3._kernels` reads these
(compiled in as constants), and the class reads them without importing a kernel.
"""

from __future__ import annotations

from ..rpr3.hanging import MAX_SOLUTIONS, TRACK_INVALID_LENGTHS, TRACK_OK

# in the kernel cache stamp (samm._jit): the kernels read these names
__kernel_constants__ = True

__all__ = ["A1_X", "C1_X", "L1", "MAX_SOLUTIONS", "N_PARAMS", "PARAMS", "RHO_MAX", "RHO_MIN",
           "S1", "S2", "S3", "SA", "T1", "TH1", "TRACK_INVALID_LENGTHS", "TRACK_OK"]

A1_X = 0  # A_i = (params[A1_X + 2 i], params[A1_X + 2 i + 1])
TH1 = 6  # theta_i = params[TH1 + i]
C1_X = 9  # c_i = (params[C1_X + 2 i], params[C1_X + 2 i + 1])
L1 = 15  # l_i = params[L1 + i]
RHO_MIN, RHO_MAX, S1, S2, S3, SA, T1 = range(18, 25)
N_PARAMS = 25
PARAMS = ("a1_x", "a1_y", "a2_x", "a2_y", "a3_x", "a3_y", "theta1", "theta2", "theta3",
          "c1_x", "c1_y", "c2_x", "c2_y", "c3_x", "c3_y", "l1", "l2", "l3", "rho_min",
          "rho_max", "s1", "s2", "s3", "sa", "min_transmission")
