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
                                   ``format_version`` (3), ``chain_name``,
                                   ``joint_names`` (a list; may be absent),
                                   ``chain_source`` (``{"urdf", "tip", "base"}``
                                   for a URDF robot; may be absent),
                                   ``settings`` (every field of
                                   :class:`~asmm.control.settings.LearningSettings`),
                                   ``n_candidates``, ``asmm_version``,
                                   ``sha256`` of the four arrays and of the
                                   rest of the metadata
=============  ==================  =========================================

Files of format versions 1 (``n_candidates`` inside ``settings``) and 2 have a checksum of the
arrays only: an edit of their metadata (the settings, the chain, the version itself) cannot be
noticed, so that setting ``format_version`` to 2 in a format 3 file would skip the check of the
metadata.  They are refused unless asked for (``ASMMMap.load(path, allow_old=True)``,
``asmm reach --allow-old-format``); :func:`upgrade_map` (``asmm upgrade-map``) shows what such a
file holds and saves it again in format 3.  Every field of every version is checked on load.

Loading is bounded in time and memory: the zip entries' declared sizes, the ``.npy`` headers'
dtypes and shapes are checked before any array is decompressed, so a file that declares more
than a map can hold (:data:`MAX_MAP_BYTES`, or more than :data:`MAX_COMPRESSION` times its own
size), an encrypted entry, an array of another dtype or shape, a non-finite value, a map of
fewer samples than its ``n_neighbors`` or a damaged stream is a
:class:`~asmm.errors.ModelFileError` naming the file.

A save writes a temporary file beside the target and renames it, so an
interrupted save never leaves a half-written map.
"""

from __future__ import annotations

import hashlib
import json
import math
import os
import shlex
import stat
import zipfile
import zlib
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from ..fileio import atomic_write
from ..errors import InvalidInputError, ModelFileError
from ..memory import GRNNRegressor
from ..validation import as_float_array, check_int
from .settings import LearningSettings

__all__ = ["ASMMMap", "FORMAT_VERSION", "OLD_VERSIONS", "MAX_MAP_BYTES", "MAX_COMPRESSION", "upgrade_map"]

FORMAT_NAME = "asmm-map"
FORMAT_VERSION = 3
#: Older versions, whose checksum does not cover the metadata: read only with ``allow_old=True``.
OLD_VERSIONS = (1, 2)
_READABLE_VERSIONS = (*OLD_VERSIONS, FORMAT_VERSION)
_ARRAYS = ("inputs", "outputs", "lower", "upper")
#: Most bytes the arrays of a map file may declare uncompressed (2,000,000 samples of a 30-joint chain fit).
MAX_MAP_BYTES = 1 << 30
#: Most a map file's entries may declare uncompressed per byte of the file (learned maps compress by less than 2).
MAX_COMPRESSION = 20
#: Bytes every file may declare beyond ``MAX_COMPRESSION`` times its size (headers, metadata, tiny maps).
_SLACK_BYTES = 1 << 20
#: Longest metadata JSON [characters].
_MAX_METADATA = 1 << 20


def _digest(arrays: dict, meta: dict | None = None) -> str:
    """The checksum of a map file: of the arrays, and from format 3 of the metadata but its ``sha256``."""
    h = hashlib.sha256()
    for name in _ARRAYS:
        a = np.ascontiguousarray(arrays[name], dtype=np.float64)
        h.update(name.encode())
        h.update(str(a.shape).encode())
        h.update(a.tobytes())
    if meta is not None:
        rest = {k: v for k, v in meta.items() if k != "sha256"}
        h.update(b"metadata")
        h.update(json.dumps(rest, sort_keys=True, separators=(",", ":")).encode())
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
        if source is not None and not (isinstance(source, dict) and set(source) - {"geometry"} == {"urdf", "tip", "base"}
                                       and all(isinstance(source[k], str) for k in ("urdf", "tip"))
                                       and isinstance(source["base"], (str, type(None)))
                                       and _is_digest(source.get("geometry", "0" * 64))):
            raise InvalidInputError("chain_source must be None or {'urdf': str, 'tip': str, 'base': str or None, "
                                    f"'geometry': a SHA-256 digest (optional)}}, got {source!r}")
        if not isinstance(self.settings, LearningSettings):
            raise InvalidInputError(f"settings must be a LearningSettings, got {self.settings!r}")
        check_int(self.n_candidates, "n_candidates", minimum=0)
        names = tuple(self.joint_names)
        if names and (len(names) != self.lower.shape[0] or not all(isinstance(n, str) for n in names)):
            raise InvalidInputError(f"joint_names must be {self.lower.shape[0]} strings, got {list(names)!r}")
        object.__setattr__(self, "joint_names", names)
        if not isinstance(self.chain_name, str) or not 0 < len(self.chain_name) <= 200:
            raise InvalidInputError(f"chain_name must be a name of 1 to 200 characters, got {self.chain_name!r}")
        lower = as_float_array(self.lower, "lower", ndim=1)
        n_dof = lower.shape[0]
        if n_dof < 1:
            raise InvalidInputError("lower must have one limit per joint (at least one), got none")
        upper = as_float_array(self.upper, "upper", shape=(n_dof,))
        if np.any(lower > upper):
            raise InvalidInputError(f"lower must be <= upper, joint by joint, got lower {lower.tolist()} and upper {upper.tolist()}")
        self.settings.feature_weights(n_dof)  # a tuple of joint factors must have one per joint
        inputs = as_float_array(self.inputs, "inputs", shape=(None, n_dof + 3))
        outputs = as_float_array(self.outputs, "outputs", shape=(inputs.shape[0], n_dof))
        if inputs.shape[0] < self.settings.n_neighbors:
            raise InvalidInputError(f"inputs must hold at least n_neighbors={self.settings.n_neighbors} samples, "
                                    f"got {inputs.shape[0]}")
        for name, value in (("lower", lower), ("upper", upper), ("inputs", inputs), ("outputs", outputs)):
            object.__setattr__(self, name, value)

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
                chain = load_urdf(candidate, tip=self.chain_source["tip"], base=self.chain_source["base"])
                why = self.mismatch(chain)
                if why is not None:
                    raise ModelFileError(f"the map does not fit the URDF robot {str(candidate)!r}: {why}")
                return chain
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
        }
        meta["sha256"] = _digest(arrays, meta)
        with atomic_write(path, "wb") as handle:
            np.savez_compressed(handle, metadata=np.array(json.dumps(meta)), **arrays)
        return path

    @classmethod
    def load(cls, path, *, allow_old: bool = False) -> "ASMMMap":
        """Read a map written by :meth:`save`, checking every field (see the module docstring).

        Parameters
        ----------
        path : path-like
        allow_old : bool
            Also read a file of an old format version (:data:`OLD_VERSIONS`), whose checksum does
            not cover its metadata: an edit of its settings or chain would go unnoticed.

        Raises
        ------
        ModelFileError
            If the file is missing, not a regular file, not an asmm map, truncated, damaged, altered,
            of an unknown version (or an old one without ``allow_old``), or declares more than a
            map can hold.
        """
        return cls._load(path, allow_old)[0]

    @classmethod
    def _load(cls, path, allow_old: bool) -> tuple:
        """The map of the file ``path`` and the file's format version (see :meth:`load`)."""
        path = Path(path)
        where = f"model file {str(path)!r}"
        try:
            mode = os.stat(path).st_mode
        except FileNotFoundError:
            raise ModelFileError(f"{where} does not exist") from None
        except OSError as exc:
            raise ModelFileError(f"{where} cannot be read: {exc.strerror}") from None
        if stat.S_ISDIR(mode):
            raise ModelFileError(f"{where} is a directory, not a map file written by 'asmm learn'")
        if not stat.S_ISREG(mode):
            raise ModelFileError(f"{where} is not a regular file (a device, a FIFO or a socket), not a map file")
        try:
            entries = _read_entries(path)
        except ModelFileError as exc:
            raise ModelFileError(f"{where} {exc}") from None
        except (OSError, ValueError, zipfile.BadZipFile, zlib.error, EOFError, KeyError, TypeError,
                RuntimeError, NotImplementedError, OverflowError, MemoryError) as exc:
            raise ModelFileError(f"{where} is damaged: truncated or not an asmm map ({type(exc).__name__}: {exc})") from None
        arrays = {name: entries[name] for name in _ARRAYS}
        try:
            meta = json.loads(str(entries["metadata"][()]))
        except (json.JSONDecodeError, RecursionError, ValueError):
            raise ModelFileError(f"{where} has unreadable metadata (not JSON)") from None
        if not isinstance(meta, dict) or meta.get("format") != FORMAT_NAME:
            raise ModelFileError(f"{where} is not an asmm map (format {meta.get('format') if isinstance(meta, dict) else None!r})")
        version = meta.get("format_version")
        if isinstance(version, bool) or version not in _READABLE_VERSIONS:
            raise ModelFileError(
                f"{where} has format_version {version!r}, expected one of {list(_READABLE_VERSIONS)}: "
                "learn the map again with this version of asmm"
            )
        if version in OLD_VERSIONS and not allow_old:
            raise ModelFileError(
                f"{where} is of format version {version}, whose checksum covers the arrays only: an edit of its "
                f"settings or chain would go unnoticed, so it is read only when asked; check what it holds and save "
                f"it in format {FORMAT_VERSION} with 'asmm upgrade-map {shlex.quote(str(path))} --out NEW.npz' (upgrade_map), or "
                "read it anyway with --allow-old-format (allow_old=True)")
        expected = _digest(arrays, meta if version >= 3 else None)
        if meta.get("sha256") != expected:
            what = "its contents" if version >= 3 else "its arrays"
            raise ModelFileError(f"{where} was altered: its checksum does not match {what}")
        settings = meta.get("settings")
        n_candidates = meta.get("n_candidates", 0)
        if version == 1 and isinstance(settings, dict):  # n_candidates was kept among the settings
            settings = dict(settings)
            n_candidates = settings.pop("n_candidates", 0)
        joint_names = meta.get("joint_names") or ()
        try:
            if not isinstance(joint_names, (list, tuple)):
                raise InvalidInputError(f"joint_names must be a list of names, got {joint_names!r}")
            found = cls(
                inputs=arrays["inputs"],
                outputs=arrays["outputs"],
                lower=arrays["lower"],
                upper=arrays["upper"],
                settings=LearningSettings.from_dict(settings),
                n_candidates=n_candidates,
                chain_name=meta.get("chain_name", "chain"),
                joint_names=tuple(joint_names),
                chain_source=meta.get("chain_source"),
            )
        except (InvalidInputError, TypeError, ValueError, OverflowError) as exc:
            raise ModelFileError(f"{where} is inconsistent: {exc}") from None
        return found, version

    def describe(self) -> str:
        """What the map holds, in a few lines: its chain, joints and limits, samples and settings."""
        joints = ", ".join(f"{name} [{lo:.3g}, {hi:.3g}]" for name, lo, hi in zip(
            self.joint_names or [f"joint {i + 1}" for i in range(self.n_dof)], self.lower, self.upper))
        source = "" if self.chain_source is None else (
            f" (URDF {self.chain_source['urdf']!r}, tip {self.chain_source['tip']!r}, base {self.chain_source['base']!r})")
        settings = ", ".join(f"{k}={v!r}" for k, v in self.settings.as_dict().items())
        return "\n".join([
            f"chain {self.chain_name!r}{source}, {self.n_dof} joints [rad]: {joints}",
            f"{self.n_samples:,} samples, from {self.n_candidates:,} candidates",
            f"settings: {settings}",
        ])

    def mismatch(self, chain) -> str | None:
        """Why this map does not belong to ``chain`` (another name, joints or limits), or None if it does."""
        name = getattr(chain, "name", None)
        n_dof = getattr(chain, "n_dof", None)
        if n_dof is not None and self.n_dof != n_dof:
            return f"it was learned for {self.n_dof} joints, and {name or 'the chain'!r} has {n_dof}"
        if isinstance(name, str) and name != "chain" and self.chain_name != "chain" and name != self.chain_name:
            return f"it was learned on {self.chain_name!r}, not on {name!r}"
        names = tuple(getattr(chain, "joint_names", ()) or ())
        if self.joint_names and names and self.joint_names != names:
            return f"it was learned for the joints {list(self.joint_names)}, and {name or 'the chain'!r} has {list(names)}"
        recorded = (self.chain_source or {}).get("geometry")
        if recorded is not None and getattr(chain, "source", None) is not None and hasattr(chain, "geometry_digest") \
                and chain.geometry_digest() != recorded:
            return (f"{name or 'the robot'!r} has changed since the map was learned on it (its joints' offsets, axes, "
                    "limits or tool differ): learn the map again")
        lower, upper = getattr(chain, "lower", None), getattr(chain, "upper", None)
        if lower is not None and upper is not None and not (
                np.allclose(self.lower, np.asarray(lower, dtype=float)) and np.allclose(self.upper, np.asarray(upper, dtype=float))):
            return f"it was learned within other joint limits than those of {name or 'the chain'!r}"
        return None


def _is_digest(text) -> bool:
    return isinstance(text, str) and len(text) == 64 and all(c in "0123456789abcdef" for c in text)


def upgrade_map(path, out) -> tuple:
    """Read the map file ``path`` of any readable version, old ones included, and save it in format 3 as ``out``.

    The arrays and every field are checked as by :meth:`ASMMMap.load`; an old file's metadata
    cannot be told from an edited one, so look at what it holds (:meth:`ASMMMap.describe`)
    before using the new file.

    Returns
    -------
    map : ASMMMap
    version : int
        The format version ``path`` was of.

    Raises
    ------
    ModelFileError
        As :meth:`ASMMMap.load`.
    InvalidInputError
        If ``out`` cannot be written (see :func:`asmm.fileio.check_output_file`).
    """
    found, version = ASMMMap._load(path, allow_old=True)
    found.save(out)
    return found, version


def _read_entries(path: Path) -> dict:
    """The five arrays of a map file, each checked from its ``.npy`` header before it is decompressed.

    Raises ModelFileError (its message to follow the file's name) on a file that is not a map.
    """
    size = path.stat().st_size
    try:
        archive = zipfile.ZipFile(path)
    except zipfile.BadZipFile:
        raise ModelFileError("is truncated or not an asmm map: not a readable .npz (zip) archive") from None
    with archive:
        infos = archive.infolist()
        names = [info.filename for info in infos]
        wanted = {f"{n}.npy" for n in ("metadata", *_ARRAYS)}
        missing = sorted(n[:-4] for n in wanted - set(names))
        if missing:
            raise ModelFileError(f"is not an asmm map: missing {missing}")
        extra = sorted(set(names) - wanted)
        if extra or len(names) != len(set(names)):
            raise ModelFileError(f"is not an asmm map: it holds other or repeated entries {extra or sorted(names)}")
        declared = sum(info.file_size for info in infos)
        bound = min(MAX_MAP_BYTES, MAX_COMPRESSION * size + _SLACK_BYTES)
        if declared > bound:
            raise ModelFileError(f"declares {declared:,} bytes uncompressed in a file of {size:,} bytes, more than a map "
                                 f"can hold (at most {bound:,}): a damaged file or a zip bomb")
        out = {}
        for info in infos:
            name = info.filename[:-4]
            if info.flag_bits & 0x1:
                raise ModelFileError(f"has an encrypted entry {info.filename!r}; map files are never encrypted")
            if info.compress_type not in (zipfile.ZIP_STORED, zipfile.ZIP_DEFLATED):
                raise ModelFileError(f"has entry {info.filename!r} compressed with method {info.compress_type}, "
                                     "expected stored or deflated")
            with archive.open(info) as handle:
                out[name] = _read_npy(handle, info, name)
    return out


def _read_npy(handle, info, name: str) -> np.ndarray:
    """One ``.npy`` entry: its header checked (dtype, shape, declared size), then its data read."""
    version = np.lib.format.read_magic(handle)
    if version == (1, 0):
        shape, fortran, dtype = np.lib.format.read_array_header_1_0(handle, max_header_size=10_000)
    elif version == (2, 0):
        shape, fortran, dtype = np.lib.format.read_array_header_2_0(handle, max_header_size=10_000)
    else:
        raise ModelFileError(f"has entry {name!r} in .npy format {version}, expected 1.0 or 2.0")
    if name == "metadata":
        if dtype.kind != "U" or shape != () or dtype.itemsize > 4 * _MAX_METADATA:
            raise ModelFileError(f"has metadata of dtype {dtype} and shape {shape}, expected one unicode string")
    else:
        want_ndim = 2 if name in ("inputs", "outputs") else 1
        if dtype != np.dtype("<f8") and dtype != np.dtype(">f8"):
            raise ModelFileError(f"has array {name!r} of dtype {dtype}, expected float64")
        if len(shape) != want_ndim:
            raise ModelFileError(f"has array {name!r} of shape {shape}, expected {want_ndim} dimension(s)")
    nbytes = math.prod(shape) * dtype.itemsize
    header = handle.tell()
    if header + nbytes != info.file_size:
        raise ModelFileError(f"has array {name!r} whose header declares shape {shape} ({nbytes:,} bytes), "
                             f"but the entry holds {info.file_size - header:,} bytes")
    data = handle.read(nbytes)
    if len(data) != nbytes or handle.read(1):
        raise ModelFileError(f"has array {name!r} shorter or longer than its header declares")
    array = np.frombuffer(data, dtype=dtype)
    return array.reshape(shape, order="F" if fortran else "C")
