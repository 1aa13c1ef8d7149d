"""Exceptions raised by RapierWorld.

Every error is a subclass of :class:`RapierWorldError` (itself a ``gymnasium.error.Error``) and of
the builtin that fits, so ``except ValueError`` and ``except RuntimeError`` both work:

=====================  ==========================================  =====================================
exception              also a                                      raised for
=====================  ==========================================  =====================================
``InvalidAction``      ``gymnasium.error.InvalidAction``,          wrong action shape, NaN/inf, values
                       ``ValueError``                              that are not numbers
``InvalidArgument``    ``ValueError``                              unknown task / module / reward mode,
                                                                   bad configuration or task vector
``ResetNeeded``        ``gymnasium.error.ResetNeeded``,            step (or render) before reset
                       ``RuntimeError``
``EpisodeOver``        ``ResetNeeded``                             step after the episode reached its
                                                                   horizon or terminated
``PhysicsDiverged``    ``RuntimeError``                            the physics state went non-finite
                                                                   (the episode is abandoned)
``InternalError``      ``RuntimeError``                            a bug in the Rust core (a caught
                                                                   panic); please report it
=====================  ==========================================  =====================================

A failed ``step`` changes nothing: the environment continues as if the call had not been made
(except after ``PhysicsDiverged``/``InternalError``, which need a ``reset()``).
"""

from __future__ import annotations

import gymnasium.error

# The Rust core raises these classes by name (pyo3::import_exception! in bindings/src/lib.rs).


class RapierWorldError(gymnasium.error.Error):
    """Base class of every RapierWorld error."""


class InvalidAction(RapierWorldError, gymnasium.error.InvalidAction, ValueError):
    """The action has the wrong shape or holds NaN, inf or non-numbers."""


class InvalidArgument(RapierWorldError, ValueError):
    """An unknown task, module or reward mode, or an invalid configuration."""


class ResetNeeded(RapierWorldError, gymnasium.error.ResetNeeded, RuntimeError):
    """The environment must be reset first."""


class EpisodeOver(ResetNeeded):
    """The episode reached its horizon (or terminated); call reset()."""


class PhysicsDiverged(RapierWorldError, RuntimeError):
    """The physics state became non-finite; the episode is abandoned."""


class InternalError(RapierWorldError, RuntimeError):
    """A bug in the Rust core (a caught panic)."""
