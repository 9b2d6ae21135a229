"""The decision loop (paper Algorithm 1): one touch episode in the simulator, its steps, the robot's check
that the object stayed where it was, and the same step on a real robot's data. Above the simulator, the
policies and the completion.

``run`` (:func:`run_episode`, :func:`run_episode_from_files`), ``step`` (:func:`run_step`: completion,
reconstruction, variance, the policy's touches), ``object_motion`` (the second look, re-registration),
``next_touch`` (``python -m actvh next-touch``). The names below are exported lazily
(:mod:`actvh.core.lazy`).
"""

from actvh.core.lazy import lazy_exports

__getattr__, __dir__, __all__ = lazy_exports(__name__, {
    "run": ["ObjectNotSeenError", "episode_settings", "run_episode", "run_episode_from_files"],
    "step": ["Camera", "Cloud", "CompletionState", "StepResult", "run_step"],
    "object_motion": ["ObjectFrame", "PosedPlanner", "register"],
    "next_touch": ["InputError", "NextTouch", "next_touch", "next_touch_from_files"],
})
