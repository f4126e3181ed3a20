"""The symmetric form of the 3-RRR (:class:`samm.mechanisms.rrr3.Rrr3`'s shortcut keys):
importable from :mod:`samm.mechanisms.rrr3`, which imports it after defining the class."""

from __future__ import annotations

import numpy as np

from . import Rrr3, _p, _space

__all__ = []


class _SymmetricRrr3(Rrr3):
    """The symmetric form of :class:`Rrr3` (``base_radius``, ``plate_radius``, ``l1``, ``l2``
    numbers): the same design, with the study-facing class data of the symmetric keys (its
    design variables, key groups, table and description); :class:`Rrr3` returns it for a
    call with the symmetric keys only."""

    variables = _space.SYMMETRIC_VARIABLES
    key_groups = _space.SYMMETRIC_GROUPS
    spaces = ()

    @classmethod
    def invalid(cls, params: np.ndarray) -> np.ndarray:
        """:meth:`Rrr3.invalid`, and a radius not positive (A_1's and c_1's y is -R/2)."""
        p = np.asarray(params, dtype=np.float64)
        with np.errstate(invalid="ignore"):
            return super().invalid(p) | ~(p[:, _p.A1Y] < 0) | ~(p[:, _p.C1Y] < 0)

    def to_table(self) -> dict[str, object]:
        """The design as a ``[mechanism]`` table with the symmetric keys."""
        return {"type": "rrr3", "base_radius": self.base_radius,
                "plate_radius": self.plate_radius, "l1": self.l1, "l2": self.l2,
                **self._table_tail()}

    def variable_values(self) -> dict[str, float]:
        """``base_radius``, ``plate_radius``, ``l1``, ``l2``."""
        return {v.name: float(getattr(self, v.key)) for v in self.variables}

    def describe(self, unit: str = "") -> str:
        """``R_b=1, R_p=0.3, l=(0.6, 0.6) m, modes +++/+``."""
        u = f" {unit}" if unit else ""
        return (f"R_b={self.base_radius:g}, R_p={self.plate_radius:g},"
                f" l=({self.l1:g}, {self.l2:g}){u}, modes {self.working_mode}/"
                f"{self.assembly_mode}")
