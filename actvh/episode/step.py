"""One step of Algorithm 1, wherever the cloud and the contacts come from.

    complete the cloud with IGR (k = 0: ``steps`` from random latents; k > 0: ``steps_after_touch``,
        from new random latents, or with ``warm_start`` each chain from the previous step's latent)
    reconstruct the mesh; voxelise the shape samples; per-voxel occupancy variance
    the policy ranks the next touches (best first)

:func:`run_step` is that step. The simulated episode (:func:`actvh.episode.run.run_episode`) calls it once per
k with the simulator's camera cloud and contacts; ``python -m actvh next-touch``
(:mod:`actvh.episode.next_touch`) calls it once per invocation with a robot's cloud and contacts from files, so a
replayed episode gives the same touches. What one step hands to the next is a :class:`CompletionState`
(chain latents and frames), which ``next-touch`` keeps in a state file between calls.

The cloud is built the same way by both (:class:`Cloud`): camera points with normals estimated and
oriented towards the camera, then one touch disc per contact (``episodes.touch_disc``), drawn with the
seed ``sub_seed(seed, "disc", k)`` of the step ``k`` whose touch made it.

Units: metres in the world frame (clouds, contacts, targets, meshes); the network's grids are in the
step's normalised frame ``x_norm = (x_m - frame.centre_m) * frame.scale``.
"""

from __future__ import annotations

import json
import time
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Callable

import numpy as np

from actvh.data import episode_files as files
from actvh import igr
from actvh.shape import uncertainty
from actvh.core.frame import NormFrame
from actvh.shape.free_space import free_segment, outside_hull
from actvh.core.metrics import chamfer_mm
from actvh.policies import PolicyState
from actvh.policies.base import LazyCandidates, checked_candidates
from actvh.core.sample import sample_points
from actvh.core.seeds import sub_seed
from actvh.sim.planning import RobotPicture
from actvh.shape.touch_cloud import disc_size, touch_disc, write_cloud

#: format tag of :class:`CompletionState` files
STATE_FORMAT = "actvh-completion-state-1"


def completion_normals(points_m: np.ndarray, normals_m: np.ndarray, touch_mask: np.ndarray,
                       touch_normals: str) -> tuple[np.ndarray, np.ndarray | None]:
    """Normals (n, 3) and per-point normal weights (n,) or None that the completion gets for a cloud.

    points_m, normals_m : (n, 3) the episode's cloud (metres) and its normals (camera points: estimated
    towards the camera; touch points: minus the approach). touch_mask : (n,) bool, touch points.
    touch_normals (``igr.completion.touch_normals``): ``approach`` -- as they are, weight 1 (the paper);
    ``none`` -- weight 0 on touch points (position only); ``estimated`` -- touch points get normals
    estimated on the merged cloud (Open3D, 30 neighbours), oriented to agree with minus the approach.
    """
    mask = np.asarray(touch_mask, dtype=bool)
    if touch_normals == "approach" or not mask.any():
        return normals_m, None
    if touch_normals == "none":
        return normals_m, np.where(mask, 0.0, 1.0)
    if touch_normals == "estimated":
        pts = np.asarray(points_m, dtype=float)
        # orientation is fixed below; any viewpoint keeps Open3D from the slow consistent propagation
        est = igr.estimate_normals(pts, camera_position_m=pts.mean(axis=0) + 10.0, knn=30)
        flip = np.einsum("ij,ij->i", est, normals_m) < 0
        est[flip] = -est[flip]
        out = np.array(normals_m, dtype=float, copy=True)
        out[mask] = est[mask]
        return out, None
    raise ValueError(f"igr.completion.touch_normals must be none, approach or estimated, got {touch_normals!r}")


def jsonable(x):
    """``x`` with numpy arrays and scalars turned into lists and Python numbers, non-finite floats into None."""
    if isinstance(x, dict):
        return {str(k): jsonable(v) for k, v in x.items()}
    if isinstance(x, (list, tuple)):
        return [jsonable(v) for v in x]
    if isinstance(x, np.ndarray):
        return jsonable(x.tolist())
    if isinstance(x, (np.integer,)):
        return int(x)
    if isinstance(x, (np.floating, float)):
        return None if not np.isfinite(x) else float(x)
    if isinstance(x, (np.bool_,)):
        return bool(x)
    return x


@dataclass
class Camera:
    """Where the cloud was seen from. camera_position_m : (3,) metres; view_direction : (3,) unit vector
    from the camera towards the object (the optical axis)."""

    camera_position_m: np.ndarray
    view_direction: np.ndarray

    def __post_init__(self):
        self.camera_position_m = np.asarray(self.camera_position_m, dtype=float).reshape(3)
        self.view_direction = np.asarray(self.view_direction, dtype=float).reshape(3)
        n = np.linalg.norm(self.view_direction)
        if not (np.isfinite(self.camera_position_m).all() and np.isfinite(n) and n > 0):
            raise ValueError(f"camera: position {self.camera_position_m} and view direction {self.view_direction} "
                             "must be finite, the direction non-zero")

    @classmethod
    def towards_cloud(cls, points_m: np.ndarray, camera_position_m: np.ndarray) -> "Camera":
        """The camera at ``camera_position_m`` (3,) looking at the centroid of what it sees, ``points_m``
        (n, 3) metres: the view axis a robot knows (the simulated episodes and ``next-touch`` alike), not
        the true object's centre."""
        pos = np.asarray(camera_position_m, dtype=float).reshape(3)
        v = np.asarray(points_m, dtype=float).reshape(-1, 3).mean(axis=0) - pos
        n = np.linalg.norm(v)
        if not np.isfinite(n) or n < 1e-9:
            raise ValueError(f"camera: the camera position {pos.tolist()} coincides with its cloud's centroid")
        return cls(pos, v / n)


@dataclass
class Cloud:
    """The cloud a step completes: camera points plus touch discs (world frame, metres).

    points_m : (n, 3); normals_m : (n, 3) unit (camera points: estimated towards the camera; touch
    points: minus the approach); touch_mask : (n,) bool, the touch points.
    """

    points_m: np.ndarray
    normals_m: np.ndarray
    touch_mask: np.ndarray

    @classmethod
    def from_camera(cls, points_m: np.ndarray, camera_position_m: np.ndarray) -> "Cloud":
        """A camera cloud (n, 3) metres, normals estimated with Open3D and oriented towards the camera."""
        points = np.asarray(points_m, dtype=float)
        normals = igr.estimate_normals(points, camera_position_m)
        return cls(points, normals, np.zeros(len(points), dtype=bool))

    def with_touch(self, contact_m: np.ndarray, approach: np.ndarray, n_points: int, seed: int,
                   disc: dict) -> "Cloud":
        """This cloud plus the touch disc at ``contact_m`` (3,) metres along ``approach`` (3,): ``n_points``
        points drawn with ``np.random.default_rng(seed)`` (the episode: ``sub_seed(seed, "disc", k)``);
        ``disc`` the ``episodes.touch_disc`` block (radius_m, rings, noise_m)."""
        pts, nrm = touch_disc(contact_m, approach, n_points, np.random.default_rng(seed),
                              radius_m=disc["radius_m"], rings=disc["rings"], noise_m=disc["noise_m"])
        return Cloud(np.vstack([self.points_m, pts]), np.vstack([self.normals_m, nrm]),
                     np.concatenate([self.touch_mask, np.ones(len(pts), dtype=bool)]))


@dataclass
class CompletionState:
    """What step k hands to step k + 1: each chain's final latent and frame.

    k : the step that wrote it. chain_latents : (C, d) float32. chain_centres_m : (C, 3) metres, each
    chain's frame centre. chain_offsets_norm : (C,) each chain's shift along the view axis relative to
    ``frame`` (normalised). frame : the step's :class:`actvh.igr.NormFrame` (chain 0's).
    meta : JSON-serialisable facts for checks (seed, policy, camera points, ...).
    """

    k: int
    chain_latents: np.ndarray
    chain_centres_m: np.ndarray
    chain_offsets_norm: np.ndarray
    frame: Any
    meta: dict = field(default_factory=dict)

    @classmethod
    def from_completion(cls, completion, k: int, meta: dict | None = None) -> "CompletionState":
        return cls(int(k), completion.chain_latents, completion.chain_centres_m, completion.chain_offsets_norm,
                   completion.frame, dict(meta or {}))

    def save(self, path: str | Path) -> None:
        """An npz: ``format``, ``k``, ``chain_latents``, ``chain_centres_m``, ``chain_offsets_norm``,
        ``frame_centre_m``, ``frame_scale``, ``meta`` (JSON text)."""
        np.savez(path, format=STATE_FORMAT, k=self.k, chain_latents=np.asarray(self.chain_latents),
                 chain_centres_m=np.asarray(self.chain_centres_m, dtype=float),
                 chain_offsets_norm=np.asarray(self.chain_offsets_norm, dtype=float),
                 frame_centre_m=np.asarray(self.frame.centre_m, dtype=float), frame_scale=float(self.frame.scale),
                 meta=json.dumps(self.meta))

    @classmethod
    def load(cls, path: str | Path) -> "CompletionState":
        """Read a file written by :meth:`save`; a missing file or key raises naming the file."""
        path = Path(path)
        if not path.is_file():
            raise FileNotFoundError(f"state file {path} does not exist (leave it out on the first call)")
        try:
            with np.load(path, allow_pickle=False) as z:
                if "format" not in z.files or str(z["format"]) != STATE_FORMAT:
                    raise ValueError(f"state file {path} is not a completion state ({STATE_FORMAT})")
                missing = {"k", "chain_latents", "chain_centres_m", "chain_offsets_norm", "frame_centre_m",
                           "frame_scale", "meta"} - set(z.files)
                if missing:
                    raise ValueError(f"state file {path} lacks {sorted(missing)}")
                return cls(int(z["k"]), z["chain_latents"], z["chain_centres_m"], z["chain_offsets_norm"],
                           NormFrame(z["frame_centre_m"], float(z["frame_scale"])), json.loads(str(z["meta"])))
        except (OSError, EOFError) as exc:  # not an npz at all
            raise ValueError(f"state file {path} cannot be read as npz: {exc}") from exc


@dataclass
class StepResult:
    """One step's completion, reconstruction, uncertainty and (when a policy was given) ranked touches.

    completion : :class:`actvh.igr.Completion`; frame : its NormFrame. mesh : trimesh.Trimesh (metres) or
    None with ``failure`` (why there is no surface). occupied : (R, R, R) bool, the reconstruction's
    occupancy; variance : (R, R, R) float, the shape samples' occupancy variance (NaN without
    variance). candidates : a sequence of :class:`actvh.policies.TouchCandidate`, best first (a list, or
    a :class:`actvh.policies.base.LazyCandidates` that checks reachability as it is read); policy_info :
    the policy's diagnostics when ``propose`` returned. Times in seconds (wall and CPU) per phase; ``seconds_trials`` /
    ``cpu_seconds_trials``: the part of the policy's spent in trial completions
    (``PolicyState.trial_touch``, analysis policies only; 0 for every other policy).
    """

    k: int
    completion: Any
    mesh: Any
    failure: str | None
    occupied: np.ndarray
    variance: np.ndarray
    n_samples: int
    seconds_completion: float
    cpu_seconds_completion: float
    seconds_uncertainty: float
    cpu_seconds_uncertainty: float
    candidates: list = field(default_factory=list)
    policy_info: dict = field(default_factory=dict)
    seconds_policy: float = 0.0
    cpu_seconds_policy: float = 0.0
    seconds_trials: float = 0.0
    cpu_seconds_trials: float = 0.0
    picture: Any = None

    @property
    def frame(self):
        return self.completion.frame

    def policy_seconds(self) -> tuple[float, float]:
        """(wall, CPU) seconds of the policy: ``propose`` and what has been read of lazily checked
        candidates since (:class:`actvh.policies.base.LazyCandidates`)."""
        c = self.candidates
        late = (c.read_seconds, c.read_cpu_seconds) if isinstance(c, LazyCandidates) else (0.0, 0.0)
        return self.seconds_policy + late[0], self.cpu_seconds_policy + late[1]

    def policy_counts(self) -> dict:
        """The policy's diagnostics as they stand now: with lazily checked candidates, its counts of what
        has been read so far; else ``policy_info``."""
        c = self.candidates
        return dict(c.info) if isinstance(c, LazyCandidates) and c.info is not None else self.policy_info

    def state(self, meta: dict | None = None) -> CompletionState:
        """The :class:`CompletionState` the next step warm-starts from."""
        return CompletionState.from_completion(self.completion, self.k, meta)

    def write(self, out_dir: Path, cloud: Cloud, bounds: float) -> None:
        """The episode's files of step k (:mod:`actvh.data.episode_files`): the cloud, its touch mask, the IGR
        mesh (or the record of its failure) and the uncertainty grids."""
        k = self.k
        write_cloud(out_dir / files.cloud(k), cloud.points_m, cloud.normals_m)
        np.save(out_dir / files.touch_mask(k), np.asarray(cloud.touch_mask, dtype=bool))
        if self.mesh is not None:
            self.mesh.export(out_dir / files.igr_mesh(k))
        else:
            (out_dir / files.igr_failed(k)).write_text(json.dumps(
                {"k": k, "status": "failed", "reason": self.failure}, indent=2))
        np.savez_compressed(out_dir / files.uncertainty(k), variance=self.variance.astype(np.float32),
                            occupied=self.occupied, centre_m=self.frame.centre_m, scale=self.frame.scale,
                            bounds=bounds, n_samples=self.n_samples)


def completion_seed(cfg: igr.CompletionSettings, seed: int, name: str, k: int) -> int:
    """The seed of step ``k``'s completion (``name`` "complete": the reconstruction's chain, "samples": the
    other chains): ``sub_seed(seed, name, k)``, or with ``common_seed`` step 0's for every step (common
    random numbers: the completions of one episode start from the same latents and draw the same noise,
    so a touch that adds little changes little)."""
    return sub_seed(seed, name, 0 if bool(cfg.common_seed) else int(k))


#: the memo's kind (:mod:`actvh.pipeline.memo`) of the first completion every policy's episode shares
FIRST_COMPLETION = "first_completion"


def _model_digest(model) -> str:
    """sha256 of what a completion reads of ``model``: its weights, latents, training block and how it is
    evaluated (kept on the model: computed once a process)."""
    from actvh.pipeline import memo

    if getattr(model, "_memo_digest", None) is None:
        weights = {name: t.detach().cpu().float().numpy() for name, t in model.network.state_dict().items()}
        model._memo_digest = memo.digest(weights=weights, latents=model.latents.detach().cpu().float().numpy(),
                                         train_config=jsonable(model.train_config), device=str(model.device),
                                         blas=model.blas_used, grid=model.grid)
    return model._memo_digest


def _completion_arrays(c) -> dict:
    """A :class:`actvh.igr.Completion` as named arrays (every field, the info as JSON)."""
    return {"latent": c.latent, "shape_samples": c.shape_samples, "sample_steps": c.sample_steps,
            "frame_centre_m": c.frame.centre_m, "frame_scale": np.float64(c.frame.scale), "losses": c.losses,
            "offset_norm": np.float64(c.offset_norm), "sample_offsets_norm": c.sample_offsets_norm,
            "chain_latents": c.chain_latents, "chain_offsets_norm": c.chain_offsets_norm,
            "chain_centres_m": c.chain_centres_m, "info": json.dumps(jsonable(c.info))}


def _completion_from_arrays(a: dict):
    return igr.Completion(
        latent=a["latent"], shape_samples=a["shape_samples"], sample_steps=a["sample_steps"],
        frame=NormFrame(a["frame_centre_m"], float(a["frame_scale"])), losses=a["losses"],
        offset_norm=float(a["offset_norm"]), sample_offsets_norm=a["sample_offsets_norm"],
        chain_latents=a["chain_latents"], chain_offsets_norm=a["chain_offsets_norm"],
        chain_centres_m=a["chain_centres_m"], info=json.loads(str(a["info"])))


def first_completion(model, cfg: igr.CompletionSettings, obs: igr.Observation, seed: int, memo=None):
    """The reconstruction's chain of step 0 (``cfg.chains`` 1, a fresh start, no free paths), which every
    policy's episode of one (run, repetition) computes alike: from ``memo`` (:class:`actvh.pipeline.memo.Memo`)
    when an episode on this kind of machine has computed it from the same model, cloud, settings, seed and
    completion code, else computed (and kept there)."""
    from actvh import core
    from actvh.pipeline import memo as memo_mod

    def compute():
        return igr.complete(model, obs, cfg, start=igr.Start(), free=None, seed=seed)

    if not memo:
        return compute()

    def array(a, dtype=None):
        return None if a is None else np.asarray(a, dtype=dtype)

    key = memo_mod.digest(model=_model_digest(model), settings=jsonable(cfg.__dict__), seed=int(seed),
                          points=array(obs.points_m), normals=array(obs.normals_m), weights=array(obs.normal_weights),
                          view=array(obs.view_direction, float), camera=array(obs.camera_position_m, float),
                          code=memo_mod.source_digest(igr, core), machine=memo_mod.machine())
    kept = memo.load(FIRST_COMPLETION, key)
    if kept is not None:
        return _completion_from_arrays(kept)
    completion = compute()
    memo.save(FIRST_COMPLETION, key, _completion_arrays(completion))
    return completion


def _complete(model, cfg: igr.CompletionSettings, obs: igr.Observation, start: igr.Start,
              free: igr.FreeSegments | None, with_variance: bool, seed: int, k: int, memo=None):
    """The step's completion: the reconstruction's chain alone, then (``with_variance`` and ``shape_samples:
    chains`` with C > 1) the other C - 1 chains in a completion of their own, seeded
    ``sub_seed(seed, "samples", k)``, merged into one :class:`actvh.igr.Completion` (chain 0 the
    reconstruction). So the reconstruction is the same whether or not the policy asks for shape samples:
    the episodes of one (run, repetition) start from the same first completion, whatever their policy.
    ``start``'s per-chain rows (warm latents, shifts, centres) go to the chains they belong to."""
    n_chains = max(1, int(cfg.chains)) if cfg.shape_samples == "chains" else 1
    split = with_variance and n_chains > 1

    def rows_of(a, rows: slice):
        return None if a is None else np.asarray(a)[rows]

    def run(rows: slice, chains: int, chain_seed: int):
        part = igr.Start(latents=rows_of(start.latents, rows), frame=start.frame,
                         offsets_norm=rows_of(start.offsets_norm, rows), centres_m=rows_of(start.centres_m, rows))
        fresh = all(a is None for a in (part.latents, part.frame, part.offsets_norm, part.centres_m))
        if memo and k == 0 and chains == 1 and free is None and fresh:  # the step every policy shares
            return first_completion(model, cfg.replace(chains=1), obs, chain_seed, memo)
        return igr.complete(model, obs, cfg.replace(chains=chains), start=part, free=free, seed=chain_seed)

    if not split:
        return run(slice(None), n_chains if with_variance else 1, completion_seed(cfg, seed, "complete", k))
    main = run(slice(0, 1), 1, completion_seed(cfg, seed, "complete", k))
    extra = run(slice(1, None), n_chains - 1, completion_seed(cfg, seed, "samples", k))
    frame = main.frame
    axis = np.zeros(3) if obs.view_direction is None else \
        np.asarray(obs.view_direction, float) / np.linalg.norm(obs.view_direction)
    # each extra chain's frame centre relative to the reconstruction's, normalised (as complete() gives them)
    rel = (np.asarray(extra.chain_centres_m) - frame.centre_m[None]) * float(frame.scale)
    latents = np.vstack([main.chain_latents, extra.chain_latents]).astype(np.float32)
    main.shape_samples = latents.copy()
    main.sample_steps = np.concatenate([main.sample_steps[-1:], extra.sample_steps]).astype(int)
    main.sample_offsets_norm = np.vstack([np.zeros((1, 3)), rel])
    main.chain_latents = latents
    main.chain_offsets_norm = np.concatenate([[0.0], rel @ axis])
    main.chain_centres_m = np.vstack([main.chain_centres_m, extra.chain_centres_m])
    main.info = {**main.info, "chains": n_chains, "sample_chains_seed": "samples"}
    return main


def run_step(model, cloud: Cloud, camera: Camera, *, k: int, seed: int, settings: dict,
             completion_settings: igr.CompletionSettings, previous: CompletionState | None = None,
             with_variance: bool = True, policy=None, contacts_m: np.ndarray | None = None, free_paths=None,
             reachable: Callable[[np.ndarray, np.ndarray], bool] | None = None, planner=None,
             ground_truth_mesh_m=None, memo=None) -> StepResult:
    """One step of Algorithm 1 (see the module docstring).

    Parameters
    ----------
    model : :class:`actvh.igr.IGRModel` (the weights and how to evaluate them).
    cloud : the current :class:`Cloud`; camera : the :class:`Camera` it was seen from.
    k : the step (touch steps so far): k = 0 completes from random latents with ``steps``, k > 0
        with ``steps_after_touch``, from new random latents (``warm_start: false``) or warm-started
        from ``previous``.
    seed : the episode's seed (:func:`actvh.core.seeds.episode_seed`); the completion draws with
        ``sub_seed(seed, "complete", k)`` (its extra shape-sample chains with ``sub_seed(seed, "samples",
        k)``; with ``common_seed`` step 0's, :func:`completion_seed`), the policy with ``sub_seed(seed,
        "policy", k)``.
    settings : the resolved ``episodes:`` block (:func:`actvh.episode.run.episode_settings`): resolution, bounds.
    completion_settings : :class:`actvh.igr.CompletionSettings` (``igr.completion``), built once by the caller.
    previous : the previous step's :class:`CompletionState` (None at k = 0).
    with_variance : run the extra chains and their grids (the policy looks at the variance).
    policy : an :class:`actvh.policies.Policy`, or None to stop after the uncertainty (the last step).
    contacts_m : (t, 3) metres, the contacts added to the cloud so far (the policy keeps away from them).
    free_paths : :class:`actvh.shape.free_space.FreePaths` of earlier attempts, or None: the completion uses them
        with ``igr.completion.free_space``, the policies with their ``exclude_free_space``.
    reachable : ``(target_m, approach) -> bool`` or None (everything reachable), e.g. a workspace box.
    planner : the robot's own touch planner (:class:`actvh.sim.planning.TouchPlanner`: its kinematics and
        the table) or None: a touch is reachable when it plans against this step's
        :class:`actvh.sim.planning.RobotPicture` (the cloud and the reconstruction's occupied voxels), never
        the true object. The picture is kept in ``StepResult.picture`` for the touch's execution.
    ground_truth_mesh_m : the true object (trimesh, world metres), handed only to a policy with
        ``uses_ground_truth`` (the analysis policy ``oracle``); never to any other.
    memo : an :class:`actvh.pipeline.memo.Memo` or None: step 0's reconstruction chain, the same for every
        policy, is read from it when kept there (:func:`first_completion`); the same bits either way.
    """
    res, bounds = int(settings["resolution"]), float(settings["bounds"])
    cfg = completion_settings
    if k > 0 and previous is None:
        raise ValueError(f"step k = {k}: a step after a touch needs the previous step's completion state")
    t0, c0 = time.perf_counter(), time.process_time()
    steps = cfg.steps if k == 0 else cfg.steps_after_touch
    obs, start, free = _completion_inputs(cfg, cloud, camera, k, previous, free_paths)
    all_chains = with_variance or cfg.reconstruction == "mean"
    completion = _complete(model, cfg.replace(steps=int(steps)), obs, start, free, all_chains, seed, k, memo)
    mesh, failure = None, None
    vol, chain_grids = _reconstruction_sdf(model, cfg, completion, res, bounds)  # fp32: the mesh and its occupancy
    try:
        mesh = igr.mesh_from_sdf(vol, completion.frame, bounds)
    except igr.NoSurfaceError as exc:
        failure = str(exc)
    seconds_completion = time.perf_counter() - t0
    cpu_seconds_completion = time.process_time() - c0

    t0, c0 = time.perf_counter(), time.process_time()
    occupied = vol < 0
    variance, n_samples = _variance(model, completion, occupied, with_variance, res, bounds, chain_grids)
    out = StepResult(k=int(k), completion=completion, mesh=mesh, failure=failure, occupied=occupied,
                     variance=variance, n_samples=n_samples, seconds_completion=seconds_completion,
                     cpu_seconds_completion=cpu_seconds_completion,
                     seconds_uncertainty=time.perf_counter() - t0, cpu_seconds_uncertainty=time.process_time() - c0)
    if policy is not None:
        _decide(out, model, cfg, cloud, camera, policy, k=k, seed=seed, settings=settings,
                with_variance=with_variance, contacts_m=contacts_m, free_paths=free_paths, reachable=reachable,
                planner=planner, ground_truth_mesh_m=ground_truth_mesh_m)
    return out


def _completion_inputs(cfg: igr.CompletionSettings, cloud: Cloud, camera: Camera, k: int,
                       previous: CompletionState | None, free_paths):
    """(observation, start, free segments) of step k's completion: the cloud with the normals and weights of
    ``touch_normals``; the previous frame kept or a new one (``refit_frame``), with the previous latents
    under ``warm_start``; the free paths in ``free_space_region``."""
    warm = k > 0 and bool(cfg.warm_start)  # false: each step after a touch starts from fresh latents
    normals_c, weights = completion_normals(cloud.points_m, cloud.normals_m, cloud.touch_mask, cfg.touch_normals)
    obs = igr.Observation(cloud.points_m, normals_c, normal_weights=weights, view_direction=camera.view_direction,
                          camera_position_m=camera.camera_position_m)
    refit = k == 0 or refits_frame(cfg.refit_frame, previous.frame, cloud)
    latents = previous.chain_latents if previous is not None and warm else None
    if refit:
        start = igr.Start(latents=latents, centres_m=previous.chain_centres_m if latents is not None else None)
    else:
        start = igr.Start(latents=latents, frame=previous.frame, offsets_norm=previous.chain_offsets_norm)
    free = None
    if free_paths is not None and len(free_paths):
        free = igr.FreeSegments(completion_segments(cfg, free_paths.segments_m, cloud), free_paths.radius_m)
    return obs, start, free


def chain_offsets(completion) -> np.ndarray:
    """(C, 3) each chain's frame centre relative to the completion's frame (chain 0's), normalised: chain c
    is evaluated at ``x_norm - offset[c]`` (chain 0 at zero)."""
    frame = completion.frame
    return (np.asarray(completion.chain_centres_m, float) - frame.centre_m[None]) * float(frame.scale)


def _reconstruction_sdf(model, cfg: igr.CompletionSettings, completion, res: int,
                        bounds: float) -> tuple[np.ndarray, np.ndarray | None]:
    """(the reconstruction's SDF grid (R, R, R) float32, the chains' grids (C, R, R, R) or None).

    ``igr.completion.reconstruction``: ``chain`` -- chain 0's grid by ``igr.grid`` (:func:`actvh.igr.sdf_grid`),
    no chain grids; ``mean`` -- the mean of every chain's SDF, each in its own frame (:func:`chain_offsets`), by
    ``igr.grid`` (:func:`actvh.igr.mean_sdf_grid`: ``dense`` also gives the chains' grids)."""
    if cfg.reconstruction == "chain":
        return igr.sdf_grid(model, completion.latent, res, bounds), None
    if cfg.reconstruction != "mean":
        raise ValueError(f"igr.completion.reconstruction: {cfg.reconstruction!r} is not one of chain, mean")
    return igr.mean_sdf_grid(model, completion.chain_latents, chain_offsets(completion), res, bounds)


def _variance(model, completion, occupied: np.ndarray, with_variance: bool, res: int,
              bounds: float, chain_grids: np.ndarray | None = None) -> tuple[np.ndarray, int]:
    """(the shape samples' occupancy variance on the grid, the number of samples); without variance, NaN
    and 0. A sample equal to the reconstruction's latent in its frame reuses its grid, ``occupied``; with
    ``chain_grids`` (the chains' SDF grids of ``reconstruction: mean``) and chain shape samples, their signs
    are the samples' occupancy."""
    samples = completion.shape_samples
    offsets = completion.sample_offsets_norm
    if len(samples) == 0:
        samples, offsets = completion.latent[None], np.zeros((1, 3))
    if not with_variance:  # a policy that does not look at the variance (episodes.uncertainty_policies)
        samples, offsets = samples[:0], offsets[:0]
    elif chain_grids is not None and np.array_equal(samples, completion.chain_latents):
        return uncertainty.occupancy_variance(chain_grids < 0), len(samples)
    same = [bool(np.array_equal(z, completion.latent) and not np.any(o)) for z, o in zip(samples, offsets)]
    others = [i for i, s_ in enumerate(same) if not s_]
    grids = (igr.occupancy_grids(model, samples[others], res, bounds, offsets_norm=offsets[others]) if others
             else np.zeros((0,) + occupied.shape, dtype=bool))
    if len(others) < len(samples):
        grids = np.concatenate([grids, np.repeat(occupied[None], len(samples) - len(others), axis=0)])
    variance = (uncertainty.occupancy_variance(grids) if len(grids)
                else np.full(occupied.shape, np.nan, dtype=np.float32))
    return variance, len(samples)


def _decide(out: StepResult, model, cfg: igr.CompletionSettings, cloud: Cloud, camera: Camera, policy, *, k: int,
            seed: int, settings: dict, with_variance: bool, contacts_m, free_paths, reachable, planner,
            ground_truth_mesh_m) -> None:
    """The policy's part of the step, into ``out``: its ranked candidates, info and seconds (the oracle's
    trial completions apart), and the robot's picture when a planner checks reachability."""
    t0, c0 = time.perf_counter(), time.process_time()
    bounds = float(settings["bounds"])
    contacts = np.zeros((0, 3)) if contacts_m is None else np.asarray(contacts_m, dtype=float).reshape(-1, 3)
    check = reachable
    if planner is not None:
        out.picture = RobotPicture.from_grid(cloud.points_m, out.occupied, out.frame, bounds)
        check = _and_reachable(reachable, planner, out.picture)
    truth = None
    if getattr(policy, "uses_ground_truth", False):
        if ground_truth_mesh_m is None:
            raise ValueError(f"policy {policy.name} reads the true mesh (an analysis policy); only a simulated "
                             "episode can give it")
        truth = ground_truth_mesh_m
    trial = None if truth is None else _trial_touch(model, cfg, cloud, camera, out.completion, truth, k=k, seed=seed,
                                                     settings=settings, free_paths=free_paths, planner=planner)
    state = PolicyState(
        k=len(contacts), points_m=cloud.points_m, normals_m=cloud.normals_m, touch_mask=cloud.touch_mask,
        camera_position_m=np.asarray(camera.camera_position_m, float),
        view_direction=np.asarray(camera.view_direction, float), frame=out.frame, bounds=bounds,
        mesh_m=out.mesh, occupied=out.occupied, variance=out.variance if with_variance else None,
        touches_m=contacts, reachable=check, free_paths=free_paths, ground_truth_mesh_m=truth,
        trial_touch=trial)
    # checked where they leave the policy, whatever class it is: finite targets, approaches and scores
    out.candidates, _ = checked_candidates(getattr(policy, "name", type(policy).__name__),
                                           policy.propose(state, np.random.default_rng(sub_seed(seed, "policy", k))))
    out.policy_info = dict(policy.last_info)
    out.seconds_policy = time.perf_counter() - t0
    out.cpu_seconds_policy = time.process_time() - c0
    if isinstance(out.candidates, LazyCandidates):  # what is read from here on is timed by the candidates
        out.candidates.mark()
    if trial is not None:
        out.seconds_trials, out.cpu_seconds_trials = trial.seconds, trial.cpu_seconds


def refits_frame(setting, frame, cloud: Cloud) -> bool:
    """Whether a completion after a touch re-estimates its normalised frame (``igr.completion.refit_frame``)
    rather than keep ``frame``, the previous completion's: ``True`` always, ``False`` never, ``"outside"``
    when a touch point of ``cloud`` (its ``touch_mask``) lies outside that frame's cube [-1, 1]^3, i.e.
    beyond the extent the kept frame was made for."""
    if setting == "outside":
        touched = np.asarray(cloud.points_m, float)[np.asarray(cloud.touch_mask, bool)]
        return bool(len(touched)) and bool((np.abs(frame.to_norm(touched)) > 1.0).any())
    if isinstance(setting, bool):
        return setting
    raise ValueError(f"igr.completion.refit_frame: {setting!r} is none of true, false, 'outside'")


def completion_segments(cfg: igr.CompletionSettings, segments_m: np.ndarray, cloud: Cloud) -> np.ndarray:
    """The free paths (m, 2, 3) metres the completion's hinge uses under ``igr.completion``
    ``free_space_region``: ``all`` of them, or (``outside_camera_hull``) their parts outside the convex
    hull of the cloud's camera points (:func:`actvh.shape.free_space.outside_hull`)."""
    region = cfg.free_space_region
    if region == "all":
        return segments_m
    if region == "outside_camera_hull":
        return outside_hull(segments_m, cloud.points_m[~np.asarray(cloud.touch_mask, bool)])
    raise ValueError(f"igr.completion.free_space_region: {region!r} is not one of all, outside_camera_hull")


def _and_reachable(reachable, planner, picture):
    """``(target_m, approach) -> bool``: ``reachable`` (None: true) and the planner's check against ``picture``."""

    def check(target_m, approach) -> bool:
        if reachable is not None and not reachable(target_m, approach):
            return False
        return bool(planner.reachable(target_m, approach, picture))

    return check


def _trial_touch(model, cfg: igr.CompletionSettings, cloud: Cloud, camera: Camera, completion, truth, *, k: int,
                 seed: int, settings: dict, free_paths, planner=None, chamfer_samples: int = 10000):
    """``(target_m, approach) -> Chamfer mm``: the next step's completion (k + 1: ``steps_after_touch``, its
    seed, one chain, warm-started from this step's as the episode would) of this cloud plus a touch disc at
    ``target_m`` along ``approach``, scored against the true mesh ``truth``. For analysis policies only
    (``uses_ground_truth``): it reads the true mesh. The free paths are this step's plus the trial touch's
    own, from its start pose (``sim.touch.start_offset_m`` before the target: the planner's, else 5 cm)
    to the target, as the next step's completion would have them."""
    res, bounds = int(settings["resolution"]), float(settings["bounds"])
    disc = settings["touch_disc"]
    n_disc = disc_size(int((~np.asarray(cloud.touch_mask, bool)).sum()), disc["fraction"], disc["rings"] + 1)
    truth_points = sample_points(truth, chamfer_samples, 1)
    trial_cfg = cfg.replace(steps=int(cfg.steps_after_touch), chains=1)
    state = CompletionState.from_completion(completion, k)  # what step k + 1 would start from
    start_offset_m = 0.05 if planner is None else float(planner.config["touch"]["start_offset_m"])

    def trial(target_m, approach) -> float:
        t0, c0 = time.perf_counter(), time.process_time()
        try:
            return _trial(target_m, approach)
        finally:
            trial.seconds += time.perf_counter() - t0
            trial.cpu_seconds += time.process_time() - c0

    def _trial(target_m, approach) -> float:
        target, a = np.asarray(target_m, float), np.asarray(approach, float) / np.linalg.norm(approach)
        c = cloud.with_touch(target, a, n_disc, sub_seed(seed, "disc", k), disc)
        paths = None if free_paths is None else free_paths.add(
            free_segment(target - start_offset_m * a, target, a, free_paths.radius_m), k, 0, True)
        obs, start, free = _completion_inputs(cfg, c, camera, k + 1, state, paths)  # as step k + 1 would
        done = igr.complete(model, obs, trial_cfg, start=start, free=free,
                            seed=completion_seed(cfg, seed, "complete", k + 1))
        try:
            mesh = igr.mesh_from_sdf(igr.sdf_grid(model, done.latent, res, bounds), done.frame, bounds)
        except igr.NoSurfaceError:
            return float("inf")
        return float(chamfer_mm(mesh, truth, chamfer_samples, seed=0, gt_points=truth_points))

    trial.seconds = trial.cpu_seconds = 0.0  # what the trials took, summed (wall, CPU)
    return trial
