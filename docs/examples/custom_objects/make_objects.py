"""Four objects outside YCB for the touch study (trimesh.creation, metres): a cone, a capsule, an L bracket of
two boxes and a flat ring, written to data/<name>.stl in the working directory.

    python docs/examples/custom_objects/make_objects.py
    snakemake --cores 2 --configfile config/config.yaml docs/examples/custom_objects/custom.yaml -- results/metrics.csv
"""

from pathlib import Path

import trimesh


def objects() -> dict:
    a = trimesh.creation.box(extents=(0.12, 0.05, 0.03))
    a.apply_translation((0, 0, 0.015))
    b = trimesh.creation.box(extents=(0.03, 0.05, 0.10))
    b.apply_translation((0.045, 0, 0.05))
    return {"cone": trimesh.creation.cone(radius=0.045, height=0.12, sections=48),
            "capsule": trimesh.creation.capsule(height=0.09, radius=0.03, count=[24, 24]),
            "bracket": trimesh.util.concatenate([a, b]),
            "annulus": trimesh.creation.annulus(r_min=0.02, r_max=0.05, height=0.04, sections=48)}


if __name__ == "__main__":
    Path("data").mkdir(exist_ok=True)
    for name, mesh in objects().items():
        mesh.export(f"data/{name}.stl")
        print(f"data/{name}.stl: {len(mesh.faces)} faces, extents {mesh.extents.round(3).tolist()} m")
