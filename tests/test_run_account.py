"""actvh.analysis.run_account: where a run's time went, from a results/ tree written the way the workflow writes it."""
import json

import pandas as pd
import pytest

from actvh.analysis.run_account import (TRIALS_PHASE, cost_by_touches, cost_markdown, cost_tables, phase_account,
                                         policy_costs, read_benchmarks)

BENCH_HEAD = "s\th:m:s\tmax_rss\tmax_vms\tmax_uss\tmax_pss\tio_in\tio_out\tmean_load\tcpu_time\n"


def _bench(path, wall, cpu, rss=100.0):
    path.parent.mkdir(parents=True, exist_ok=True)
    path.write_text(BENCH_HEAD + f"{wall}\t0:00:00\t{rss}\t0\t0\t0\t0\t0\t0\t{cpu}\n")


def _episode(results, policy, run, rep, phases, process_cpu, wall):
    ep = results / "episodes" / policy / run / rep
    ep.mkdir(parents=True)
    steps = [{"k": k, **{f"cpu_seconds_{p}": v for p, v in phases.items()}} for k in range(2)]
    (ep / "episode.json").write_text(json.dumps({"steps": steps, "cpu_seconds_process": process_cpu}))
    _bench(results / "benchmarks" / "episodes" / policy / run / f"{rep}.tsv", wall, process_cpu - 1)


@pytest.fixture
def results(tmp_path):
    r = tmp_path / "results"
    _episode(r, "actvh", "box", "0", {"completion": 3.0, "uncertainty": 0.5, "policy": 1.0, "touch": 0.5}, 20.0, 30.0)
    # the oracle's policy time holds its trial completions (30 of its 40 s a step)
    _episode(r, "oracle", "box", "0", {"completion": 3.0, "uncertainty": 0.0, "policy": 40.0, "touch": 0.5,
                                       "trials": 30.0}, 95.0, 110.0)
    # the evaluation of actvh/box/0: two methods' reconstruction seconds, the process CPU in its log
    for method, secs in (("igr", [0.1, 0.2]), ("hull", [1.0, 1.5])):
        m = r / "reconstructions" / "actvh" / "box" / "0" / method
        m.mkdir(parents=True)
        pd.DataFrame({"touches": [0, 1], "seconds": secs}).to_csv(m / "metrics.csv", index=False)
    log = r / "logs" / "reconstructions" / "actvh" / "box" / "0.log"
    log.parent.mkdir(parents=True)
    log.write_text("2026-12-21 INFO actvh: process CPU 10.80 s (start-up, reconstructions, metrics, files)\n")
    _bench(r / "benchmarks" / "reconstructions" / "actvh" / "box" / "0.tsv", 12.0, 10.0)
    _bench(r / "benchmarks" / "train_igr.tsv", 400.0, 700.0, rss=900.0)
    _bench(r / "benchmarks" / "dataset" / "box.prepare.tsv", 2.0, 1.5)
    return r


def test_phases_add_up_to_each_job_s_own_cpu(results):
    p = phase_account(results)
    # two steps per episode: 2 x the step's phases; the rest of the job is the process CPU minus them
    assert p.loc[("episodes", "completion"), "cpu_s"] == pytest.approx(2 * 3.0 + 2 * 3.0)
    # the oracle's trial completions are a phase of their own, out of its policy time
    assert p.loc[("episodes", "policy"), "cpu_s"] == pytest.approx(2 * 1.0 + 2 * (40.0 - 30.0))
    assert p.loc[("episodes", TRIALS_PHASE), "cpu_s"] == pytest.approx(2 * 30.0)
    assert p.loc[("episodes", "start-up, scene, camera, files"), "cpu_s"] == pytest.approx((20 - 10) + (95 - 87))
    assert p.loc[("evaluation", "reconstruction: hull"), "cpu_s"] == pytest.approx(2.5)
    assert p.loc[("evaluation", "Chamfer, Jaccard, start-up, files"), "cpu_s"] == pytest.approx(10.8 - 2.8)
    assert p.loc[("other", "train_igr"), "cpu_s"] == pytest.approx(700.0)
    assert p.loc[("other", "prepare_object"), "cpu_s"] == pytest.approx(1.5)
    assert p.share.sum() == pytest.approx(1.0)


def test_policy_costs_and_rules(results):
    c = policy_costs(results)
    assert c.loc["oracle", "median_cpu_s"] == 95.0 and c.loc["actvh", "median_wall_s"] == 30.0
    rules = read_benchmarks(results).groupby("rule").size().to_dict()
    assert rules == {"episode": 2, "reconstruct_episode": 1, "train_igr": 1, "prepare_object": 1}


def test_the_cost_page_leads_with_the_completions_share(results):
    md = cost_markdown(cost_tables(results), "avx512f")
    total = 12 + 1 + 82 + 2 + 18 + 2.8 + 8.0 + 700 + 1.5  # completion, uncertainty, policy, touch, rest, ...
    first = md.splitlines()[2]
    assert first.startswith(f"Completions: 12 CPU s of {total:.0f} ({12 / total:.1%})") and "avx512f" in first
    assert f"with the oracle's trial completions 72 CPU s ({72 / total:.1%})" in first
    assert "| oracle | 1 | 110.0 |" in md and "| train_igr | 1 | 400.0 |" in md


def test_no_benchmarks_is_a_clear_error(tmp_path):
    with pytest.raises(FileNotFoundError, match="no benchmark files"):
        read_benchmarks(tmp_path / "results")


def test_the_default_target_ends_with_the_cost_table(tmp_path):
    """`snakemake` (rule all) plans rule run_cost once, after everything else: its inputs are every
    other default target."""
    import trimesh
    from workflow_utils import planned_jobs, run_snakemake

    trimesh.creation.box(extents=(0.06, 0.08, 0.10)).export(tmp_path / "box.stl")
    config = {"custom_objects": {"box": "box.stl"}, "test_objects": ["box"], "policies": ["actvh", "random"],
              "repetitions": 1, "methods": ["igr", "hull"], "long_exploration": {"runs": []},
              "igr": {"pretrained": "models/igr_default/model.pt"}, "grasping": {"objects": ["box"], "repetitions": 1}}
    res = run_snakemake(tmp_path, config, "-n", timeout=300)
    assert res.returncode == 0, res.stderr[-3000:]
    jobs = planned_jobs(res.stdout)
    assert jobs["run_cost"] == 1 and jobs["episode"] == 2 and jobs["grasp_episode"] >= 1, jobs
    block = res.stdout[res.stdout.index("rule run_cost:"):].split("\n\n")[0]
    for needed in ("results/metrics.csv", "results/grasping.csv", "results/episodes/random/box/0/episode.json"):
        assert needed in block, (needed, block)


def test_cost_by_touches_sums_the_first_steps_of_the_long_explorations(tmp_path):
    """An episode of n touches costs its steps k < n and the completion after the n-th touch; the steps are
    binned by the touches before them, and a run without long explorations is a clear error."""
    results = tmp_path / "results"
    with pytest.raises(FileNotFoundError, match="no long-exploration episodes"):
        cost_by_touches(results)
    ep = results / "episodes" / "actvh_long" / "box" / "0"
    ep.mkdir(parents=True)
    # step k: completion 3 + k/10 s, policy 2 s, touch 0.5 s; the record after the last touch only completes
    steps = [{"k": k, "points": 1000 + 100 * k, "seconds_touch": 1.0, "cpu_seconds_completion": 3.0 + k / 10,
              "cpu_seconds_uncertainty": 0.0, "cpu_seconds_policy": 2.0, "cpu_seconds_touch": 0.5}
             for k in range(20)] + [{"k": 20, "cpu_seconds_completion": 4.0, "cpu_seconds_uncertainty": 0.0}]
    (ep / "episode.json").write_text(json.dumps({"steps": steps}))
    by_k, by_n = cost_by_touches(results, touches=(5, 20, 50))
    assert list(by_k.index) == ["0", "1-4", "5-19"] and list(by_k.steps) == [1, 4, 15]
    assert by_k.loc["1-4", "completion_cpu_s"] == pytest.approx(3.25) and by_k.loc["5-19", "n_points"] == 2200
    five = sum(3.0 + k / 10 + 2.5 for k in range(5)) + (3.0 + 0.5)  # the 5th record's completion
    assert by_n.loc[("box", 0, 5), "cpu_s"] == pytest.approx(five)
    assert by_n.loc[("box", 0, 20), "cpu_s"] == pytest.approx(sum(3.0 + k / 10 + 2.5 for k in range(20)) + 4.0)
    assert ("box", 0, 50) not in by_n.index  # beyond the episode's touches
