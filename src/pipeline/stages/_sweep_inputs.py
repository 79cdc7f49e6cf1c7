"""What the landscape and sweep rules read besides their own files: the task (the config's robot
and trajectory) and the drive train of the sessions' pooled losses
(:func:`pipeline.analysis.sweep_drive.sweep_drive`, from their drive.parquet and Session)."""

from __future__ import annotations

from ..errors import ConfigError


def read_sweep_drive(drive_config: dict, drives: list[str], sessions: list, robot: str | None = None):
    """:func:`pipeline.analysis.sweep_drive.sweep_drive` of the files ``drives`` (every session's
    drive.parquet) and ``sessions`` (their :class:`~pipeline.io.session.Session`, as the job read
    them): a :class:`~pipeline.analysis.sweep_drive.SweepDrive`."""
    import pandas as pd

    from ..analysis.robots import drive_robots
    from ..analysis.sweep_drive import sweep_drive
    from ..io import layout

    robots = drive_robots(drives)
    tables = {layout.session_of(p): pd.read_parquet(p) for p in drives}
    return sweep_drive(drive_config, tables, robots, list(sessions), robot)


def robot_and_trajectory(config, trajectory: str):
    """The config's robot and its trajectory ``trajectory`` (one line if the config has none)."""
    from ..model import Robot
    from ..motion.trajectory import build_trajectory

    if trajectory not in config["trajectories"]:
        raise ConfigError(f"trajectories: no trajectory {trajectory!r} in the config")
    robot = Robot.from_config(config["robot"])
    return robot, build_trajectory(trajectory, config["trajectories"][trajectory], robot)
