"""Wall time of Act-VH touch steps (completion + uncertainty + choice + touch) at the default config.

Runs one short Act-VH episode (default 2 touches: the first step completes with ``steps``
iterations, the later ones warm-started with ``steps_after_touch``) in the simulator and prints
where each step's time goes. Uses the trained checkpoint when it exists; otherwise an untrained
network of the configured size (the time per step depends on the network's size, not its weights).

    python benchmarks/bench_episode.py                        # config/config.yaml, episodes.threads
    python benchmarks/bench_episode.py --object 004_sugar_box --threads 1 --touches 3
    python benchmarks/bench_episode.py --object 057_racquetball --config config/config.yaml config/fast.yaml

Prints one line per step and a summary; ``--json`` writes the numbers to a file.
"""

from __future__ import annotations

import argparse
import json
import logging
import os
import sys
import tempfile
import time
from pathlib import Path

REPO = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(REPO))


def _config(paths: list[Path]) -> dict:
    """The config files merged in order (a later file's keys update the earlier ones', nested blocks key
    by key, as ``snakemake --configfile A B`` does), validated with the schema's defaults filled in."""
    import yaml
    from snakemake.utils import update_config, validate

    cfg: dict = {}
    for path in paths:
        update_config(cfg, yaml.safe_load(Path(path).read_text()) or {})
    validate(cfg, str(REPO / "workflow/schemas/config.schema.yaml"), set_default=True)
    return cfg


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--config", nargs="+", default=[str(REPO / "config/config.yaml")],
                    help="config files, merged in order (e.g. config/config.yaml config/fast.yaml)")
    ap.add_argument("--object", default="004_sugar_box", help="object of results/dataset (else a 6x8x10 cm box)")
    ap.add_argument("--model", default=str(REPO / "results/igr/model.pt"))
    ap.add_argument("--policy", default="actvh")
    ap.add_argument("--touches", type=int, default=2)
    ap.add_argument("--threads", type=int, default=None, help="torch threads (default episodes.threads)")
    ap.add_argument("--json", default=None, help="write the timings here")
    args = ap.parse_args(argv)

    import torch
    import trimesh

    cfg = _config(args.config)
    if args.threads is None:
        args.threads = int(cfg["episodes"]["threads"])
    torch.set_num_threads(args.threads)
    logging.basicConfig(level=logging.WARNING)
    from actvh import igr, sim
    from actvh.episode.run import run_episode

    if Path(args.model).is_file():
        model, model_src = igr.load_model(args.model, cfg["igr"]), args.model
    else:
        net = igr.build_network(cfg["igr"])
        model = igr.IGRModel(network=net, latents=torch.zeros(1, net.latent_size), blas=cfg["igr"]["blas"],
                             grid=cfg["igr"]["grid"])
        model_src = "untrained network of the configured size"
    mesh_path = REPO / "results/dataset" / args.object / "mesh.ply"
    if mesh_path.is_file():
        mesh, name = trimesh.load(mesh_path, force="mesh", process=False), args.object
    else:
        mesh, name = trimesh.creation.box(extents=(0.06, 0.08, 0.10)), "bench_box"
    t0 = time.perf_counter()
    scene = sim.build_scene(mesh, name, cfg["sim"], cache_dir=REPO / "results/sim" / name if mesh_path.is_file()
                            else None)
    t_scene = time.perf_counter() - t0
    episodes = dict(cfg["episodes"])
    with tempfile.TemporaryDirectory() as tmp:
        info = run_episode(scene, model, args.policy, tmp, run=name, rep=0, touches=args.touches,
                           completion_settings=igr.CompletionSettings.from_config(cfg["igr"]),
                           settings={k: v for k, v in episodes.items() if k not in ("actvh", "random", "gpis")},
                           policy_params=episodes.get(args.policy, {}))
    c = cfg["igr"]["completion"]
    fast, why = igr.precision.bf16_is_fast("cpu")
    print(f"# CPU: {why}; bf16 {'fast' if fast else 'slow'} here")
    rec = info["completion"]
    print(f"# gradient {rec['gradient']}, products {rec['blas_used']} (igr.blas: {cfg['igr']['blas']}), "
          f"SDF grid {rec['grid']}")
    print(f"# {args.policy} steps on {name}: {os.cpu_count()} cores visible, torch threads {args.threads}, "
          f"model: {model_src} (width {cfg['igr']['width']}, depth {cfg['igr']['depth']}, latent "
          f"{cfg['igr']['latent_size']}), completion {c['steps']}/{c['steps_after_touch']} steps x "
          f"{c['points_per_step']} points ({c['free_space_points_per_step']} free-space points once "
          f"the finger has moved), grids {episodes['resolution']}^3; scene built in {t_scene:.1f} s")
    print("wall seconds (CPU seconds of this process in brackets: on a loaded machine the wall time is")
    print("inflated; with one thread, CPU seconds ~ the wall time on an idle core)")
    phases = ("completion", "uncertainty", "policy", "touch")
    print(f"{'k':>2} {'iters':>5} " + " ".join(f"{p:>16}" for p in (*phases, "total")) + "  outcome")
    steps = []
    for st in info["steps"][:-1]:
        k = st["k"]
        row = {"k": k, "iterations": c["steps"] if k == 0 else c["steps_after_touch"], "outcome": st["outcome"],
               "attempts": st["attempts"]}
        for p in phases:
            row[f"{p}_s"], row[f"{p}_cpu_s"] = st[f"seconds_{p}"], st[f"cpu_seconds_{p}"]
        row["total_s"] = sum(row[f"{p}_s"] for p in phases)
        row["total_cpu_s"] = sum(row[f"{p}_cpu_s"] for p in phases)
        steps.append(row)
        cells = " ".join(f"{row[p + '_s']:>7.2f} ({row[p + '_cpu_s']:>6.2f})" for p in (*phases, "total"))
        print(f"{k:>2} {row['iterations']:>5} {cells}  {row['outcome']} ({row['attempts']} attempts)")
    last = info["steps"][-1]
    print(f"final completion (k = {last['k']}): {last['seconds_completion']:.2f} s + grids "
          f"{last['seconds_uncertainty']:.2f} s; episode {info['seconds']:.1f} s")
    if args.json:
        Path(args.json).write_text(json.dumps({"object": name, "threads": args.threads, "model": model_src,
                                               "steps": steps, "episode_s": info["seconds"]}, indent=2))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
