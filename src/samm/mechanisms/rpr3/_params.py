"""The 3-RPR kernels' parameter layout and codes, without the kernels (no Numba).

The packed parameter vector's indices (:data:`PARAMS`), the forward kinematics' bounds and the
tracking solver's status codes: :mod:`samm.mechanisms.rpr3._kernels` reads them (compiled in
as constants), and the class (:mod:`samm.mechanisms.rpr3.geometry`) and its kinematics read
them without importing a kernel.
"""

from __future__ import annotations

# in the kernel cache stamp (samm._jit): the kernels read these names
__kernel_constants__ = True

# Layout of the packed parameter vector.
P_X, P_Y, Q_X, Q_Y, R_X, R_Y, H1, H2, BETA, E, ALPHA, D_MIN, D_MAX = range(13)
N_PARAMS = 13
PARAMS = (
    "p_x", "p_y", "q_x", "q_y", "r_x", "r_y", "h1", "h2", "beta", "e", "alpha", "d_min", "d_max"
)

MAX_SOLUTIONS = 6
# Forward kinematics accepts a solution whose inverse kinematics matches the given lengths to this
# relative residual (max |d_ik - d| / max d).
FK_RESIDUAL = 1e-9

# Status codes of the tracking solver.
TRACK_OK = 0
TRACK_NO_CONVERGENCE = 1
TRACK_MODE_CHANGE = 2
TRACK_SINGULAR = 3
TRACK_INVALID_LENGTHS = 4
