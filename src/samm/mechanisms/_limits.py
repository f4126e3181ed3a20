"""Per-actuator force limits in the force kernels: the 3-actuator ones (3-RPR, 3-RRR, 3-PRR)
and the 2-actuator wrench layer (serial 2R, five-bar).

One compiled helper, so the three mechanisms read a layer's ``actuator_limit`` slots the same way
(:mod:`samm.maps.layers`: slot i 0 means slot 0's limit; a shorter row gives every actuator
slot 0's).
"""

from __future__ import annotations

from .._jit import jit


@jit(inline="always")
def limit_weights3(args, consts):
    """Per-design constants of an isotropic-force layer from the actuators' limits ``args[:3]``
    (``args[0]`` 0: 1, the capability per unit actuator effort; ``args[i]`` 0: ``args[0]``'s):
    ``consts[0]`` = the largest limit c_max and ``consts[1:4]`` = (c_max / c_i)^2, so that
    ``c_max / sqrt(max_i g_i (c_max / c_i)^2) = min_i c_i / sqrt(g_i)`` (one square root per
    pose; with one shared limit every weight is exactly 1)."""
    n = args.shape[0]
    c1 = args[0] if args[0] > 0.0 else 1.0
    c2 = args[1] if n > 1 and args[1] > 0.0 else c1
    c3 = args[2] if n > 2 and args[2] > 0.0 else c1
    cmax = max(c1, max(c2, c3))
    consts[0] = cmax
    consts[1] = 1.0 if c1 == cmax else (cmax / c1) * (cmax / c1)
    consts[2] = 1.0 if c2 == cmax else (cmax / c2) * (cmax / c2)
    consts[3] = 1.0 if c3 == cmax else (cmax / c3) * (cmax / c3)
    return True


@jit(inline="always")
def wrench_consts2(args, consts):
    """The 2-actuator ``wrench`` layer's constants: limits ``args[:2]`` (``args[0]`` 0: 1;
    ``args[1]`` 0: ``args[0]``'s) into ``consts[:2]``, the required force F (``args[4]``) into
    ``consts[4]`` (the handle has no moment: the required torque is not read)."""
    n = args.shape[0]
    c1 = args[0] if args[0] > 0.0 else 1.0
    consts[0] = c1
    consts[1] = args[1] if n > 1 and args[1] > 0.0 else c1
    consts[4] = args[4] if n > 5 else 0.0
    return True
