"""Shared fixtures for the Python tests."""
from pathlib import Path

import numpy as np
import pytest

import spidar

REPO = Path(__file__).resolve().parents[2]
URDF = REPO / "urdf" / "spidar.urdf"
VARIANTS = sorted((REPO / "urdf" / "variants").glob("*.urdf"))


@pytest.fixture(scope="session")
def urdf_path():
    return URDF


@pytest.fixture(scope="session")
def model():
    return spidar.RobotModel(str(URDF))


def random_state(model, rng, base=True):
    """A random configuration within the joint limits (gimbals within +-1.2 rad)."""
    state = model.neutral_state()
    state.q = rng.uniform(model.joint_lower, model.joint_upper)
    state.phi = rng.uniform(-1.2, 1.2, model.num_rotors)
    state.theta = rng.uniform(-1.2, 1.2, model.num_rotors)
    if base:
        state.base_position = rng.normal(size=3)
        quat = rng.normal(size=4)
        state.base_orientation = quat / np.linalg.norm(quat)
    return state
