"""The epsilon quality: positive for force closure, zero otherwise."""

import numpy as np
import pytest

from actvh.grasping.quality import (characteristic_radius, contact_wrenches, epsilon_quality,
                                    friction_cone_edges)


def _patch(y, normal_y, half=0.01):
    """Four contacts on a square patch in the plane y = const, normals along +-y (inward)."""
    pts = np.array([[x, y, z] for x in (-half, half) for z in (-half, half)])
    return pts, np.tile([0.0, normal_y, 0.0], (4, 1))


def test_cone_edges_have_unit_normal_part_and_mu_tangent():
    n = np.array([0.0, 0.0, 2.0])
    edges = friction_cone_edges(n, mu=0.4, n_edges=8)
    assert edges.shape == (8, 3)
    np.testing.assert_allclose(edges @ [0, 0, 1], 1.0)
    np.testing.assert_allclose(np.linalg.norm(edges[:, :2], axis=1), 0.4)


def test_antipodal_patches_are_force_closure():
    a, na = _patch(-0.03, 1.0)
    b, nb = _patch(0.03, -1.0)
    q = epsilon_quality(np.vstack([a, b]), np.vstack([na, nb]), np.zeros(3), 0.05, mu=0.5)
    assert q > 0.01


def test_perpendicular_faces_are_not_force_closure():
    a, na = _patch(-0.03, 1.0)
    b = np.array([[0.03, y, z] for y in (-0.01, 0.01) for z in (-0.01, 0.01)])
    nb = np.tile([-1.0, 0.0, 0.0], (4, 1))
    assert epsilon_quality(np.vstack([a, b]), np.vstack([na, nb]), np.zeros(3), 0.05, mu=0.5) == 0.0


def test_normals_outside_the_friction_cone_are_not_force_closure():
    a, _ = _patch(-0.03, 1.0)
    b, _ = _patch(0.03, -1.0)
    tilt = np.radians(40)  # beyond atan(0.5) = 26.6 degrees, both tilted the same way
    na = np.tile([np.sin(tilt), np.cos(tilt), 0.0], (4, 1))
    nb = np.tile([np.sin(tilt), -np.cos(tilt), 0.0], (4, 1))
    assert epsilon_quality(np.vstack([a, b]), np.vstack([na, nb]), np.zeros(3), 0.05, mu=0.5) == 0.0


def test_two_hard_points_cannot_resist_torque_about_their_line_but_soft_fingers_can():
    pts = np.array([[0.0, -0.03, 0.0], [0.0, 0.03, 0.0]])
    nrm = np.array([[0.0, 1.0, 0.0], [0.0, -1.0, 0.0]])
    assert epsilon_quality(pts, nrm, np.zeros(3), 0.05, mu=0.5) == 0.0
    assert epsilon_quality(pts, nrm, np.zeros(3), 0.05, mu=0.5, torsional_friction=0.3) > 0.0


def test_quality_grows_with_friction_and_is_scale_free():
    a, na = _patch(-0.03, 1.0)
    b, nb = _patch(0.03, -1.0)
    pts, nrm = np.vstack([a, b]), np.vstack([na, nb])
    q_low = epsilon_quality(pts, nrm, np.zeros(3), 0.05, mu=0.3)
    q_high = epsilon_quality(pts, nrm, np.zeros(3), 0.05, mu=0.8)
    assert 0 < q_low < q_high
    q_big = epsilon_quality(pts * 3, nrm, np.zeros(3), 0.15, mu=0.3)
    assert q_big == pytest.approx(q_low, rel=1e-6)


def test_wrench_torques_are_scaled_by_the_radius():
    w = contact_wrenches(np.array([[0.1, 0, 0]]), np.array([[0, 0, 1.0]]), np.zeros(3), 0.05, mu=0.0, n_edges=1)
    np.testing.assert_allclose(w[0], [0, 0, 1, 0, -2.0, 0], atol=1e-12)
    with pytest.raises(ValueError, match="radius"):
        contact_wrenches(np.zeros((1, 3)), np.ones((1, 3)), np.zeros(3), 0.0, 0.5)
    assert characteristic_radius(np.array([[0, 0, 0.2], [0.1, 0, 0]]), np.zeros(3)) == pytest.approx(0.2)
