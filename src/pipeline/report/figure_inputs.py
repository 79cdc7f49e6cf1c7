"""A session's figures' arguments, read from its files only when the figure is drawn.

Each function takes the files a figure reads (paths) and the small values it needs besides, and
returns the arguments of its drawing function in :mod:`pipeline.report.figures`. The report asks
for a figure by these (:meth:`pipeline.report.render.FigureWriter.draw_files`): a figure that
its cache holds for the same files' bytes and values is copied without reading a table, so that
a report of many sessions reads the large tables (synced, power, model, a run's samples) only of
the sessions whose figures changed. A function here reads only the files and values it is given:
the figure cache keys it on exactly those (:func:`pipeline.report.figure_cache.files_key`).
"""

from __future__ import annotations

import pandas as pd

#: the axis whose raw samples, cycles and energies the session's figures show (the paper's)
AXIS = 2


def raw(parsed: str, cycle_table: str, title: str) -> tuple:
    """Fig. 4's arguments (:func:`pipeline.report.figures.raw_run`): a run's logged samples and cycles."""
    return pd.read_parquet(parsed), pd.read_parquet(cycle_table), AXIS, title


def cycles(synced: str, run: str, title: str) -> tuple:
    """Fig. 5's arguments (:func:`pipeline.report.figures.cycles_overlay`): the session on its cycle clock."""
    return pd.read_parquet(synced), run, AXIS, title


def velocity_fit(model: str, synced: str, mse: dict, title: str) -> tuple:
    """Fig. 12's arguments (:func:`pipeline.report.figures.model_vs_experiment_velocity`)."""
    return pd.read_parquet(model), pd.read_parquet(synced), mse, title


def axis2_energy(model: str, power: str, drive: str, mse: dict, title: str, overrides: dict, speed: float) -> tuple:
    """Fig. 13's arguments (:func:`pipeline.report.figures.model_vs_experiment_energy`): with the
    model's curves through the drive train this session identifies (its drive.parquet, as
    validate takes a lone session's: :func:`pipeline.analysis.pooled_losses.pooled`, the config's
    ``overrides`` held, ``speed`` the Coulomb smoothing). A fit, not a prediction: the prediction
    from the other sessions' losses is the validation table's, with its band; a figure of the
    session's own files is not redrawn when another session joins its robot."""
    from ..analysis.pooled_losses import drive_values, pooled
    from ..model.drive import DriveTrain
    from .session_tables import with_drive

    planned = pd.read_parquet(model)
    values = DriveTrain.from_values(drive_values(pooled([pd.read_parquet(drive)]), overrides), speed=speed).values()
    return planned, pd.read_parquet(power), mse, AXIS, title, with_drive(planned, values, AXIS)
