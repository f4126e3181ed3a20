"""What the map stage needs from a mechanism, and nothing more.

A mechanism's geometry object (a frozen dataclass) provides:

- ``type`` (str) and ``to_table()``: its study-file form;
- ``params``: a read-only float64 vector its kernels read;
- ``grid_center()`` and ``grid_half_width()``: the square of handle locations worth mapping;
- ``kernel_id``: the index of its Numba map kernels in :mod:`samm.mechanisms._dispatch`;
- ``reachable_manipulability(poses)``: a plain NumPy version of the pointwise kernel (the
  reference the tests and benchmarks compare the kernels with);
- ``pose_layer(name, poses, options)``: a plain NumPy version of each map layer's per-pose
  kernel (:mod:`samm.maps.layers`), the reference of the layer kernels;
- ``drawing(pose)``: points and segments to draw the device at a pose.

The maps (:mod:`samm.maps`) and workspaces (:mod:`samm.workspaces`) never name a mechanism.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Protocol, runtime_checkable

import numpy as np

__all__ = ["Drawing", "Mechanism"]


@dataclass(frozen=True)
class Drawing:
    """What to draw of a device at one pose (physical coordinates).

    Attributes
    ----------
    bases : ndarray of shape (n, 2)
        Fixed joints (drawn as ground symbols).
    links : list of ndarray of shape (2, 2)
        Segments: legs or arm links.
    body : ndarray of shape (m, 2)
        A closed polygon for the moving body (the plate), possibly empty.
    handle : ndarray of shape (2,)
        The point the user holds.
    """

    bases: np.ndarray
    links: list
    body: np.ndarray
    handle: np.ndarray


@runtime_checkable
class Mechanism(Protocol):
    """The interface a mechanism's geometry offers to the pipeline (see module docstring)."""

    type: str
    params: np.ndarray

    def to_table(self) -> dict: ...

    def grid_center(self) -> tuple[float, float]: ...

    def grid_half_width(self) -> float: ...

    @property
    def kernel_id(self) -> int: ...

    def reachable_manipulability(self, poses) -> tuple[np.ndarray, np.ndarray]: ...

    def pose_layer(self, name: str, poses, options=None) -> np.ndarray: ...

    def drawing(self, pose) -> Drawing: ...
