"""Helpers shared by the planar mechanisms (private: only the mechanism packages import them).

- :mod:`._kernels`: Numba kernels (the 3x3 determinant, a limited motor's angle check, the
  symmetric base circle's constants, the 3-RRR / 3-PRR torque and wrench rows);
- :mod:`.arrays`: the batch functions' array arguments checked (:func:`~.arrays.pairs`);
- :mod:`.limits`: revolute joints' angle limits (five-bar, 3-RRR);
- :mod:`.efforts`: the torque and wrench layers from effort matrices (3-RRR, 3-PRR);
- :mod:`.hanging`: the NumPy reference of a plate hanging from three points by three links
  (3-RRR, 3-PRR; the compiled solver is :mod:`samm.mechanisms.rpr3.hanging`).
"""
