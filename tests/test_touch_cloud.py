"""Tests of the touch disc and the cloud PLY round trip."""

import numpy as np
import pytest

from actvh.shape.touch_cloud import disc_size, read_cloud, touch_disc, write_cloud


@pytest.mark.parametrize("approach", [[0, 0, -1.0], [1.0, 2.0, -0.5], [1.0, 0, 0]])
def test_touch_disc_geometry(approach):
    rng = np.random.default_rng(0)
    c = np.array([0.3, -0.1, 0.05])
    a = np.asarray(approach) / np.linalg.norm(approach)
    pts, nrm = touch_disc(c, approach, 150, rng)
    assert pts.shape == (150, 3) and nrm.shape == (150, 3)
    assert np.allclose(nrm, -a)
    rel = pts - c
    height = rel @ a
    radial = np.linalg.norm(rel - height[:, None] * a, axis=1)
    assert np.abs(height).max() <= 0.0005 * np.sqrt(3) + 1e-12  # noise only: +-0.5 mm per axis
    assert radial.max() <= 0.006 + 0.0005 * np.sqrt(3)
    assert radial.max() > 0.005  # the outer ring is there
    assert np.std(height) > 1e-5  # and noise was added
    # 25 rings: the noise-free radii take 25 distinct non-zero values
    p0, _ = touch_disc(c, approach, 150, rng, noise_m=0.0)
    r0 = np.linalg.norm((p0 - c) - ((p0 - c) @ a)[:, None] * a, axis=1)
    assert len(np.unique(np.round(r0[r0 > 1e-9], 9))) == 25


def test_disc_size_and_errors():
    assert disc_size(2000) == 150  # 7.5 %
    assert disc_size(10) == 26
    with pytest.raises(ValueError, match="at least 26"):
        touch_disc([0, 0, 0], [0, 0, 1.0], 10, np.random.default_rng(0))


def test_cloud_round_trip(tmp_path):
    rng = np.random.default_rng(1)
    pts = rng.normal(size=(50, 3))
    nrm = rng.normal(size=(50, 3))
    nrm /= np.linalg.norm(nrm, axis=1, keepdims=True)
    write_cloud(tmp_path / "c.ply", pts, nrm)
    p2, n2 = read_cloud(tmp_path / "c.ply")
    assert np.allclose(p2, pts) and np.allclose(n2, nrm)
    with pytest.raises(FileNotFoundError, match="missing.ply"):
        read_cloud(tmp_path / "missing.ply")
