"""The one error of a run directory: :class:`RunDirectoryError`.

Every part of the run directory's writer (:mod:`.manifest`, :mod:`.lock`, :mod:`.parts`,
:mod:`.store`) and its reader (:mod:`.run`) raises it; :mod:`samm.io.store` re-exports it.
"""

from __future__ import annotations

import os
from pathlib import Path

from ..errors import SammError

__all__ = ["RunDirectoryError"]


class RunDirectoryError(SammError):
    """A run directory cannot be created, opened, locked or finished as asked.

    The message names the directory and the problem, and can be shown to a user as it is.

    Parameters
    ----------
    path : str or os.PathLike
        The run directory.
    reason : str
        What is wrong, phrased to follow the directory's name.
    """

    def __init__(self, path: str | os.PathLike[str], reason: str):
        self.path = Path(path)
        self.reason = reason
        super().__init__(f"{self.path}: {reason}")

