"""Tests of actvh.shape.gpis: a GPIS fitted to a sphere must reproduce it, with sensible uncertainty."""

import numpy as np
import pytest
import trimesh

from actvh.shape.gpis import DEFAULTS, GPISError, fit_gpis, subsample_indices

CENTRE = np.array([0.4, -0.1, 0.06])
RADIUS = 0.05


def sphere_cloud(n=2000, seed=0, keep=None):
    mesh = trimesh.creation.icosphere(4, radius=RADIUS)
    pts, fi = trimesh.sample.sample_surface(mesh, n, seed=seed)
    nrm = mesh.face_normals[fi]
    if keep is not None:
        m = keep(pts)
        pts, nrm = pts[m], nrm[m]
    return pts + CENTRE, nrm


@pytest.fixture(scope="module")
def full_sphere():
    pts, nrm = sphere_cloud()
    return fit_gpis(pts, nrm, seed=0, max_points=200, resolution=40)


def test_subsample_follows_authors_scheme():
    idx = subsample_indices(5000, 350)
    # every 3rd point: 1667, then halve: 834, 417, 209
    assert idx.size == 209 and idx.size <= 350
    assert np.all(np.diff(idx) == 24)
    assert subsample_indices(300, 350).size == 300
    r = subsample_indices(5000, 350, "random", seed=1)
    assert r.size == 350 and len(np.unique(r)) == 350
    assert np.array_equal(r, subsample_indices(5000, 350, "random", seed=1))
    with pytest.raises(GPISError, match="subsample"):
        subsample_indices(10, 5, "bogus")


def test_training_set_and_frame(full_sphere):
    g = full_sphere
    m = len(g.train_x) // 3
    assert m <= 200
    # surface, outside (+d along normal, target +d), inside (target -d)
    assert np.allclose(g.train_y[:m], 0) and np.allclose(g.train_y[m:2 * m], DEFAULTS["offset"])
    assert np.allclose(g.train_y[2 * m:], -DEFAULTS["offset"])
    assert np.allclose(np.linalg.norm(g.train_x[m:2 * m] - g.train_x[:m], axis=1), 0.01)
    # frame: longest side of the kept surface points spans 2
    ext = g.train_x[:m].max(0) - g.train_x[:m].min(0)
    assert ext.max() == pytest.approx(2.0)
    assert np.allclose(g.to_metres(g.to_frame(CENTRE[None])), CENTRE)


def _initial_theta():
    """The protocol's starting hyper-parameters: signal std 0.5, length scales 0.5 (log variance, log scales)."""
    return np.log([DEFAULTS["signal_std"] ** 2] + [DEFAULTS["length_scale"]] * 3)


def test_hyperparameters_maximise_marginal_likelihood(full_sphere):
    from actvh.shape.gpis import exponential_lml

    g = full_sphere
    initial, _ = exponential_lml(_initial_theta(), g.train_x, g.train_y - g.prior_mean, DEFAULTS["noise"] ** 2)
    assert g.gp.log_marginal_likelihood_value_ > initial
    assert not np.allclose(g.gp.theta, _initial_theta())
    assert g.gp.noise_var == pytest.approx(1e-6)  # noise std 1e-3


def test_mean_sign_and_std(full_sphere):
    g = full_sphere
    q = np.array([CENTRE, CENTRE + [RADIUS, 0, 0], CENTRE + [3 * RADIUS, 0, 0]])
    mean, std = g.predict(q)
    assert mean.shape == (3,) and std.shape == (3,)
    assert mean[0] < 0 < mean[2]
    assert abs(mean[1]) < 2e-3  # on the surface: within 2 mm
    # uncertainty grows away from the data
    assert std[1] < std[2]
    # fast mean path equals scikit-learn's prediction
    ref = g.gp.predict(g.to_frame(q)) + g.prior_mean
    assert np.allclose(g.predict(q, return_std=False) * g.scale, ref, atol=1e-9)


def test_mesh_reproduces_sphere(full_sphere):
    mesh = full_sphere.mesh()
    r = np.linalg.norm(mesh.vertices - CENTRE, axis=1)
    assert len(mesh.faces) > 500
    assert np.median(np.abs(r - RADIUS)) < 1.5e-3  # 1.5 mm on a 5 cm sphere
    # marching cubes orients faces outwards (negative inside)
    assert mesh.volume > 0


def test_partial_cloud_more_uncertain_on_missing_side():
    pts, nrm = sphere_cloud(keep=lambda p: p[:, 0] < 0.01)
    g = fit_gpis(pts, nrm, max_points=150)
    _, std = g.predict(np.array([CENTRE - [RADIUS, 0, 0], CENTRE + [RADIUS, 0, 0]]))
    assert std[1] > 2 * std[0]


def test_bad_input_errors():
    pts, nrm = sphere_cloud(50)
    with pytest.raises(GPISError, match="at least 4"):
        fit_gpis(pts[:3], nrm[:3])
    with pytest.raises(GPISError, match="same shape"):
        fit_gpis(pts, nrm[:10])
    bad = nrm.copy()
    bad[0] = 0
    with pytest.raises(GPISError, match="zero-length"):
        fit_gpis(pts, bad)
    with pytest.raises(GPISError, match="unknown gpis parameter"):
        fit_gpis(pts, nrm, kernel="rbf")


def test_exponential_lml_matches_scikit_learn():
    """The fast objective the fit optimises: scikit-learn's value and gradient for that kernel."""
    from sklearn.gaussian_process import GaussianProcessRegressor
    from sklearn.gaussian_process.kernels import ConstantKernel, Matern

    from actvh.shape.gpis import exponential_lml

    rng = np.random.default_rng(3)
    x = rng.normal(size=(120, 3))
    x[1] = x[0]  # a repeated input: zero distance, zero length-scale gradient
    y = 0.01 * rng.normal(size=120)
    kernel = ConstantKernel(0.25) * Matern(length_scale=[0.5, 0.3, 0.7], nu=0.5)
    gp = GaussianProcessRegressor(kernel=kernel, alpha=1e-6, optimizer=None).fit(x, y)
    for theta in (kernel.theta, kernel.theta + np.array([0.3, -0.5, 0.2, 1.0])):
        want, want_grad = gp.log_marginal_likelihood(theta, eval_gradient=True)
        got, got_grad = exponential_lml(theta, x, y, 1e-6)
        assert got == pytest.approx(want, rel=1e-9)
        np.testing.assert_allclose(got_grad, want_grad, rtol=1e-7, atol=1e-9)


def _scikit_learn_gp(optimizer="fmin_l_bfgs_b"):
    """scikit-learn's regressor with the GPIS kernel and noise, the reference of actvh's own GP."""
    from sklearn.gaussian_process import GaussianProcessRegressor
    from sklearn.gaussian_process.kernels import ConstantKernel, Matern

    kernel = ConstantKernel(DEFAULTS["signal_std"] ** 2, (1e-6, 1e3)) * Matern(
        length_scale=[DEFAULTS["length_scale"]] * 3, length_scale_bounds=(1e-3, 1e2), nu=0.5)
    return GaussianProcessRegressor(kernel=kernel, alpha=DEFAULTS["noise"] ** 2, optimizer=optimizer,
                                    normalize_y=False, random_state=0)


def test_fit_reaches_the_scikit_learn_optimum(full_sphere):
    """Same start, same L-BFGS-B, same objective: the same hyper-parameters as scikit-learn's optimiser."""
    m = full_sphere
    ref = _scikit_learn_gp().fit(m.train_x, m.train_y - m.prior_mean)
    np.testing.assert_allclose(m.gp.theta, ref.kernel_.theta, rtol=1e-4, atol=1e-4)
    assert m.gp.log_marginal_likelihood_value_ == pytest.approx(ref.log_marginal_likelihood_value_, rel=1e-6)


@pytest.mark.parametrize("keep", [None, lambda p: p[:, 0] < 0.01])
def test_the_gp_gives_scikit_learns_bits(keep):
    """actvh's GP repeats scikit-learn's arithmetic: given the same objective for L-BFGS-B (exponential_lml),
    the same hyper-parameters, factor, weights, means and stds, bit for bit, so GPIS meshes did not change
    when scikit-learn was dropped from it."""
    import warnings

    from scipy.optimize import minimize
    from sklearn.exceptions import ConvergenceWarning

    from actvh.shape.gpis import exponential_lml

    pts, nrm = sphere_cloud(keep=keep)
    g = fit_gpis(pts, nrm, seed=0, max_points=150)
    y = g.train_y - g.prior_mean

    def optimizer(obj_func, initial_theta, bounds):
        res = minimize(lambda t: tuple(-v for v in exponential_lml(t, g.train_x, y, DEFAULTS["noise"] ** 2)),
                       initial_theta, method="L-BFGS-B", jac=True, bounds=bounds)
        return res.x, res.fun

    with warnings.catch_warnings():
        warnings.simplefilter("ignore", ConvergenceWarning)
        ref = _scikit_learn_gp(optimizer).fit(g.train_x, y)
    assert np.array_equal(g.gp.theta, ref.kernel_.theta)
    assert g.gp.log_marginal_likelihood_value_ == ref.log_marginal_likelihood_value_
    assert np.array_equal(g.gp.L_, ref.L_) and np.array_equal(g.gp.alpha_, ref.alpha_)
    q = np.random.default_rng(1).uniform(-1.5, 1.5, size=(500, 3))
    mean, std = g.gp.predict(q, return_std=True)
    want_mean, want_std = ref.predict(q, return_std=True)
    assert np.array_equal(mean, want_mean) and np.array_equal(std, want_std)
    assert np.array_equal(g.gp.predict(q), ref.predict(q))
    assert std.min() >= 0 and std.max() > 0


def test_the_gp_without_optimisation_keeps_the_initial_hyper_parameters():
    pts, nrm = sphere_cloud(300)
    g = fit_gpis(pts, nrm, optimise=False, max_points=100)
    np.testing.assert_allclose(g.gp.theta, _initial_theta())
    ref = _scikit_learn_gp(None).fit(g.train_x, g.train_y - g.prior_mean)
    assert g.gp.log_marginal_likelihood_value_ == pytest.approx(ref.log_marginal_likelihood_value_, rel=1e-9)
    q = np.random.default_rng(2).uniform(-1, 1, size=(50, 3))
    assert np.array_equal(g.gp.predict(q, return_std=True)[1], ref.predict(q, return_std=True)[1])


def test_the_gpis_fit_does_not_import_scikit_learn():
    """scikit-learn's import is 1.1 s of a job's start-up; GPIS reconstructions and the GPIS policy use none."""
    import subprocess
    import sys

    code = ("import sys, numpy as np; from actvh.shape.gpis import fit_gpis; "
            "p = np.random.default_rng(0).normal(size=(60, 3)); "
            "fit_gpis(p, p / np.linalg.norm(p, axis=1, keepdims=True), resolution=12).mesh(); "
            "print(any(m == 'sklearn' or m.startswith('sklearn.') for m in sys.modules))")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert out.stdout.strip() == "False"


def test_exact_mean_and_std_on_a_subset_equal_the_full_prediction(full_sphere):
    """The GPIS policy takes the mean on the whole grid and the std on its surface points only:
    the same values as predicting both everywhere (the same bits on one BLAS thread, as in the
    workflow's episodes; multi-threaded BLAS may round the std differently)."""
    axes = full_sphere.grid(20, 0.6)
    g = np.stack(np.meshgrid(*axes, indexing="ij"), axis=-1).reshape(-1, 3)
    mean, std = full_sphere.predict_frame(g, batch=1000)
    assert np.array_equal(full_sphere.predict_frame(g, return_std=False, exact=True, batch=1000), mean)
    sub = np.flatnonzero(np.abs(mean) < 0.05)
    assert 0 < len(sub) < len(g)
    np.testing.assert_allclose(full_sphere.predict_frame(g[sub], batch=1000)[1], std[sub], rtol=1e-10, atol=1e-14)
    fast = full_sphere.predict_frame(g, return_std=False)
    np.testing.assert_allclose(fast, mean, atol=1e-9)
