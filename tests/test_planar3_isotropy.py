"""Isotropy of the symmetric 3-RRR, 3-PRR and 3-RPR (issue 18): a closed-form conditioning
anchor.

With the plate's centre P at the base's centre, every orientation phi and every leg in the same
working mode, the design is symmetric under a turn of 120 degrees: leg i+1 is leg i turned.
The rows of the homogenized inverse Jacobian, r_i = (w_i, (o_i x w_i)/L) / b_i (w_i = C_i - B_i
the distal link, o_i = C_i - P, b_i the actuator's column of B), then have equal |w_i|, equal
m = o_i x w_i and equal |b_i|, and the w_i sum to zero, so

    sum_i r_i r_i^T = (1/b^2) diag(3/2 |w|^2, 3/2 |w|^2, 3 m^2 / L^2):

(the 3-RPR alike, with its legs for w_i and b_i = |w_i|): the translation singular value
(double) is |w| sqrt(3/2) / |b|, the rotation one
sqrt(3) |m| / (L |b|), and with rho = L / (sqrt(2) d), d = |m| / |w| the distance from P to a
distal link's line,

    1/kappa(L) = min(rho, 1/rho),  kappa = 1 (isotropy) exactly at L* = sqrt(2) d.

That is the isotropy condition of Angeles's characteristic length (the L minimizing kappa;
J. Angeles, *Fundamentals of Robotic Mechanical Systems*; F. Zanganeh and J. Angeles,
"Kinematic isotropy and the optimum design of parallel manipulators", IJRR 16(2), 1997) worked
out here for samm's symmetric designs. It is derived, not copied: no published 3-RRR or 3-PRR
number (forward kinematics solutions, singular pose, conditioning value) could be read and
verified when this was written (only abstracts were reachable), so the anchor is this exact
value, kappa = 1, at a pose and length given in closed form. It checks samm's 1/kappa (the
NumPy reference of the layer, its Numba map kernel and the best-L search) independently of the
SVD the code uses.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from _isotropy import isotropic_length as _isotropic_length
from samm import maps
from samm.analysis.dexterity import best_characteristic_length
from samm.mechanisms.prr3 import Prr3
from samm.mechanisms.rpr3 import Rpr3
from samm.mechanisms.rrr3 import Rrr3

PLATE = 2.0 / math.sqrt(3.0)  # the thesis's plate of side 2
DESIGNS = [
    Rrr3(base_radius=6.0, plate_radius=PLATE, l1=4.0, l2=4.0),
    Rrr3(base_radius=5.0, plate_radius=1.5, l1=3.0, l2=4.5, working_mode="---",
         assembly_mode="+"),
    Prr3(base_radius=5.0, plate_radius=PLATE, l=6.0),
    Prr3(base_radius=4.0, plate_radius=1.0, l=5.0, rail_angle=math.radians(75.0),
         working_mode="---", assembly_mode="-"),
]
IDS = ["rrr3", "rrr3-mode---", "prr3", "prr3-rail75-mode---"]
PHIS = (0.0, math.radians(7.0), math.radians(-12.0))


def _expected(length, best):
    rho = length / best
    return min(rho, 1.0 / rho)


@pytest.mark.parametrize("mech", DESIGNS, ids=IDS)
@pytest.mark.parametrize("phi", PHIS)
def test_the_symmetric_pose_is_isotropic_at_the_closed_form_length(mech, phi):
    pose = [0.0, 0.0, phi]
    best = _isotropic_length(mech, pose)
    for factor in (1.0, 0.5, 1.7, 3.0):
        length = factor * best
        got = mech.pose_layer("conditioning", [pose], {"characteristic_length": length})[0]
        assert got == pytest.approx(_expected(length, best), rel=1e-12)
    assert mech.pose_layer("conditioning", [pose], {"characteristic_length": best})[0] \
        == pytest.approx(1.0, abs=1e-12)


@pytest.mark.parametrize("mech", DESIGNS, ids=IDS)
def test_the_map_kernel_gives_the_closed_form_at_the_centre(mech):
    """The Numba map kernel (not only the NumPy reference): a grid with a point at P = 0 and
    one orientation, so the conditioning layer there is 1/kappa of that pose."""
    phi = PHIS[1]
    best = _isotropic_length(mech, [0.0, 0.0, phi])
    half = mech.grid_half_width()
    cx, cy = mech.grid_center()
    assert (cx, cy) == (0.0, 0.0)
    step = half / 10.0
    for length in (best, 0.6 * best):
        fmap = maps.phi_range_map(mech, step=step, phi_min=phi, phi_max=phi, phi_step=0.1,
                                  threshold=0.0, layers=["conditioning"],
                                  layer_options={"characteristic_length": length})
        ix, iy = int(np.argmin(np.abs(fmap.xs))), int(np.argmin(np.abs(fmap.ys)))
        assert abs(fmap.xs[ix]) < 1e-9 * half
        assert abs(fmap.ys[iy]) < 1e-9 * half
        assert fmap.values[iy, ix] != 0
        assert fmap.layers["conditioning"][iy, ix] == pytest.approx(_expected(length, best),
                                                                    rel=1e-7)


@pytest.mark.parametrize("mech", DESIGNS, ids=IDS)
def test_the_best_length_search_finds_the_isotropic_length(mech):
    pose = [0.0, 0.0, PHIS[2]]
    best = _isotropic_length(mech, pose)
    found = best_characteristic_length(mech, pose, xtol=1e-10)
    assert found == pytest.approx(best, rel=1e-6)
    # ... and the same with tight bounds that exclude it: the nearer bound
    assert best_characteristic_length(mech, pose, (2.0 * best, 5.0 * best)) \
        == pytest.approx(2.0 * best, rel=1e-5)


def test_off_centre_the_pose_is_not_isotropic():
    """The closed form is the symmetric pose's: moved off centre, no L gives kappa = 1."""
    mech = DESIGNS[0]
    pose = [0.8, -0.3, 0.0]
    best = best_characteristic_length(mech, pose)
    assert mech.pose_layer("conditioning", [pose], {"characteristic_length": best})[0] < 0.99


# A symmetric 3-RPR: an equilateral base of side 8 and the thesis's plate (equilateral, side 2,
# the handle at its centroid), the handle at the base's centroid G. At phi = 0 the legs are
# radial (d = 0: a type-2 singularity), so the orientations are off 0.
SIDE = 8.0
RPR3 = Rpr3(base_q=(SIDE, 0.0), base_r=(SIDE / 2.0, SIDE * math.sqrt(3.0) / 2.0))
CENTROID = (SIDE / 2.0, SIDE * math.sqrt(3.0) / 6.0)


@pytest.mark.parametrize("phi", [0.3, -0.5, 1.0])
def test_the_symmetric_3rpr_is_isotropic_at_the_closed_form_length(phi):
    pose = [*CENTROID, phi]
    best = _isotropic_length(RPR3, pose)
    for factor in (1.0, 0.5, 2.5):
        length = factor * best
        got = RPR3.pose_layer("conditioning", [pose], {"characteristic_length": length})[0]
        assert got == pytest.approx(_expected(length, best), rel=1e-12)
    assert best_characteristic_length(RPR3, pose, xtol=1e-10) == pytest.approx(best, rel=1e-6)
