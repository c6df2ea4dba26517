"""The settings of control, as frozen dataclasses with one default per setting.

* :class:`LearningSettings`: the naive learning algorithm (paper section 5.3)
  and the GRNN memory it grows (sections 5.2, 5.4), stored whole with every
  learned map (:class:`~asmm.control.learned_map.ASMMMap`): the memory of a map
  is built from it (:meth:`LearningSettings.regressor`), so the settings a map
  was learned with are the settings it is used with.
* :class:`LoopParameters`: the sensory-motor loop (:mod:`asmm.control.loop`),
  written whole into the results of the experiments.

Each field is declared once, with :func:`~asmm.fields.setting`: its default, a short help, its unit,
its choices (:data:`NOVELTY_TESTS`, :data:`JOINT_SCALES`) and the command-line option that sets it,
from which the ``asmm`` command builds its options.  :func:`chain_defaults` says which defaults a
chain gets: :data:`ROBOT_LEARNING` and :data:`ROBOT_LOOP` for a robot, the paper's for the arm.
"""

from __future__ import annotations

from dataclasses import asdict, dataclass, fields

import numpy as np

from ..errors import InvalidInputError
from ..fields import setting
from ..memory import DEFAULT_N_NEIGHBORS, GRNNRegressor
from ..validation import check_int, check_nonnegative, check_positive

__all__ = ["LearningSettings", "LoopParameters", "MAX_SAMPLES", "MAX_STEPS", "JOINT_SCALES", "NOVELTY_TESTS", "ROBOT_LEARNING",
           "ROBOT_LOOP", "chain_defaults", "parse_tolerance"]

#: Most steps a reach may take (``LoopParameters.max_steps``).
MAX_STEPS = 100_000
#: Most neurons a map may store (``LearningSettings.n_samples``): 20 times the paper's largest map.
MAX_SAMPLES = 2_000_000

#: The named choices of ``LearningSettings.joint_scale``.
JOINT_SCALES = ("uniform", "sensitivity")
#: The novelty tests of ``LearningSettings.novelty``.
NOVELTY_TESTS = ("joint", "sensory")


@dataclass(frozen=True)
class LearningSettings:
    """Settings of the naive learning algorithm and of the GRNN it grows.

    Parameters
    ----------
    n_samples : int
        Number ``N`` of neurons to store.
    n_neighbors : int
        ``k``, neighbours in each estimate (>= 1; the paper uses 40).
    bandwidth : float
        Relative bandwidth ``h`` of the kernel (see :mod:`asmm.memory.kernel`); the
        maps are learned and used with it (the plain GRNNRegressor's default is 0.5).
    joint_weight : float
        Diagonal entry of ``W`` for each joint coordinate of ``x = [q, da]`` [1/rad^2].
    direction_weight : float
        Diagonal entry of ``W`` for each coordinate of the unit direction ``da``.
    epsilon : float
        Novelty threshold: keep a candidate when the estimate misses it by more.
    novelty : "joint" or "sensory"
        What the estimate must miss for a candidate to be stored: its joint change ``d_i``
        (``"joint"``, the paper's step 4) or its sensory change ``da``, observed by moving the
        chain along the estimate (``"sensory"``; see :mod:`asmm.control.learning`).
    step : float
        Size of the probing change ``step * d_i`` [rad].
    batch_size : int
        Candidates drawn and estimated together (does not change the result).
    joint_scale : "uniform", "sensitivity" or tuple of float
        Per-joint factors of ``joint_weight`` in ``W``: all 1 (``"uniform"``, the paper's metric);
        ``"sensitivity"``, measured by the learning from probes of the chain (each joint's mean
        end-point displacement per radian over the mean of all joints: a joint that barely moves
        the end point barely counts in the distance between states), the map then holding the
        measured tuple; or a tuple of ``n_dof`` factors >= 0.
    """

    n_samples: int = setting(85_000, help="number N of samples to store", flag="--samples")
    n_neighbors: int = setting(DEFAULT_N_NEIGHBORS, help="GRNN neighbours k", flag="--neighbors")
    # wider than the plain GRNNRegressor's 0.5: measured better for the arm's maps
    bandwidth: float = setting(1.0, help="relative bandwidth h of the kernel")
    joint_weight: float = setting(1.0, help="weight of each joint in W", unit="1/rad^2")
    direction_weight: float = setting(2.0, help="weight of da in W", flag="--direction-weight")
    epsilon: float = setting(0.1, help="novelty threshold", flag="--epsilon")
    novelty: str = setting("joint", help="what a candidate must be new in to be stored: its joint change (joint, the "
                                         "paper's test) or the sensory change the map's estimate makes (sensory)",
                           flag="--novelty", choices=NOVELTY_TESTS)
    step: float = setting(0.01, help="size of the probing change", unit="rad")
    batch_size: int = setting(1024, help="candidates drawn and estimated together")
    joint_scale: str | tuple = setting("uniform", help="the metric over the joints: the paper's uniform one (uniform) "
                                                       "or per-joint weights measured from probes (sensitivity)",
                                       flag="--joint-scale", choices=JOINT_SCALES)

    def __post_init__(self):
        check_int(self.n_samples, "n_samples", minimum=1, maximum=MAX_SAMPLES,
                  reason="20 times the paper's largest map; the learning's time and memory grow with it")
        check_int(self.n_neighbors, "n_neighbors", minimum=1)
        if self.n_samples < self.n_neighbors:
            raise InvalidInputError(
                f"n_samples must be >= n_neighbors={self.n_neighbors}, got {self.n_samples}"
            )
        check_positive(self.bandwidth, "bandwidth")
        check_nonnegative(self.joint_weight, "joint_weight")
        check_nonnegative(self.direction_weight, "direction_weight")
        if self.joint_weight == 0 and self.direction_weight == 0:
            raise InvalidInputError("joint_weight and direction_weight must not both be 0")
        check_nonnegative(self.epsilon, "epsilon")
        if self.novelty not in NOVELTY_TESTS:
            raise InvalidInputError(f"novelty must be one of {NOVELTY_TESTS}, got {self.novelty!r}")
        check_positive(self.step, "step")
        check_int(self.batch_size, "batch_size", minimum=1)
        scale = self.joint_scale
        if isinstance(scale, (list, tuple, np.ndarray)):
            try:
                scale = tuple(check_nonnegative(v, "joint_scale") for v in scale)
            except TypeError:
                raise InvalidInputError(f"joint_scale must be 'uniform', 'sensitivity' or numbers >= 0, got {self.joint_scale!r}") from None
            if not scale:
                raise InvalidInputError("joint_scale must not be empty")
            object.__setattr__(self, "joint_scale", scale)
        elif scale not in JOINT_SCALES:
            raise InvalidInputError(f"joint_scale must be one of {JOINT_SCALES} or a tuple of numbers >= 0, got {scale!r}")

    def feature_weights(self, n_dof: int) -> np.ndarray:
        """The diagonal of ``W`` for ``x = [q, da]``, shape (n_dof + 3,).

        ``"sensitivity"`` counts as uniform here: the learning measures it and stores the tuple.
        """
        scale = np.ones(n_dof)
        if isinstance(self.joint_scale, tuple):
            if len(self.joint_scale) != n_dof:
                raise InvalidInputError(f"joint_scale must have {n_dof} factors for {n_dof} joints, got {len(self.joint_scale)}")
            scale = np.asarray(self.joint_scale)
        return np.concatenate([self.joint_weight * scale, np.full(3, self.direction_weight)])

    def as_dict(self) -> dict:
        """The settings as a plain dictionary (for JSON)."""
        return asdict(self)

    @classmethod
    def from_dict(cls, values) -> "LearningSettings":
        """Settings from :meth:`as_dict`'s dictionary, checked like any others.

        Raises
        ------
        InvalidInputError
            If ``values`` is not a dictionary of the fields, or a value is out of range.
        """
        names = [f.name for f in fields(cls)]
        if not isinstance(values, dict):
            raise InvalidInputError(f"settings must be a dictionary of {names}, got {type(values).__name__}")
        unknown = sorted(set(values) - set(names))
        if unknown:
            raise InvalidInputError(f"settings must have only the keys {names}, got {unknown}")
        if isinstance(values.get("joint_scale"), list):  # a tuple written as JSON
            values = {**values, "joint_scale": tuple(values["joint_scale"])}
        return cls(**values)

    def regressor(self, n_dof: int) -> GRNNRegressor:
        """The (unfitted) GRNN memory these settings grow, for a chain of ``n_dof`` joints."""
        return GRNNRegressor(
            n_neighbors=self.n_neighbors, feature_weights=self.feature_weights(n_dof), bandwidth=self.bandwidth
        )


def parse_tolerance(text: str) -> float | str:
    """A tolerance given as text: a distance in metres (``"0.05"`` -> 0.05) or a share of the chain's
    workspace radius (``"5%"``, kept as text).

    The one reading of a tolerance written by a user (the command line, a sweep's values); its value
    is checked by :class:`LoopParameters`.

    Raises
    ------
    InvalidInputError
        If ``text`` is neither a number nor ends in ``%``.
    """
    text = str(text).strip()
    if text.endswith("%"):
        return text
    try:
        return float(text)
    except ValueError:
        raise InvalidInputError(f"expected a distance in metres or a share of the chain's workspace radius like 5%, "
                                f"got {text!r}") from None


def _percent(text: str) -> float:
    """``"5%"`` -> 5.0, refusing anything but a number in (0, 100] followed by ``%``."""
    value = None
    if text.strip().endswith("%"):
        try:
            value = float(text.strip()[:-1])
        except ValueError:
            value = None
    if value is None or not 0.0 < value <= 100.0:
        raise InvalidInputError(f"tolerance must be a distance in metres or a share of the chain's workspace radius "
                                f"like '5%', got {text!r}")
    return value


@dataclass(frozen=True)
class LoopParameters:
    """Settings of the sensory-motor loop.

    Parameters
    ----------
    dt : float
        Control period [s].
    max_speed : float
        Saturation of the gain, the joint speed far from the target [rad/s].
    stiffness : float
        Final value of the GO signal, the slope of the gain near the target [rad/s per m].
    onset : float
        Time for the GO signal to reach half its final value [s].
    go_exponent : float
        How the GO signal rises, ``t**go_exponent / (t**go_exponent + onset**go_exponent)``
        (>= 1; 2 is VITE's; a larger one holds the start back and brings the speed peak later).
    tau : float
        Time constant of each stage of the second-order filter [s].
    limit_margin : float
        Angle before a joint limit over which motion towards it is slowed down [rad];
        0 stops it only at the limit.
    limit_avoidance : float
        Weight, relative to the unit direction, of the term that pushes every joint towards the
        middle of its range (:mod:`asmm.control.loop`); 0 (the paper's loop) adds nothing, 0.5
        suits robot arms whose tight limits otherwise stall reaches.
    sensitivity : float
        End-point displacement per radian of joint motion the gain is meant for [m/rad]:
        when positive, the gain is scaled by ``sensitivity`` over the observed closing rate (the
        decrease of the distance per radian), so that the end point, not the joints, keeps the gain's time course in every
        posture (:mod:`asmm.control.loop`); 0 (the paper's loop) scales nothing.
    tolerance : float or str
        A target is reached when the end point is nearer than this [m]; or a share of the
        chain's workspace radius, as a string such as ``"5%"``
        (:meth:`~asmm.kinematics.base.ChainBase.workspace_radius`, resolved by the loop that drives
        the chain; :func:`parse_tolerance` reads either from text).
    max_steps : int
        Longest trial [steps].
    stall_steps : int
        Window of the stall test [steps].
    stall_distance : float
        Least improvement of the best distance over the window [m].
    """

    dt: float = setting(0.02, help="control period", unit="s")
    max_speed: float = setting(3.0, help="saturation of the gain, the joint speed far from the target", unit="rad/s")
    stiffness: float = setting(16.0, help="final value of the GO signal", unit="rad/s per m")
    onset: float = setting(1.0, help="time for the GO signal to reach half its final value", unit="s")
    go_exponent: float = setting(2.0, help="how the GO signal rises (2 is VITE's)")
    tau: float = setting(0.02, help="time constant of each stage of the filter", unit="s")
    limit_margin: float = setting(0.2, help="angle before a joint limit over which motion towards it slows down",
                                  unit="rad")
    limit_avoidance: float = setting(0.0, help="push the joints towards the middle of their ranges with this weight; "
                                               "0 is the paper's loop", flag="--limit-avoidance", metavar="WEIGHT")
    sensitivity: float = setting(0.0, help="end-point displacement per radian the gain is meant for; 0 is the paper's "
                                           "loop", unit="m/rad")
    tolerance: float | str = setting(0.05, help="reached below this distance [unit], or a share of the chain's "
                                                "workspace radius like 5%", flag="--tolerance", unit="m",
                                     parse=parse_tolerance)
    max_steps: int = setting(400, help="longest reach", flag="--max-steps", unit="steps")
    stall_steps: int = setting(50, help="window of the stall test", unit="steps")
    stall_distance: float = setting(0.002, help="least improvement of the best distance over the window", unit="m")

    def __post_init__(self):
        for name in ("dt", "max_speed", "stiffness", "onset", "tau"):
            check_positive(getattr(self, name), name)
        check_nonnegative(self.limit_margin, "limit_margin")
        check_nonnegative(self.limit_avoidance, "limit_avoidance")
        check_nonnegative(self.sensitivity, "sensitivity")
        if check_positive(self.go_exponent, "go_exponent") < 1.0:
            raise InvalidInputError(f"go_exponent must be a finite number >= 1, got {self.go_exponent!r}")
        if isinstance(self.tolerance, str):
            object.__setattr__(self, "tolerance", f"{_percent(self.tolerance):g}%")
        else:
            check_nonnegative(self.tolerance, "tolerance")
        check_nonnegative(self.stall_distance, "stall_distance")
        check_int(self.max_steps, "max_steps", minimum=1, maximum=MAX_STEPS,
                  reason="the history of every step is kept; at 50 Hz that is over half an hour of motion")
        check_int(self.stall_steps, "stall_steps", minimum=1)

    def replace(self, **changes) -> "LoopParameters":
        """A copy with some fields changed."""
        unknown = set(changes) - {f.name for f in fields(self)}
        if unknown:
            raise InvalidInputError(f"unknown loop parameter(s) {sorted(unknown)}, expected some of {[f.name for f in fields(self)]}")
        return LoopParameters(**{**asdict(self), **changes})

    def time_scaled(self, factor: float) -> "LoopParameters":
        """The same loop ``factor`` times faster: every rate times ``factor``, every time constant divided by it.

        In continuous time the path is unchanged and only time is scaled.
        """
        factor = check_positive(factor, "factor")
        return self.replace(
            max_speed=self.max_speed * factor,
            stiffness=self.stiffness * factor,
            onset=self.onset / factor,
            tau=self.tau / factor,
        )

    @property
    def relative_tolerance(self) -> float | None:
        """The tolerance as a share of the chain's workspace radius (0.05 for ``"5%"``), None when it is in metres."""
        return _percent(self.tolerance) / 100.0 if isinstance(self.tolerance, str) else None

    def resolved(self, radius: float) -> "LoopParameters":
        """These parameters with a relative tolerance turned into metres for a chain of workspace ``radius`` [m]."""
        share = self.relative_tolerance
        return self if share is None else self.replace(tolerance=share * check_positive(radius, "radius"))

    @property
    def alpha(self) -> float:
        """Smoothing factor of each filter stage, ``1 - exp(-dt / tau)``."""
        return float(1.0 - np.exp(-self.dt / self.tau))


#: The loop's defaults for a robot arm (a URDF chain): a tolerance of 5 % of its workspace radius, and joint-limit
#: avoidance, which lifts the reaches of the KUKA iiwa and the Franka Panda that stall with joints
#: pinned at their stops (docs/chains.md).  The human arm keeps the paper's loop, ``LoopParameters()``.
ROBOT_LOOP = LoopParameters(tolerance="5%", limit_avoidance=0.5)

#: The learning's defaults for a robot arm (a URDF chain): the per-joint metric measured from probes,
#: the novelty test in the sensory space with a threshold of 0.2 (about half the candidates are
#: stored at N = 20,000) and k = 80 neighbours, which together lift ASMM on the KUKA iiwa and the
#: Franka Panda (docs/chains.md).  ``n_samples`` is the default one; the human arm keeps the paper's
#: learning, ``LearningSettings()``.
ROBOT_LEARNING = LearningSettings(joint_scale="sensitivity", novelty="sensory", epsilon=0.2, n_neighbors=80)


def chain_defaults(robot: bool) -> tuple[LearningSettings, LoopParameters]:
    """The learning and loop defaults of a chain: the one place that says which a chain gets.

    Parameters
    ----------
    robot : bool
        Whether the chain is a robot arm read from a URDF file (a chain with a ``source``).

    Returns
    -------
    (LearningSettings, LoopParameters)
        :data:`ROBOT_LEARNING` and :data:`ROBOT_LOOP` for a robot; the paper's, ``LearningSettings()``
        and ``LoopParameters()``, for the human arm and any other chain.
    """
    return (ROBOT_LEARNING, ROBOT_LOOP) if robot else (LearningSettings(), LoopParameters())
