"""Touch the reconstruction's highest unexplored points first, straight down (an example plug-in)."""

import numpy as np

from actvh.policies import TouchCandidate

DEFAULTS = {"max_candidates": 5, "min_spacing_m": 0.03}


def propose(state, rng, params):
    """Candidates on the current IGR mesh (``state.mesh_m``, metres), highest first, at least
    ``min_spacing_m`` from earlier touches, reachable, approached along minus z."""
    if state.mesh_m is None:
        return [], {"reason": "no reconstruction"}
    verts = np.asarray(state.mesh_m.vertices, dtype=float)
    order = np.argsort(-verts[:, 2] + 1e-6 * rng.random(len(verts)))  # ties broken by the episode's rng
    down = np.array([0.0, 0.0, -1.0])
    out = []
    for i in order:
        target = verts[i]
        if len(state.touches_m) and np.linalg.norm(state.touches_m - target, axis=1).min() < params["min_spacing_m"]:
            continue
        if any(np.linalg.norm(c.target_m - target) < params["min_spacing_m"] for c in out):
            continue
        if state.is_reachable(target, down):
            out.append(TouchCandidate(target, down, score=float(target[2]), info={"vertex": int(i)}))
        if len(out) >= params["max_candidates"]:
            break
    return out, {"checked_up_to": int(len(out))}
