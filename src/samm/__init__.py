"""samm: optimal kinematic design of parallel haptic interfaces.

SAMM stands for singularity avoidance / manipulability maximization (Harris 2010). The Python
API uses radians and ndarrays; study files, the command line and JSON use degrees.

Importing ``samm`` pulls in no plotting, web or distributed library, no Numba and no kernel,
and compiles nothing: the API's names are imported on first use (:mod:`samm._lazy`).

Examples
--------
>>> import samm
>>> mech = samm.Rpr3(base_q=(10.0, 0.0), base_r=(5.0, 8.0))
>>> len(samm.forward_kinematics(mech, [6.0, 6.0, 6.0]))
2

The same functions take every registered mechanism (``samm.registered_mechanisms()``):

>>> arm = samm.Serial2R(a1=2.0, a2=1.5)
>>> round(float(samm.manipulability_at(arm, [1.5, 1.0])), 6) == round(
...     float(arm.det_j_at([1.5, 1.0])), 6)
True
>>> sorted(samm.registered_mechanisms())
['delta', 'fivebar', 'prr3', 'rpr3', 'rrr3', 'serial2r']
"""

from typing import TYPE_CHECKING

from ._lazy import lazy_exports
from .errors import ConfigError, SammError, SingularPoseError

if TYPE_CHECKING:  # the same names for type checkers and the API reference (never run)
    from .analysis.evaluation import evaluate
    from .io.run import FinishedRun
    from .mechanisms import mechanism_from_table, registered_mechanisms
    from .mechanisms.delta import Delta
    from .mechanisms.fivebar import FiveBar
    from .mechanisms.prr3 import Prr3
    from .mechanisms.rpr3 import Rpr3, Tracker, forward_kinematics_batch, manipulability, track
    from .mechanisms.rrr3 import Rrr3
    from .mechanisms.serial2r import Serial2R
    from .runs import run_study
    from .study import Study, WorkspaceSettings, load_study

# The public API beside the errors, imported on first use (PEP 562, :mod:`samm._lazy`): `import
# samm` imports no kernel and no Numba; a mechanism's class imports that mechanism.
_WHERE = {
    "Delta": ".mechanisms.delta",
    "FinishedRun": ".io.run",
    "FiveBar": ".mechanisms.fivebar",
    "Prr3": ".mechanisms.prr3",
    # the 3-RPR's own: vectorized or allocation-free versions
    "Rpr3": ".mechanisms.rpr3",
    "Tracker": ".mechanisms.rpr3",
    "forward_kinematics_batch": ".mechanisms.rpr3",
    "manipulability": ".mechanisms.rpr3",
    "track": ".mechanisms.rpr3",
    "Rrr3": ".mechanisms.rrr3",
    "Serial2R": ".mechanisms.serial2r",
    "mechanism_from_table": ".mechanisms",
    "registered_mechanisms": ".mechanisms",
    "Study": ".study",
    "WorkspaceSettings": ".study",
    "load_study": ".study",
    # one design, a whole study and its finished run (each displays itself in a notebook)
    "evaluate": ".analysis.evaluation",
    "run_study": ".runs",
}
__getattr__, __dir__ = lazy_exports(__name__, _WHERE)


# The kinematics of any registered mechanism: each calls the mechanism's protocol method (for
# the 3-RPR the same functions as samm.mechanisms.rpr3's, so the same objects come back).
def _finite_values(key: str, value):
    """:func:`samm._checks.finite_values` (imported when first called: it needs NumPy)."""
    from ._checks import finite_values

    return finite_values(key, value)


def inverse_kinematics(mech, pose):
    """Actuator values of a pose (radians for revolute actuators): ``mech.ik(pose)``."""
    return mech.ik(_finite_values("pose", pose))


def forward_kinematics(mech, values):
    """Every pose of actuator values, each with its det J (a
    :class:`~samm.mechanisms.base.Solutions`): ``mech.fk(values)``."""
    return mech.fk(_finite_values("values", values))


def jacobian(mech, pose):
    """The Jacobian at a pose, in the mechanism's convention (``mech.jacobian_doc``):
    ``mech.jacobian_at(pose)``."""
    return mech.jacobian_at(_finite_values("pose", pose))


def handle_wrench(mech, pose, forces):
    """The handle wrench that actuator forces or torques produce:
    ``mech.wrench_from_forces(pose, forces)``."""
    return mech.wrench_from_forces(_finite_values("pose", pose), _finite_values("forces", forces))


def manipulability_at(mech, pose):
    """The manipulability omega the maps use at a pose (method.md §2.11; the thesis's det J
    for the 3-RPR): ``mech.manipulability_at(pose)``."""
    return mech.manipulability_at(_finite_values("pose", pose))


def actuator_forces(mech, pose, wrench):
    """The actuator forces or torques that render a handle wrench:
    ``mech.forces_for_wrench(pose, wrench)``."""
    return mech.forces_for_wrench(_finite_values("pose", pose), _finite_values("wrench", wrench))


__version__ = "0.1.0"

__all__ = [
    "ConfigError",
    "Delta",
    "FinishedRun",
    "FiveBar",
    "Prr3",
    "Rpr3",
    "Rrr3",
    "SammError",
    "Serial2R",
    "SingularPoseError",
    "Study",
    "Tracker",
    "WorkspaceSettings",
    "__version__",
    "actuator_forces",
    "evaluate",
    "forward_kinematics",
    "forward_kinematics_batch",
    "handle_wrench",
    "inverse_kinematics",
    "jacobian",
    "load_study",
    "manipulability",
    "manipulability_at",
    "mechanism_from_table",
    "registered_mechanisms",
    "run_study",
    "track",
]
