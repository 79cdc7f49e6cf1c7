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
    cache, first, again = tmp_path / "cache", tmp_path / "first", tmp_path / "again"
    first.mkdir()
    again.mkdir()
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
