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
