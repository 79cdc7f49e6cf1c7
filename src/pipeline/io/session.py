"""``session.yaml``: what the logs of one session were taken with (docs/formats.md).

The architecture (alpha1, alpha2, optional robot overrides), the trajectory name and per axis the
gear ratio, encoder counts per motor revolution, torque constant and continuous current that
turn controller units into joint-side SI. The session's name is its folder's name.
"""

from __future__ import annotations

import copy
import functools
import math
import os
from collections.abc import Mapping
from dataclasses import dataclass
from pathlib import Path
from types import MappingProxyType

import yaml

from ..errors import ConfigError, LogFormatError
from .atomic import write_text_atomic
from .config import REPO_ROOT, degrees_problem, load_schema, validate_config
from .guard import load_yaml

SESSION_SCHEMA = REPO_ROOT / "workflow" / "schemas" / "session.schema.yaml"
SESSION_FILE = "session.yaml"


@dataclass(frozen=True)
class AxisSpec:
    """Drive train of one axis: joint = motor / gear_ratio."""

    gear_ratio: float
    encoder_counts_per_rev: int
    torque_constant: float  # N m / A at the motor
    continuous_current: float  # A
    gear_efficiency: float = 1.0
    velocity_delay_ms: float = 0.0  # lag of the velocity reading behind the torque reading
    winding_resistance: float | None = None  # ohm; none given: no copper loss

    def copper(self) -> float | None:
        """Copper-loss coefficient R / (Kt N)^2 [W / (N m)^2] of the joint-side torque, if R is given."""
        if self.winding_resistance is None:
            return None
        return self.winding_resistance / (self.torque_constant * self.gear_ratio) ** 2


@dataclass(frozen=True)
class Session:
    name: str
    folder: Path
    trajectory: str
    alpha: tuple[float, float]
    robot: Mapping  # read-only (types.MappingProxyType)
    axes: tuple[AxisSpec, AxisSpec, AxisSpec]
    robot_id: str = "lab"  # the robot the logs come from: losses are pooled over one robot's sessions

    @property
    def path(self) -> Path:
        """The session.yaml it was read from."""
        return self.folder / SESSION_FILE

    @property
    def runs(self) -> list[Path]:
        """The run logs of the session (``run*.csv``), sorted by name."""
        return sorted(self.folder.glob("run*.csv"))

    def to_dict(self) -> dict:
        return {
            "trajectory": self.trajectory,
            "alpha": [float(a) for a in self.alpha],
            "robot": self.robot,
            "axes": [{k: v for k, v in vars(ax).items() if v is not None} for ax in self.axes],
        }

    def check_trajectory(self, config: dict) -> dict:
        """The config's spec of this session's trajectory; LogFormatError naming session.yaml if absent."""
        trajectories = config.get("trajectories", {})
        if self.trajectory not in trajectories:
            raise LogFormatError(
                self.folder / SESSION_FILE,
                None,
                f"field trajectory: {self.trajectory!r} is not a trajectory of the config "
                f"({', '.join(sorted(trajectories))})",
            )
        return trajectories[self.trajectory]

    def robot_config(self, config_robot: dict) -> dict:
        """The config's robot section with this session's overrides and torsion angles applied."""
        merged = {**config_robot, **{k: v for k, v in self.robot.items() if k != "masses"}}
        merged["masses"] = {**config_robot["masses"], **self.robot.get("masses", {})}
        merged["alpha"] = [float(self.alpha[0]), float(self.alpha[1]), float(config_robot["alpha"][2])]
        return merged


def read_session(path: str | Path) -> Session:
    """Read and validate a session.yaml (the file or its folder); :class:`LogFormatError` naming
    the field if bad. The session's name is its folder's name.

    A job's stages read the same session.yaml several times (a composite job's parts, each run of
    a session): it is parsed and validated once per version of the file (its size, modification
    time and inode) and the same :class:`Session` handed to each (a frozen dataclass; its ``robot``
    mapping read-only)."""
    path = Path(path)
    if path.name != SESSION_FILE or path.is_dir():
        path = path / SESSION_FILE
    try:
        st = os.stat(path)
    except OSError:
        return _parsed_session(path, -1, -1, -1)  # load_yaml names the file and what is wrong
    return _parsed_session(path, st.st_size, st.st_mtime_ns, st.st_ino)


@functools.lru_cache(maxsize=4096)  # a workflow's every session, each once (a Session is small)
def _parsed_session(path: Path, size: int, mtime_ns: int, inode: int) -> Session:
    """:func:`read_session` of one version of the file (a bad one raises, and is not cached)."""
    folder = path.parent
    raw = load_yaml(path)  # size-capped, no aliases
    if not isinstance(raw, dict):
        raise LogFormatError(path, None, "session.yaml must be a mapping")
    try:
        raw = validate_config(raw, str(path), load_schema(SESSION_SCHEMA))
    except ConfigError as exc:
        raise LogFormatError(path, None, str(exc).split(": ", 1)[1]) from None
    for k, a in enumerate(raw["alpha"]):
        if problem := degrees_problem(a):
            raise LogFormatError(path, None, f"field alpha.{k}: {problem}")
    return Session(
        name=folder.name,
        folder=folder,
        trajectory=raw["trajectory"],
        alpha=(float(raw["alpha"][0]), float(raw["alpha"][1])),
        robot=MappingProxyType(raw["robot"]),
        axes=tuple(AxisSpec(**ax) for ax in raw["axes"]),
        robot_id=str(raw.get("robot_id", "lab")),
    )


def write_session(folder: str | Path, session: dict) -> Path:
    """Write a session.yaml (validated first) into ``folder``."""
    folder = Path(folder)
    validate_config(copy.deepcopy(session), str(folder / SESSION_FILE), load_schema(SESSION_SCHEMA))
    text = yaml.safe_dump(session, sort_keys=False, default_flow_style=None)
    write_text_atomic(folder / SESSION_FILE, text)
    return folder / SESSION_FILE


def joint_conversion(axes, channel_quantity: str, axis: int) -> float:
    """Factor from controller units to joint-side SI for one channel (docs/formats.md):
    counts -> rad: 2 pi / (cpr N); RPM -> rad/s: 2 pi / 60 / N; % -> N m: I_cont Kt N eta / 100."""
    ax = axes[axis]
    if channel_quantity == "position":
        return 2.0 * math.pi / (ax.encoder_counts_per_rev * ax.gear_ratio)
    if channel_quantity == "velocity":
        return 2.0 * math.pi / 60.0 / ax.gear_ratio
    if channel_quantity == "torque":
        return ax.continuous_current * ax.torque_constant * ax.gear_ratio * ax.gear_efficiency / 100.0
    raise ValueError(f"unknown quantity {channel_quantity!r}")


def declared_trajectory(path: str | Path) -> str | None:
    """The ``trajectory`` field of a session.yaml, or None if the file cannot be read as one (the
    workflow resolves a job's config with it at parse time, for every job of the session: the file
    is parsed once per version, by its size and modification time; the stage refuses a bad file itself)."""
    try:
        st = os.stat(path)
    except OSError:
        return None
    return _declared_trajectory(str(path), st.st_size, st.st_mtime_ns)


@functools.lru_cache(maxsize=4096)
def _declared_trajectory(path: str, size: int, mtime_ns: int) -> str | None:
    try:
        raw = load_yaml(path)
    except LogFormatError:
        return None
    value = raw.get("trajectory") if isinstance(raw, dict) else None
    return value if isinstance(value, str) else None
