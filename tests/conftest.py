"""Shared fixtures: random robot geometries and an independent Pinocchio model of the same DH robot."""

from __future__ import annotations

import numpy as np
import pytest

from pipeline.config import load_config
from pipeline.model import Robot

DEFAULT_ROBOT = {
    "a": [0.15, 0.25, 0.20],
    "d": [0.30, 0.04, 0.0],
    "alpha": [-np.pi / 2, np.pi, 0.0],
    "masses": {"mE1": 0.56, "m1": 2.3, "mE2": 0.36, "m2": 1.7, "mE3": 0.17, "mC": 0.0},
}


def random_robot(rng: np.random.Generator, base_inertia: bool = True) -> Robot:
    """A robot of general geometry: lengths, offsets, torsions and masses drawn at random."""
    return Robot(
        a=rng.uniform(-0.5, 0.5, 3),
        d=rng.uniform(-0.5, 0.5, 3),
        alpha=rng.uniform(-np.pi, np.pi, 3),
        link_masses=rng.uniform(0.1, 3.0, 3),
        origin_masses=rng.uniform(0.0, 3.0, 3),
        base_inertia=rng.uniform(0.0, 0.05) if base_inertia else 0.0,
    )


@pytest.fixture
def rng() -> np.random.Generator:
    return np.random.default_rng(20221314)


@pytest.fixture
def default_robot() -> Robot:
    return Robot.from_config(DEFAULT_ROBOT)


@pytest.fixture(scope="module")
def config() -> dict:
    """The default config (validated, defaults filled); a fresh copy for every test module."""
    return load_config()
