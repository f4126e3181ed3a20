"""The result type of a characterization, :class:`Workspaces`, built from the registry."""

from __future__ import annotations

from dataclasses import dataclass, fields

import numpy as np

from .characteristics import CHARACTERISTICS

__all__ = ["Workspaces"]


# --------------------------------------------------------------------------------------------------
# Result type
# --------------------------------------------------------------------------------------------------
def _attributes_doc() -> str:
    """The numpydoc Attributes section of :class:`Workspaces`, from the registry."""
    lines = []
    for c in CHARACTERISTICS:
        lines.append(f"    {c.name} : ndarray of shape (k,), {c.dtype}")
        words = c.doc.split()
        line = "       "
        for w in words:
            if len(line) + 1 + len(w) > 96:
                lines.append(line)
                line = "       "
            line += " " + w
        lines.append(line)
    return "\n".join(lines)


def _fields_from_registry(cls):
    """Give ``cls`` one ndarray field per characteristic, in the registry's order, then make it
    a frozen dataclass (its docstring's ``{attributes}`` filled in from the registry)."""
    cls.__annotations__ = {c.name: np.ndarray for c in CHARACTERISTICS}
    cls.__doc__ = cls.__doc__.replace("{attributes}", _attributes_doc())
    return dataclass(frozen=True, eq=False)(cls)


_DTYPES = {c.name: np.dtype(c.dtype) for c in CHARACTERISTICS}


@_fields_from_registry
class Workspaces:
    """Characteristics of the workspaces of one manipulability map, one element per workspace.

    Every attribute is a read-only 1-D ndarray of shape ``(k,)``, ``k`` being the number of
    workspaces; the workspaces are sorted by ``area_points`` descending, ties by ``label``.
    Physical quantities use the grid's ``step`` and ``origin`` (see :func:`characterize`).
    The attributes are the characteristics of :mod:`samm.workspaces.characteristics`, in its
    order and with its dtypes.

    Attributes
    ----------
{attributes}

    Examples
    --------
    >>> import numpy as np
    >>> from samm.workspaces import characterize
    >>> ws = characterize(np.ones((3, 3)), step=0.5)
    >>> len(ws)
    1
    >>> ws.rows()[0]["perimeter_points"], ws.rows()[0]["area"]
    (8, 2.25)
    """

    def __post_init__(self):
        n = None
        for f in fields(self):
            arr = np.array(getattr(self, f.name), dtype=_DTYPES[f.name], copy=True)
            if arr.ndim != 1:
                raise ValueError(f"Workspaces.{f.name}: must be 1-D, got shape {arr.shape}")
            if n is None:
                n = arr.shape[0]
            elif arr.shape[0] != n:
                raise ValueError(f"Workspaces.{f.name}: has {arr.shape[0]} elements, expected {n}")
            arr.setflags(write=False)
            object.__setattr__(self, f.name, arr)

    def __len__(self) -> int:
        """Return the number of workspaces."""
        return int(self.label.shape[0])

    def __repr__(self) -> str:
        return f"Workspaces(n={len(self)}, area_points={self.area_points.tolist()})"

    def to_dict(self) -> dict[str, np.ndarray]:
        """Return the columns as ``{name: ndarray of shape (k,)}``, in field order."""
        return {f.name: getattr(self, f.name) for f in fields(self)}

    def rows(self) -> list[dict[str, int | float]]:
        """Return one dict of Python scalars (``int`` or ``float``) per workspace, for JSON."""
        names = [f.name for f in fields(self)]
        columns = [getattr(self, name).tolist() for name in names]
        return [dict(zip(names, row, strict=True)) for row in zip(*columns, strict=True)]



def _empty() -> Workspaces:
    return Workspaces(**{f.name: np.empty(0) for f in fields(Workspaces)})


def _assemble(*, sign, area_points, perimeter_points, step, **columns) -> Workspaces:
    """Build a Workspaces from per-label columns (index j = label j + 1), sorted (reference)."""
    k = sign.shape[0]
    lab = np.arange(1, k + 1, dtype=np.int32)
    area_points = np.asarray(area_points, dtype=np.int64)
    perimeter_points = np.asarray(perimeter_points, dtype=np.int64)
    order = np.lexsort((lab, -area_points))
    cols = {
        "label": lab,
        "sign": sign,
        "area_points": area_points,
        "area": area_points * (step * step),
        "perimeter_points": perimeter_points,
        "compactness": perimeter_points.astype(np.float64) ** 2 / area_points,
        **columns,
    }
    return Workspaces(**{f.name: np.asarray(cols[f.name])[order] for f in fields(Workspaces)})
