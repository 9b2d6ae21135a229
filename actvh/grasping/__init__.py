"""The grasping experiment (paper section IV-C, in simulation).

* :mod:`actvh.grasping.gripper` — the Robotiq 2F-85 of the robosuite assets and its geometry;
* :mod:`actvh.grasping.planner` — antipodal parallel-jaw grasps on a (reconstructed) mesh;
* :mod:`actvh.grasping.quality` — the GraspIt! epsilon metric;
* :mod:`actvh.grasping.execute` — a grasp trial with the Kinova Gen3 in MuJoCo;
* :mod:`actvh.grasping.experiment` — trials on an episode's reconstructions, one row each;
* :mod:`actvh.grasping.figures` — Fig. 9 and its summary.

See docs/grasping.md.
"""
