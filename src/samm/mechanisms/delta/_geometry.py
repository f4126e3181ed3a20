"""The Delta's parameters in R. E. Stamper's notation, and the Novint Falcon's values.

R. E. Stamper, *A Three Degree of Freedom Parallel Manipulator with Only Translational Degrees of
Freedom*, PhD thesis 97-4, University of Maryland, 1997, Chapter 2 (Figs. 2.1 and 2.2) and
Chapter 3 (Eqs. 3.1-3.4). Leg ``i`` has a frame (u_i, v_i, w_i) at its motor axis A_i: u_i is
horizontal at the angle ``phi_i`` from the base x axis, v_i is along the motor axis, w_i = z. In
that frame the handle point P (the centre of the moving platform) is

    p_u = a cos(t1) - c + (d + e + b sin(t3)) cos(t2)          (Stamper 3.2)
    p_v = b cos(t3) - f                                      (Stamper 3.3 with f)
    p_w = a sin(t1) + (d + e + b sin(t3)) sin(t2)             (Stamper 3.4)

with (p_u, p_v, p_w) = R(phi_i) (x, y, z) - (r, s, 0)            (Stamper 3.1 with s),

t1 = theta_1i the motor angle (from u_i to the arm AB), t2 = theta_2i (from u_i to BC) and
t3 = theta_3i (from v_i to the parallelogram side CD). Stamper's thesis has ``f = s = 0``: the
v-components ``f`` (platform) and ``s`` (leg base) are the extension libnifalcon's
``FalconGeometry.h`` carries for the Falcon, entered exactly as there (only ``s - f`` matters).
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import dataclass, field

import numpy as np

from ..._units import tidy_degrees
from ...errors import ConfigError, NotAvailableError
from ..base import MechanismBase
from ._protocol import DeltaKinematics

__all__ = ["FALCON_COMMIT", "Delta", "falcon_encoder_to_theta", "falcon_theta_to_encoder"]

FALCON_COMMIT = "f7c727aa24403ea10dc1507d7d396eeb7d55564a"
# libnifalcon include/falcon/core/FalconGeometry.h at FALCON_COMMIT
_FALCON_SHAFT_DIAMETER = 0.01425   # m
_FALCON_SMALL_ARM_DIAMETER = 0.110  # m
_FALCON_WHEEL_SLOTS = 320
_FALCON_THETA_OFFSET_DEG = 35.0


_KEYS = ("type", "a", "b", "c", "d", "e", "f", "r", "s", "phi", "working_mode")
_REQUIRED = ("a", "b", "c", "r", "phi")


def _mode_triple(value) -> tuple[int, int, int]:
    """``working_mode``: three integers 0..3 (ConfigError naming the key otherwise)."""
    try:
        modes = tuple(value)
    except TypeError:
        modes = ()
    if len(modes) != 3 or not all(isinstance(m, (int, np.integer)) and not isinstance(m, bool)
                                  and 0 <= int(m) <= 3 for m in modes):
        raise ConfigError("working_mode", value,
                          "must be three integers 0..3, each leg's branch 2 k3 + k1"
                          " (samm.mechanisms.delta.ik)")
    return tuple(int(m) for m in modes)


@dataclass(frozen=True, kw_only=True, repr=False)  # MechanismBase.__repr__: degrees
class Delta(DeltaKinematics, MechanismBase):
    """One Delta design in Stamper's parameterization (lengths in one unit, angles in radians).

    Parameters
    ----------
    a : float
        Arm (input link) length, A_i to B_i (Stamper Fig. 2.2).
    b : float
        Parallelogram side length, C_i to D_i.
    c : float
        Platform offset along u_i, from E_i to P.
    d, e : float
        Offsets between the arm's joint B and the parallelogram (``d``) and between the
        parallelogram and the platform joint E (``e``); only ``d + e`` enters the kinematics.
        ``d = e = 0`` is Stamper's special case (Section 2.4).
    r : float
        Leg-base offset along u_i, from the base centre O to A_i.
    phi : tuple of 3 float
        The legs' angles about the vertical axis, radians (study files give degrees).
    f, s : float, optional
        Platform and leg-base offsets along v_i (0 in Stamper; the Falcon's header has both).
    working_mode : tuple of 3 int, optional
        Each leg's inverse-kinematics branch, 0..3 (``2 k3 + k1``,
        :mod:`samm.mechanisms.delta.ik`); (0, 0, 0), the Falcon's, by default.

    Examples
    --------
    >>> Delta.stamper_table31().describe()
    'Delta a=4, b=5.8, c=5, d=0.1, e=0.1, r=5, phi=(0, 120, 240) deg'
    """

    a: float
    b: float
    c: float
    d: float = 0.0
    e: float = 0.0
    r: float
    phi: tuple[float, float, float]
    f: float = 0.0
    s: float = 0.0
    working_mode: tuple[int, int, int] = (0, 0, 0)
    type: str = field(default="delta", init=False, repr=False)

    def __post_init__(self):
        for name in ("a", "b"):
            value = getattr(self, name)
            if not (isinstance(value, (int, float, np.number)) and math.isfinite(value)
                    and value > 0.0):
                raise ConfigError(name, value, "must be a finite length > 0")
            object.__setattr__(self, name, float(value))
        for name in ("c", "d", "e", "r", "f", "s"):
            value = getattr(self, name)
            if not (isinstance(value, (int, float, np.number)) and math.isfinite(value)):
                raise ConfigError(name, value, "must be a finite length")
            object.__setattr__(self, name, float(value))
        try:
            phi = tuple(float(p) for p in self.phi)
        except (TypeError, ValueError):
            phi = ()
        if len(phi) != 3 or not all(math.isfinite(p) for p in phi):
            raise ConfigError("phi", self.phi, "must be three finite leg angles")
        for i in range(3):
            for j in range(i + 1, 3):
                if abs(math.sin(phi[i] - phi[j])) < 1e-6:
                    raise ConfigError("phi", [tidy_degrees(p) for p in phi],
                                      f"legs {i + 1} and {j + 1} are parallel (their angles"
                                      " differ by 0 or 180 degrees): no finite forward"
                                      " kinematics")
        object.__setattr__(self, "phi", phi)
        object.__setattr__(self, "working_mode", _mode_triple(self.working_mode))

    @classmethod
    def from_table(cls, table: Mapping[str, object]) -> Delta:
        """Build a Delta from a ``[mechanism]`` table with ``type = "delta"`` (``phi`` in
        degrees)."""
        for key in table:
            if key not in _KEYS:
                raise ConfigError(key, table[key], f"unknown key (known keys: {', '.join(_KEYS)})")
        for key in _REQUIRED:
            if key not in table:
                raise ConfigError(key, None, "is required")
        kwargs = {k: v for k, v in table.items() if k != "type"}
        deg = kwargs["phi"]
        try:
            values = [float(v) for v in deg]
        except (TypeError, ValueError):
            raise ConfigError("phi", deg, "must be three leg angles in degrees") from None
        if len(values) != 3:
            raise ConfigError("phi", deg, "must be three leg angles in degrees")
        kwargs["phi"] = tuple(math.radians(v) for v in values)
        return cls(**kwargs)

    def to_table(self) -> dict[str, object]:
        """The design as a ``[mechanism]`` table (``phi`` in degrees)."""
        return {"type": "delta", "a": self.a, "b": self.b, "c": self.c, "d": self.d,
                "e": self.e, "f": self.f, "r": self.r, "s": self.s,
                "phi": [tidy_degrees(p) for p in self.phi],
                "working_mode": list(self.working_mode)}

    @property
    def offset(self) -> float:
        """``d + e``, the only combination of the two offsets the kinematics sees."""
        return self.d + self.e

    def describe(self, unit: str = "") -> str:
        """One line: the parameters (lengths in ``unit`` when given), the leg angles in
        degrees, the working modes when not (0, 0, 0)."""
        deg = tuple(round(math.degrees(p), 6) for p in self.phi)
        u = f" {unit}" if unit else ""
        text = (f"Delta a={self.a:g}, b={self.b:g}, c={self.c:g}, d={self.d:g}, e={self.e:g}, "
                f"r={self.r:g}")
        if self.f or self.s:
            text += f", f={self.f:g}, s={self.s:g}"
        text += f"{u}, phi=({deg[0]:g}, {deg[1]:g}, {deg[2]:g}) deg"
        if self.working_mode != (0, 0, 0):
            text += ", working mode " + " ".join(str(m) for m in self.working_mode)
        return text

    # -- the planar pipeline's members: a spatial mechanism has none yet ---------------------
    def _planar_only(self, what: str):
        raise NotAvailableError(
            f"{what} is not available for mechanism delta: it moves in (x, y, z); samm"
            " evaluate and samm optimize map it in three dimensions, and ik, fk, jacobian,"
            " force and haptics work, but the planar maps (samm map, aspects), the planar"
            " drawing and the exports do not cover it yet (issue 35)")

    @property
    def kernel_id(self) -> int:
        """Not available: the planar map kernels (the Delta is spatial)."""
        self._planar_only("a map over the (x, y) plane")

    def grid_center(self) -> tuple[float, float]:
        """Not available: the planar handle grid (the Delta is spatial)."""
        self._planar_only("a map over the (x, y) plane")

    def grid_half_width(self) -> float:
        """Not available: the planar handle grid (the Delta is spatial)."""
        self._planar_only("a map over the (x, y) plane")

    def rotations(self) -> np.ndarray:
        """The three base-to-leg rotations R(phi_i) of Stamper's Eq. 3.1, shape (3, 3, 3)."""
        cp, sp = np.cos(self.phi), np.sin(self.phi)
        out = np.zeros((3, 3, 3))
        out[:, 0, 0], out[:, 0, 1] = cp, sp
        out[:, 1, 0], out[:, 1, 1] = -sp, cp
        out[:, 2, 2] = 1.0
        return out

    @classmethod
    def stamper_table31(cls) -> Delta:
        """Stamper's general-case numerical example (Table 3.1): a=4, b=5.8, c=5, d=e=0.1, r=5."""
        return cls(a=4.0, b=5.8, c=5.0, d=0.1, e=0.1, r=5.0,
                   phi=(0.0, math.radians(120.0), math.radians(240.0)))

    @classmethod
    def stamper_table34(cls) -> Delta:
        """Stamper's special-case example (Table 3.4): Table 3.1 with d = e = 0 and b = 6."""
        return cls(a=4.0, b=6.0, c=5.0, d=0.0, e=0.0, r=5.0,
                   phi=(0.0, math.radians(120.0), math.radians(240.0)))

    @classmethod
    def novint_falcon(cls) -> Delta:
        """The Novint Falcon as libnifalcon describes it, in metres.

        The values of ``include/falcon/core/FalconGeometry.h`` in libnifalcon at commit
        f7c727aa24403ea10dc1507d7d396eeb7d55564a, i.e. its last version of values, commit
        935a31e (2009, "Flipped r/s values ... advice from Steven Martin"; later commits only
        switch ``const``/``constexpr``). Earlier versions had r = 0.02309, s = -0.0400
        (5ca9c0b) and, before that, c = 0.014, r = 0.037233758, s = -0.027330909. Values: a = 0.060,
        b = 0.1025, c = 0.01443, d = e = 0.01125, f = -0.025, r = 0.0400, s = -0.02309, and
        ``phy = (pi/2 + pi/12, -pi/6 + pi/12, -5 pi/6 + pi/12)`` (the legs with the header's
        15 degree offset from the desk plane; the header's truncated PI = 3.14159265 is
        replaced by pi). Motor angles from encoder counts: :func:`falcon_encoder_to_theta`.
        """
        off = math.pi / 12.0
        return cls(a=0.060, b=0.1025, c=0.01443, d=0.01125, e=0.01125, r=0.0400,
                   phi=(math.pi / 2 + off, -math.pi / 6 + off, -5 * math.pi / 6 + off),
                   f=-0.025, s=-0.02309)


def falcon_encoder_to_theta(counts):
    """Falcon encoder counts to motor angles theta_1i in radians.

    libnifalcon's ``FalconKinematic::getTheta`` (``include/falcon/core/FalconKinematic.h`` at
    commit f7c727a), in degrees ``(SHAFT_DIAMETER pi / (4 WHEEL_SLOTS)) counts /
    (pi SMALL_ARM_DIAMETER / 360) + THETA_OFFSET_ANGLE`` with the header's 0.01425 m shaft,
    0.110 m arm pulley, 320 slots and 35 degrees, then to radians.

    Parameters
    ----------
    counts : array_like of int
        Encoder readings.

    Returns
    -------
    numpy.ndarray
        The motor angles, radians.
    """
    counts = np.asarray(counts, dtype=float)
    deg = (_FALCON_SHAFT_DIAMETER / (4 * _FALCON_WHEEL_SLOTS)) * counts \
        / (_FALCON_SMALL_ARM_DIAMETER / 360.0) + _FALCON_THETA_OFFSET_DEG
    return np.radians(deg)


def falcon_theta_to_encoder(theta):
    """The inverse of :func:`falcon_encoder_to_theta` (real-valued counts; round to read)."""
    deg = np.degrees(np.asarray(theta, dtype=float)) - _FALCON_THETA_OFFSET_DEG
    return deg * (_FALCON_SMALL_ARM_DIAMETER / 360.0) / (_FALCON_SHAFT_DIAMETER
                                                         / (4 * _FALCON_WHEEL_SLOTS))
