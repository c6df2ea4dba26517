"""Checks used at the public edge of every module.

Each function converts its input, checks it and raises
:class:`asmm.errors.InvalidInputError` with a message of the form
``"<name> must be <expected>, got <found>"``.
"""

from __future__ import annotations

import numbers

import numpy as np

from .errors import InvalidInputError

__all__ = [
    "as_float_array",
    "as_points",
    "as_rows",
    "check_positive",
    "check_nonnegative",
    "check_int",
    "check_between",
    "check_rng",
    "check_chain",
]


def _describe(value) -> str:
    if isinstance(value, np.ndarray):
        return f"an array of shape {value.shape}"
    return repr(value)


def as_float_array(value, name: str, *, ndim=None, shape=None, finite: bool = True) -> np.ndarray:
    """Return ``value`` as a float64 array after checking it.

    Parameters
    ----------
    value : array_like
        The input.
    name : str
        The parameter name used in error messages.
    ndim : int or tuple of int, optional
        Accepted numbers of dimensions.
    shape : tuple, optional
        Expected shape; ``None`` entries accept any length.
    finite : bool
        Refuse NaN and infinite entries.

    Raises
    ------
    InvalidInputError
        If the value is not numeric, has the wrong shape or is not finite.
    """
    try:
        array = np.asarray(value, dtype=np.float64)
    except (TypeError, ValueError):
        raise InvalidInputError(f"{name} must be an array of numbers, got {_describe(value)}") from None
    if ndim is not None:
        allowed = (ndim,) if isinstance(ndim, int) else tuple(ndim)
        if array.ndim not in allowed:
            raise InvalidInputError(
                f"{name} must have {' or '.join(str(a) for a in allowed)} dimension(s), "
                f"got shape {array.shape}"
            )
    if shape is not None:
        if array.ndim != len(shape) or any(
            s is not None and s != a for s, a in zip(shape, array.shape)
        ):
            want = "(" + ", ".join("n" if s is None else str(s) for s in shape) + ("," if len(shape) == 1 else "") + ")"
            raise InvalidInputError(f"{name} must have shape {want}, got {array.shape}")
    if finite and not np.isfinite(array).all():
        raise InvalidInputError(f"{name} must contain only finite numbers, got NaN or infinity")
    return array


def as_points(value, name: str, dim: int) -> tuple[np.ndarray, bool]:
    """Return ``value`` as an array of shape (n, dim) and whether it was a single point.

    Accepts shape (dim,) or (n, dim). Raises :class:`InvalidInputError` otherwise.
    """
    array = as_float_array(value, name, finite=False)
    if array.ndim == 1 and array.shape[0] == dim:
        single = True
        array = array[None, :]
    elif array.ndim == 2 and array.shape[1] == dim and array.shape[0] > 0:
        single = False
    else:
        raise InvalidInputError(f"{name} must have shape ({dim},) or (n, {dim}), got {array.shape}")
    if not np.isfinite(array).all():
        raise InvalidInputError(f"{name} must contain only finite numbers, got NaN or infinity")
    return array, single


def as_rows(value, name: str, n: int, dim: int) -> np.ndarray:
    """Return ``value`` as an array of shape (n, dim): one row of shape (dim,) is shared by all ``n`` (a read-only view).

    Raises :class:`InvalidInputError` on another shape or non-finite values.
    """
    array = as_float_array(value, name, ndim=(1, 2))
    if array.shape == (dim,):
        return np.broadcast_to(array, (n, dim))
    if array.shape != (n, dim):
        raise InvalidInputError(f"{name} must have shape ({dim},) or ({n}, {dim}), got {array.shape}")
    return array


def _check_real(value, name):
    if isinstance(value, bool) or not isinstance(value, numbers.Real):
        raise InvalidInputError(f"{name} must be a real number, got {value!r}")
    if not np.isfinite(value):
        raise InvalidInputError(f"{name} must be finite, got {value!r}")
    return float(value)


def check_positive(value, name: str) -> float:
    """Return ``value`` as a float, refusing anything not finite and > 0."""
    value = _check_real(value, name)
    if value <= 0:
        raise InvalidInputError(f"{name} must be > 0, got {value!r}")
    return value


def check_nonnegative(value, name: str) -> float:
    """Return ``value`` as a float, refusing anything not finite and >= 0."""
    value = _check_real(value, name)
    if value < 0:
        raise InvalidInputError(f"{name} must be >= 0, got {value!r}")
    return value


def check_int(value, name: str, minimum: int | None = None, maximum: int | None = None, reason: str = "") -> int:
    """Return ``value`` as an int, refusing non-integers and values outside [``minimum``, ``maximum``].

    Parameters
    ----------
    value : int
    name : str
        The parameter name used in error messages.
    minimum, maximum : int, optional
        The accepted range (either end open when None).
    reason : str
        Why the maximum is what it is, added to the message of a value above it.
    """
    if isinstance(value, bool) or not isinstance(value, numbers.Integral):
        raise InvalidInputError(f"{name} must be an integer, got {value!r}")
    value = int(value)
    if minimum is not None and value < minimum:
        raise InvalidInputError(f"{name} must be >= {minimum}, got {value}")
    if maximum is not None and value > maximum:
        why = f" ({reason})" if reason else ""
        raise InvalidInputError(f"{name} must be <= {maximum:,}{why}, got {value:,}")
    return value


def check_between(value, name: str, low: float, high: float, unit: str = "", reason: str = "") -> float:
    """Return ``value`` as a float, refusing anything not finite or outside [``low``, ``high``].

    Parameters
    ----------
    value : float
    name : str
        The parameter name used in error messages.
    low, high : float
        The accepted range, both ends included.
    unit : str
        The unit shown after the bounds (``"m"``, say).
    reason : str
        Why the range is what it is, added to the message.
    """
    value = _check_real(value, name)
    if not low <= value <= high:
        unit = f" {unit}" if unit else ""
        why = f" ({reason})" if reason else ""
        raise InvalidInputError(f"{name} must be between {low:g} and {high:g}{unit}{why}, got {value!r}")
    return value


def check_rng(rng) -> np.random.Generator:
    """Return a :class:`numpy.random.Generator` from a Generator, an int seed or None."""
    if isinstance(rng, np.random.Generator):
        return rng
    if rng is None or (isinstance(rng, numbers.Integral) and not isinstance(rng, bool)):
        if rng is not None and rng < 0:
            raise InvalidInputError(f"rng must be a non-negative seed, got {rng}")
        return np.random.default_rng(rng)
    if isinstance(rng, np.random.SeedSequence):
        return np.random.default_rng(rng)
    raise InvalidInputError(f"rng must be a numpy Generator, an integer seed or None, got {rng!r}")


def check_chain(chain, name: str = "chain"):
    """``chain`` if it has ``n_dof``, ``lower``, ``upper`` and ``forward``; a clear error otherwise.

    A bare forward function is pointed to :class:`~asmm.kinematics.blackbox.BlackBoxChain`.
    """
    for attr in ("n_dof", "lower", "upper", "forward"):
        if not hasattr(chain, attr):
            hint = ": wrap a forward function in BlackBoxChain(forward, lower, upper)" if callable(chain) else ""
            raise InvalidInputError(f"{name} must have n_dof, lower, upper and forward, got {chain!r} without {attr}{hint}")
    return chain
