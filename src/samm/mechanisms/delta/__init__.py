"""The Delta of R. E. Stamper (1997): kinematics in plain NumPy (issue 35, first step).

R. E. Stamper, *A Three Degree of Freedom Parallel Manipulator with Only Translational Degrees of
Freedom*, PhD thesis 97-4, University of Maryland, 1997. This subpackage is not (yet) a
registered mechanism type: it holds the design (:class:`Delta`, Stamper's parameters; the Novint
Falcon as libnifalcon has it), the inverse kinematics of every leg branch (:func:`ik_all`), the
forward kinematics with every real pose (:func:`fk`, Stamper's dialytic elimination done
numerically) and its brute-force oracle (:func:`fk_brute_force`), the Jacobian with both
singularity types (:func:`jacobian`), statics (:func:`torques`) and tracking FK (:func:`track`).

Examples
--------
>>> import numpy as np
>>> poses = fk(Delta.stamper_table31(), np.radians([10.0, 45.0, 35.0]))
>>> len(poses)
16
"""

from ._geometry import FALCON_COMMIT, Delta, falcon_encoder_to_theta, falcon_theta_to_encoder
from .fk import FKResult, fk, leg_centres, torus_residuals
from .ik import FALCON_MODES, LEG_MODE_LABELS, ik, ik_all, leg_frames, leg_point
from .jacobian import JacobianParts, jacobian, torques, track
from .reference import fk_brute_force

__all__ = ["FALCON_COMMIT", "FALCON_MODES", "LEG_MODE_LABELS", "Delta", "FKResult",
           "JacobianParts", "falcon_encoder_to_theta", "falcon_theta_to_encoder", "fk",
           "fk_brute_force", "ik", "ik_all", "jacobian", "leg_centres", "leg_frames",
           "leg_point", "torques", "torus_residuals", "track"]
