"""The report's figures drawn by worker processes: the same bytes as drawn in the job's own
process, embedded as the PNG written, a worker's error raised to the job."""

from __future__ import annotations

import base64

import numpy as np
import pandas as pd
import pytest

from pipeline.report.render import FigureWriter

LAND = pd.DataFrame(
    {
        "alpha1": np.repeat(np.linspace(-3, 3, 6), 6),
        "alpha2": np.tile(np.linspace(-3, 3, 6), 6),
        "energy": np.linspace(1.0, 2.0, 36),
        "feasible": np.ones(36, bool),
    }
)
BEST = pd.DataFrame({"start": ["domain"], "alpha1": [0.5], "alpha2": [-0.5], "energy": [1.0]})


def _draw_all(workers: int, folder):
    with FigureWriter(workers) as writer:
        images = [
            writer.draw("refused", "s1", "a reason", path=folder / "a.png"),
            writer.draw("landscape", LAND, BEST, "a landscape", path=folder / "b.png"),
            writer.draw("refused", "s2", "another reason", path=folder / "c.png"),
        ]
        writer.wait()
        return images


def test_workers_draw_the_same_bytes_as_the_job_itself(tmp_path):
    (tmp_path / "one").mkdir()
    (tmp_path / "two").mkdir()
    one = _draw_all(1, tmp_path / "one")
    two = _draw_all(2, tmp_path / "two")
    for a, b in zip(one, two, strict=True):
        assert a.path.read_bytes() == b.path.read_bytes()
        assert a.path.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
        uri = b.__html__()
        assert uri.startswith("data:image/png;base64,")
        assert base64.b64decode(uri.split(",", 1)[1]) == b.path.read_bytes()


@pytest.mark.parametrize("workers", [1, 2])
def test_a_figure_that_fails_fails_the_report(tmp_path, workers):
    with FigureWriter(workers) as writer, pytest.raises(AttributeError):
        writer.draw("no_such_figure", path=tmp_path / "x.png")
        writer.wait()
    assert not (tmp_path / "x.png").exists()


@pytest.mark.parametrize("workers", [1, 2])
def test_a_figure_kept_from_the_same_arguments_is_copied_with_the_bytes_drawing_gives(tmp_path, workers):
    # the same kind's folder (reports/figures/{kind}/) in two builds
    cache, first, again = tmp_path / "cache", tmp_path / "first" / "landscape", tmp_path / "again" / "landscape"
    first.mkdir(parents=True)
    again.mkdir(parents=True)
    with FigureWriter(workers, cache) as writer:
        writer.draw("landscape", LAND, BEST, "a landscape", path=first / "b.png")
        writer.draw("refused", "s1", "a reason", path=first / "a.png")
        writer.wait()
    assert (writer.drawn, writer.copied) == (2, 0)
    with FigureWriter(workers, cache) as writer:
        writer.draw("landscape", LAND, BEST, "a landscape", path=again / "b.png")
        writer.draw("refused", "s1", "another reason", path=again / "a.png")  # its data changed
        writer.wait()
    assert (writer.drawn, writer.copied) == (1, 1)
    assert (again / "b.png").read_bytes() == (first / "b.png").read_bytes()
    assert (again / "a.png").read_bytes() != (first / "a.png").read_bytes()
    # the slot now holds the figure as drawn last: the first arguments draw again, the last copy
    with FigureWriter(1, cache) as writer:
        writer.draw("refused", "s1", "another reason", path=first / "a.png")
        writer.wait()
    assert (writer.drawn, writer.copied) == (0, 1) and (first / "a.png").read_bytes() == (again / "a.png").read_bytes()
    assert len(list(cache.iterdir())) == 2  # one slot per figure name, however often it changes


def test_a_damaged_slot_is_drawn_again(tmp_path):
    from pipeline.report import figure_cache

    cache = tmp_path / "cache"
    with FigureWriter(1, cache) as writer:
        writer.draw("refused", "s1", "a reason", path=tmp_path / "a.png")
        writer.wait()
    good = (tmp_path / "a.png").read_bytes()
    slot = figure_cache.slot(cache, tmp_path / "a.png")
    slot.write_bytes(slot.read_bytes()[:200])  # its key intact, the PNG cut short
    with FigureWriter(1, cache) as writer:
        writer.draw("refused", "s1", "a reason", path=tmp_path / "a.png")
        writer.wait()
    assert (writer.drawn, writer.copied) == (1, 0) and (tmp_path / "a.png").read_bytes() == good


def test_a_landscape_on_a_small_domain_leaves_the_marks_off_it_out(tmp_path):
    """Fig. 17 of a domain a milliradian wide: the orthogonal arm (π/2 away) is not drawn, and
    the figure keeps its size (an unclipped marker that far off would stretch it to gigabytes)."""
    import matplotlib.image as mpimg

    from pipeline.report import figures

    a = np.linspace(0.0, 0.001, 5)
    a1, a2 = np.meshgrid(a, a, indexing="ij")
    land = pd.DataFrame({"alpha1": a1.ravel(), "alpha2": a2.ravel(), "energy": 1.0 + a1.ravel() + a2.ravel()})
    de = pd.DataFrame({"start": ["domain"], "alpha1": [0.0005], "alpha2": [0.0005], "design": [1]})
    fig = figures.landscape(land, de, "tiny", marks=[("the orthogonal arm", -1.5707963268, 3.1415926536)])
    assert "the orthogonal arm" not in [t.get_text() for t in fig.axes[0].get_legend().get_texts()]
    figures.save(fig, tmp_path / "landscape.png")
    height, width = mpimg.imread(tmp_path / "landscape.png").shape[:2]
    assert width < 2000 and height < 2000


def test_at_most_a_few_figures_per_worker_wait_to_be_drawn(tmp_path):
    """However many figures a report has, at most IN_FLIGHT per worker are held undrawn (their
    arguments, a session's tables, in memory); every one is still written."""
    from pipeline.report import render

    with FigureWriter(2) as writer:
        most = 0
        for i in range(12):
            writer.draw("landscape", LAND, BEST, f"landscape {i}", path=tmp_path / f"{i}.png")
            most = max(most, len(writer.undrawn()))
        writer.wait()
    assert most <= render.IN_FLIGHT * 2
    assert all((tmp_path / f"{i}.png").read_bytes()[:8] == b"\x89PNG\r\n\x1a\n" for i in range(12))


def test_figures_of_one_name_in_two_kinds_folders_keep_two_slots(tmp_path):
    """raw/orthogonal.png and velocity_fit/orthogonal.png are two figures: two slots, neither copied for the other."""
    from pipeline.report import figure_cache

    assert figure_cache.slot(tmp_path, "x/raw/s.png") != figure_cache.slot(tmp_path, "x/velocity_fit/s.png")
    assert figure_cache.slot(tmp_path, "a/raw/s.png") == figure_cache.slot(tmp_path, "b/raw/s.png")
