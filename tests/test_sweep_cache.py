"""The sweep keeps its primary part (landscape, DE from the domain and the cells, Table VI) between
runs: read back only when nothing it reads changed, and then the same bytes as computed anew."""

from __future__ import annotations

import copy
import json
from pathlib import Path

import pytest

from pipeline.io.config import REPO_ROOT, load_config
from pipeline.stages import rule_config, stage

LOSSES = {"rotor_inertia": [0.02, 0.02, 0.005], "coulomb": [0.3, 0.3, 0.1], "viscous": [0.1, 0.1, 0.02]}
LOSSES |= {"efficiency": [0.9, 0.9, 0.85], "coulomb_speed": [0.02, 0.02, 0.04]}


@pytest.fixture(scope="module")
def config():
    cfg = load_config(REPO_ROOT / ".test" / "config" / "config.yaml")
    cfg["drive"]["parameters"] = copy.deepcopy(LOSSES)  # a drive without sessions: the config's losses
    return cfg


def _sweep(config, out: Path, cache: Path | None) -> dict:
    """Run the sweep stage on table_i into ``out``; its timing.json."""
    out.mkdir(parents=True, exist_ok=True)
    stage("sweep").run(
        rule_config("sweep", config, {"trajectory": "table_i"}),
        trajectory="table_i",
        programs=[],
        drives=[],
        session_yamls=[],
        landscape=str(out / "landscape.parquet"),
        de=str(out / "de.parquet"),
        timing=str(out / "timing.json"),
        cache=str(cache) if cache else None,
    )
    return json.loads((out / "timing.json").read_text())


def _same_bytes(a: Path, b: Path) -> bool:
    return all((a / f).read_bytes() == (b / f).read_bytes() for f in ("landscape.parquet", "de.parquet"))


def test_other_losses_read_the_mechanical_part_back_with_the_same_bytes(config, tmp_path):
    cache = tmp_path / "cache"
    assert _sweep(config, tmp_path / "first", cache)["cached"] is False
    other = copy.deepcopy(config)
    other["drive"]["parameters"]["coulomb"] = [0.5, 0.4, 0.2]  # what a new session changes: the losses
    timing = _sweep(other, tmp_path / "kept", cache)
    assert timing["cached"] is True
    assert _sweep(other, tmp_path / "fresh", None)["cached"] is False
    assert _same_bytes(tmp_path / "kept", tmp_path / "fresh")
    assert "drive: domain" in timing["de_seconds"]  # the drive objective's own search ran again


def test_a_setting_the_part_reads_computes_it_again(config, tmp_path):
    cache = tmp_path / "cache"
    _sweep(config, tmp_path / "first", cache)
    other = copy.deepcopy(config)
    other["sweep"]["de"]["seed"] = 1234
    assert _sweep(other, tmp_path / "reseeded", cache)["cached"] is False
    assert _sweep(other, tmp_path / "again", cache)["cached"] is True  # the store holds the newest
    assert len(list(cache.iterdir())) == 1  # one part per trajectory: the store does not grow


def test_losses_are_part_of_the_key_when_the_landscape_objective_has_them(config, tmp_path):
    cache = tmp_path / "cache"
    drive = copy.deepcopy(config)
    drive["sweep"]["objective"] = "drive"
    assert _sweep(drive, tmp_path / "first", cache)["cached"] is False
    assert _sweep(drive, tmp_path / "same", cache)["cached"] is True
    drive["drive"]["parameters"]["viscous"] = [0.2, 0.2, 0.05]
    assert _sweep(drive, tmp_path / "other", cache)["cached"] is False


def test_a_damaged_store_is_computed_again(config, tmp_path):
    cache = tmp_path / "cache"
    _sweep(config, tmp_path / "first", cache)
    for f in cache.iterdir():
        f.write_bytes(b"not a parquet file")
    assert _sweep(config, tmp_path / "second", cache)["cached"] is False
    assert _same_bytes(tmp_path / "first", tmp_path / "second")
