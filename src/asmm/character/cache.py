"""Learned maps cached on disk: learned on first use, reused afterwards.

The cache folder is, in this order of precedence: the ``cache_dir``
argument, the environment variable ``ASMM_CACHE_DIR``,
``$XDG_CACHE_HOME/asmm``, ``~/.cache/asmm``.  A map's file name carries a
digest of everything it depends on (the chain's geometry and limits, the
learning settings, the seed and the map format), so a changed chain or
setting is learned anew instead of reusing a stale map.

The cache heals itself: a cached map that cannot be loaded (damaged, truncated, altered) or that
belongs to another chain (the left arm's map in the right arm's place, say) is moved aside, beside
it, as ``<name>.damaged-<date>.npz`` for the user to inspect, a :class:`CacheRepairWarning` says
where, and the map is learned again.
"""

from __future__ import annotations

import hashlib
import json
import os
import time
import warnings
from pathlib import Path


from ..control.learned_map import FORMAT_VERSION, ASMMMap
from ..control.learning import learn_asmm_map
from ..control.settings import LearningSettings
from ..errors import InvalidInputError, ModelFileError
from .arm import SIDES, arm_wrist_chain
from .body import Character

__all__ = ["cache_dir", "cached_map", "map_cache_path", "wrist_maps", "WRIST_LEARNING", "CacheRepairWarning"]


class CacheRepairWarning(UserWarning):
    """A cached map could not be used: it was moved aside and is learned again."""

#: How the wrist map of each arm of the character is learned (4 joints: 20,000 neurons, about a second each).
WRIST_LEARNING = LearningSettings(n_samples=20_000)


def cache_dir(override=None) -> Path:
    """The folder where learned maps are kept (see the module docstring); not created here."""
    if override is not None:
        return Path(override).expanduser()
    env = os.environ.get("ASMM_CACHE_DIR")
    if env:
        return Path(env).expanduser()
    xdg = os.environ.get("XDG_CACHE_HOME")
    base = Path(xdg).expanduser() if xdg else Path.home() / ".cache"
    return base / "asmm"


def map_cache_path(chain, settings: LearningSettings, seed: int, folder=None) -> Path:
    """Where the map of ``chain`` learned with ``settings`` and ``seed`` is cached."""
    parts = {
        "format": FORMAT_VERSION,
        "settings": settings.as_dict(),
        "seed": int(seed),
        "geometry": chain.geometry_digest(),  # (KinematicChain.geometry_digest: what a map of a robot records too)
    }
    digest = hashlib.sha256(json.dumps(parts, sort_keys=True).encode()).hexdigest()[:16]
    return cache_dir(folder) / f"{chain.name}-N{settings.n_samples}-seed{seed}-{digest}.npz"


def cached_map(chain, settings: LearningSettings, seed: int = 0, folder=None, progress=None) -> tuple[ASMMMap, bool]:
    """Load the cached map of ``chain``, or learn it and cache it.

    Parameters
    ----------
    chain : KinematicChain
    settings : LearningSettings
    seed : int
    folder : path-like, optional
        The cache folder (see :func:`cache_dir`); created when needed.
    progress : callable, optional
        Passed to :func:`~asmm.control.learning.learn_asmm_map` when learning.

    Returns
    -------
    map : ASMMMap
    learned : bool
        True when the map had to be learned now.
    """
    path = map_cache_path(chain, settings, seed, folder)
    if path.exists() or path.is_symlink():
        try:
            found = ASMMMap.load(path)
            problem = found.mismatch(chain)
            if problem is None:
                return found, False
            problem = f"is not a map of {chain.name!r}: {problem}"
        except ModelFileError as exc:
            problem = str(exc).replace(f"model file {str(path)!r} ", "", 1)
        aside = _move_aside(path)
        warnings.warn(f"the cached map {str(path)!r} {problem}; it was moved to {str(aside)!r} and is learned again",
                      CacheRepairWarning, stacklevel=2)
    try:  # a folder that cannot be made or written is reported before the learning, not after
        path.parent.mkdir(parents=True, exist_ok=True)
    except OSError as exc:
        raise InvalidInputError(f"cache folder {str(path.parent)!r} cannot be created: {exc.strerror}") from None
    if not os.access(path.parent, os.W_OK):
        raise InvalidInputError(f"cache folder {str(path.parent)!r} is not writable")
    learned = learn_asmm_map(chain, settings, rng=seed, progress=progress)
    learned.save(path)
    return learned, True


def _move_aside(path: Path) -> Path:
    """Rename the unusable cached map ``path`` to ``<stem>.damaged-<date>[-n].npz`` beside it; the new name."""
    stamp = time.strftime("%Y%m%dT%H%M%S")
    for n in range(100):
        aside = path.with_name(f"{path.stem}.damaged-{stamp}{f'-{n}' if n else ''}{path.suffix}")
        if not aside.exists():
            break
    try:
        os.replace(path, aside)
    except OSError as exc:
        raise InvalidInputError(f"the cached map {str(path)!r} cannot be used and cannot be moved aside "
                                f"({exc.strerror}): remove it") from None
    return aside


def wrist_maps(character: Character, settings: LearningSettings = WRIST_LEARNING, seed: int = 0, cache=None,
               progress=None) -> tuple[dict, dict]:
    """The learned wrist maps of both arms, from the cache or learned now.

    Parameters
    ----------
    character : Character
    settings : LearningSettings
    seed : int
    cache : path-like, optional
        The cache folder (see :func:`cache_dir`).
    progress : callable, optional
        ``progress(side, n_stored, n_samples)`` while learning.

    Returns
    -------
    maps : dict of side to ASMMMap
    learned_seconds : dict of side to float or None
        Time spent learning each map now (None when it came from the cache).
    """
    maps, seconds = {}, {}
    for side in SIDES:
        start = time.perf_counter()
        report = None if progress is None else (lambda n, total, side=side: progress(side, n, total))
        maps[side], learned = cached_map(arm_wrist_chain(character.arm(side)), settings, seed, cache, report)
        seconds[side] = time.perf_counter() - start if learned else None
    return maps, seconds
