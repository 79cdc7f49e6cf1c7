"""The report's tables as a reader needs them (pipeline.report.build): one measure each, names in
words, relative errors in per cent, none where a signed energy is near zero; the models' miss per
session of a task; the captions from the one source Snakemake's report reads too."""

from __future__ import annotations

import numpy as np
import pandas as pd

from pipeline.report.build import FIGURE_KINDS, model_misses, validation_tables
from pipeline.report.names import caption, caption_html


def _validation():
    rows = []
    for axis, e_abs, e_signed in ((1, 2.0, 0.9), (2, 17.0, 0.3)):  # axis 2: signed E near zero (< 5 % of |E|)
        for model, m_abs, m_signed in (("rigid", 1.8, 0.8), ("drive", 1.98, 0.88), ("drive_measured", 2.0, 0.9)):
            scale = 1.0 if axis == 1 else 8.5
            for q, exp, mod in (("energy_abs", e_abs, m_abs * scale), ("energy", e_signed, m_signed)):
                rows.append(
                    {
                        "axis": axis,
                        "quantity": q,
                        "model": model,
                        "mse": 0.01,
                        "unit": "J^2",
                        "experiment_total": exp,
                        "model_total": mod,
                        "rel_error": (exp - mod) / mod,
                        "error_share_abs": (exp - mod) / e_abs,
                    }
                )
    return pd.DataFrame(rows)


def test_the_validation_tables_hold_one_measure_each_in_words_and_per_cent():
    t = validation_tables(_validation())
    assert {r["quantity"] for r in t["energy_abs"]} == {"energy_abs"} and {r["quantity"] for r in t["energy"]} == {
        "energy"
    }
    first = t["energy_abs"][0]
    assert first["model_words"] == "mechanical (no losses), on the plan" and first["unit_words"] == "J²"
    assert np.isclose(first["percent"], 100 * (2.0 - 1.8) / 1.8)
    near = [r for r in t["energy"] if r["axis"] == 2]
    assert near and all(r["percent"] is None for r in near)  # 0.3 J against 17 J of |E|: no relative error
    assert all(r["share_percent"] is not None for r in near)  # the share of |E| stands instead
    assert all(r["percent"] is not None for r in t["energy"] if r["axis"] == 1)


def test_the_models_miss_per_session_sums_the_logged_axes_as_validation_does():
    (m,) = model_misses({"s": _validation()})
    measured = 2.0 + 17.0
    assert m["measured"] == measured and m["axes"] == [1, 2]
    rigid = 1.8 + 1.8 * 8.5
    assert np.isclose(m["rigid"], (measured - rigid) / rigid)
    assert np.allclose(m["rigid_axes"], [(2.0 - 1.8) / 1.8, (17.0 - 15.3) / 15.3])


def test_every_figure_kind_has_its_caption_and_literals_become_code():
    for kind in FIGURE_KINDS:
        assert len(caption(kind)) > 40 and "\n" not in caption(kind)
    assert "<code>segment</code>" in caption_html("raw") and "``" not in caption_html("raw")


def test_table_v_gives_each_cycles_resampled_energy_its_mean_power_and_the_raw_one_beside_it():
    from pipeline.report.session_tables import table_v

    energy = pd.DataFrame(
        {
            "method": ["resampled", "eq17_raw", "resampled", "resampled", "eq17_raw", "resampled"],
            "run": ["run02", "run02", "run01", "run01", "run01", "run01"],
            "cycle": [1, 1, 2, 2, 2, 1],
            "axis": [2, 2, 2, 3, 3, 2],
            "energy_abs": [9.0, 9.5, 4.5, 1.8, 1.9, 3.6],
        }
    )
    rows = table_v(energy, period=9.0)
    assert [(r["run"], r["cycle"]) for r in rows] == [("run01", 1), ("run01", 2), ("run02", 1)]
    assert rows[1] == {"run": "run01", "cycle": 2, "E2": 4.5, "P2": 0.5, "E3": 1.8, "P3": 0.2, "raw": {3: 1.9}}
    assert rows[0]["raw"] == {} and rows[2]["raw"] == {2: 9.5} and rows[2]["P2"] == 1.0
