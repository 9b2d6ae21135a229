"""The epsilon quality of a grasp (Ferrari and Canny 1992, as in GraspIt!).

The grasp wrench space (GWS) is the convex hull of the wrenches that unit normal forces at the
contacts can exert through their linearised friction cones (the L1 variant: the union of all cone
edges of all contacts).  The epsilon quality is the radius of the largest ball centred on the
origin of wrench space that lies inside the GWS; it is zero when the origin is not strictly inside
(the grasp is not force closure) and when the GWS is flat (fewer than six independent wrenches).

Torques are divided by the object's characteristic radius (GraspIt! uses the largest distance
from the centre of mass to the surface), so forces and torques have the same unit and the
quality does not depend on the object's size in metres.

Two hard point contacts can never resist a torque about the line through them, so a
parallel-jaw grasp modelled as one point per jaw has quality zero.  The planner therefore gives
each jaw a small contact patch (several points where the pad meets the surface); a
soft-finger term (``torsional_friction``) is available for point pairs.
"""

from __future__ import annotations

import numpy as np
from scipy.spatial import ConvexHull, QhullError

__all__ = ["friction_cone_edges", "contact_wrenches", "epsilon_quality", "characteristic_radius"]


def friction_cone_edges(normal: np.ndarray, mu: float, n_edges: int = 8) -> np.ndarray:
    """Unit-normal-force edges of the linearised friction cone at one contact.

    Parameters
    ----------
    normal : (3,) float
        The contact normal pointing *into* the object (the direction the finger pushes).
    mu : float
        Coulomb friction coefficient (>= 0).
    n_edges : int
        Number of edges of the pyramid approximating the cone.

    Returns
    -------
    (n_edges, 3) float
        Force vectors ``n + mu * t_j`` whose normal component is 1.
    """
    n = np.asarray(normal, dtype=float)
    n = n / np.linalg.norm(n)
    helper = np.array([1.0, 0.0, 0.0]) if abs(n[0]) < 0.9 else np.array([0.0, 1.0, 0.0])
    t1 = np.cross(n, helper)
    t1 /= np.linalg.norm(t1)
    t2 = np.cross(n, t1)
    angles = 2.0 * np.pi * np.arange(n_edges) / n_edges
    tangents = np.cos(angles)[:, None] * t1 + np.sin(angles)[:, None] * t2
    return n[None, :] + mu * tangents


def contact_wrenches(
    points: np.ndarray,
    normals: np.ndarray,
    centre: np.ndarray,
    radius: float,
    mu: float,
    n_edges: int = 8,
    torsional_friction: float = 0.0,
) -> np.ndarray:
    """Primitive wrenches of all contacts.

    Parameters
    ----------
    points : (m, 3) float, metres
        Contact points.
    normals : (m, 3) float
        Inward contact normals (unit or not; they are normalised).
    centre : (3,) float, metres
        Torque origin (the object's centre of mass or its estimate).
    radius : float, metres
        Characteristic radius; torques are divided by it.
    mu : float
        Friction coefficient.
    n_edges : int
        Edges of each friction cone.
    torsional_friction : float
        Soft-finger coefficient: each contact can also exert a pure torque
        ``+-torsional_friction * n`` (in units of the scaled torque) per unit normal force.
        0 gives hard point contacts.

    Returns
    -------
    (m * (n_edges + 2 * soft), 6) float
        Wrenches ``(f, (r x f) / radius)``.
    """
    points = np.asarray(points, dtype=float).reshape(-1, 3)
    normals = np.asarray(normals, dtype=float).reshape(-1, 3)
    if len(points) != len(normals):
        raise ValueError(f"contact_wrenches: {len(points)} points but {len(normals)} normals")
    if radius <= 0:
        raise ValueError(f"contact_wrenches: characteristic radius must be positive, got {radius}")
    rows = []
    for p, n in zip(points, normals):
        forces = friction_cone_edges(n, mu, n_edges)
        torques = np.cross(p - centre, forces) / radius
        rows.append(np.hstack([forces, torques]))
        if torsional_friction > 0:
            nu = n / np.linalg.norm(n)
            for sign in (1.0, -1.0):
                rows.append(np.hstack([nu, np.cross(p - centre, nu) / radius + sign * torsional_friction * nu])[None])
    return np.vstack(rows)


def epsilon_quality(
    points: np.ndarray,
    normals: np.ndarray,
    centre: np.ndarray,
    radius: float,
    mu: float = 0.5,
    n_edges: int = 8,
    torsional_friction: float = 0.0,
) -> float:
    """The epsilon (largest origin-centred ball) quality of a grasp; 0 when not force closure.

    Parameters are those of :func:`contact_wrenches`.

    Returns
    -------
    float
        Radius of the largest ball about the origin inside the convex hull of the wrenches
        (dimensionless: unit normal force, torque over ``radius``); 0.0 when the origin is not
        strictly inside or the wrenches do not span the 6-D wrench space.
    """
    wrenches = contact_wrenches(points, normals, centre, radius, mu, n_edges, torsional_friction)
    if len(wrenches) < 7 or np.linalg.matrix_rank(wrenches, tol=1e-9) < 6:
        return 0.0
    try:
        hull = ConvexHull(wrenches)
    except QhullError:
        return 0.0
    # facet equations: a . x + b <= 0 inside, with |a| = 1; the distance of the origin is -b
    distances = -hull.equations[:, -1]
    eps = float(distances.min())
    return eps if eps > 1e-12 else 0.0


def characteristic_radius(vertices: np.ndarray, centre: np.ndarray) -> float:
    """Largest distance from ``centre`` (3,) to the ``vertices`` (n, 3), metres."""
    return float(np.linalg.norm(np.asarray(vertices) - np.asarray(centre), axis=1).max())
