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
from .mechanisms.rpr3 import (
    Rpr3,
    Tracker,
    actuator_forces,
    forward_kinematics,
    forward_kinematics_batch,
    handle_wrench,
    inverse_kinematics,
    jacobian,
    manipulability,
    track,
)
from .study import Study, WorkspaceSettings, load_study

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
