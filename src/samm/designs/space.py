"""Design spaces: which designs a study tries, enumerated from its :class:`DesignSettings`.

Generic over the mechanism: its design variables, named spaces and validity rules come from its
class (:mod:`samm.mechanisms.base`). Two kinds of space, both optionally crossed with more
variables:

- a mechanism's named space (``space = NAME``; the default is the mechanism's own
  ``default_space``), which sets some variables itself from the space's options (e.g. the
  3-RPR mechanism's ``"thesis"`` space of method.md §2.1, with options ``q_step``,
  ``r_step``);
- ``space = "grid"`` — the Cartesian product of the ranges in ``[design.vary]`` only (with no
  ``[design]`` table at all, a mechanism whose default space is the grid has one design: the
  study's own).

``[design.vary]`` gives any of the mechanism's design variables a range
``{start, stop, step}`` (stop included, to 1e-9 steps) or an explicit list of values; angles in
degrees. Variables not varied keep the study's ``[mechanism]`` values. Designs whose geometry is
invalid are an error naming the design and the key.

Examples
--------
>>> from samm.study import load_study
>>> space = design_space(load_study(preset="serial2r-demo"))
>>> len(space), space.names
(9, ('a1', 'a2'))
>>> space.table(5)
{'type': 'serial2r', 'a1': 1.5, 'a2': 1.5, 'elbow': 'up'}
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from .._checks import check_memory
from ..errors import ConfigError
from ..mechanisms import mechanism_from_table
from .settings import _CHECK_BLOCK, _MAX_DESIGNS, _range_length, _range_values

__all__ = ["DesignSpace", "design_count", "design_space", "design_table_bytes"]

@dataclass(frozen=True, eq=False)
class DesignSpace:
    """An enumerated design space: one row of ``values`` per design.

    Attributes
    ----------
    names : tuple of str
        The varied design variables of the mechanism (angles in degrees), e.g. ``a1``.
    values : ndarray of shape (n_designs, n_vars)
        Their values, design by design (design id = row index).
    base : MechanismBase
        The study's mechanism: every variable not varied keeps its value.
    """

    names: tuple[str, ...]
    values: np.ndarray
    base: object

    def __len__(self) -> int:
        return self.values.shape[0]

    @property
    def mechanism_class(self) -> type:
        """The class of the designs (:class:`samm.mechanisms.base.MechanismBase`)."""
        return type(self.base)

    def variables(self, i: int) -> dict[str, float]:
        """Every design variable of design ``i`` (table units), varied or not."""
        out = self.base.variable_values()
        out.update(zip(self.names, self.values[i].tolist(), strict=True))
        return out

    def table(self, i: int) -> dict[str, object]:
        """The ``[mechanism]`` table of design ``i``."""
        return self.base.with_variables(dict(zip(self.names, self.values[i].tolist(),
                                                 strict=True)))

    def mechanism(self, i: int):
        """The geometry of design ``i`` (validated)."""
        try:
            return mechanism_from_table(self.table(i))
        except ConfigError as exc:
            raise ConfigError(f"design {i} ({exc.key})", exc.value, exc.reason) from None

    def params(self, start: int = 0, stop: int | None = None) -> np.ndarray:
        """Packed kernel parameters of designs ``start:stop``, ndarray of shape (n, n_params)."""
        stop = len(self) if stop is None else stop
        return self.mechanism_class.pack(self.base, self.names, self.values[start:stop])


def design_count(study) -> tuple[int, int]:
    """How many designs the study's space holds, computed without enumerating it.

    Returns
    -------
    about, at_most : int
        The count (exact for grids; a named space's estimate otherwise) and an upper bound of
        it (what enumerating the space allocates for).

    Raises
    ------
    ConfigError
        For a bad ``[design]`` table.
    """
    design = study.design
    named = type(study.mechanism).named_space(design.space)
    about = at_most = 1
    if named is not None:
        options = design.space_options()
        if named.count is not None:
            about, at_most = named.count(study.mechanism, options)
        else:  # a space with no count: enumerate it (its own business to stay small)
            about = at_most = len(named.enumerate(study.mechanism, options)[1][0])
    n_vary = math.prod(_range_length(f"design.vary.{k}", v) for k, v in design.vary.items())
    return about * n_vary, at_most * n_vary


def design_table_bytes(n_designs: int, n_names: int) -> int:
    """Bytes the enumerated space of ``n_designs`` designs over ``n_names`` variables holds
    (its values and a copy while it is built, float64), an estimate."""
    return int(n_designs) * max(1, int(n_names)) * 8 * 2


def _count_text(n: int, about: bool = False) -> str:
    """A count of designs for a message: ``16,000,000,016``, ``about 6,657``, or, past what
    :func:`samm.mechanisms.base.grid_length` counts exactly, ``more than 10^30``."""
    if n >= 10**30:
        return "more than 10^30"
    return f"{'about ' if about else ''}{n:,}"


def design_space(study) -> DesignSpace:
    """Enumerate the designs of a study (see the module docstring).

    The number of designs is computed first (:func:`design_count`), so a space that is too
    large is refused before anything is allocated.

    Raises
    ------
    ConfigError
        For a bad ``[design]`` table, an empty space, a space of more than 5e7 designs (or
        whose table would need more memory than :func:`samm._checks.memory_limit`), or a
        design whose geometry is invalid.
    """
    mech = study.mechanism
    design = study.design
    about, at_most = design_count(study)
    if about > _MAX_DESIGNS:
        raise ConfigError("design", design.to_table(),
                          f"the design space has {_count_text(about, about != at_most)}"
                          f" designs (limit {_MAX_DESIGNS:,})")
    named = type(mech).named_space(design.space)
    n_names = (len(named.sets) if named is not None else 0) + len(design.vary)
    check_memory("design", design.to_table(), design_table_bytes(at_most, n_names),
                 f"the design space has {_count_text(about, about != at_most)}"
                 f" designs of {max(1, n_names)} variables: its table needs")
    names: list[str] = []
    columns: list[np.ndarray] = []
    if named is not None:
        set_names, set_columns = named.enumerate(mech, design.space_options())
        names += list(set_names)
        columns += [np.asarray(c, dtype=np.float64) for c in set_columns]
    vary = {k: _range_values(f"design.vary.{k}", v) for k, v in design.vary.items()}
    n_base = len(columns[0]) if columns else 1
    n_total = n_base * math.prod(len(v) for v in vary.values())
    if n_total == 0:
        raise ConfigError("design", design.to_table(), "the design space is empty")
    if n_total > _MAX_DESIGNS:
        raise ConfigError("design", design.to_table(),
                          f"the design space has {_count_text(n_total)} designs (limit"
                          f" {_MAX_DESIGNS:,})")
    if vary:
        # The Cartesian product, last variable fastest (itertools.product's order), in arrays.
        grids = np.meshgrid(*vary.values(), indexing="ij")
        combos = np.column_stack([g.reshape(-1) for g in grids]).astype(np.float64)
        del grids
        if columns:
            base_block = np.column_stack(columns)
            values = np.hstack([np.repeat(base_block, len(combos), axis=0),
                                np.tile(combos, (n_base, 1))])
        else:
            values = combos
        names += list(vary)
    elif columns:
        values = np.column_stack(columns)
    else:  # no [design] table, a mechanism whose default space is the grid: the study's design
        values = np.empty((1, 0))
    space = DesignSpace(tuple(names), np.ascontiguousarray(values), mech)
    _check_geometry(space)
    return space


def _check_geometry(space: DesignSpace) -> None:
    """Every design must be a valid geometry: the mechanism's vectorized check of the packed
    designs, then the first flagged design built to raise the error that names its key."""
    for start in range(0, len(space), _CHECK_BLOCK):  # blocks: the packed designs stay small
        bad = space.mechanism_class.invalid(space.params(start, start + _CHECK_BLOCK))
        if np.any(bad):
            i = start + int(np.argmax(bad))
            space.mechanism(i)  # raises with the key and design number
            raise ConfigError(f"design {i}", space.variables(i), "is not a valid geometry")
