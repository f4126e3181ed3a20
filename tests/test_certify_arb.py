"""samm's interval enclosures against Arb (python-flint), a well-kept interval library
(issue 34, item 2; method.md §3.5).

The mechanisms' conditions are written once (:mod:`samm.certify.expressions`); the same code runs
on Arb balls unchanged (their ``sin``, ``cos``, ``sqrt`` methods and arithmetic). For every
mechanism and random boxes over its handle grid: (1) at random points of a box, Arb's rigorous
ball of each condition's exact value lies inside samm's enclosure of the condition over the box
(the centred form intersected with the natural one), compared exactly (Arb's own comparisons
of balls with the float ends); (2) samm's enclosure and Arb's natural enclosure over the whole
box overlap (both hold the range).
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from samm.certify import interval as iv
from samm.certify.expressions import conditions
from samm.study import load_study

flint = pytest.importorskip(
    "flint", reason="python-flint (Arb) is not installed: pip install 'python-flint>=0.7,<1'")

PRESETS = ["harris2010", "serial2r-demo", "haply-2diy", "desktop-pantograph",
           "icube-pantograph", "rrr3-demo", "kotlarski2012-3rrr", "prr3-demo"]


def _boxes(mech, rng, n, size):
    (cx, cy), h = mech.grid_center(), mech.grid_half_width()
    d = len(mech.pose)
    scale = np.array([h, h, 1.0][:d])
    centre = np.array([cx, cy, 0.0][:d]) + (2 * rng.random((n, d)) - 1) * scale
    width = size * scale * (0.1 + rng.random((n, d)))
    return centre - width, centre + width


def _samm(mech, lo, hi, sign, threshold):
    duals, centres = iv.variables(lo, hi)
    natural = conditions(mech, duals, sign, threshold)
    at_c = conditions(mech, centres, sign, threshold)
    return [iv.mean_value(a[1], b[1], duals) for a, b in zip(natural, at_c, strict=True)]


def _arb(mech, coords, sign, threshold):
    with flint.ctx.workprec(128):
        return [c[1] for c in conditions(mech, coords, sign, threshold)]


@pytest.mark.parametrize("preset", PRESETS)
@pytest.mark.parametrize("size", [1e-3, 3e-2])
def test_arb_point_balls_lie_in_samm_enclosures(preset, size, rng):
    mech = load_study(preset=preset).mechanism
    lo, hi = _boxes(mech, rng, 40, size)
    checked = 0
    for sign in (1.0, -1.0):
        with np.errstate(all="ignore"):
            enclosures = _samm(mech, lo, hi, sign, 0.1)
        for b in range(len(lo)):
            for t in rng.random((5, lo.shape[1])):
                p = lo[b] + t * (hi[b] - lo[b])
                balls = _arb(mech, [flint.arb(float(v)) for v in p], sign, 0.1)
                for e, ball in zip(enclosures, balls, strict=True):
                    elo, ehi = float(np.broadcast_to(e.lo, (len(lo),))[b]), \
                        float(np.broadcast_to(e.hi, (len(lo),))[b])
                    if not ball.is_finite():  # out of a formula's domain (a leg too short)
                        continue
                    assert elo == -math.inf or flint.arb(elo) <= ball, (preset, b, p, elo, ball)
                    assert ehi == math.inf or ball <= flint.arb(ehi), (preset, b, p, ehi, ball)
                    checked += 1
    assert checked >= 200  # most points are in every formula's domain


@pytest.mark.parametrize("preset", PRESETS)
def test_samm_and_arb_box_enclosures_overlap(preset, rng):
    mech = load_study(preset=preset).mechanism
    lo, hi = _boxes(mech, rng, 40, 1e-2)
    with np.errstate(all="ignore"):
        enclosures = _samm(mech, lo, hi, 1.0, 0.1)
    for b in range(len(lo)):
        box = [flint.arb(float(a)).union(flint.arb(float(c))) for a, c in zip(lo[b], hi[b],
                                                                             strict=True)]
        balls = _arb(mech, box, 1.0, 0.1)
        for e, ball in zip(enclosures, balls, strict=True):
            elo = float(np.broadcast_to(e.lo, (len(lo),))[b])
            ehi = float(np.broadcast_to(e.hi, (len(lo),))[b])
            if not ball.is_finite() or not (math.isfinite(elo) and math.isfinite(ehi)):
                continue
            assert not ball < flint.arb(elo), (preset, b)
            assert not ball > flint.arb(ehi), (preset, b)
