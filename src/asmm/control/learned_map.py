"""A learned ASMM map ``dq = f(q, da)`` (paper equation 2) and its file format.

The map is the GRNN memory grown by the learning algorithm: ``N`` inputs
``x_i = [q_i, da_i]`` and outputs ``d_i``, with the settings it was learned
with.  Its first ``n`` samples are the map learned up to ``n``.

File format (``.npz``, read with ``allow_pickle=False``, never a pickle):

=============  ==================  =========================================
array          shape / dtype       content
=============  ==================  =========================================
``inputs``     (N, n_dof + 3) f8   ``[q, da]`` of every neuron [rad, -]
``outputs``    (N, n_dof) f8       ``d_i``, unit joint-space changes
``lower``      (n_dof,) f8         joint limits the map was learned within [rad]
``upper``      (n_dof,) f8
``metadata``   () unicode          JSON: ``format`` ("asmm-map"),
                                   ``format_version`` (2), ``chain_name``,
                                   ``joint_names`` (a list; may be absent),
                                   ``chain_source`` (``{"urdf", "tip", "base"}``
                                   for a URDF robot; may be absent),
                                   ``settings`` (every field of
                                   :class:`~asmm.control.settings.LearningSettings`),
                                   ``n_candidates``, ``asmm_version``,
                                   ``sha256`` of the four arrays
=============  ==================  =========================================

Files of format version 1 (``n_candidates`` inside ``settings``) still load.

A save writes a temporary file beside the target and renames it, so an
interrupted save never leaves a half-written map.
"""

from __future__ import annotations

import hashlib
import json
import zipfile
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from ..fileio import atomic_write
from ..errors import InvalidInputError, ModelFileError
from ..memory import GRNNRegressor
from ..validation import check_int
from .settings import LearningSettings

__all__ = ["ASMMMap", "FORMAT_VERSION"]

FORMAT_NAME = "asmm-map"
FORMAT_VERSION = 2
#: Older versions that still load.
_READABLE_VERSIONS = (1, FORMAT_VERSION)
_ARRAYS = ("inputs", "outputs", "lower", "upper")


def _digest(arrays: dict) -> str:
    h = hashlib.sha256()
    for name in _ARRAYS:
        a = np.ascontiguousarray(arrays[name], dtype=np.float64)
        h.update(name.encode())
        h.update(str(a.shape).encode())
        h.update(a.tobytes())
    return h.hexdigest()


@dataclass(frozen=True, eq=False)
class ASMMMap:
    """The stored neurons of an ASMM map and how they were learned.

    Attributes
    ----------
    inputs : ndarray of shape (N, n_dof + 3)
        ``x_i = [q_i, da_i]`` [rad, unitless].
    outputs : ndarray of shape (N, n_dof)
        ``d_i``.
    lower, upper : ndarray of shape (n_dof,)
        Joint limits of the chain [rad].
    settings : LearningSettings
        How the map was learned; its memory is built from them.
    n_candidates : int
        Candidates the learning drew to store the ``N`` neurons (0 when unknown).
    chain_name : str
    joint_names : tuple of str
        The chain's joint names, when it has them (empty otherwise): a map is refused on a chain
        whose joints are named otherwise.
    chain_source : dict or None
        Where the chain was read from, ``{"urdf": path, "tip": link, "base": link or None}`` for a
        chain of :func:`~asmm.kinematics.urdf.load_urdf`; None otherwise (see :meth:`chain`).
    """

    inputs: np.ndarray
    outputs: np.ndarray
    lower: np.ndarray
    upper: np.ndarray
    settings: LearningSettings = field(default_factory=LearningSettings)
    n_candidates: int = 0
    chain_name: str = "chain"
    joint_names: tuple = ()
    chain_source: dict | None = field(default=None, compare=False)

    def __post_init__(self):
        source = self.chain_source
        if source is not None and not (isinstance(source, dict) and set(source) == {"urdf", "tip", "base"}
                                       and all(isinstance(source[k], str) for k in ("urdf", "tip"))
                                       and isinstance(source["base"], (str, type(None)))):
            raise InvalidInputError(f"chain_source must be None or {{'urdf': str, 'tip': str, 'base': str or None}}, got {source!r}")
        if not isinstance(self.settings, LearningSettings):
            raise InvalidInputError(f"settings must be a LearningSettings, got {self.settings!r}")
        check_int(self.n_candidates, "n_candidates", minimum=0)
        names = tuple(self.joint_names)
        if names and (len(names) != self.lower.shape[0] or not all(isinstance(n, str) for n in names)):
            raise InvalidInputError(f"joint_names must be {self.lower.shape[0]} strings, got {list(names)!r}")
        object.__setattr__(self, "joint_names", names)
        n_dof = self.lower.shape[0]
        if self.inputs.ndim != 2 or self.inputs.shape[1] != n_dof + 3:
            raise InvalidInputError(f"inputs must have shape (N, {n_dof + 3}), got {self.inputs.shape}")
        if self.outputs.shape != (self.inputs.shape[0], n_dof):
            raise InvalidInputError(f"outputs must have shape ({self.inputs.shape[0]}, {n_dof}), got {self.outputs.shape}")

    @property
    def n_samples(self) -> int:
        """Number of stored neurons ``N``."""
        return self.inputs.shape[0]

    @property
    def n_dof(self) -> int:
        return self.lower.shape[0]

    def chain(self, path=None):
        """The URDF robot this map was learned on, read again (None for a chain of another kind).

        The URDF file is looked for where it was when the map was learned, then by its name in the
        folder of ``path`` (the map file), so that a map and its robot can be moved together.

        Raises
        ------
        ModelFileError
            If the map names a URDF file that is in neither place.
        """
        if self.chain_source is None:
            return None
        from ..kinematics.urdf import load_urdf

        recorded = Path(self.chain_source["urdf"])
        beside = Path(path).parent / recorded.name if path is not None else None
        for candidate in (recorded, beside):
            if candidate is not None and candidate.is_file():
                return load_urdf(candidate, tip=self.chain_source["tip"], base=self.chain_source["base"])
        where = f" nor beside the map in {str(beside.parent)!r}" if beside is not None else ""
        raise ModelFileError(f"the map was learned on the URDF robot {str(recorded)!r}, which is not there{where}: give its file with --urdf")

    def regressor(self, n_samples: int | None = None, **overrides) -> GRNNRegressor:
        """A :class:`~asmm.memory.GRNNRegressor` holding the first ``n_samples`` neurons.

        Parameters
        ----------
        n_samples : int, optional
            How many of the stored neurons (all by default).
        **overrides
            GRNN hyperparameters to change (``n_neighbors``, ``bandwidth``, ``feature_weights``).
        """
        n = self.n_samples if n_samples is None else int(n_samples)
        if not 1 <= n <= self.n_samples:
            raise InvalidInputError(f"n_samples must be between 1 and {self.n_samples}, got {n_samples}")
        return self.settings.regressor(self.n_dof).set_params(**overrides).fit(self.inputs[:n], self.outputs[:n])

    # ------------------------------------------------------------------ files
    def save(self, path) -> Path:
        """Write the map to ``path`` (``.npz``) atomically.

        Returns
        -------
        Path
            The path written.
        """
        from .. import __version__

        path = Path(path)
        arrays = {name: np.asarray(getattr(self, name), dtype=np.float64) for name in _ARRAYS}
        meta = {
            "format": FORMAT_NAME,
            "format_version": FORMAT_VERSION,
            "chain_name": self.chain_name,
            "joint_names": list(self.joint_names),
            "chain_source": self.chain_source,
            "settings": self.settings.as_dict(),
            "n_candidates": int(self.n_candidates),
            "asmm_version": __version__,
            "sha256": _digest(arrays),
        }
        with atomic_write(path, "wb") as handle:
            np.savez_compressed(handle, metadata=np.array(json.dumps(meta)), **arrays)
        return path

    @classmethod
    def load(cls, path) -> "ASMMMap":
        """Read a map written by :meth:`save`.

        Raises
        ------
        ModelFileError
            If the file is missing, not an asmm map, truncated, altered or of an unknown version.
        """
        path = Path(path)
        if not path.is_file():
            raise ModelFileError(f"model file {str(path)!r} does not exist")
        try:
            with np.load(path, allow_pickle=False) as data:
                names = set(data.files)
                missing = {"metadata", *_ARRAYS} - names
                if missing:
                    raise ModelFileError(f"model file {str(path)!r} is not an asmm map: missing {sorted(missing)}")
                arrays = {name: np.array(data[name], dtype=np.float64) for name in _ARRAYS}
                meta_text = str(data["metadata"][()])
        except ModelFileError:
            raise
        except (OSError, ValueError, zipfile.BadZipFile, EOFError, KeyError, TypeError) as exc:
            raise ModelFileError(f"model file {str(path)!r} is truncated or not an asmm map ({type(exc).__name__}: {exc})") from None
        try:
            meta = json.loads(meta_text)
        except json.JSONDecodeError:
            raise ModelFileError(f"model file {str(path)!r} has unreadable metadata") from None
        if not isinstance(meta, dict) or meta.get("format") != FORMAT_NAME:
            raise ModelFileError(f"model file {str(path)!r} is not an asmm map (format {meta.get('format') if isinstance(meta, dict) else None!r})")
        version = meta.get("format_version")
        if version not in _READABLE_VERSIONS:
            raise ModelFileError(
                f"model file {str(path)!r} has format_version {version!r}, expected one of {list(_READABLE_VERSIONS)}: "
                "learn the map again with this version of asmm"
            )
        if meta.get("sha256") != _digest(arrays):
            raise ModelFileError(f"model file {str(path)!r} was altered: its checksum does not match its contents")
        settings = meta.get("settings")
        n_candidates = meta.get("n_candidates", 0)
        if version == 1 and isinstance(settings, dict):  # n_candidates was kept among the settings
            settings = dict(settings)
            n_candidates = settings.pop("n_candidates", 0)
        try:
            return cls(
                inputs=arrays["inputs"],
                outputs=arrays["outputs"],
                lower=arrays["lower"],
                upper=arrays["upper"],
                settings=LearningSettings.from_dict(settings),
                n_candidates=n_candidates,
                chain_name=str(meta.get("chain_name", "chain")),
                joint_names=tuple(meta.get("joint_names") or ()),
                chain_source=meta.get("chain_source"),
            )
        except (InvalidInputError, TypeError) as exc:
            raise ModelFileError(f"model file {str(path)!r} is inconsistent: {exc}") from None
