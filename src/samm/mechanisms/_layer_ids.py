"""The integer id of each map layer's per-pose kernels in :mod:`samm.mechanisms._dispatch`.

The layers themselves (name, reduction, dimension, label, doc) are registered in
:mod:`samm.maps.layers`; these ids only let the compiled dispatch pick a mechanism's kernel for
a layer with an integer (Numba's on-disk cache needs plain globals, not function arguments),
and the codes of the reductions over phi (:data:`samm.maps.layers.REDUCTIONS`), here so that the
registry reads them without importing the kernels.
"""

__kernel_constants__ = True

DET_J = 0
CONDITIONING = 1
FORCE = 2
DEXTERITY = 3  # issue 18: the conditioning layer's per-pose kernel, reduced by the mean
TORQUE = 4  # issue 15: the isotropic torque (3-DOF mechanisms)
WRENCH = 5  # issue 15: the margin of a required wrench (force and torque)
CLEARANCE = 16  # issue 28: the smallest distance between checked links ([build] link_width)

N_LAYER_ARGS = 8
"""Width of a layer's row of arguments (from the study) and of per-design constants."""

MAX_ACTUATORS = 4
"""Slots of a per-actuator layer option (``actuator_limit``) in a layer's argument row."""

REDUCE_MEAN = 0
REDUCE_MIN = 1
REDUCE_MAX = 2
"""The codes of a layer's reduction over phi in the map kernels (:mod:`samm.maps._kernels`)."""
