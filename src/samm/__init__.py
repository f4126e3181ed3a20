"""samm: optimal kinematic design of parallel haptic interfaces.

SAMM stands for singularity avoidance / manipulability maximization (Harris 2010). The Python
API uses radians and ndarrays; study files, the command line and JSON use degrees.

Importing ``samm`` pulls in no plotting, web or distributed library, and compiles nothing.

Examples
--------
>>> import samm
>>> mech = samm.Rpr3(base_q=(10.0, 0.0), base_r=(5.0, 8.0))
>>> len(samm.forward_kinematics(mech, [6.0, 6.0, 6.0]))
2
"""

from .errors import ConfigError, SammError, SingularPoseError
from .mechanisms.rpr3 import (  # the 3-RPR's own: vectorized or allocation-free versions
    Rpr3,
    Tracker,
    forward_kinematics_batch,
    manipulability,
    track,
)
from .study import Study, WorkspaceSettings, load_study


# The kinematics of any registered mechanism: each calls the mechanism's protocol method (for
# the 3-RPR the same functions as samm.mechanisms.rpr3's, so the same objects come back).
def inverse_kinematics(mech, pose):
    """Actuator values of a pose (radians for revolute actuators): ``mech.ik(pose)``."""
    return mech.ik(pose)


def forward_kinematics(mech, values):
    """Every pose of actuator values, each with its det J (a
    :class:`~samm.mechanisms.base.Solutions`): ``mech.fk(values)``."""
    return mech.fk(values)


def jacobian(mech, pose):
    """The Jacobian at a pose, in the mechanism's convention (``mech.jacobian_doc``):
    ``mech.jacobian_at(pose)``."""
    return mech.jacobian_at(pose)


def handle_wrench(mech, pose, forces):
    """The handle wrench that actuator forces or torques produce:
    ``mech.wrench_from_forces(pose, forces)``."""
    return mech.wrench_from_forces(pose, forces)


def actuator_forces(mech, pose, wrench):
    """The actuator forces or torques that render a handle wrench:
    ``mech.forces_for_wrench(pose, wrench)``."""
    return mech.forces_for_wrench(pose, wrench)


__version__ = "0.1.0"

__all__ = [
    "ConfigError",
    "Rpr3",
    "SammError",
    "SingularPoseError",
    "Study",
    "Tracker",
    "WorkspaceSettings",
    "__version__",
    "actuator_forces",
    "forward_kinematics",
    "forward_kinematics_batch",
    "handle_wrench",
    "inverse_kinematics",
    "jacobian",
    "load_study",
    "manipulability",
    "track",
]
