"""Synthetic training shapes (spheres and boxes) with exact normals, for tests and benchmarks.

All in the normalised frame: each shape's longest side spans at most 2.
"""

from __future__ import annotations

import numpy as np


def sphere_samples(n: int, radius: float, rng: np.random.Generator, centre=(0.0, 0.0, 0.0)):
    """Points (n, 3) on a sphere and their unit outward normals (n, 3)."""
    u = rng.normal(size=(n, 3))
    u /= np.linalg.norm(u, axis=1, keepdims=True)
    return (np.asarray(centre) + radius * u).astype(np.float32), u.astype(np.float32)


def box_samples(n: int, half_extents, rng: np.random.Generator):
    """Points (n, 3) uniform on the surface of an axis-aligned box centred at 0, with unit outward normals."""
    h = np.asarray(half_extents, dtype=float)
    areas = np.array([h[1] * h[2], h[0] * h[2], h[0] * h[1]])
    axis = rng.choice(3, size=n, p=areas / areas.sum())
    sign = rng.choice([-1.0, 1.0], size=n)
    pts = rng.uniform(-1, 1, size=(n, 3)) * h
    pts[np.arange(n), axis] = sign * h[axis]
    nrm = np.zeros((n, 3))
    nrm[np.arange(n), axis] = sign
    return pts.astype(np.float32), nrm.astype(np.float32)


def synthetic_dataset(n_points: int = 2048, seed: int = 0):
    """Four shapes: spheres of radius 0.9 and 0.6, a cube of half side 0.7, a flat box.

    Returns points (4, n, 3), normals (4, n, 3) float32 and names.
    """
    rng = np.random.default_rng(seed)
    shapes = [
        sphere_samples(n_points, 0.9, rng),
        sphere_samples(n_points, 0.6, rng),
        box_samples(n_points, (0.7, 0.7, 0.7), rng),
        box_samples(n_points, (0.9, 0.6, 0.3), rng),
    ]
    names = ["sphere_0.9@r0", "sphere_0.6@r0", "cube_0.7@r0", "box_flat@r0"]
    return np.stack([s[0] for s in shapes]), np.stack([s[1] for s in shapes]), names
