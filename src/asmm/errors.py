"""The exception family of asmm.

Every error raised on bad input is an :class:`ASMMError`, a subclass of
:class:`ValueError`, whose message names the parameter, what was expected and
what was found, e.g. ``"target must have shape (3,) or (n, 3), got (2,)"``.
"""

__all__ = ["ASMMError", "InvalidInputError", "ModelFileError", "GestureFileError"]


class ASMMError(ValueError):
    """Base class of every error asmm raises on bad input."""


class InvalidInputError(ASMMError):
    """An argument has the wrong shape, type or value."""


class ModelFileError(ASMMError):
    """A learned-map file is missing, truncated, altered or of another format."""


class GestureFileError(ASMMError):
    """A gesture file cannot be read or does not follow the gesture format."""
