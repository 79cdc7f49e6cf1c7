"""Figures of the report (matplotlib, Agg): the paper's Fig. 4/5, 12-18 for our data."""

from __future__ import annotations

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
import pandas as pd  # noqa: E402

plt.rcParams.update(
    {
        "figure.dpi": 100,
        "savefig.dpi": 150,
        "font.size": 9,
        "legend.fontsize": 9,
        "axes.grid": True,
        "grid.alpha": 0.3,
        "svg.hashsalt": "r3energy",
        "path.simplify": False,
    }
)
EXPERIMENT = "tab:green"
MODEL = "tab:blue"
DRIVE = "tab:orange"


def save(fig, path) -> None:
    """PNG with no timestamp in its metadata (same data, same bytes)."""
    fig.savefig(path, format="png", metadata={"Software": None}, bbox_inches="tight")
    plt.close(fig)


def refused(name: str, reason: str):
    """The figure of a session that one of its jobs refused: its name and the reason, no data."""
    import textwrap

    fig, ax = plt.subplots(figsize=(8, 1.6))
    ax.axis("off")
    ax.text(0.0, 0.5, textwrap.fill(f"session {name} refused: {reason}", 110), va="center", fontsize=8)
    return fig


def raw_run(parsed: pd.DataFrame, cycles: pd.DataFrame, axis: int, title: str):
    """Fig. 4(b)/5: the raw logged velocity and torque of one axis over a run, cycles shaded."""
    fig, (a, b) = plt.subplots(2, 1, figsize=(8, 4.2), sharex=True)
    t = (parsed.time_ms - parsed.time_ms.iloc[0]) / 1000.0
    t0 = parsed.time_ms.iloc[0]
    for ax_, col, label in (
        (a, f"velocity_{axis}", r"$\dot\theta_%d$ [rad/s]" % axis),
        (b, f"torque_{axis}", r"$\tau_%d$ [N m]" % axis),
    ):
        if col in parsed:
            ax_.plot(t, parsed[col], ".", ms=2, color=EXPERIMENT)
        ax_.set_ylabel(label)
        for c in cycles.itertuples():
            ax_.axvspan(
                (c.start_ms - t0) / 1000, (c.end_ms - t0) / 1000, color="0.85" if c.cycle % 2 else "0.95", zorder=0
            )
    b.set_xlabel("time since the first record [s]")
    a.set_title(title)
    return fig


def cycles_overlay(synced: pd.DataFrame, run: str, axis: int, title: str):
    """Per-cycle curves of theta'_i and tau_i on the cycle clock, with the mean cycle."""
    fig, axes = plt.subplots(1, 2, figsize=(8, 3))
    for ax_, sig, label in (
        (axes[0], f"velocity_{axis}", r"$\dot\theta_%d$ [rad/s]" % axis),
        (axes[1], f"torque_{axis}", r"$\tau_%d$ [N m]" % axis),
    ):
        rows = synced[(synced.signal == sig) & (synced.run == run)]
        for _, c in rows.groupby("cycle"):
            ax_.plot(c.phase, c.value, lw=0.8, alpha=0.7)
        mean = synced[(synced.signal == sig) & (synced.cycle == 0)]
        ax_.plot(mean.phase, mean.value, "k--", lw=1, label="mean of all runs")
        ax_.set_xlabel("cycle time [s]")
        ax_.set_ylabel(label)
    axes[0].legend(loc="best")
    fig.suptitle(title, y=1.04)
    return fig


def model_vs_experiment_velocity(model: pd.DataFrame, synced: pd.DataFrame, mse: dict, title: str):
    """Fig. 12: theta'_2 and theta'_3, analytic (blue) and experimental (green)."""
    fig, axes = plt.subplots(1, 2, figsize=(8, 3))
    mean = synced[synced.cycle == 0]
    for ax_, axis in zip(axes, (2, 3)):
        e = mean[mean.signal == f"velocity_{axis}"]
        ax_.plot(model.phase, model[f"qd_{axis}"], color=MODEL, label="analytic")
        ax_.plot(e.phase, e.value, color=EXPERIMENT, lw=1, label="experimental (mean cycle)")
        ax_.set_title(r"$\dot\theta_%d$, MSE %.3g rad$^2$/s$^2$" % (axis, mse.get(axis, np.nan)))
        ax_.set_xlabel("cycle time [s]")
        ax_.set_ylabel("rad/s")
    axes[0].legend()
    fig.suptitle(title, y=1.04)
    return fig


def on_cycle_clock(cycle: pd.DataFrame, period: float, value: str) -> tuple[np.ndarray, np.ndarray]:
    """One measured cycle's cumulative energy (``value``: energy or energy_abs) on the model's clock
    [0, ``period``): a cycle's window starts before the phase zero, so its samples before zero are
    the same period's end, moved by one period; the power integrated again from zero."""
    from scipy.integrate import cumulative_trapezoid

    phase = np.mod(cycle.phase.to_numpy(float), period)
    order = np.argsort(phase, kind="stable")
    p = cycle.power.to_numpy(float)[order]
    return phase[order], cumulative_trapezoid(np.abs(p) if value == "energy_abs" else p, phase[order], initial=0.0)


def model_vs_experiment_energy(
    model: pd.DataFrame, power: pd.DataFrame, mse: dict, axis: int, title: str, with_drive: pd.DataFrame | None = None
):
    """Fig. 13: energy and absolute energy of one axis over a cycle, analytic (without and, given
    ``with_drive``, with the drive train the session identifies: a fit) and experimental, each
    measured cycle on the model's clock (:func:`on_cycle_clock`)."""
    period = float(model.phase.max())
    fig, axes = plt.subplots(1, 2, figsize=(8, 3), gridspec_kw={"wspace": 0.3})
    for ax_, value, col in ((axes[0], "energy", f"energy_{axis}"), (axes[1], "energy_abs", f"energy_abs_{axis}")):
        ax_.plot(model.phase, model[col], color=MODEL, label="analytic, no losses")
        if with_drive is not None:
            ax_.plot(
                with_drive.phase,
                with_drive[col],
                color=DRIVE,
                ls="--",
                label="analytic, this session's drive train (a fit)",
            )
        for k, (_, c) in enumerate(power[power.axis == axis].groupby(["run", "cycle"])):
            phase, curve = on_cycle_clock(c, period, value)
            ax_.plot(
                phase,
                curve,
                color=EXPERIMENT,
                lw=0.6,
                alpha=0.5,
                label="experimental (each cycle)" if k == 0 else None,
            )
        ax_.set_title(
            f"{'absolute ' if value == 'energy_abs' else ''}energy, axis {axis}, MSE {mse.get(value, np.nan):.3g} J$^2$"
        )
        ax_.set_xlabel("cycle time [s]")
        ax_.set_ylabel("J")
    handles, labels = axes[0].get_legend_handles_labels()  # below the panels: no curve hidden
    fig.legend(handles, labels, loc="upper center", ncol=len(labels), bbox_to_anchor=(0.5, 0.0), frameon=False)
    fig.suptitle(title, y=1.04)
    return fig


def two_architectures(curves: dict[str, pd.DataFrame], kind: str):
    """Fig. 14 (velocity and torque of axes 2, 3), 15 (axis energies) or 16 (total |E|)."""
    colours = [MODEL, EXPERIMENT]
    if kind == "table_vi_motion":
        fig, axes = plt.subplots(2, 2, figsize=(8, 5))
        panels = [
            ("qd_2", r"$\dot\theta_2$ [rad/s]"),
            ("tau_2", r"$\tau_2$ [N m]"),
            ("qd_3", r"$\dot\theta_3$ [rad/s]"),
            ("tau_3", r"$\tau_3$ [N m]"),
        ]
    elif kind == "table_vi_energy":
        fig, axes = plt.subplots(2, 2, figsize=(8, 5))
        panels = [
            ("energy_2", "energy, axis 2 [J]"),
            ("energy_abs_2", "|energy|, axis 2 [J]"),
            ("energy_3", "energy, axis 3 [J]"),
            ("energy_abs_3", "|energy|, axis 3 [J]"),
        ]
    else:
        fig, ax = plt.subplots(figsize=(6, 3))
        axes = np.array([ax])
        panels = [("total_abs", "total |energy| [J]")]
    for ax_, (col, label) in zip(axes.ravel(), panels):
        for colour, (name, c) in zip(colours, curves.items()):
            y = c[["energy_abs_1", "energy_abs_2", "energy_abs_3"]].sum(axis=1) if col == "total_abs" else c[col]
            ax_.plot(c.phase, y, color=colour, label=name)
        ax_.set_ylabel(label)
        ax_.set_xlabel("time [s]")
    axes.ravel()[0].legend()
    fig.tight_layout()
    return fig


def onto_map(angle: float, low: float) -> float:
    """An angle [rad] moved by whole turns into [low, low + 2π): where it sits on a map from ``low``."""
    return float(low + np.mod(angle - low, 2 * np.pi))


def _energy_norm(E: np.ndarray):
    """The colour scale of the map's energies ``E`` and its name: logarithmic where every finite
    energy is positive, else linear and clipped to their 2–98 % range."""
    from matplotlib.colors import LogNorm, Normalize

    finite = E[np.isfinite(E)]
    if finite.size and finite.min() > 0:
        return LogNorm(vmin=finite.min(), vmax=finite.max()), "log scale"
    lo, hi = np.percentile(finite, [2, 98]) if finite.size else (0.0, 1.0)
    return Normalize(vmin=lo, vmax=hi), "clipped to its 2–98 % range"


def _map_axes(task_path):
    """The figure and the axes of the map; with ``task_path`` ((T, 3) [m]), the task's end-effector
    path drawn in space to the map's left."""
    if task_path is None:
        return plt.subplots(figsize=(6.4, 6.2))
    fig = plt.figure(figsize=(12.0, 6.2))
    grid = fig.add_gridspec(1, 2, width_ratios=(1.0, 1.15), wspace=0.32)
    space = fig.add_subplot(grid[0], projection="3d")
    p = np.asarray(task_path, float)
    space.plot(p[:, 0], p[:, 1], p[:, 2], color="k", lw=1.2, label="end-effector path")
    space.plot(*p[0], "go", ms=6, label="start")
    space.plot([0.0], [0.0], [0.0], "ks", ms=6, label="base (joint 1)")
    space.set_xlabel("x [m]")
    space.set_ylabel("y [m]")
    space.set_zlabel("z [m]", labelpad=2)
    space.set_title("the task's path")
    space.legend(loc="upper left", fontsize=8)
    return fig, fig.add_subplot(grid[1])


def _plain_colour_bar(fig, mesh, ax, label: str) -> None:
    """The map's colour bar, its ticks in plain numbers (on a log scale at 1, 2 and 5 a decade)."""
    from matplotlib.colors import LogNorm
    from matplotlib.ticker import FuncFormatter, LogLocator

    bar = fig.colorbar(mesh, ax=ax, label=label)
    if isinstance(mesh.norm, LogNorm):
        bar.ax.yaxis.set_major_locator(LogLocator(subs=(1.0, 2.0, 5.0)))
        bar.ax.yaxis.set_minor_formatter(FuncFormatter(lambda v, _: ""))
    bar.ax.yaxis.set_major_formatter(FuncFormatter(lambda v, _: f"{v:g}"))


def _draw_cells(ax, cells: pd.DataFrame) -> None:
    """Each cell of the domain outlined (dotted) and named by its place in its top left corner."""
    for c in cells.itertuples():
        ax.text(
            c.alpha2_lo + 0.04 * (c.alpha2_hi - c.alpha2_lo),
            c.alpha1_hi - 0.04 * (c.alpha1_hi - c.alpha1_lo),
            str(c.start).removeprefix("cell "),
            color="w",
            fontsize=7,
            va="top",
            ha="left",
        )
        ax.add_patch(
            plt.Rectangle(
                (c.alpha2_lo, c.alpha1_lo),
                c.alpha2_hi - c.alpha2_lo,
                c.alpha1_hi - c.alpha1_lo,
                fill=False,
                lw=0.5,
                ls=":",
                color="w",
            )
        )


def _marks_on_map(
    marks: list[tuple[str, float, float]], a1: np.ndarray, a2: np.ndarray
) -> list[tuple[str, float, float]]:
    """The ``marks`` (name, α1, α2) as drawn on the map of axes ``a1``, ``a2``: each one off the map
    moved by whole turns onto it (said in its name); one still off it (a domain under a turn) left
    out, as it would stretch the figure."""

    def placed(m, axis):  # where on the map: as it is if it lies on it, else moved by whole turns
        return float(m) if axis.min() <= m <= axis.max() else onto_map(m, axis.min())

    moved = [(name, placed(m1, a1), placed(m2, a2), m1, m2) for name, m1, m2 in marks]
    return [
        (name if np.allclose((w1, w2), (m1, m2)) else f"{name} (moved by 2π onto the map)", w1, w2)
        for name, w1, w2, m1, m2 in moved
        if a1.min() <= w1 <= a1.max() and a2.min() <= w2 <= a2.max()
    ]


def landscape(
    land: pd.DataFrame,
    de: pd.DataFrame,
    title: str,
    marks: list[tuple[str, float, float]] = (),
    measure: str = "cycle energy",
    task_path=None,
):
    """Fig. 17: the energy over (alpha1, alpha2) on a log scale (a clipped 2–98 % range where an
    energy is not positive), infeasible architectures grey and named, the DE optima of the cells
    (the starting regions of Fig. 18) and of the whole domain, the members of the optimum's design
    (``de.design``) and ``marks`` (name, α1, α2: the sessions' architectures, the orthogonal arm),
    each moved by whole turns onto the map (said in its label); each cell named by its place
    (row, column); the colour bar in plain numbers, named by ``measure``; the legend under the map,
    nothing cut by the frame. ``task_path`` ((T, 3) [m]): the task's end-effector path drawn in
    space to the map's left, as the paper's Fig. 17 does."""
    from matplotlib.patches import Patch

    a1 = np.unique(land.alpha1)
    a2 = np.unique(land.alpha2)
    E = land.sort_values(["alpha1", "alpha2"]).energy.to_numpy().reshape(a1.size, a2.size)
    norm, scale = _energy_norm(E)
    cmap = plt.get_cmap("viridis").with_extremes(bad="0.8")
    fig, ax = _map_axes(task_path)
    mesh = ax.pcolormesh(a2, a1, np.ma.masked_invalid(E), shading="auto", cmap=cmap, norm=norm)
    _plain_colour_bar(fig, mesh, ax, f"{measure} a cycle [J], {scale}")
    cells = de[de.start != "domain"]
    _draw_cells(ax, cells)
    handles = [Patch(facecolor="0.8", edgecolor="0.5", label="infeasible: cannot follow the path")]
    handles += [Patch(fill=False, ls=":", edgecolor="k", label="cell i,j of Fig. 18 (i along α1, j along α2)")]
    handles += ax.plot(cells.alpha2, cells.alpha1, "o", mfc="w", mec="k", ms=5, label="DE optimum of each cell")
    best = de[de.start == "domain"].iloc[0]
    if "design" in de and best.design > 0:
        family = de[(de.design == best.design) & (de.start != "domain")]
        handles += ax.plot(family.alpha2, family.alpha1, "x", color="r", ms=8, mew=1.5, label="the same design")
    for k, (name, m1, m2) in enumerate(_marks_on_map(marks, a1, a2)):
        handles += ax.plot(m2, m1, "^v<>sD"[k % 6], mfc="w", mec="k", ms=8, clip_on=False, label=name)
    handles += ax.plot(best.alpha2, best.alpha1, "r*", ms=15, mec="k", clip_on=False, label="DE optimum, whole domain")
    ax.set_xlim(a2.min(), a2.max())
    ax.set_ylim(a1.min(), a1.max())
    ax.set_xlabel(r"$\alpha_2$ [rad]")
    ax.set_ylabel(r"$\alpha_1$ [rad]")
    ax.set_title(title, pad=14)
    ax.legend(handles=handles, loc="upper left", bbox_to_anchor=(0.0, -0.1), ncol=2, frameon=False)
    return fig
