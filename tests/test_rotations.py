import numpy as np
import pytest

from actvh.core.rotations import TRAINING_ROTATIONS, rotation_matrix


def test_sixteen_distinct_proper_rotations():
    mats = [rotation_matrix(label) for label in TRAINING_ROTATIONS]
    assert len(mats) == 16
    for R in mats:
        np.testing.assert_allclose(R @ R.T, np.eye(3), atol=1e-12)
        assert np.linalg.det(R) == pytest.approx(1.0)
    keys = {tuple(np.round(R).astype(int).ravel()) for R in mats}
    assert len(keys) == 16


def test_labels_compose_left_to_right():
    # x90 maps y to z; then z90 maps z to z: a point on +y ends on +z.
    np.testing.assert_allclose(rotation_matrix("x90") @ [0, 1, 0], [0, 0, 1], atol=1e-12)
    np.testing.assert_allclose(rotation_matrix("x90z90") @ [0, 1, 0], [0, 0, 1], atol=1e-12)
    # z90 first maps x to y, then x90 maps y to z.
    np.testing.assert_allclose(rotation_matrix("z90x90") @ [1, 0, 0], [0, 0, 1], atol=1e-12)
    np.testing.assert_allclose(rotation_matrix("y180"), np.diag([-1, 1, -1]), atol=1e-12)


@pytest.mark.parametrize("label", ["y45", "q90", "x90y", "90"])
def test_bad_labels_are_rejected(label):
    with pytest.raises(ValueError, match="not valid|multiple of 90"):
        rotation_matrix(label)
