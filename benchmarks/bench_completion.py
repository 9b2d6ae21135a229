"""Another completion setting on the same clouds: finished episodes' IGR meshes against a recompletion (by hand).

    python benchmarks/bench_completion.py --episodes results/episodes --config config/config.yaml config/fast.yaml
        [--policies actvh,random] [--runs R1,R2] [--rep 0] [--ks 0,1,3,5] [--jobs 2] [--csv out.csv]

An episode's touches depend on its completions, so two completion settings run as whole episodes
differ in where the finger went as well as in how well each cloud is completed. This separates the
second part. The episode's steps are run again on the clouds it had (``cloud_k{k}.ply``, its touch
mask and the finger's free paths of the earlier touches) with :func:`actvh.episode.step.run_step` as the
episode ran them (its seed, settings and grid, each step handed the previous one's state), with the
completion settings of ``--config`` (files merged in order, as ``snakemake --configfile`` merges them). Both
that mesh and the episode's own ``igr_k{k}.ply`` are scored against the true mesh with the config's
``metrics`` settings. Printed: new minus episode per k (Chamfer mm, Jaccard; bootstrap 95 % interval,
Wilcoxon p, how many improved) and the completion's CPU seconds.

``--check`` first recompletes one episode's clouds with the episode's own settings (its
``episode.json`` ``completion`` block) and prints how far those meshes lie from the episode's
(0 when the harness reproduces the episode). One torch thread per job.
"""

from __future__ import annotations

import argparse
import json
import sys
from concurrent.futures import ProcessPoolExecutor
from pathlib import Path

import numpy as np

REPO = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(REPO))


def _settings(config: list[str]) -> dict:
    from actvh.pipeline.config_check import load_config

    return load_config(config)  # merged in order, validated, the schema's defaults filled in


def ensemble_mesh(model, completion, res: int, bounds: float):
    """The mesh of the mean SDF of a completion's chains (each evaluated in its own frame: chain c at
    ``x - sample_offsets_norm[c]``; dense grids), in chain 0's frame; None without a surface."""
    from actvh import igr

    pts = igr.grid_points(res, bounds)
    vols = [model.sdf(z, (pts - o).astype(np.float32)) for z, o in zip(completion.chain_latents,
                                                                     completion.sample_offsets_norm)]
    try:
        return igr.mesh_from_sdf(np.mean(vols, axis=0).reshape(res, res, res), completion.frame, bounds)
    except igr.NoSurfaceError:
        return None


def recompletions(model, settings, ep: Path, ks: list[int], info: dict,
                  ensemble: bool = False) -> dict[int, tuple]:
    """{k: (mesh or None, CPU seconds, ensemble mesh or None)}: the episode's steps 0..max(ks) run again on its
    recorded clouds
    with the completion ``settings`` (:class:`actvh.igr.CompletionSettings`; :func:`actvh.episode.step.run_step`
    without a policy, each step handed the previous one's state, as :func:`actvh.episode.run.run_episode`
    does); the mesh is None when the completion has no surface. CPU seconds: the completion and its grid.
    With ``ensemble`` every step also runs the other chains (as for a policy that reads the variance; chain 0,
    the reconstruction, stays the same) and the ensemble mesh is :func:`ensemble_mesh`'s."""
    from actvh.data import episode_files as files
    from actvh.shape.free_space import FreePaths
    from actvh.episode.step import Camera, Cloud, run_step
    from actvh.shape.touch_cloud import read_cloud

    camera = Camera(info["camera_position_m"], info["view_direction"])
    free = FreePaths.load(ep / files.FREE_SPACE_NPZ) if (ep / files.FREE_SPACE_NPZ).is_file() else None
    with_variance = ensemble or info["policy"] in info["settings"].get("uncertainty_policies", [])
    out, previous = {}, None
    for k in range(max(ks) + 1):
        if not (ep / files.cloud(k)).is_file():
            break
        pts, nrm = read_cloud(ep / files.cloud(k))
        cloud = Cloud(pts, nrm, np.load(ep / files.touch_mask(k)))
        step = run_step(model, cloud, camera, k=k, seed=int(info["seed"]), settings=info["settings"],
                        completion_settings=settings, previous=previous, with_variance=with_variance,
                        free_paths=None if free is None else free.before(k))
        previous = step.state()
        if k in ks:
            res, bounds = int(info["settings"]["resolution"]), float(info["settings"]["bounds"])
            out[k] = (step.mesh, step.cpu_seconds_completion,
                      ensemble_mesh(model, step.completion, res, bounds) if ensemble else None)
    return out


def _one(task: dict) -> list[dict]:
    """Every k of one episode: the episode's IGR mesh and the recompletion, scored."""
    import torch

    from actvh.data import episode_files as files
    from actvh import igr
    from actvh.core import metrics as M
    from actvh.igr.settings import COMPLETION_DEFAULTS
    from actvh.methods import EpisodeInputs, load_mesh

    torch.set_num_threads(1)
    cfg = _settings(task["config"])
    ep = Path(task["episode"])
    info = json.loads((ep / files.EPISODE_JSON).read_text())
    igr_cfg = dict(cfg["igr"])
    if task.get("episode_settings"):  # the episode's record, less what it adds (precision_used, blas_used, grid)
        igr_cfg["completion"] = {**igr_cfg["completion"],
                                 **{k: v for k, v in info["completion"].items() if k in COMPLETION_DEFAULTS}}
    model = igr.load_model(task["model"], igr_cfg)
    truth = EpisodeInputs(ep, cfg.get("metrics"))  # the true mesh and its Chamfer samples, as the evaluation
    rows = []
    settings = igr.CompletionSettings.from_config(igr_cfg)
    ensemble = bool(task.get("ensemble"))
    for k, (mesh, seconds, ens) in recompletions(model, settings, ep, task["ks"], info, ensemble).items():
        row = {"policy": ep.parts[-3], "run": ep.parts[-2], "rep": int(ep.parts[-1]), "k": k, "cpu_s": seconds}
        old = load_mesh(ep / files.igr_mesh(k)) if (ep / files.igr_mesh(k)).is_file() else None
        for name, m in (("new", mesh), ("episode", old)) + ((("ensemble", ens),) if ensemble else ()):
            if m is None:
                row[f"chamfer_{name}"] = row[f"jaccard_{name}"] = np.nan
                continue
            scores = M.evaluate(m, truth.mesh, cfg.get("metrics"), truth.points)
            row[f"chamfer_{name}"], row[f"jaccard_{name}"] = scores["chamfer_mm"], scores["jaccard"]
        if task.get("episode_settings") and mesh is not None and old is not None:
            same = mesh.vertices.shape == old.vertices.shape
            row["max_vertex_offset_mm"] = (float(np.abs(mesh.vertices - old.vertices).max() * 1000) if same
                                           else float("inf"))
        rows.append(row)
    return rows


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--episodes", default=str(REPO / "results/episodes"), help="the episodes folder (policy/run/rep)")
    ap.add_argument("--model", default=str(REPO / "results/igr/model.pt"))
    ap.add_argument("--config", nargs="+", default=[str(REPO / "config/config.yaml")],
                    help="config files, merged in order: the completion settings to try")
    ap.add_argument("--policies", default="actvh,random")
    ap.add_argument("--runs", default=None, help="comma-separated runs (default: every run found)")
    ap.add_argument("--rep", default="0")
    ap.add_argument("--ks", default="0,1,3,5")
    ap.add_argument("--jobs", type=int, default=2)
    ap.add_argument("--check", action="store_true", help="first reproduce one episode with its own settings")
    ap.add_argument("--csv", default=None, help="write the per-(episode, k) rows here")
    ap.add_argument("--ensemble", action="store_true",
                    help="also score the mean SDF of the completion's chains (ensemble_mesh) as column *_ensemble")
    args = ap.parse_args(argv)

    import pandas as pd
    import torch

    from actvh.data import episode_files as files
    from actvh.igr.precision import cpu_flags
    from actvh.analysis.stats import paired_comparison

    ks = [int(k) for k in args.ks.split(",")]
    root = Path(args.episodes)
    eps = []
    for policy in args.policies.split(","):
        runs = args.runs.split(",") if args.runs else sorted(p.name for p in (root / policy).iterdir() if p.is_dir())
        folders = [root / policy / r / args.rep for r in runs]
        eps += [e for e in folders if (e / files.EPISODE_JSON).is_file()]
    if not eps:
        raise SystemExit(f"no finished episodes under {root} for policies {args.policies}, rep {args.rep}")
    cfg = _settings(args.config)
    c = cfg["igr"]["completion"]
    flags = sorted(set(cpu_flags()) & {"amx_bf16", "avx512_bf16"}) or ["no amx_bf16/avx512_bf16"]
    print(f"# CPU: {', '.join(flags)}, torch capability {torch.backends.cpu.get_cpu_capability()}; one torch thread "
          f"per job, {args.jobs} jobs; {len(eps)} episodes x k in {ks}")
    print(f"# new: {' + '.join(args.config)}: {c['steps']}/{c['steps_after_touch']} steps x {c['points_per_step']} "
          f"points, {c['free_space_points_per_step']} free-space points; episode: each episode's own igr_k meshes")
    base = {"model": args.model, "config": args.config, "ks": ks, "ensemble": args.ensemble}
    if args.check:
        rows = _one({**base, "episode": str(eps[0]), "episode_settings": True})
        offs = [r.get("max_vertex_offset_mm", float("nan")) for r in rows]
        print(f"# check on {eps[0]}: the episode's own settings give meshes within {max(offs):.4f} mm of its igr_k "
              f"meshes (k = {ks})", flush=True)
    with ProcessPoolExecutor(args.jobs) as pool:
        rows = [r for rs in pool.map(_one, [{**base, "episode": str(e)} for e in eps]) for r in rs]
    df = pd.DataFrame(rows)
    if args.csv:
        df.to_csv(args.csv, index=False)
    head = f"{'k':>2} {'metric':>10} {'episode':>8} {'new':>8} {'new - episode [95 % CI]':>28} {'p':>8}"
    print(head + "  improved  CPU s new")
    for k in ks:
        d = df[df["k"] == k]
        for metric, lower in (("chamfer", True), ("jaccard", False)):
            a, b = d[f"{metric}_new"].to_numpy(), d[f"{metric}_episode"].to_numpy()
            ok = np.isfinite(a) & np.isfinite(b)
            r = paired_comparison(a[ok], b[ok], lower_is_better=lower)
            print(f"{k:>2} {metric:>10} {b[ok].mean():8.3f} {a[ok].mean():8.3f} {r['mean_diff']:+8.3f} "
                  f"[{r['ci_low']:+.3f}, {r['ci_high']:+.3f}] {r['p_wilcoxon']:8.3g}  {r['wins']:>3} / {r['n']:<3} "
                  f"{d['cpu_s'].median():6.2f}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
