"""The visuo-haptic simulator: MuJoCo scene with a Kinova Gen3, a finger and a depth camera.

Public API (docs/architecture.md, "simulator"; details in docs/simulator.md):

* :func:`build_scene` -> :class:`Scene` with ``capture``, ``touch``, ``reachable``, ``planner``,
  ``object_mesh_world``;
* :class:`TouchPlanner`, the robot's own touch planner (the arm and the table, never the object),
  and :class:`RobotPicture`, what the robot knows of the object (observed points, the
  reconstruction's occupied voxels), which plans are checked against; :class:`TouchPlan`;
* :func:`load_arm` and :class:`ArmIK` to reuse the arm with another end-effector, its postures
  :data:`HOME_QPOS`, :data:`READY_QPOS` (the rest posture of the inverse kinematics; also
  ``ArmInfo.ready_qpos``) and :data:`TRANSFER_QPOS` (every move from home to a touch passes it),
  :func:`add_table` for the same table, :func:`placement_transform` for the same object placement;
* the cached convex decomposition: :func:`load_or_compute` and :func:`cache_is_fresh`.
"""

from .camera import CameraCloud
from .collision import cache_is_fresh, load_or_compute
from .config import DEFAULT_SIM_CONFIG, resolve_sim_config
from .planning import RobotPicture, TouchPlan, TouchPlanner
from .robot import HOME_QPOS, READY_QPOS, TRANSFER_QPOS, ArmIK, ArmInfo, IKSolution, load_arm
from .scene import Scene, build_scene, placement_transform, split_run
from .touch import OUTCOMES, TouchResult
from .world import TABLE_FRICTION, add_table

__all__ = [
    "ArmIK", "ArmInfo", "CameraCloud", "DEFAULT_SIM_CONFIG", "HOME_QPOS", "IKSolution", "OUTCOMES",
    "READY_QPOS", "RobotPicture", "Scene", "TABLE_FRICTION", "TRANSFER_QPOS", "TouchPlan", "TouchPlanner",
    "TouchResult", "add_table", "build_scene", "cache_is_fresh", "load_arm", "load_or_compute",
    "placement_transform", "resolve_sim_config", "split_run",
]
