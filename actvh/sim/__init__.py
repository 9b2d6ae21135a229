"""The visuo-haptic simulator: MuJoCo scene with a Kinova Gen3, a finger and a depth camera.

Public API (docs/architecture.md, "simulator"; details in docs/simulator.md):

* :func:`build_scene` -> :class:`Scene` with ``capture``, ``touch``, ``reachable``,
  ``object_mesh_world``;
* :func:`load_arm` and :class:`ArmIK` to reuse the arm with another end-effector.
"""

from .camera import CameraCloud
from .config import DEFAULT_SIM_CONFIG, resolve_sim_config
from .robot import ArmIK, ArmInfo, IKSolution, load_arm
from .scene import Scene, build_scene, placement_transform, split_run
from .touch import OUTCOMES, TouchResult

__all__ = [
    "ArmIK", "ArmInfo", "CameraCloud", "DEFAULT_SIM_CONFIG", "IKSolution", "OUTCOMES", "Scene",
    "TouchResult", "build_scene", "load_arm", "placement_transform", "resolve_sim_config", "split_run",
]
