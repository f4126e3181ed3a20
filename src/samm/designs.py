"""Design spaces: which designs a study tries, from its ``[design]`` table.

Two kinds of space, both optionally crossed with more variables:

- ``space = "thesis"`` (default) — method.md §2.1: P at the origin, Q on the x-axis from 0 to
  ``2 d_max + h2`` in steps of ``q_step``; R on the square grid ``-L + k r_step`` over
  ``[-L, L]^2``, ``L = 2 d_max + h1``, keeping ``|R| <= d_max + h1 + d_max``. With the thesis's
  steps (1.1, 2.2) this is 21 x 317 = 6,657 designs.
- ``space = "grid"`` — the Cartesian product of the ranges in ``[design.vary]`` only.

``[design.vary]`` gives any scalar design variable a range ``{start, stop, step}`` (stop
included, to 1e-9 steps) or an explicit list of values; angles in degrees. Scalar variables of
3-RPR: ``base_p_x``, ``base_p_y``, ``base_q_x``, ``base_q_y``, ``base_r_x``, ``base_r_y``, ``h1``,
``h2``, ``beta``, ``e``, ``alpha``, ``d_min``, ``d_max``. Variables not varied keep the study's
``[mechanism]`` values. Designs whose geometry is invalid (e.g. d_min >= d_max) are an error.

Examples
--------
>>> from samm.config import load_study
>>> space = design_space(load_study())
>>> len(space), space.names[:3]
(6657, ('base_q_x', 'base_r_x', 'base_r_y'))
"""

from __future__ import annotations

import itertools
import math
from collections.abc import Mapping
from dataclasses import dataclass

import numpy as np

from ._checks import finite_number, positive_number
from .errors import ConfigError

__all__ = ["DesignSpace", "design_space", "validate_design_table"]

RPR3_VARIABLES = ("base_p_x", "base_p_y", "base_q_x", "base_q_y", "base_r_x", "base_r_y",
                  "h1", "h2", "beta", "e", "alpha", "d_min", "d_max")
_ANGLES = ("beta", "alpha")
_DESIGN_KEYS = ("space", "q_step", "r_step", "vary")
_MAX_DESIGNS = 50_000_000
_RANGE_FORM = "must be {start = ..., stop = ..., step = ...} or a list of values"


def _range_values(key: str, spec: object) -> np.ndarray:
    if isinstance(spec, list):
        if not spec:
            raise ConfigError(key, spec, "is an empty list of values")
        return np.array([finite_number(key, v) for v in spec])
    if isinstance(spec, Mapping):
        unknown = set(spec) - {"start", "stop", "step"}
        if unknown or set(spec) != {"start", "stop", "step"}:
            raise ConfigError(key, dict(spec), _RANGE_FORM)
        start = finite_number(f"{key}.start", spec["start"])
        stop = finite_number(f"{key}.stop", spec["stop"])
        step = positive_number(f"{key}.step", spec["step"])
        if stop < start:
            raise ConfigError(f"{key}.stop", stop, f"is below start ({start}): an empty range")
        n = math.floor((stop - start) / step + 1e-9) + 1
        return _clean(start + step * np.arange(n), step)
    raise ConfigError(key, spec, _RANGE_FORM)


def _clean(values: np.ndarray, step: float) -> np.ndarray:
    """Round grid values to 12 significant digits of the step (2.2, not 2.199999999999992)."""
    digits = max(0, 12 - math.floor(math.log10(step)))
    return np.round(values, min(digits, 15))


def validate_design_table(table: Mapping[str, object], mechanism_type: str) -> dict:
    """Check a ``[design]`` table; return it normalized (errors name ``design.KEY``)."""
    for key in table:
        if key not in _DESIGN_KEYS:
            raise ConfigError(f"design.{key}", table[key],
                              f"unknown key (known keys: {', '.join(_DESIGN_KEYS)})")
    space = table.get("space", "thesis")
    if space not in ("thesis", "grid"):
        raise ConfigError("design.space", space, 'must be "thesis" or "grid"')
    if mechanism_type != "rpr3" and table:
        raise ConfigError("mechanism.type", mechanism_type,
                          "design spaces are defined for rpr3 only so far")
    out: dict = {"space": space}
    if space == "thesis":
        out["q_step"] = positive_number("design.q_step", table.get("q_step", 1.1))
        out["r_step"] = positive_number("design.r_step", table.get("r_step", 2.2))
    else:  # q_step and r_step are the thesis space's; a grid space ignores them
        for key in ("q_step", "r_step"):
            if key in table:
                out[key] = positive_number(f"design.{key}", table[key])
    vary = table.get("vary", {})
    if not isinstance(vary, Mapping):
        raise ConfigError("design.vary", vary, "must be a table of variable = range")
    for key, spec in vary.items():
        if key not in RPR3_VARIABLES:
            raise ConfigError(f"design.vary.{key}", spec,
                              f"unknown design variable (known: {', '.join(RPR3_VARIABLES)})")
        if space == "thesis" and key in ("base_q_x", "base_q_y", "base_r_x", "base_r_y"):
            raise ConfigError(f"design.vary.{key}", spec,
                              'is set by space = "thesis"; use space = "grid" to vary it')
        _range_values(f"design.vary.{key}", spec)
    if space == "grid" and not vary:
        raise ConfigError("design.vary", {}, 'space = "grid" needs at least one variable')
    out["vary"] = {k: (list(v) if isinstance(v, list) else dict(v)) for k, v in vary.items()}
    return out


@dataclass(frozen=True, eq=False)
class DesignSpace:
    """An enumerated design space: one row of ``values`` per design.

    Attributes
    ----------
    names : tuple of str
        The varied scalar design variables (angles in degrees), e.g. ``base_q_x``.
    values : ndarray of shape (n_designs, n_vars)
        Their values, design by design (design id = row index).
    base : object
        The study's mechanism: every variable not varied keeps its value.
    """

    names: tuple[str, ...]
    values: np.ndarray
    base: object

    def __len__(self) -> int:
        return self.values.shape[0]

    def table(self, i: int) -> dict[str, object]:
        """The ``[mechanism]`` table of design ``i``."""
        t = self.base.to_table()
        for name, v in zip(self.names, self.values[i], strict=True):
            if name.startswith("base_"):
                key, axis = name[:6], 0 if name.endswith("_x") else 1
                t[key] = list(t[key])
                t[key][axis] = float(v)
            else:
                t[name] = float(v)
        return t

    def mechanism(self, i: int):
        """The geometry of design ``i`` (validated)."""
        from .mechanisms import mechanism_from_table

        try:
            return mechanism_from_table(self.table(i))
        except ConfigError as exc:
            raise ConfigError(f"design {i} ({exc.key})", exc.value, exc.reason) from None

    def params(self, start: int = 0, stop: int | None = None) -> np.ndarray:
        """Packed kernel parameters of designs ``start:stop``, ndarray of shape (n, 13)."""
        from .mechanisms.rpr3._kernels import (
            ALPHA,
            BETA,
            D_MAX,
            D_MIN,
            H1,
            H2,
            N_PARAMS,
            P_X,
            P_Y,
            Q_X,
            Q_Y,
            R_X,
            R_Y,
            E,
        )

        stop = len(self) if stop is None else stop
        index = {"base_p_x": P_X, "base_p_y": P_Y, "base_q_x": Q_X, "base_q_y": Q_Y,
                 "base_r_x": R_X, "base_r_y": R_Y, "h1": H1, "h2": H2, "beta": BETA, "e": E,
                 "alpha": ALPHA, "d_min": D_MIN, "d_max": D_MAX}
        out = np.empty((stop - start, N_PARAMS))
        out[:] = self.base.params
        for j, name in enumerate(self.names):
            col = self.values[start:stop, j]
            out[:, index[name]] = np.radians(col) if name in _ANGLES else col
        return out


def design_space(study) -> DesignSpace:
    """Enumerate the designs of a study (see the module docstring).

    Raises
    ------
    ConfigError
        For a bad ``[design]`` table, an empty space, a space of more than 5e7 designs, or a
        design whose geometry is invalid.
    """
    mech = study.mechanism
    table = validate_design_table(study.design, mech.type)
    names: list[str] = []
    columns: list[np.ndarray] = []
    if table["space"] == "thesis":
        qs = _clean(np.arange(math.floor((2 * mech.d_max + mech.h2) / table["q_step"] + 1e-9) + 1)
                    * table["q_step"], table["q_step"])
        half = 2 * mech.d_max + mech.h1
        rs = _clean(-half + table["r_step"] * np.arange(
            math.floor(2 * half / table["r_step"] + 1e-9) + 1), table["r_step"])
        rx, ry = np.meshgrid(rs, rs, indexing="xy")  # R row by row: y outer, x inner
        keep = np.hypot(rx, ry) <= 2 * mech.d_max + mech.h1 + 1e-9
        r_pts = np.column_stack([rx[keep], ry[keep]])
        q_col = np.repeat(qs, len(r_pts))
        r_cols = np.tile(r_pts, (len(qs), 1))
        names += ["base_q_x", "base_r_x", "base_r_y"]
        columns += [q_col, r_cols[:, 0], r_cols[:, 1]]
    vary = {k: _range_values(f"design.vary.{k}", v) for k, v in table["vary"].items()}
    n_base = len(columns[0]) if columns else 1
    n_total = n_base * math.prod(len(v) for v in vary.values())
    if n_total == 0:
        raise ConfigError("design", dict(study.design), "the design space is empty")
    if n_total > _MAX_DESIGNS:
        raise ConfigError("design", dict(study.design),
                          f"the design space has {n_total:,} designs (limit {_MAX_DESIGNS:,})")
    if vary:
        combos = np.array(list(itertools.product(*vary.values())), dtype=np.float64)
        if columns:
            base_block = np.column_stack(columns)
            values = np.hstack([np.repeat(base_block, len(combos), axis=0),
                                np.tile(combos, (n_base, 1))])
        else:
            values = combos
        names += list(vary)
    else:
        values = np.column_stack(columns)
    space = DesignSpace(tuple(names), np.ascontiguousarray(values), mech)
    _check_geometry(space)
    return space


def _check_geometry(space: DesignSpace) -> None:
    """Every design must be a valid geometry; check the varied columns' extremes cheaply."""
    for name, col in zip(space.names, space.values.T, strict=True):
        if name in ("h1", "h2", "d_min") and np.any(col <= 0):
            i = int(np.argmax(col <= 0))
            space.mechanism(i)  # raises with the key and design number
        if name == "e" and np.any(col < 0):
            space.mechanism(int(np.argmax(col < 0)))
    p = space.params()
    from .mechanisms.rpr3._kernels import BETA, D_MAX, D_MIN

    bad = (p[:, D_MIN] >= p[:, D_MAX]) | (np.abs(np.sin(p[:, BETA])) < 1e-6)
    if np.any(bad):
        space.mechanism(int(np.argmax(bad)))
