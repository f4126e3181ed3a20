"""The result type of the maps: values over the handle grid, with named layers."""

from __future__ import annotations

from collections.abc import Iterator, Mapping
from dataclasses import dataclass, field

import numpy as np

__all__ = ["ManipulabilityMap"]


class _Layers(Mapping):
    """A read-only mapping of layer names to arrays (picklable, unlike a mappingproxy)."""

    __slots__ = ("_layers",)

    def __init__(self, layers: dict[str, np.ndarray]):
        self._layers = layers

    def __getitem__(self, name: str) -> np.ndarray:
        return self._layers[name]

    def __iter__(self) -> Iterator[str]:
        return iter(self._layers)

    def __len__(self) -> int:
        return len(self._layers)

    def __repr__(self) -> str:
        return f"{{{', '.join(repr(k) for k in self._layers)}}}"


@dataclass(frozen=True, eq=False)
class ManipulabilityMap:
    """A map over the handle grid.

    Attributes
    ----------
    values : ndarray of shape (ny, nx)
        ``values[iy, ix]`` at (xs[ix], ys[iy]): the primary layer, det J (see
        :mod:`samm.maps`; for the phi-range map, its mean over the orientations where the
        location is usable, else 0).
    xs : ndarray of shape (nx,)
    ys : ndarray of shape (ny,)
    step : float
        Grid step.
    phis : ndarray of shape (n_phi,)
        The plate angles sampled (radians); one element for a fixed-phi map.
    threshold : float
        The ill-conditioning threshold T used (0 for a fixed-phi map).
    layers : mapping of str to ndarray of shape (ny, nx)
        The extra layers asked for (:mod:`samm.maps.layers`), by name, read-only: each
        reduced over the orientations as its layer says where the location is usable (the
        phi-range map) or reachable (the fixed-phi map), NaN elsewhere. Empty by default.
    """

    values: np.ndarray
    xs: np.ndarray
    ys: np.ndarray
    step: float
    phis: np.ndarray
    threshold: float
    layers: Mapping[str, np.ndarray] = field(default_factory=dict)

    def __post_init__(self):
        layers = {}
        for name, arr in dict(self.layers).items():
            a = np.array(arr, dtype=np.float64, copy=True)
            if a.shape != np.shape(self.values):
                raise ValueError(f"layers[{name!r}]: shape {a.shape} differs from values' shape"
                                 f" {np.shape(self.values)}")
            a.setflags(write=False)
            layers[name] = a
        object.__setattr__(self, "layers", _Layers(layers))

    def layer(self, name: str) -> np.ndarray:
        """The values of layer ``name``: ``"det_j"`` is :attr:`values`, the others are
        :attr:`layers`.

        Raises
        ------
        KeyError
            If the map does not carry that layer.
        """
        if name == "det_j":
            return self.values
        if name not in self.layers:
            carried = ", ".join(["det_j", *self.layers])
            raise KeyError(f"layer {name!r} is not in this map (it carries: {carried})")
        return self.layers[name]

    @property
    def origin(self) -> tuple[float, float]:
        """Physical coordinates of ``values[0, 0]``."""
        return (float(self.xs[0]), float(self.ys[0]))

    @property
    def extent(self) -> tuple[float, float, float, float]:
        """(x_min, x_max, y_min, y_max) of the cells, for ``imshow(extent=...)``."""
        h = self.step / 2
        return (self.xs[0] - h, self.xs[-1] + h, self.ys[0] - h, self.ys[-1] + h)
