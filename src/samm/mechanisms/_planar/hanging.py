"""A plain NumPy reference of the forward kinematics of a plate hanging from three points by
three links (the 3-RRR on its elbows, the 3-PRR on its sliders).

The compiled solver is the 3-RPR's (:mod:`samm.mechanisms.rpr3.hanging`); this reference finds
the same poses by another elimination.
"""

from __future__ import annotations

import math

import numpy as np

__all__ = ["hanging_plate_reference"]

_FK_SAMPLES = 16  # f below is a trigonometric polynomial of degree <= 4: 16 samples are exact


def hanging_plate_reference(b, plate_joints, links) -> np.ndarray:
    """Every pose (x, y, phi) of the plate hanging from the points ``b`` (3, 2) by three links
    of lengths ``links`` (3,), plate joints ``C_i = P + R(phi) p_i`` with ``p_i`` the rows of
    ``plate_joints`` (3, 2) in the plate frame (the handle P at its origin): plain NumPy, rows
    sorted by phi (the reference of the compiled forward kinematics, by another elimination).

    With ``c_i(phi) = R(phi) p_i - b_i`` the closures are ``|P + c_i|^2 = l_i^2``; the
    differences of closures 2 and 3 from 1 are linear in P, ``M P = r`` (rows ``2 (c_k -
    c_1)``, ``r_k = |c_1|^2 - |c_k|^2 + l_k^2 - l_1^2``); Cramer's rule and closure 1 leave
    ``f(phi) = |adj(M) r + det(M) c_1|^2 - l_1^2 det(M)^2 = 0``. Its Fourier coefficients (an
    FFT of samples) give a polynomial in ``z = exp(i phi)`` whose roots on the unit circle
    (``numpy.roots``) are the candidates, polished by Newton's method on the closures
    (``numpy.linalg.solve``) and kept if every closure holds to 1e-9 of its link.
    """
    b = np.asarray(b, dtype=np.float64)
    p = np.asarray(plate_joints, dtype=np.float64)
    lk = np.asarray(links, dtype=np.float64).reshape(3)
    sq = lk ** 2

    def rotated(phi):  # R(phi) p_i and its derivative, (n, 3, 2) each
        cs, sn = np.cos(phi)[:, None], np.sin(phi)[:, None]
        rp = np.stack([cs * p[:, 0] - sn * p[:, 1], sn * p[:, 0] + cs * p[:, 1]], axis=-1)
        return rp, np.stack([-rp[..., 1], rp[..., 0]], axis=-1)

    def parts(phi):
        phi = np.atleast_1d(np.asarray(phi, dtype=np.float64))
        c = rotated(phi)[0] - b
        m = 2.0 * (c[:, 1:] - c[:, :1])  # (n, 2, 2): rows 2 (c_k - c_1)
        r = (np.sum(c[:, :1] ** 2, axis=-1) - np.sum(c[:, 1:] ** 2, axis=-1)
             + sq[1:] - sq[0])  # (n, 2)
        det = m[:, 0, 0] * m[:, 1, 1] - m[:, 0, 1] * m[:, 1, 0]
        adj_r = np.stack([m[:, 1, 1] * r[:, 0] - m[:, 0, 1] * r[:, 1],
                          -m[:, 1, 0] * r[:, 0] + m[:, 0, 0] * r[:, 1]], axis=-1)
        return c, det, adj_r

    phis = 2.0 * np.pi * np.arange(_FK_SAMPLES) / _FK_SAMPLES
    c, det, adj_r = parts(phis)
    f = np.sum((adj_r + det[:, None] * c[:, 0]) ** 2, axis=-1) - sq[0] * det ** 2
    coef = np.fft.fft(f) / _FK_SAMPLES  # f(phi) = sum_m coef[m] exp(i m phi), |m| <= 4
    scale = np.max(np.abs(coef))
    if scale == 0.0:
        return np.empty((0, 3))
    deg = 4
    while deg > 0 and abs(coef[deg]) <= 1e-12 * scale:
        deg -= 1
    # z^deg f = sum_{k=0}^{2 deg} coef[k - deg] z^k, numpy.roots wants the highest power first
    poly = np.array([coef[(k - deg) % _FK_SAMPLES] for k in range(2 * deg, -1, -1)])
    found: list[np.ndarray] = []
    for z in np.roots(poly) if deg > 0 else []:
        if abs(abs(z) - 1.0) > 1e-3:
            continue
        phi = float(np.angle(z))
        _, d1, ar1 = parts(phi)
        if abs(d1[0]) < 1e-9 * scale ** 0.25:  # det M (a length^2) ~ 0: P not determined
            continue
        x = np.array([*(ar1[0] / d1[0]), phi])
        for _ in range(20):  # Newton on g_i = |P + c_i(phi)|^2 - l_i^2
            ci, _, _ = parts(x[2])
            v = x[:2] + ci[0]
            dc = rotated(np.atleast_1d(x[2]))[1][0]
            g = np.sum(v ** 2, axis=-1) - sq
            jac = np.column_stack([2.0 * v, 2.0 * np.sum(v * dc, axis=-1)])
            try:
                step = np.linalg.solve(jac, g)
            except np.linalg.LinAlgError:
                break
            x = x - step
            if np.max(np.abs(step)) <= 1e-15 * (1.0 + np.max(np.abs(x))):
                break
        x[2] = math.atan2(math.sin(x[2]), math.cos(x[2]))
        ci, _, _ = parts(x[2])
        if np.any(np.abs(np.linalg.norm(x[:2] + ci[0], axis=-1) - lk) > 1e-9 * lk):
            continue
        if any(abs(math.remainder(x[2] - y[2], 2 * math.pi)) <= 1e-6
               and np.sum(np.abs(x[:2] - y[:2])) <= 1e-6 * lk.max() for y in found):
            continue
        found.append(x)
    out = np.array(found).reshape(-1, 3)
    return out[np.argsort(out[:, 2])]
