"""The report draws what the stages wrote: its modules import no sweep kernel, no path following,
no optimiser, no interpolation and no numba (the curves of Fig. 14-16 and the paper's evaluated
optima are the sweep job's tables)."""

from __future__ import annotations

from conftest import loaded_modules

HEAVY = (
    "numba",
    "scipy.optimize",
    "scipy.interpolate",
    "scipy.signal",
    "pipeline.model.sweep_kernel",
    "pipeline.model.path",
    "pipeline.analysis.sweep",
)


def test_the_report_imports_no_kernel_and_no_optimiser():
    code = (
        "import pipeline.stages.report, pipeline.report.build, pipeline.report.headline\n"
        "import pipeline.report.session_tables, pipeline.report.figures\n"
        "from pipeline.signals.accuracy import accuracy_from_outputs\n"
    )
    assert loaded_modules(code, HEAVY) == []


def test_the_report_jobs_own_process_loads_no_matplotlib():
    """The job's own process reads the tables, builds the page and copies the unchanged figures
    from the cache; only its workers draw, so a job whose figures are all unchanged never pays
    matplotlib's import."""
    code = (
        "import pipeline.stages.report, pipeline.report.build, pipeline.report.inputs\n"
        "import pipeline.report.render, pipeline.report.session_tables, pipeline.report.headline\n"
        "from pipeline.report import figure_cache\n"
        "figure_cache.key('velocity_fit', (1, 'a'))\n"
    )
    assert loaded_modules(code, ("matplotlib",)) == []
