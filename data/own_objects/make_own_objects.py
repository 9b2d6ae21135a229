"""Twenty-one household objects outside YCB, built procedurally with trimesh (metres, z up, resting on z = 0,
centred on the z axis), written as binary PLY next to this file.

    .venv/bin/python data/own_objects/make_own_objects.py

They cover what the YCB test objects have and a shape prior finds hard: handles, through holes, thin
walls, open cavities, elongated and flat shapes, sharp edges, from 3 cm to 30 cm. None is trained on:
config/validation.yaml runs the validation ones (:data:`VALIDATION`), config/unseen.yaml adds the others
(:data:`UNSEEN`) to the final study's test runs. Every mesh is one watertight body (booleans by
manifold3d); tests/test_own_objects.py checks the shipped files with the dataset stage's cleaning.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import trimesh
from shapely.geometry import Polygon

HERE = Path(__file__).resolve().parent

#: objects settings may be chosen on (config/validation.yaml)
VALIDATION = ("own_mug", "own_bowl", "own_ring", "own_open_box", "own_l_bracket", "own_rolling_pin",
              "own_plate", "own_bottle", "own_pyramid", "own_cube", "own_large_box")
#: objects kept for the final study only (config/unseen.yaml): nothing is tuned on them
UNSEEN = ("own_cup", "own_tube", "own_hammer", "own_wedge", "own_board",
          # five more, added (2026-12-21) before any run saw them, so the final study has more objects
          # outside YCB that nothing was tuned on (still fewer than the validation ones)
          "own_dumbbell", "own_stool", "own_t_beam", "own_vase", "own_kettlebell")

SECTIONS = 64  # around every circle


def _revolve(profile_rz) -> trimesh.Trimesh:
    """A solid of revolution about z from a closed (r, z) profile (metres) that starts and ends on the axis."""
    prof = np.asarray(profile_rz, float)
    assert prof[0, 0] == 0 and prof[-1, 0] == 0, "the profile must start and end on the axis"
    assert Polygon(prof).is_valid, "the profile crosses itself"
    mesh = trimesh.creation.revolve(prof, sections=SECTIONS)
    mesh.merge_vertices()
    if mesh.volume < 0:
        mesh.invert()
    return mesh


def _box(extents, centre) -> trimesh.Trimesh:
    return trimesh.creation.box(extents=extents, transform=trimesh.transformations.translation_matrix(centre))


def _cylinder(radius, height, centre=(0, 0, 0), axis="z") -> trimesh.Trimesh:
    rot = {"z": np.eye(4),
           "x": trimesh.transformations.rotation_matrix(np.pi / 2, (0, 1, 0)),
           "y": trimesh.transformations.rotation_matrix(np.pi / 2, (1, 0, 0))}[axis]
    cyl = trimesh.creation.cylinder(radius=radius, height=height, sections=SECTIONS, transform=rot)
    cyl.apply_translation(centre)
    return cyl


def _ellipse(a, c, z0, theta):
    return np.c_[a * np.sin(theta), z0 + c * (1 - np.cos(theta))]


def mug() -> trimesh.Trimesh:
    """A mug with a handle: 80 mm across, 95 mm high, 5 mm wall, a ring handle with a 28 mm opening."""
    body = _cylinder(0.040, 0.095, (0, 0, 0.0475))
    handle = trimesh.creation.torus(major_radius=0.030, minor_radius=0.007, major_sections=SECTIONS,
                                    minor_sections=24)
    handle.apply_transform(trimesh.transformations.rotation_matrix(np.pi / 2, (1, 0, 0)))
    handle.apply_translation((0.045, 0, 0.050))
    cavity = _cylinder(0.035, 0.095, (0, 0, 0.007 + 0.0475))
    return trimesh.boolean.difference([trimesh.boolean.union([body, handle]), cavity])


def cup() -> trimesh.Trimesh:
    """A tapered cup open on top: 56 mm across the base, 80 mm at the rim, 90 mm high, 3 mm wall."""
    return _revolve([(0, 0), (0.028, 0), (0.040, 0.090), (0.037, 0.090), (0.0253, 0.004), (0, 0.004)])


def bowl() -> trimesh.Trimesh:
    """A bowl: 160 mm across, 56 mm high, a curved 4-5 mm wall on a flat 60 mm foot."""
    a, c = 0.080, 0.060
    t0 = np.arcsin(0.030 / a)
    z0 = c * (1 - np.cos(t0))
    theta = np.linspace(t0, np.pi / 2, 24)
    outer = _ellipse(a, c, -z0, theta)
    top = c - z0
    inner = _ellipse(0.076, top - 0.005, 0.005, np.linspace(np.pi / 2, 0, 24)[:-1])
    return _revolve([(0, 0), *outer, *inner, (0, 0.005)])


def ring() -> trimesh.Trimesh:
    """A flat ring (torus): 114 mm across, 24 mm thick, a 66 mm hole."""
    return trimesh.creation.torus(major_radius=0.045, minor_radius=0.012, major_sections=SECTIONS,
                                  minor_sections=24)


def open_box() -> trimesh.Trimesh:
    """A thin-walled box open on top: 200 x 140 x 90 mm, 4 mm walls and bottom."""
    outer = _box((0.200, 0.140, 0.090), (0, 0, 0.045))
    inner = _box((0.192, 0.132, 0.090), (0, 0, 0.004 + 0.045))
    return trimesh.boolean.difference([outer, inner])


def l_bracket() -> trimesh.Trimesh:
    """An angle bracket of 10 mm plate: base 120 x 40 mm, upright 80 mm high, a 12 mm hole in the base."""
    base = _box((0.120, 0.040, 0.010), (0, 0, 0.005))
    upright = _box((0.010, 0.040, 0.080), (0.055, 0, 0.040))
    hole = _cylinder(0.006, 0.030, (-0.025, 0, 0.005))
    return trimesh.boolean.difference([trimesh.boolean.union([base, upright]), hole])


def rolling_pin() -> trimesh.Trimesh:
    """A rolling pin lying along x: a 50 mm barrel 200 mm long, 22 mm handles, 300 mm in all."""
    barrel = _cylinder(0.025, 0.200, (0, 0, 0.025), axis="x")
    handles = _cylinder(0.011, 0.300, (0, 0, 0.025), axis="x")
    return trimesh.boolean.union([barrel, handles])


def plate() -> trimesh.Trimesh:
    """A flat plate: 200 mm across, 12 mm high, a 4 mm deep well 150 mm across."""
    return _revolve([(0, 0), (0.100, 0), (0.100, 0.012), (0.080, 0.012), (0.075, 0.008), (0, 0.008)])


def bottle() -> trimesh.Trimesh:
    """A closed bottle: a 70 mm body 150 mm high, a shoulder, a 26 mm neck, 225 mm in all."""
    return _revolve([(0, 0), (0.035, 0), (0.035, 0.150), (0.013, 0.185), (0.013, 0.225), (0, 0.225)])


def hammer() -> trimesh.Trimesh:
    """A T-shaped hammer lying flat: a 26 mm handle 250 mm long, a 30 x 110 x 30 mm head, 280 mm in all."""
    handle = _cylinder(0.013, 0.250, (-0.015, 0, 0.015), axis="x")
    head = _box((0.030, 0.110, 0.030), (0.125, 0, 0.015))
    return trimesh.boolean.union([handle, head])


def wedge() -> trimesh.Trimesh:
    """A door wedge: a right-angled triangle 120 mm long and 40 mm high, 60 mm wide."""
    prism = trimesh.creation.extrude_polygon(Polygon([(0, 0), (0.120, 0), (0, 0.040)]), height=0.060)
    prism.apply_transform(trimesh.transformations.rotation_matrix(np.pi / 2, (1, 0, 0)))  # (x, y) -> (x, z)
    return prism


def pyramid() -> trimesh.Trimesh:
    """A square pyramid: base 80 x 80 mm, 70 mm high."""
    h = 0.040
    pts = [(-h, -h, 0), (h, -h, 0), (h, h, 0), (-h, h, 0), (0, 0, 0.070)]
    return trimesh.convex.convex_hull(np.array(pts))


def cube() -> trimesh.Trimesh:
    """A small cube: 45 mm (a 30 mm one gave the camera 162 points, fewer than a completion's
    mini-batch of 256)."""
    return _box((0.045, 0.045, 0.045), (0, 0, 0.0225))


def large_box() -> trimesh.Trimesh:
    """A large closed box: 300 x 200 x 150 mm."""
    return _box((0.300, 0.200, 0.150), (0, 0, 0.075))


def tube() -> trimesh.Trimesh:
    """A standing pipe open at both ends: 60 mm across, 120 mm high, 5 mm wall."""
    return trimesh.creation.annulus(r_min=0.025, r_max=0.030, height=0.120, sections=SECTIONS)


def board() -> trimesh.Trimesh:
    """A cutting board: 250 x 150 x 15 mm, a 24 mm hanging hole 25 mm from one end."""
    slab = _box((0.250, 0.150, 0.015), (0, 0, 0.0075))
    hole = _cylinder(0.012, 0.040, (0.100, 0, 0.0075))
    return trimesh.boolean.difference([slab, hole])


def dumbbell() -> trimesh.Trimesh:
    """A dumbbell lying on its side: two 70 mm discs 30 mm thick on a 25 mm bar, 220 mm long."""
    bar = _cylinder(0.0125, 0.200, (0, 0, 0.035), axis="x")
    ends = [_cylinder(0.035, 0.030, (x, 0, 0.035), axis="x") for x in (-0.095, 0.095)]
    return trimesh.boolean.union([bar, *ends])


def stool() -> trimesh.Trimesh:
    """A small stool: a 140 x 140 x 15 mm seat on four 16 mm legs, 110 mm high (open underneath)."""
    seat = _box((0.140, 0.140, 0.015), (0, 0, 0.1025))
    legs = [_box((0.016, 0.016, 0.100), (x, y, 0.050)) for x in (-0.058, 0.058) for y in (-0.058, 0.058)]
    return trimesh.boolean.union([seat, *legs])


def t_beam() -> trimesh.Trimesh:
    """A T-profile beam lying on its flange: 60 mm flange 8 mm thick, a 50 mm web 8 mm thick, 200 mm long."""
    t = Polygon([(-0.030, 0), (0.030, 0), (0.030, 0.008), (0.004, 0.008), (0.004, 0.058), (-0.004, 0.058),
                 (-0.004, 0.008), (-0.030, 0.008)])
    beam = trimesh.creation.extrude_polygon(t, height=0.200)
    beam.apply_transform(trimesh.transformations.rotation_matrix(np.pi / 2, (1, 0, 0)))  # extrusion along -y
    return beam


def vase() -> trimesh.Trimesh:
    """A closed vase with a waist: 90 mm across at the belly, 40 mm at the waist, 60 mm at the lip, 200 mm high."""
    z = np.linspace(0.0, 0.200, 21)
    r = np.interp(z, [0, 0.03, 0.06, 0.12, 0.17, 0.2], [0.035, 0.045, 0.045, 0.020, 0.026, 0.030])
    return _revolve([(0, 0), *zip(r, z), (0, 0.200)])


def kettlebell() -> trimesh.Trimesh:
    """A kettlebell: a 120 mm ball with a flat base and a 22 mm thick handle loop on top, 190 mm high."""
    ball = trimesh.creation.icosphere(subdivisions=3, radius=0.060)
    ball.apply_translation((0, 0, 0.052))
    ball = trimesh.boolean.intersection([ball, _box((0.2, 0.2, 0.2), (0, 0, 0.100))])  # flat base at z = 0
    loop = trimesh.creation.torus(major_radius=0.045, minor_radius=0.011, major_sections=SECTIONS,
                                  minor_sections=24)
    loop.apply_transform(trimesh.transformations.rotation_matrix(np.pi / 2, (1, 0, 0)))
    loop.apply_translation((0, 0, 0.135))
    return trimesh.boolean.union([ball, loop])


BUILDERS = {"own_mug": mug, "own_cup": cup, "own_bowl": bowl, "own_ring": ring, "own_open_box": open_box,
            "own_l_bracket": l_bracket, "own_rolling_pin": rolling_pin, "own_plate": plate, "own_bottle": bottle,
            "own_hammer": hammer, "own_wedge": wedge, "own_pyramid": pyramid, "own_cube": cube,
            "own_large_box": large_box, "own_tube": tube, "own_board": board, "own_dumbbell": dumbbell,
            "own_stool": stool, "own_t_beam": t_beam, "own_vase": vase, "own_kettlebell": kettlebell}


def build(name: str) -> trimesh.Trimesh:
    """One object (metres): centred on the z axis (bounding box), resting on z = 0."""
    mesh = BUILDERS[name]()
    lo, hi = mesh.bounds
    mesh.apply_translation((-(lo[0] + hi[0]) / 2, -(lo[1] + hi[1]) / 2, -lo[2]))
    return mesh


def main(out_dir: Path = HERE) -> None:
    assert set(VALIDATION) | set(UNSEEN) == set(BUILDERS) and not set(VALIDATION) & set(UNSEEN)
    for name in BUILDERS:
        mesh = build(name)
        path = out_dir / f"{name}.ply"
        mesh.export(path, file_type="ply")
        print(f"{path.name}: {len(mesh.faces)} faces, {path.stat().st_size // 1024} KB, extents "
              f"{' x '.join(f'{e * 1000:.0f}' for e in mesh.extents)} mm, watertight {mesh.is_watertight}")


if __name__ == "__main__":
    main()
