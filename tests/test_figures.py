"""Tests of actvh.analysis.figures: curves and summary numbers, PNG + PDF output, and the figure rules."""

import sys
from pathlib import Path

import numpy as np
import pandas as pd
import pytest
import trimesh

from workflow_utils import run_snakemake
from PIL import Image

from actvh.analysis import figures as F
from actvh.methods import evaluate_episode, get_method

sys.path.insert(0, str(Path(__file__).parent))
from test_methods import make_episode  # noqa: E402

REPO = Path(__file__).resolve().parents[1]


def fake_table(seed=0):
    """Metrics of 2 policies x 2 methods x 2 runs x 2 reps x touches 0..5, one failure."""
    rng = np.random.default_rng(seed)
    rows = []
    for policy, gain in [("actvh", 0.04), ("random", 0.02)]:
        for method, base in [("igr", 0.6), ("hull", 0.5)]:
            for run in ["a", "b@y90"]:
                for rep in ["0", "1"]:
                    for k in range(6):
                        rows.append(dict(policy=policy, run=run, object=run.split("@")[0], rep=rep,
                                         method=method, touches=k, status="ok", reason="",
                                         jaccard=base + gain * k + rng.normal(0, 0.01),
                                         chamfer_mm=20 - 2 * gain * 50 * k + rng.normal(0, 0.5),
                                         seconds=1.0))
    t = pd.DataFrame(rows)
    bad = (t.policy == "random") & (t.method == "hull") & (t.touches == 5) & (t.run == "a") & (t.rep == "0")
    t.loc[bad, ["status", "reason", "jaccard", "chamfer_mm"]] = ["failed", "qhull", np.nan, np.nan]
    return t


def test_touch_curves_match_manual_means():
    t = fake_table()
    c = F.touch_curves(t, max_touches=5)
    assert len(c) == 2 * 2 * 6
    sel = t[(t.policy == "actvh") & (t.method == "igr") & (t.touches == 3)]
    row = c[(c.policy == "actvh") & (c.method == "igr") & (c.touches == 3)].iloc[0]
    assert row.jaccard_mean == pytest.approx(sel.jaccard.mean())
    assert row.chamfer_mm_std == pytest.approx(sel.chamfer_mm.std(ddof=1))
    assert row.jaccard_sem == pytest.approx(sel.jaccard.std(ddof=1) / 2)
    # the failed row is left out of the mean, not counted as zero
    r5 = c[(c.policy == "random") & (c.method == "hull") & (c.touches == 5)].iloc[0]
    assert r5.jaccard_n == 3
    assert len(F.touch_curves(t, max_touches=2).touches.unique()) == 3


def test_summary_table_and_markdown():
    t = fake_table()
    s = F.summary_table(t, touches=(0, 5))
    assert set(s.touches) == {0, 5} and len(s) == 8
    r = s[(s.policy == "random") & (s.method == "hull") & (s.touches == 5)].iloc[0]
    assert (r.n_ok, r.n_not_ok) == (3, 1)
    ok = t[(t.policy == "random") & (t.method == "hull") & (t.touches == 5) & (t.status == "ok")]
    assert r.chamfer_mm_mean == pytest.approx(ok.chamfer_mm.mean())
    md = F.summary_markdown(s)
    assert md.count("\n") == 2 + 8 and "| Act-VH | IGR | 0 |" in md


def _check_outputs(paths):
    png, pdf = paths
    assert png.suffix == ".png" and pdf.suffix == ".pdf"
    assert pdf.read_bytes()[:4] == b"%PDF"
    img = np.asarray(Image.open(png).convert("L"))
    assert img.shape[0] > 200 and img.std() > 5  # not a blank canvas
    return img


def test_plot_touch_curves_writes_png_and_pdf(tmp_path):
    paths = F.plot_touch_curves(fake_table(), tmp_path / "fig5a", 5, "std")
    _check_outputs(paths)
    with pytest.raises(ValueError, match="spread"):
        F.plot_touch_curves(fake_table(), tmp_path / "x", spread="iqr")
    with pytest.raises(ValueError, match="no rows"):
        F.plot_touch_curves(fake_table().assign(status="failed"), tmp_path / "y")


def _series(ax):
    """(colour, line style, x, y, has error bars) of every curve drawn with errorbar on ``ax``."""
    out = []
    for c in ax.containers:
        line = c.lines[0]
        out.append((line.get_color(), line.get_linestyle(), line.get_xdata(), line.get_ydata(), c.has_yerr))
    return out


def test_touch_curves_figure_reads_at_a_glance():
    """A panel per metric; colour = method and line style = policy, each with its own short legend;
    a method equal to another (alpha at 1 m is the hull) drawn beside it, not hidden under it;
    error bars only when a spread is asked for."""
    import matplotlib.colors as mcolors
    import matplotlib.pyplot as plt

    t = fake_table()
    t = pd.concat([t, t[t.method == "hull"].assign(method="alpha")], ignore_index=True)
    fig = F.touch_curves_figure(t, 5, "sem")
    axes = fig.axes
    assert [a.get_ylabel() for a in axes] == ["Jaccard similarity [-]", "Chamfer distance [mm]"]
    assert [[x.get_text() for x in leg.get_texts()] for leg in fig.legends] == [["IGR", "Hull", "Alpha"],
                                                                               ["Act-VH", "random"]]
    colours = F.method_colours(["igr", "hull", "alpha"])
    series = _series(axes[0])
    assert len(series) == 3 * 2 and all(s[4] for s in series)
    by = {(m, style): s for m in colours for s in series
          if mcolors.to_rgba(s[0]) == colours[m] for style in [s[1]] if style in ("-", ":")}
    assert {style for _, style in by} == {"-", ":"}  # solid Act-VH, dotted random
    hull, alpha = by[("hull", "-")], by[("alpha", "-")]
    assert np.allclose(hull[3], alpha[3])  # equal values ...
    assert np.all(alpha[2] - hull[2] > 0.05) and np.allclose(np.round(hull[2]), np.arange(6))  # ... side by side
    assert len({tuple(np.round(c, 3)) for c in colours.values()}) == 3
    # the method legend shows colour and marker, no line (a line there would read as a policy)
    assert all(h.get_linestyle() == "None" and h.get_marker() not in ("", "None")
               for h in fig.legends[0].legend_handles)
    plt.close(fig)
    fig = F.touch_curves_figure(t, 5, "none")
    assert not any(s[4] for s in _series(fig.axes[0]))
    plt.close(fig)


def test_method_colours_do_not_depend_on_the_subset():
    assert F.method_colours(["igr", "hull"])["hull"] == F.method_colours(list(F.METHOD_LABELS))["hull"]
    assert F.method_colours(["hull", "alpha"])["hull"] != F.method_colours(["hull", "alpha"])["alpha"]


@pytest.fixture(scope="module")
def evaluated(tmp_path_factory):
    root = tmp_path_factory.mktemp("fig")
    ep = make_episode(root / "episodes/actvh/box/0", touches=2, igr_fail_k=(1,))
    rec = root / "reconstructions/actvh/box/0"
    for m in ["igr", "hull"]:
        evaluate_episode(ep, get_method(m), rec / m, {"chamfer_samples": 2000})
    return ep, rec


def test_mesh_grid_and_sequence(evaluated, tmp_path):
    ep, rec = evaluated
    touches = F.read_touch_points(ep, 2)
    assert len(touches) == 120  # two discs of 60 points
    mesh, why = F.load_reconstruction(rec / "igr", 1)
    assert mesh is None and "no zero crossing" in why
    rows = [{"run": "box", "episode_dir": ep, "reconstruction_dir": rec}] * 2
    _check_outputs(F.plot_mesh_grid(rows, ["igr", "hull"], tmp_path / "fig6", k=1))
    img = _check_outputs(F.plot_sequence(ep, rec / "igr", tmp_path / "fig7", run="box"))
    # touch points are drawn in green
    rgb = np.asarray(Image.open(tmp_path / "fig7.png").convert("RGB")).astype(int)
    green = (rgb[..., 1] > 150) & (rgb[..., 0] < 120) & (rgb[..., 2] < 120)
    assert green.sum() > 20, img.shape


def test_decimate_limits_faces():
    import trimesh

    s = trimesh.creation.icosphere(5)
    assert len(F.decimate(s, 1000).faces) <= 1100


@pytest.mark.slow
def test_figure_rules_build_every_target(tmp_path):
    work = tmp_path / "work"
    for policy in ["actvh", "random", "actvh_long"]:
        for rep in ["0"]:
            make_episode(work / f"results/episodes/{policy}/box/{rep}", touches=2, igr_fail_k=(1,))
    config = {
        "test_objects": ["box"],
        "touches": 2,  # as the fabricated episodes
        "igr": {"pretrained": "models/igr_default/model.pt"},  # no training objects: the shipped model
        "methods": ["igr", "hull"],
        "metrics": {"chamfer_samples": 2000},
        "policies": ["actvh", "random"],
        "repetitions": 1,
        "long_exploration": {"runs": ["box"], "touches": 2, "repetitions": 1, "folder": "actvh_long"},
        "figures": {"mesh_touches": 2, "curve_touches": 2, "summary_touches": [0, 2]},
        "grasping": {"touches": [0, 2]},
    }
    trimesh.creation.box(extents=(0.1, 0.06, 0.04)).export(work / "box.stl")
    config["custom_objects"] = {"box": "box.stl"}
    # The real workflow; the episodes are given, so only the evaluation and figure rules may run.
    rules = ["reconstruct_episode", "reconstruct_long_episode", "metrics_table", "fig_touch_curves",
             "fig_long_exploration", "summary_table", "fig_meshes", "fig_igr_sequence"]
    targets = [f"results/figures/{n}.{e}" for n in ["fig5a_reconstruction", "fig6_meshes", "fig7_igr_sequence",
                                                    "fig8_long_exploration"] for e in ("png", "pdf")]
    res = run_snakemake(work, config, "--allowed-rules", *rules, "--", *targets,
                        "results/figures/summary.csv", "results/figures/summary.md", timeout=600)
    assert res.returncode == 0, res.stderr[-3000:]
    for name in ["fig5a_reconstruction", "fig6_meshes", "fig7_igr_sequence", "fig8_long_exploration"]:
        _check_outputs([work / f"results/figures/{name}.png", work / f"results/figures/{name}.pdf"])
    summary = pd.read_csv(work / "results/figures/summary.csv")
    assert set(summary.policy) == {"actvh", "random"} and set(summary.touches) == {0, 2}
    table = pd.read_csv(work / "results/metrics.csv")
    assert set(table.policy) == {"actvh", "random", "actvh_long"}
    assert (table[(table.method == "igr") & (table.touches == 1)].status == "failed").all()
