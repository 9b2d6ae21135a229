"""The paper's figures and the summary table, from ``results/metrics.csv`` and the reconstructions.

* Fig. 5a -- :func:`plot_touch_curves`: mean Jaccard and mean Chamfer distance against the number
  of touches, a panel per metric, colour and marker per method, line style per policy (solid
  Act-VH, dotted random, dashed GPIS), thin error bars for the spread (standard error or std
  across runs and repetitions, or none).
* Fig. 6 -- :func:`plot_mesh_grid`: the reconstructions of every method after k touches for a few
  objects, touch points in green, the true mesh beside them.
* Fig. 7 -- :func:`plot_sequence`: the IGR reconstruction after each touch for one object.
* Fig. 8 -- :func:`plot_touch_curves` on the long (50-touch) exploration.
* :func:`summary_table`: the numbers behind Fig. 5a after 0 and 5 touches (CSV and Markdown).

Only rows with status ``ok`` enter means; the count of the others is reported in the summary.
Every figure is written as PNG and PDF (:func:`save_figure`).
"""

from __future__ import annotations

from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
import pandas as pd  # noqa: E402
import trimesh  # noqa: E402
from mpl_toolkits.mplot3d.art3d import Poly3DCollection  # noqa: E402

from actvh.data import episode_files as files  # noqa: E402
from actvh.methods import episode_ks, load_mesh, read_cloud  # noqa: E402

POLICY_STYLES = {"actvh": "-", "random": ":", "gpis": "--", "actvh_paper": "-.", "random_free": (0, (1, 1)),
                 "oracle": (0, (5, 1))}
POLICY_LABELS = {"actvh": "Act-VH", "random": "random", "gpis": "GPIS", "actvh_paper": "Act-VH (paper's rule)",
                 "random_free": "random, swept space skipped", "oracle": "oracle (reads the true mesh)"}
METHOD_LABELS = {"igr": "IGR", "bpa": "BPA", "poisson": "Poisson", "hull": "Hull", "alpha": "Alpha",
                 "gpis": "GPIS"}
METRICS = [("jaccard", "Jaccard similarity [-]"), ("chamfer_mm", "Chamfer distance [mm]")]


def method_colours(methods) -> dict:
    """A fixed colour per method, the same in every figure whatever subset it shows (the paper's
    methods first, then the others in name order); no green, the touches' colour."""
    palette = ["tab:blue", "tab:orange", "tab:purple", "tab:red", "0.3", "tab:cyan", "tab:pink",
               "tab:brown", "tab:olive"]  # alpha in dark grey, apart from the hull's red
    known = list(METHOD_LABELS)
    others = sorted(set(methods) - set(known))
    index = {m: i for i, m in enumerate(known)} | {m: len(known) + i for i, m in enumerate(others)}
    return {m: matplotlib.colors.to_rgba(palette[index[m] % len(palette)]) for m in methods}


def save_figure(fig, out_base: str | Path) -> list[Path]:
    """Write ``<out_base>.png`` (150 dpi) and ``<out_base>.pdf``; close the figure; return both paths."""
    out_base = Path(out_base)
    out_base.parent.mkdir(parents=True, exist_ok=True)
    paths = [out_base.with_suffix(".png"), out_base.with_suffix(".pdf")]
    fig.savefig(paths[0], dpi=150, bbox_inches="tight")
    fig.savefig(paths[1], bbox_inches="tight")
    plt.close(fig)
    return paths


# --------------------------------------------------------------------------- curves
def touch_curves(table: pd.DataFrame, max_touches: int | None = None) -> pd.DataFrame:
    """Mean, std, standard error and count of both metrics per (policy, method, touches), ok rows.

    Columns: policy, method, touches, {jaccard,chamfer_mm}_{mean,std,sem,n}.
    """
    ok = table[table["status"] == "ok"]
    if max_touches is not None:
        ok = ok[ok["touches"] <= max_touches]
    g = ok.groupby(["policy", "method", "touches"])
    out = []
    for key, _ in METRICS:
        agg = g[key].agg(["mean", "std", "count"]).rename(
            columns={"mean": f"{key}_mean", "std": f"{key}_std", "count": f"{key}_n"})
        agg[f"{key}_std"] = agg[f"{key}_std"].fillna(0.0)
        agg[f"{key}_sem"] = agg[f"{key}_std"] / np.sqrt(agg[f"{key}_n"].clip(lower=1))
        out.append(agg)
    return pd.concat(out, axis=1).reset_index()


#: A marker per method, so that curves that coincide (the alpha shape at alpha = 1 m is the convex
#: hull) still show both; filled for the learned and volumetric methods, open for the surface ones.
METHOD_MARKERS = {"igr": "o", "bpa": "s", "poisson": "D", "hull": "^", "alpha": "v", "gpis": "P"}
SPREAD_LABELS = {"std": "error bars: ±1 standard deviation over episodes",
                 "sem": "error bars: ±1 standard error of the mean over episodes", "none": ""}


def plot_touch_curves(table: pd.DataFrame, out_base: str | Path, max_touches: int | None = 5,
                      spread: str = "sem", title: str | None = None,
                      policies: list[str] | None = None, methods: list[str] | None = None,
                      dodge: float = 0.36) -> list[Path]:
    """Fig. 5a (and Fig. 8) of :func:`touch_curves_figure` written as PNG + PDF; their paths."""
    return save_figure(touch_curves_figure(table, max_touches, spread, title, policies, methods, dodge), out_base)


def touch_curves_figure(table: pd.DataFrame, max_touches: int | None = 5, spread: str = "sem",
                        title: str | None = None, policies: list[str] | None = None,
                        methods: list[str] | None = None, dodge: float = 0.36):
    """Fig. 5a (and Fig. 8): a panel per metric (Jaccard, Chamfer) against touches; the Figure.

    Colour and marker = method, line style = policy (solid Act-VH, dotted random, dashed GPIS); one
    legend for each. ``spread`` (``sem``, ``std`` or ``none``) is drawn as thin error bars. Each
    method's points are shifted sideways by up to ``dodge``/2 touches (0 for none) so that methods with
    equal values (hull and alpha, BPA and Poisson) and their error bars stay visible side by side.
    """
    if spread not in SPREAD_LABELS:
        raise ValueError(f"figures.spread must be std, sem or none, got {spread!r}")
    curves = touch_curves(table, max_touches)
    if curves.empty:
        raise ValueError("no rows with status 'ok' to plot")
    policies = policies or [p for p in POLICY_STYLES if p in set(curves.policy)] + sorted(
        set(curves.policy) - set(POLICY_STYLES))
    policies = [p for p in policies if p in set(curves.policy)]
    methods = methods or [m for m in METHOD_LABELS if m in set(curves.method)] + sorted(
        set(curves.method) - set(METHOD_LABELS))
    methods = [m for m in methods if m in set(curves.method)]
    colours = method_colours(methods)
    extra_styles = iter(["-.", (0, (5, 1)), (0, (1, 3)), (0, (3, 1, 1, 1))])
    styles = {p: POLICY_STYLES.get(p) or next(extra_styles, "-.") for p in policies}
    extra_markers = iter(["X", "*", "h", "<", ">", "p"])
    markers = {m: METHOD_MARKERS.get(m) or next(extra_markers, "o") for m in methods}
    offsets = dict(zip(methods, np.linspace(-dodge / 2, dodge / 2, len(methods)) if len(methods) > 1 else [0.0]))
    fig, axes = plt.subplots(1, len(METRICS), figsize=(10, 4.4))
    for ax, (key, label) in zip(axes, METRICS):
        for method in methods:
            for policy in policies:
                c = curves[(curves.policy == policy) & (curves.method == method)].sort_values("touches")
                if c.empty:
                    continue
                x = c.touches.to_numpy() + offsets[method]
                y = c[f"{key}_mean"].to_numpy()
                yerr = c[f"{key}_{spread}"].to_numpy() if spread != "none" else None
                ax.errorbar(x, y, yerr=yerr, color=colours[method], linestyle=styles[policy], linewidth=1.4,
                            marker=markers[method], ms=4.5, mfc=colours[method], mec="white", mew=0.5,
                            elinewidth=0.7, capsize=1.5, ecolor=(*colours[method][:3], 0.6))
        ax.set_xlabel("touches")
        ax.set_ylabel(label)
        ax.grid(True, alpha=0.3)
        ax.xaxis.set_major_locator(matplotlib.ticker.MaxNLocator(integer=True))
    # the method legend shows colour and marker only: a line there would read as a policy's line style
    method_handles = [matplotlib.lines.Line2D([], [], color=colours[m], marker=markers[m], ms=7, mec="white",
                                              mew=0.5, linestyle="", label=METHOD_LABELS.get(m, m))
                      for m in methods]
    policy_handles = [matplotlib.lines.Line2D([], [], color="0.2", linestyle=styles[p], linewidth=1.4,
                                              label=POLICY_LABELS.get(p, p)) for p in policies]
    top = 0.80
    fig.subplots_adjust(left=0.07, right=0.99, bottom=0.12, top=top, wspace=0.22)
    leg = fig.legend(handles=method_handles, title="method (colour, marker)", loc="lower left",
                     bbox_to_anchor=(0.06, top + 0.01), ncol=len(methods), fontsize=8, title_fontsize=8,
                     frameon=False, handlelength=1.0, columnspacing=1.0)
    leg._legend_box.align = "left"
    leg2 = fig.legend(handles=policy_handles, title="touch policy (line)", loc="lower right",
                      bbox_to_anchor=(0.99, top + 0.01), ncol=len(policies), fontsize=8, title_fontsize=8,
                      frameon=False, handlelength=2.6, columnspacing=1.0)
    leg2._legend_box.align = "left"
    heading = title or "Reconstruction accuracy against touches"
    if SPREAD_LABELS[spread]:
        heading += f" ({SPREAD_LABELS[spread]})"
    fig.suptitle(heading, fontsize=10, y=0.99)
    return fig


def summary_table(table: pd.DataFrame, touches=(0, 5)) -> pd.DataFrame:
    """The numbers behind Fig. 5a at the given touch counts.

    One row per (policy, method, touches): means and stds of Jaccard and Chamfer (mm) over the ok
    rows, ``n_ok`` and ``n_not_ok`` (failed or degenerate reconstructions).
    """
    sel = table[table["touches"].isin(list(touches))]
    rows = []
    for (policy, method, k), g in sel.groupby(["policy", "method", "touches"]):
        ok = g[g.status == "ok"]
        rows.append({
            "policy": policy, "method": method, "touches": int(k),
            "jaccard_mean": ok.jaccard.mean(), "jaccard_std": ok.jaccard.std(ddof=1) if len(ok) > 1 else 0.0,
            "chamfer_mm_mean": ok.chamfer_mm.mean(),
            "chamfer_mm_std": ok.chamfer_mm.std(ddof=1) if len(ok) > 1 else 0.0,
            "n_ok": int(len(ok)), "n_not_ok": int(len(g) - len(ok)),
        })
    return pd.DataFrame(rows, columns=["policy", "method", "touches", "jaccard_mean", "jaccard_std",
                                       "chamfer_mm_mean", "chamfer_mm_std", "n_ok", "n_not_ok"])


def summary_markdown(summary: pd.DataFrame) -> str:
    """The summary as a Markdown table (Jaccard and Chamfer as mean +- std)."""
    lines = ["| policy | method | touches | Jaccard | Chamfer [mm] | n ok | n failed |",
             "|---|---|---:|---:|---:|---:|---:|"]
    for r in summary.itertuples():
        j = f"{r.jaccard_mean:.3f} ± {r.jaccard_std:.3f}" if r.n_ok else "–"
        c = f"{r.chamfer_mm_mean:.1f} ± {r.chamfer_mm_std:.1f}" if r.n_ok else "–"
        lines.append(f"| {POLICY_LABELS.get(r.policy, r.policy)} | {METHOD_LABELS.get(r.method, r.method)} | "
                     f"{r.touches} | {j} | {c} | {r.n_ok} | {r.n_not_ok} |")
    return "\n".join(lines) + "\n"


# --------------------------------------------------------------------------- meshes
def decimate(mesh: trimesh.Trimesh, max_faces: int) -> trimesh.Trimesh:
    """At most about ``max_faces`` faces (Open3D quadric decimation), for drawing only."""
    if len(mesh.faces) <= max_faces:
        return mesh
    import open3d as o3d

    m = o3d.geometry.TriangleMesh(o3d.utility.Vector3dVector(mesh.vertices),
                                  o3d.utility.Vector3iVector(mesh.faces))
    m = m.simplify_quadric_decimation(int(max_faces))
    return trimesh.Trimesh(np.asarray(m.vertices), np.asarray(m.triangles), process=False)


def draw_mesh(ax, mesh: trimesh.Trimesh | None, bounds: np.ndarray, colour=(0.7, 0.75, 0.85),
              touches_m: np.ndarray | None = None, title: str = "", note: str = "", max_faces: int = 4000):
    """Draw ``mesh`` (metres) shaded by its normals on a 3D axis with equal scale over ``bounds`` (2, 3).

    ``touches_m`` (n, 3) are drawn as green points; ``mesh`` None draws ``note`` instead.
    """
    if mesh is not None and len(mesh.faces):
        mesh = decimate(mesh, max_faces)
        light = np.array([0.4, -0.6, 0.7])
        light /= np.linalg.norm(light)
        shade = 0.35 + 0.65 * np.abs(mesh.face_normals @ light)
        face_colours = np.clip(np.asarray(colour)[None] * shade[:, None], 0, 1)
        ax.add_collection3d(Poly3DCollection(mesh.triangles, facecolors=face_colours, linewidths=0))
    elif note:
        import textwrap

        ax.text2D(0.5, 0.5, textwrap.fill(note, 26), transform=ax.transAxes, ha="center", va="center",
                  fontsize=6)
    if touches_m is not None and len(touches_m):
        ax.computed_zorder = False  # touches stay visible in front of the mesh
        ax.scatter(*np.asarray(touches_m).T, s=2, c="limegreen", depthshade=False, zorder=10)
    centre = bounds.mean(axis=0)
    half = 0.5 * float((bounds[1] - bounds[0]).max())
    ax.set_xlim(centre[0] - half, centre[0] + half)
    ax.set_ylim(centre[1] - half, centre[1] + half)
    ax.set_zlim(centre[2] - half, centre[2] + half)
    ax.set_box_aspect((1, 1, 1))
    ax.view_init(elev=20, azim=-60)
    ax.set_axis_off()
    if title:
        ax.set_title(title, fontsize=8)


def read_touch_points(episode_dir: str | Path, k: int) -> np.ndarray:
    """The touch points (n, 3) metres of ``cloud_k{k}.ply``, from ``touch_points_k{k}.npy``."""
    episode_dir = Path(episode_dir)
    mask_path = episode_dir / files.touch_mask(k)
    pts, _ = read_cloud(episode_dir / files.cloud(k))
    if not mask_path.exists():
        return np.empty((0, 3))
    mask = np.load(mask_path).astype(bool)
    if mask.shape != (len(pts),):
        raise ValueError(f"{mask_path} has shape {mask.shape}, {files.cloud(k)} has {len(pts)} points")
    return pts[mask]


def load_reconstruction(method_dir: str | Path, k: int) -> tuple[trimesh.Trimesh | None, str]:
    """(mesh, "") from ``k{k}.ply`` or (None, reason) from ``k{k}.failed.json`` / a missing file."""
    import json

    method_dir = Path(method_dir)
    ply, failed = method_dir / files.method_mesh(k), method_dir / files.method_failed(k)
    if ply.exists():
        m = trimesh.load(ply, force="mesh", process=False)
        return trimesh.Trimesh(m.vertices, m.faces, process=False), ""
    if failed.exists():
        info = json.loads(failed.read_text())
        return None, f"{info.get('status', 'failed')}: {info.get('reason', '')}"[:80]
    return None, "missing"


def plot_mesh_grid(rows: list[dict], methods: list[str], out_base: str | Path, k: int = 5,
                   max_faces: int = 4000) -> list[Path]:
    """Fig. 6: one row per object: every method's reconstruction after ``k`` touches, then the truth.

    rows : dicts with ``run`` (label), ``episode_dir`` and ``reconstruction_dir`` (the folder holding
    ``<method>/k{k}.ply``).
    """
    if not rows:
        raise ValueError("no runs to draw for Fig. 6")
    colours = method_colours(methods)
    n_cols = len(methods) + 1
    fig = plt.figure(figsize=(1.9 * n_cols, 2.0 * len(rows)))
    for r, row in enumerate(rows):
        gt = load_mesh(Path(row["episode_dir"]) / files.OBJECT_WORLD)
        touches = read_touch_points(row["episode_dir"], k)
        bounds = gt.bounds.copy()
        bounds[0] -= 0.01
        bounds[1] += 0.01
        for c, method in enumerate(methods):
            ax = fig.add_subplot(len(rows), n_cols, r * n_cols + c + 1, projection="3d")
            mesh, why = load_reconstruction(Path(row["reconstruction_dir"]) / method, k)
            title = METHOD_LABELS.get(method, method) if r == 0 else ""
            draw_mesh(ax, mesh, bounds, colours[method][:3], touches, title, why, max_faces)
            if c == 0:
                ax.text2D(-0.05, 0.5, row["run"], transform=ax.transAxes, rotation=90, va="center",
                          ha="right", fontsize=7)
        ax = fig.add_subplot(len(rows), n_cols, r * n_cols + n_cols, projection="3d")
        draw_mesh(ax, gt, bounds, (0.6, 0.6, 0.6), None, "ground truth" if r == 0 else "", max_faces=max_faces)
    fig.suptitle(f"Reconstructions after {k} touches (touches in green)", fontsize=10,
                 y=1.0 + 0.12 / len(rows))
    fig.subplots_adjust(wspace=0.0, hspace=0.05)
    return save_figure(fig, out_base)


def plot_sequence(episode_dir: str | Path, method_dir: str | Path, out_base: str | Path, run: str = "",
                  ks: list[int] | None = None, max_faces: int = 4000) -> list[Path]:
    """Fig. 7: the reconstruction in ``method_dir`` after each touch k (and the truth), touches in green."""
    ks = list(ks) if ks is not None else episode_ks(episode_dir)
    if not ks:
        raise ValueError(f"episode {episode_dir} has no clouds to draw")
    gt = load_mesh(Path(episode_dir) / files.OBJECT_WORLD)
    bounds = gt.bounds.copy()
    bounds[0] -= 0.01
    bounds[1] += 0.01
    fig = plt.figure(figsize=(2.0 * (len(ks) + 1), 2.3))
    for i, k in enumerate(ks):
        ax = fig.add_subplot(1, len(ks) + 1, i + 1, projection="3d")
        mesh, why = load_reconstruction(method_dir, k)
        draw_mesh(ax, mesh, bounds, (0.55, 0.7, 0.9), read_touch_points(episode_dir, k), f"{k} touches",
                  why, max_faces)
    ax = fig.add_subplot(1, len(ks) + 1, len(ks) + 1, projection="3d")
    draw_mesh(ax, gt, bounds, (0.6, 0.6, 0.6), None, "ground truth", max_faces=max_faces)
    fig.suptitle(f"IGR reconstruction after each touch{': ' + run if run else ''}", fontsize=10, y=1.1)
    fig.subplots_adjust(wspace=0.0)
    return save_figure(fig, out_base)
