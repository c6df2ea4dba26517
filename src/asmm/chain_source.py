"""Where a chain comes from: a URDF robot (``urdf``, ``tip``, ``base``) or the human arm preset (``height``).

:class:`ChainSource` is the one check of these four settings and the one place that loads the
chain they name (:meth:`ChainSource.load`); :meth:`ChainSource.defaults` gives the learning and loop
defaults of that chain (:func:`~asmm.control.settings.chain_defaults`: a robot's, or the paper's for
the arm).  The commands that drive a chain (``asmm learn``, ``reach``, ``reproduce``, ``sweep``) and
:class:`~asmm.experiments.protocol.ReproduceSettings` go through it.

Examples
--------
>>> source = ChainSource(height=1.6)
>>> source.is_robot, source.load().name
(False, 'right_arm')
"""

from __future__ import annotations

import os
from dataclasses import dataclass

from .character import arm
from .control.settings import chain_defaults
from .errors import InvalidInputError
from .fields import format_value, setting

__all__ = ["ChainSource"]


def _height(text: str) -> float:
    """A body height given as text [m] (its value is checked by :class:`ChainSource`)."""
    try:
        return float(text)
    except ValueError:
        raise InvalidInputError(f"expected a body height in metres like {arm.REFERENCE_HEIGHT:g}, got {text!r}") from None


@dataclass(frozen=True)
class ChainSource:
    """The chain a command or an experiment drives, checked when made.

    Parameters
    ----------
    urdf : str or path-like, optional
        A URDF file: the chain of this robot instead of the human arm (needs ``asmm[urdf]``).
    tip : str, optional
        With ``urdf`` (and required by it): the link whose origin is the end point.
    base : str, optional
        With ``urdf``: the link the chain starts from (the robot's root link by default).
    height : float, optional
        Body height of the arm preset [m], :data:`~asmm.character.arm.REFERENCE_HEIGHT` by
        default; refused with ``urdf``.

    Raises
    ------
    InvalidInputError
        If ``tip`` is missing with ``urdf`` or given without it (``base`` likewise), or ``height`` is
        given with ``urdf`` or is not a human body height.  A URDF file or link that does not exist is
        refused by :meth:`load`.
    """

    urdf: str | None = setting(None, help="the chain of this URDF robot instead of the arm (needs asmm[urdf])",
                               flag="--urdf")
    tip: str | None = setting(None, help="with --urdf: the link whose origin is the end point", flag="--tip")
    base: str | None = setting(None, help="with --urdf: the link the chain starts from, by default the root link",
                               flag="--base")
    height: float | None = setting(None, help="body height of the arm, not with --urdf", flag="--height", unit="m",
                                   parse=_height, shown=lambda height: format_value(arm.REFERENCE_HEIGHT))

    def __post_init__(self):
        if self.urdf is not None:
            if self.height is not None:
                raise InvalidInputError(f"height is the arm preset's body height and does not apply to a URDF robot "
                                        f"(urdf={os.fspath(self.urdf)!r}), got {self.height!r}")
            for name in ("tip", "base"):
                link = getattr(self, name)
                if not isinstance(link, str) and not (name == "base" and link is None):
                    raise InvalidInputError(f"{name} must name a link of the URDF robot, got {link!r}")
            object.__setattr__(self, "urdf", os.fspath(self.urdf))
        else:
            for name in ("tip", "base"):
                if getattr(self, name) is not None:
                    raise InvalidInputError(f"{name} must be given with urdf (the human arm has no links to choose), "
                                            f"got {getattr(self, name)!r}")
            if self.height is not None:
                object.__setattr__(self, "height", arm.check_height(self.height))

    @property
    def is_robot(self) -> bool:
        """Whether the chain is a URDF robot (else the human arm preset)."""
        return self.urdf is not None

    @property
    def arm_height(self) -> float | None:
        """The body height of the arm preset [m] (``height`` or the reference height), None for a robot."""
        if self.is_robot:
            return None
        return arm.REFERENCE_HEIGHT if self.height is None else self.height

    def load(self):
        """The chain: the URDF robot (read from its file), or the human arm preset of :attr:`arm_height`.

        Returns
        -------
        KinematicChain

        Raises
        ------
        InvalidInputError
            If the URDF file or a link is not there, or the file is not a URDF robot.
        """
        if not self.is_robot:
            return arm.human_arm(self.arm_height)
        from .kinematics.urdf import load_urdf

        return load_urdf(self.urdf, tip=self.tip, base=self.base)

    def defaults(self):
        """The learning and loop defaults of this chain, ``(LearningSettings, LoopParameters)``
        (see :func:`~asmm.control.settings.chain_defaults`)."""
        return chain_defaults(self.is_robot)
