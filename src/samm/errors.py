"""Exceptions samm raises on purpose.

Every error about user input names the offending key and value, so that a message such as
``workspace.h_step = -1.0: must be positive`` can be shown to a user as it is.
"""

from __future__ import annotations

__all__ = ["ActuatorValueError", "ConfigError", "MechanismTypeError", "NotAvailableError",
           "SammError", "SammWarning", "SingularPoseError", "UnreachablePoseError"]


class SammError(Exception):
    """Base class of samm's own errors."""


class SammWarning(UserWarning):
    """Base class of the warnings samm gives on purpose, to be read by a user as they are:
    the command line prints them as ``samm: warning: MESSAGE`` (no source line)."""


class ConfigError(SammError, ValueError):
    """A study file, preset, override or geometry value is invalid.

    Parameters
    ----------
    key : str
        Dotted name of the offending key (``"workspace.h_step"``), or ``""`` when the problem is
        not tied to one key.
    value : object
        The offending value (shown with ``repr``).
    reason : str
        What is wrong, phrased to follow ``key = value:``.
    """

    def __init__(self, key: str, value: object, reason: str):
        self.key = key
        self.value = value
        self.reason = reason
        super().__init__(f"{key} = {value!r}: {reason}" if key else reason)

    def with_prefix(self, prefix: str) -> ConfigError:
        """Return the same error with ``prefix.`` put before its key."""
        key = f"{prefix}.{self.key}" if self.key else prefix
        return ConfigError(key, self.value, self.reason)


class SingularPoseError(SammError, ValueError):
    """A computation needs a non-singular pose (for instance inverting ``J``) and got one."""


class NotAvailableError(SammError):
    """A mechanism does not offer what was asked of it (e.g. forward kinematics).

    The message names what and the mechanism: ``forward kinematics is not available for
    mechanism fivebar``. The command line prints it as one line and exits with status 2.
    """


class MechanismTypeError(SammError, TypeError):
    """A function of one mechanism was given another mechanism's geometry (or something else).

    The message names the function, the mechanism it needs and what it was given.
    """


class UnreachablePoseError(SammError, ValueError):
    """A computation needs a pose the mechanism can reach (e.g. a Jacobian) and got another."""


class ActuatorValueError(SammError, ValueError):
    """An actuator value outside its actuator's domain (a leg length that is not positive, a
    value that is not finite). ``actuator`` names the actuator, ``value`` is the value."""

    def __init__(self, actuator: str, value: object, reason: str):
        self.actuator = actuator
        self.value = value
        self.reason = reason
        super().__init__(f"actuator {actuator} = {value!r}: {reason}")
