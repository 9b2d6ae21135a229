"""Shared fixtures: small meshes in metres and the repository root."""

from pathlib import Path

import numpy as np
import pytest
import trimesh

REPO = Path(__file__).resolve().parents[1]


@pytest.fixture
def repo() -> Path:
    return REPO


@pytest.fixture
def box_mesh() -> trimesh.Trimesh:
    """A 0.10 x 0.06 x 0.04 m box, off the origin, so centring and scaling are not trivial."""
    box = trimesh.creation.box(extents=(0.10, 0.06, 0.04))
    box.apply_translation((0.3, -0.1, 0.02))
    return box


@pytest.fixture
def sphere_mesh() -> trimesh.Trimesh:
    """A sphere of radius 0.05 m at (0.01, 0.02, 0.03)."""
    s = trimesh.creation.icosphere(subdivisions=3, radius=0.05)
    s.apply_translation((0.01, 0.02, 0.03))
    return s


@pytest.fixture
def rng() -> np.random.Generator:
    return np.random.default_rng(0)
