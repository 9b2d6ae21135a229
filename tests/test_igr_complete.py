"""Tests of actvh.igr.complete: latent optimisation, shape samples, frames, meshes, occupancy, errors."""

import numpy as np
import pytest
import torch

from actvh.igr import (CompletionSettings, IGRModel, IGRNetwork, NoSurfaceError, NormFrame, Observation, Start,
                       complete, estimate_normals, grid_points, load_model, occupancy_grids, reconstruct_mesh,
                       sdf_grid)
from actvh.igr.synthetic import sphere_samples

from conftest import TINY_IGR as CFG  # noqa: E402
SIZE_M = 0.05  # the synthetic shapes are scaled to metres by this factor (longest side about 0.1 m)
SETTINGS = CompletionSettings.from_config(CFG)


def fit(model, pts, nrm=None, *, seed=0, start=None, view_direction=None, normal_weights=None, **changes):
    """complete() of one observation with SETTINGS changed by ``changes``."""
    obs = Observation(pts, nrm, normal_weights=normal_weights, view_direction=view_direction)
    return complete(model, obs, SETTINGS.replace(**changes), start=start, seed=seed)


@pytest.fixture(scope="module")
def trained(tiny_igr):
    path, data = tiny_igr
    return load_model(path, CFG), data


def cube_cloud_m(data, offset=(0.3, -0.2, 0.1)):
    """The cube training shape (index 2) in metres, moved away from the origin."""
    return data[0][2] * SIZE_M + np.asarray(offset), data[1][2]


def test_latent_optimisation_reduces_the_loss_on_a_training_shape(trained):
    model, data = trained
    pts, nrm = cube_cloud_m(data)
    c = fit(model, pts, nrm, steps=150, sample_every=50, seed=0)
    assert c.losses.shape == (150,)
    assert c.losses[-20:].mean() < 0.7 * c.losses[:5].mean()
    assert c.latent.shape == (8,) and c.latent.dtype == np.float32
    # the frame is the cloud's bounding box: centre and longest side spanning 2
    lo, hi = pts.min(0), pts.max(0)
    assert np.allclose(c.frame.centre_m, (lo + hi) / 2) and c.frame.scale == pytest.approx(2 / (hi - lo).max())
    assert c.offset_norm == 0.0


def test_shape_samples_are_kept_every_L_steps_and_the_last_is_the_latent(trained):
    model, data = trained
    pts, nrm = cube_cloud_m(data)
    c = fit(model, pts, nrm, steps=60, sample_every=20, seed=1, shape_samples="trajectory")
    assert c.shape_samples.shape == (3, 8)
    assert list(c.sample_steps) == [20, 40, 60]
    assert np.array_equal(c.shape_samples[-1], c.latent)
    assert not np.array_equal(c.shape_samples[0], c.shape_samples[1])
    c2 = fit(model, pts, nrm, steps=50, sample_every=20, seed=1, shape_samples="trajectory")
    assert c2.shape_samples.shape == (2, 8) and list(c2.sample_steps) == [20, 40]


def test_same_seed_same_completion_other_seed_differs(trained):
    model, data = trained
    pts, nrm = cube_cloud_m(data)
    a = fit(model, pts, nrm, steps=30, sample_every=10, seed=5)
    b = fit(model, pts, nrm, steps=30, sample_every=10, seed=5)
    c = fit(model, pts, nrm, steps=30, sample_every=10, seed=6)
    assert np.array_equal(a.latent, b.latent) and np.array_equal(a.shape_samples, b.shape_samples)
    assert np.array_equal(a.losses, b.losses)
    assert not np.array_equal(a.latent, c.latent)


def test_fixed_frame_and_warm_start_are_used(trained):
    model, data = trained
    pts, nrm = cube_cloud_m(data)
    first = fit(model, pts, nrm, steps=40, sample_every=20, seed=0, view_direction=[0, 0, 1.0])
    frame = NormFrame(np.array([0.3, -0.2, 0.1]), 1 / SIZE_M)
    later = fit(model, pts, nrm, steps=1, sample_every=1, seed=0, start=Start(latents=first.latent, frame=frame),
                view_direction=[0, 0, 1.0], warm_start_std=0.0, lr=1e-12)
    assert later.frame is frame and later.offset_norm == 0.0
    assert np.allclose(later.latent, first.latent, atol=1e-6)  # warm start, no noise, no step to speak of
    noisy = fit(model, pts, nrm, steps=1, sample_every=1, seed=0, start=Start(latents=first.latent, frame=frame),
                lr=1e-12, warm_start_std=0.01)
    assert 0 < np.abs(noisy.latent - first.latent).max() < 0.1
    with pytest.raises(ValueError, match="warm-start latent has 3 values"):
        fit(model, pts, nrm, steps=1, start=Start(latents=np.zeros(3)))


def test_offset_along_the_view_axis_moves_the_frame_only_along_it(trained):
    model, data = trained
    pts, nrm = cube_cloud_m(data, offset=(0, 0, 0))
    keep = pts[:, 0] <= 0  # camera on the -x side: the far half is missing
    v = np.array([1.0, 0.0, 0.0])
    c = fit(model, pts[keep], nrm[keep], steps=150, sample_every=50, seed=0, view_direction=v, offset_lr=0.01)
    base = NormFrame.from_points(pts[keep])
    shift = c.frame.centre_m - base.centre_m
    assert c.info["offset_optimised"]
    assert np.allclose(shift[1:], 0) and c.frame.scale == base.scale
    assert -0.1 <= c.offset_norm <= 0.8 and shift[0] == pytest.approx(c.offset_norm / base.scale)
    # the true centre (0) lies behind the visible half's box centre (-0.035 m): the shift goes that way
    assert c.offset_norm > 0


def test_reconstruct_mesh_is_in_metres_around_the_cloud(trained):
    model, data = trained
    pts, nrm = cube_cloud_m(data)
    c = fit(model, pts, nrm, steps=200, sample_every=50, seed=0)
    mesh = reconstruct_mesh(model, c.latent, c.frame)
    assert len(mesh.faces) > 100 and mesh.volume > 0
    assert np.all(np.abs(mesh.bounds - np.array([pts.min(0), pts.max(0)])) < 0.3 * SIZE_M * 2)
    assert len(mesh.split(only_watertight=False)) == 1


def test_no_surface_is_an_error_not_an_empty_mesh():
    torch.manual_seed(0)
    tiny_sphere = IGRNetwork(latent_size=4, width=64, depth=3, skip_in=[1], radius_init=0.001)
    model = IGRModel(network=tiny_sphere, latents=torch.zeros(1, 4))
    # the network is positive everywhere on the grid (the sphere is far smaller than a voxel)
    with torch.no_grad():
        for lin in tiny_sphere.layers[:-1]:
            lin.weight.zero_()
    with pytest.raises(NoSurfaceError, match="no zero crossing"):
        reconstruct_mesh(model, np.zeros(4), NormFrame(np.zeros(3), 1.0))


def test_occupancy_grids_are_sdf_below_zero_at_voxel_centres(trained):
    model, _ = trained
    latents = model.latents.numpy()[:2]
    occ = occupancy_grids(model, latents, resolution=16, bounds=1.2)
    assert occ.shape == (2, 16, 16, 16) and occ.dtype == bool
    assert np.array_equal(occ[1], sdf_grid(model, latents[1], 16, 1.2) < 0)
    g = grid_points(16, 1.2).reshape(16, 16, 16, 3)
    assert np.allclose(g[3, 5, 7], -1.2 + (np.array([3, 5, 7]) + 0.5) * 2.4 / 16)
    # shape 0 is the sphere of radius 0.9, shape 1 the sphere of radius 0.6
    r = np.linalg.norm(g, axis=-1)
    assert (occ[0] == (r < 0.9)).mean() > 0.9 and (occ[1] == (r < 0.6)).mean() > 0.9
    assert occ[0].sum() > occ[1].sum()


def test_bad_clouds_give_clear_errors(trained):
    model, data = trained
    pts, nrm = cube_cloud_m(data)
    with pytest.raises(ValueError, match="empty"):
        fit(model, np.zeros((0, 3)), steps=1)
    bad = pts.copy()
    bad[3] = np.nan
    with pytest.raises(ValueError, match="1 points with NaN"):
        fit(model, bad, nrm, steps=1)
    with pytest.raises(ValueError, match="fewer than a mini-batch"):
        fit(model, pts[:100], nrm[:100], steps=1)
    with pytest.raises(ValueError, match=r"must be \(n, 3\)"):
        fit(model, pts[:, :2], steps=1)


def test_estimated_normals_are_oriented_outward_or_towards_the_camera():
    rng = np.random.default_rng(0)
    pts, true = sphere_samples(2000, 0.05, rng)
    n = estimate_normals(pts)
    assert np.mean(np.einsum("ij,ij->i", n, true) > 0.9) > 0.95
    cam = np.array([0.0, 0.0, 1.0])
    front = pts[:, 2] > 0.01
    n_cam = estimate_normals(pts[front], camera_position_m=cam)
    assert np.mean(np.einsum("ij,ij->i", n_cam, true[front]) > 0.9) > 0.95


def test_completion_without_normals_estimates_them(trained):
    model, data = trained
    pts, _ = cube_cloud_m(data)
    c = fit(model, pts, None, steps=20, sample_every=10, seed=0, chains=2)
    assert np.isfinite(c.losses).all() and c.shape_samples.shape == (2, 8)


def test_chains_are_independent_samples_and_chain_zero_is_the_reconstruction(trained):
    model, data = trained
    pts, nrm = cube_cloud_m(data)
    view = np.array([1.0, 0.0, 0.0])
    c = fit(model, pts, nrm, steps=30, seed=3, shape_samples="chains", chains=3, view_direction=view)
    assert c.shape_samples.shape == (3, 8) and list(c.sample_steps) == [30, 30, 30]
    assert np.array_equal(c.shape_samples[0], c.latent) and np.array_equal(c.chain_latents, c.shape_samples)
    # different random starts: the chains do not collapse onto one latent
    assert not np.allclose(c.shape_samples[1], c.shape_samples[2])
    # each chain optimised its own frame shift; offsets are relative to chain 0's (returned) frame
    assert c.chain_offsets_norm[0] == 0.0 and c.sample_offsets_norm.shape == (3, 3)
    assert np.allclose(c.sample_offsets_norm, c.chain_offsets_norm[:, None] * view[None])
    assert np.allclose(c.chain_centres_m[0], c.frame.centre_m)
    # a warm start per chain keeps each chain near its own latent
    w = fit(model, pts, nrm, steps=5, seed=4, shape_samples="chains", chains=3,
            start=Start(latents=c.chain_latents, centres_m=c.chain_centres_m), view_direction=view, lr=1e-6,
            offset_lr=1e-6)
    assert np.allclose(w.chain_latents, c.chain_latents, atol=0.01)
    assert np.allclose(w.chain_centres_m, c.chain_centres_m, atol=1e-3)


def test_occupancy_grids_evaluate_each_sample_in_its_own_frame(trained):
    model, data = trained
    z = model.latents[0].numpy()
    res, bounds = 16, 1.2
    h = 2 * bounds / res
    base = occupancy_grids(model, z[None], res, bounds)[0]
    # a sample whose frame centre lies one voxel further along +x shows the same shape one voxel on
    moved = occupancy_grids(model, z[None], res, bounds, offsets_norm=np.array([[h, 0.0, 0.0]]))[0]
    assert moved[1:].sum() > 0 and np.array_equal(moved[1:], base[:-1])


def test_zero_normal_weight_leaves_the_normals_unconstrained(trained):
    model, data = trained
    pts, nrm = cube_cloud_m(data)
    wrong = -nrm  # inward normals: the loss pulls towards a different surface unless weighted out
    a = fit(model, pts, wrong, steps=20, seed=2, chains=1, normal_weights=np.zeros(len(pts)))
    b = fit(model, pts, nrm, steps=20, seed=2, chains=1, normal_weights=np.zeros(len(pts)))
    c = fit(model, pts, wrong, steps=20, seed=2, chains=1)
    assert np.allclose(a.latent, b.latent) and not np.allclose(a.latent, c.latent)
    with pytest.raises(ValueError, match="normal_weights"):
        fit(model, pts, nrm, steps=2, normal_weights=np.ones(3))


def test_completion_is_bit_identical_with_torch_optim_adam(trained, monkeypatch):
    # actvh.igr.adam replaces torch.optim.Adam in the latent optimisation without changing a bit
    import sys

    complete_mod = sys.modules["actvh.igr.complete"]  # the module (actvh.igr.complete is the function)
    model, data = trained
    pts, nrm = cube_cloud_m(data)
    kwargs = dict(steps=60, seed=3, chains=2, view_direction=np.array([0.0, 0.6, -0.8]))
    ours = fit(model, pts, nrm, **kwargs)

    class TorchAdam(torch.optim.Adam):
        def zero_grad(self):
            super().zero_grad(set_to_none=True)

    monkeypatch.setattr(complete_mod, "Adam", TorchAdam)
    ref = fit(model, pts, nrm, **kwargs)
    assert np.array_equal(ours.chain_latents, ref.chain_latents)
    assert np.array_equal(ours.chain_offsets_norm, ref.chain_offsets_norm)
    assert np.array_equal(ours.losses, ref.losses)
    assert ours.offset_norm != 0.0  # the frame shift was optimised too (the second parameter group)


def test_completion_settings_come_from_the_igr_block_and_name_a_bad_key():
    s = CompletionSettings.from_config({"completion": {"steps": 7, "chains": 1}, "local_sigma": 0.02, "width": 8})
    assert s.steps == 7 and s.chains == 1 and s.steps_after_touch == CompletionSettings().steps_after_touch
    # the Eikonal samples: the block's value, else the checkpoint's training value, else the schema default
    assert s.sampling({"local_sigma": 0.5, "global_extent": 1.5}) == (0.02, 1.5, 0.125)
    record = s.record()
    assert list(record)[:2] == ["steps", "steps_after_touch"] and "local_sigma" not in record
    assert record["steps"] == 7 and s.replace(steps=9).steps == 9 and s.steps == 7  # frozen: a copy
    with pytest.raises(ValueError, match=r"igr.completion: unknown setting\(s\) \['stepz'\]"):
        CompletionSettings.from_config({"completion": {"stepz": 3}})
    with pytest.raises(ValueError, match="stepz"):
        s.replace(stepz=3)


def test_the_model_carries_no_completion_settings(trained, tiny_igr):
    """One road for a completion setting: a changed igr.completion in the block that loads the model does
    not change a completion; the settings passed to it do."""
    model, data = trained
    pts, nrm = cube_cloud_m(data)
    assert not hasattr(model, "config")
    other = load_model(tiny_igr[0], {**CFG, "completion": {"points_per_step": 64}})
    a = fit(model, pts, nrm, steps=10, seed=0, chains=1)
    b = fit(other, pts, nrm, steps=10, seed=0, chains=1)
    assert np.array_equal(a.latent, b.latent)
    c = complete(model, Observation(pts, nrm), SETTINGS.replace(steps=10, chains=1, points_per_step=64), seed=0)
    assert not np.array_equal(a.latent, c.latent)


def test_a_cool_end_lowers_the_learning_rates_and_settles_the_latent(trained):
    """cool_fraction / cool_lr_factor: constant rates up to the last fraction of the steps, then a linear fall
    to the factor; the same draws, so the completions agree until the cool end begins and the cooled latent
    moves less over its last steps (sample_every keeps the trajectory)."""
    from actvh.igr.complete import learning_rates

    assert learning_rates(SETTINGS, 100) is None
    r = learning_rates(SETTINGS.replace(cool_fraction=0.25, cool_lr_factor=0.1), 100)
    assert np.all(r[:75] == 1) and r[-1] == pytest.approx(0.1) and np.all(np.diff(r[75:]) < 0)
    assert learning_rates(SETTINGS.replace(cool_fraction=0.001), 100) is None  # under one step: constant
    model, data = trained
    pts, nrm = cube_cloud_m(data)
    hot = fit(model, pts, nrm, steps=120, sample_every=10, seed=5, shape_samples="trajectory")
    cool = fit(model, pts, nrm, steps=120, sample_every=10, seed=5, shape_samples="trajectory",
               cool_fraction=0.5, cool_lr_factor=0.05)
    assert np.array_equal(hot.shape_samples[:6], cool.shape_samples[:6])  # steps 1..60 are the same
    assert not np.array_equal(hot.latent, cool.latent)

    def late_motion(c):
        return float(np.linalg.norm(np.diff(c.shape_samples[-4:], axis=0), axis=1).sum())

    assert late_motion(cool) < 0.5 * late_motion(hot)
