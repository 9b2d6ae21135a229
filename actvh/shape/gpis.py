"""Gaussian-process implicit surface (GPIS), the protocol's baseline and the GPIS touch policy's core.

Protocol ("Baselines", from the authors' MATLAB code, ``GPIS/gpis.m`` with TacoPig):

* the cloud is thinned to at most ``max_points`` (350) points by the authors' scheme
  (keep every 3rd point, then halve until <= 350), centred on its mean and scaled so that its
  longest bounding-box side spans 2 (the "GPIS frame");
* for every kept point ``x`` with unit outward normal ``n`` two more training points are added:
  ``x + d n`` (outside, target ``+d``) and ``x - d n`` (inside, target ``-d``), ``d = 0.01`` in
  the GPIS frame; surface points have target 0.  (The authors' code uses the opposite sign, inside
  positive; we use the signed-distance convention of :mod:`actvh.igr`, negative inside. The zero
  level set is the same.)
* kernel: exponential (Matern nu = 1/2) with one length scale per axis times a signal variance,
  a constant prior mean equal to the mean target, fixed noise standard deviation 1e-3;
  hyper-parameters by maximising the log marginal likelihood (L-BFGS-B, scikit-learn's default)
  starting from length scales 0.5 and signal std 0.5 like the authors; the objective and its gradient
  come from :func:`exponential_lml` (scikit-learn's values, 4x faster for 1050 training points), the
  regression from :class:`ExponentialGP` (scikit-learn's arithmetic and bits, without its import);
* the mesh is the zero level set of the predictive mean on a ``resolution``^3 grid (100) over the
  training points' bounding box grown by ``padding`` (0.6) in the GPIS frame, by marching cubes.
  The GP does not assume a closed volume, so the surface may be open or have spurious pieces far
  from the data; like the authors we keep it as it is.

Public API (used by :mod:`actvh.methods.gpis` and the GPIS touch policy)::

    model = fit_gpis(points_m, normals_m, seed=0)        # GPIS
    mean_m, std_m = model.predict(x_m)                    # (n,), (n,) metres
    mesh = model.mesh()                                   # trimesh.Trimesh, metres, world frame
"""

from __future__ import annotations

import logging
from dataclasses import dataclass, field

import numpy as np
import trimesh

from actvh.core.frame import NormFrame, to_metres, to_norm

log = logging.getLogger(__name__)

#: Protocol defaults (protocol.md "Baselines").
DEFAULTS = {
    "max_points": 350,
    "offset": 0.01,
    "noise": 1e-3,
    "length_scale": 0.5,
    "signal_std": 0.5,
    "optimise": True,
    "subsample": "uniform",
    "resolution": 100,
    "padding": 0.6,
    "level": 0.0,
    "batch": 20000,
}


class GPISError(ValueError):
    """Raised when the input cloud cannot train a GPIS (too few points, bad normals)."""


def subsample_indices(n: int, max_points: int, method: str = "uniform", seed: int = 0) -> np.ndarray:
    """Indices of at most ``max_points`` of ``n`` points.

    ``"uniform"`` is the authors' Open3D scheme: every 3rd point, then every 2nd until at most
    ``max_points`` remain (deterministic, spread over the cloud's index order, so touch points
    appended at the end keep their share). ``"random"``: a uniform random subset drawn with
    ``seed``. Returns sorted int indices, shape (m,), m <= max_points.
    """
    if max_points < 1:
        raise GPISError(f"gpis max_points must be >= 1, got {max_points}")
    if method == "uniform":
        idx = np.arange(n)
        if n > max_points:
            idx = idx[::3]
        while idx.size > max_points:
            idx = idx[::2]
        return idx
    if method == "random":
        if n <= max_points:
            return np.arange(n)
        rng = np.random.default_rng(seed)
        return np.sort(rng.choice(n, size=max_points, replace=False))
    raise GPISError(f"gpis subsample must be 'uniform' or 'random', got {method!r}")


def exponential_lml(theta: np.ndarray, x: np.ndarray, y: np.ndarray, noise_var: float
                    ) -> tuple[float, np.ndarray]:
    """Log marginal likelihood and its gradient for ``C * Matern(nu=1/2, ARD)`` plus fixed noise.

    theta : (1 + 3,) log signal variance and log length scales, scikit-learn's ``kernel.theta``
    order; x : (n, 3) inputs; y : (n,) targets minus the prior mean; noise_var : added to the
    diagonal (scikit-learn's ``alpha``). The same value and gradient as
    ``GaussianProcessRegressor.log_marginal_likelihood(theta, eval_gradient=True)`` for that kernel
    (a test checks it), several times faster for 1050 points: the distances by cdist, the inverse
    from the Cholesky factor (LAPACK potri) instead of n solves, the length-scale gradient from
    matrix products instead of a pairwise-difference tensor. Returns (-inf, 0) when K is not
    positive definite, like scikit-learn.
    """
    from scipy.linalg import cho_solve, lapack
    from scipy.spatial.distance import cdist

    c = float(np.exp(theta[0]))
    ls = np.exp(np.asarray(theta[1:], dtype=float))
    xs = x / ls
    xs = xs - xs.mean(axis=0)  # distances do not change; the length-scale gradient's sums below stay small
    r = cdist(xs, xs)
    kc = np.negative(r)
    np.exp(kc, out=kc)
    kc *= c
    k = kc.copy()
    k[np.diag_indices_from(k)] += noise_var
    chol, info = lapack.dpotrf(k, lower=1, clean=1, overwrite_a=1)  # clean: its upper triangle is 0
    if info != 0:
        return -np.inf, np.zeros_like(theta, dtype=float)
    alpha = cho_solve((chol, True), y)
    lml = -0.5 * float(y @ alpha) - float(np.log(np.diag(chol)).sum()) - 0.5 * len(y) * np.log(2 * np.pi)
    kinv, info = lapack.dpotri(chol, lower=1, overwrite_c=1)  # writes the lower triangle only
    if info != 0:
        return -np.inf, np.zeros_like(theta, dtype=float)
    diagonal = np.diag(kinv).copy()
    kinv += kinv.T  # the full inverse from its lower triangle (the upper is 0): one pass, the same bits
    kinv[np.diag_indices_from(kinv)] = diagonal
    wk = np.outer(alpha, alpha)  # d lml / dK = W / 2, W = alpha alpha^T - K^-1; times K's constant part
    wk -= kinv
    wk *= kc
    grad = np.empty(len(theta))
    grad[0] = 0.5 * wk.sum()
    # d K_ij / d log l_d = K_ij (x_id - x_jd)^2 / (l_d^2 r_ij): with M = W K / r (0 where r = 0),
    # 0.5 sum_ij M_ij (xs_id - xs_jd)^2 = sum_i xs_id^2 (M 1)_i - xs_d^T M xs_d (M is symmetric)
    zero = r <= 0
    np.divide(wk, r, out=wk, where=~zero)
    wk[zero] = 0.0
    grad[1:] = (xs * xs).T @ wk.sum(axis=1) - (xs * (wk @ xs)).sum(axis=0)
    return lml, grad


class ExponentialGP:
    """A Gaussian process with the kernel ``c * exp(-|(x - x') / l|)`` (Matern nu = 1/2, one length scale
    per axis) plus fixed noise, fitted to targets with zero prior mean.

    The arithmetic of scikit-learn's ``GaussianProcessRegressor`` with the kernel
    ``ConstantKernel(c) * Matern(l, nu=0.5)``, ``alpha=noise_var`` and ``normalize_y=False``, step for
    step, so its hyper-parameters, means and standard deviations are the same bits (a test compares them);
    without importing scikit-learn (1.1 s of every job that reconstructs with GPIS).

    Attributes: ``theta`` (4,) log signal variance and log length scales (scikit-learn's ``kernel_.theta``);
    ``constant`` float; ``length_scale`` (3,); ``X_train_`` (n, 3); ``L_`` (n, n) lower Cholesky factor of
    K + noise; ``alpha_`` (n,) ``(K + noise)^-1 y``; ``log_marginal_likelihood_value_`` float.
    """

    #: scikit-learn's bounds of the kernel built in :func:`fit_gpis`: signal variance, then length scales
    BOUNDS = ((1e-6, 1e3), (1e-3, 1e2))

    def __init__(self, noise_var: float):
        self.noise_var = float(noise_var)

    def fit(self, x: np.ndarray, y: np.ndarray, initial_theta: np.ndarray, optimise: bool = True):
        """Fit to inputs ``x`` (n, 3) and targets ``y`` (n,); with ``optimise``, L-BFGS-B (scikit-learn's
        default) from ``initial_theta`` on :func:`exponential_lml` within :attr:`BOUNDS`."""
        from scipy.linalg import cho_solve, cholesky

        self.X_train_ = np.array(x, dtype=float)
        y = np.array(y, dtype=float)
        theta = np.asarray(initial_theta, dtype=float)
        if optimise:
            from scipy.optimize import minimize

            def neg(t):
                lml, grad = exponential_lml(t, self.X_train_, y, self.noise_var)
                return -lml, -grad

            (c_lo, c_hi), (l_lo, l_hi) = self.BOUNDS
            bounds = np.log([[c_lo, c_hi]] + [[l_lo, l_hi]] * (len(theta) - 1))
            res = minimize(neg, theta, method="L-BFGS-B", jac=True, bounds=bounds)
            theta, self.log_marginal_likelihood_value_ = res.x, -res.fun
        else:
            self.log_marginal_likelihood_value_ = exponential_lml(theta, self.X_train_, y, self.noise_var)[0]
        self.theta = theta
        self.constant = np.exp(theta[0])
        self.length_scale = np.exp(theta[1:]).astype(float)
        k = self.kernel(self.X_train_)
        k[np.diag_indices_from(k)] += self.noise_var
        try:
            self.L_ = cholesky(k, lower=True, check_finite=False)
        except np.linalg.LinAlgError as exc:
            raise GPISError(f"the GPIS kernel {self} is not positive definite on its training points") from exc
        self.alpha_ = cho_solve((self.L_, True), y, check_finite=False)
        return self

    def kernel(self, x: np.ndarray, y: np.ndarray | None = None) -> np.ndarray:
        """The kernel matrix between ``x`` (n, 3) and ``y`` (m, 3), or ``x`` and itself."""
        from scipy.spatial.distance import cdist, pdist, squareform

        if y is None:
            k = squareform(np.exp(-pdist(x / self.length_scale)))
            np.fill_diagonal(k, 1)
        else:
            k = np.exp(-cdist(x / self.length_scale, y / self.length_scale))
        return np.full(k.shape, self.constant) * k

    def predict(self, x: np.ndarray, return_std: bool = False):
        """Posterior mean (n,) at ``x`` (n, 3) and, with ``return_std``, the latent function's std (n,)."""
        from scipy.linalg import solve_triangular

        k_trans = self.kernel(x, self.X_train_)
        mean = k_trans @ self.alpha_
        if not return_std:
            return mean
        v = solve_triangular(self.L_, k_trans.T, lower=True, check_finite=False)
        var = np.full(len(x), self.constant)
        var -= np.einsum("ij,ji->i", v.T, v)
        var[var < 0] = 0.0
        return mean, np.sqrt(var)

    def __repr__(self) -> str:
        ls = ", ".join(f"{v:.3g}" for v in self.length_scale)
        return f"{np.sqrt(self.constant):.3g}**2 * Exponential(length_scale=[{ls}])"


@dataclass
class GPIS:
    """A fitted GPIS.

    Attributes
    ----------
    gp : :class:`ExponentialGP`, fitted in the GPIS frame.
    centre_m : (3,) float, metres; the GPIS frame is ``x_g = (x_m - centre_m) * scale``.
    scale : float, 1 / metres.
    prior_mean : float, constant prior mean (GPIS-frame units).
    train_x : (m, 3) float, GPIS frame; the training inputs (surface, outside, inside).
    train_y : (m,) float, GPIS frame; targets (0, +offset, -offset).
    params : dict, the settings used (DEFAULTS updated by the caller).
    """

    gp: ExponentialGP
    centre_m: np.ndarray
    scale: float
    prior_mean: float
    train_x: np.ndarray
    train_y: np.ndarray
    params: dict = field(default_factory=dict)

    def to_frame(self, x_m: np.ndarray) -> np.ndarray:
        """World metres (n, 3) -> GPIS frame (n, 3)."""
        return to_norm(x_m, self)

    def to_metres(self, x_g: np.ndarray) -> np.ndarray:
        """GPIS frame (n, 3) -> world metres (n, 3)."""
        return to_metres(x_g, self)

    def predict_frame(self, x_g: np.ndarray, return_std: bool = True, batch: int | None = None,
                      exact: bool = False):
        """Predictive mean and std at points in the GPIS frame.

        x_g : (n, 3) float, GPIS frame. Returns ``mean (n,)`` and, if ``return_std``, ``std (n,)``,
        both in GPIS-frame units (negative inside). Evaluated in batches of ``batch`` points so
        memory stays at ``batch * m`` floats. The mean alone comes from a faster formula (equal
        to ~1e-12) unless ``exact``: then it is the same bits as with the std.
        """
        x_g = np.asarray(x_g, dtype=float).reshape(-1, 3)
        batch = int(batch or self.params.get("batch", DEFAULTS["batch"]))
        mean = np.empty(len(x_g))
        std = np.empty(len(x_g)) if return_std else None
        for s in range(0, len(x_g), batch):
            sl = slice(s, s + batch)
            if return_std:
                m, sd = self.gp.predict(x_g[sl], return_std=True)
                std[sl] = sd
            elif exact:
                m = self.gp.predict(x_g[sl])
            else:
                m = self._mean_only(x_g[sl])
            mean[sl] = m + self.prior_mean
        return (mean, std) if return_std else mean

    def _mean_only(self, x_g: np.ndarray) -> np.ndarray:
        """Posterior mean minus the prior mean, (n,), for the kernel C * Matern(nu=1/2).

        Same value as ``gp.predict`` (to ~1e-12) without its extra copies; used for the
        100^3 mesh grid, where speed matters.
        """
        from scipy.spatial.distance import cdist

        length = self.gp.length_scale
        k = cdist(x_g / length, self.gp.X_train_ / length)
        np.negative(k, out=k)
        np.exp(k, out=k)
        return self.gp.constant * (k @ self.gp.alpha_)

    def predict(self, x_m: np.ndarray, return_std: bool = True, batch: int | None = None):
        """Predictive mean and std of the implicit function at world points.

        x_m : (n, 3) float, metres. Returns ``mean_m (n,)`` (signed-distance-like value in metres,
        negative inside, zero on the surface) and ``std_m (n,)`` (predictive standard deviation of
        the latent function, metres) -- the GPIS-frame values divided by ``scale``.
        """
        out = self.predict_frame(self.to_frame(x_m), return_std=return_std, batch=batch)
        if return_std:
            return out[0] / self.scale, out[1] / self.scale
        return out / self.scale

    def grid(self, resolution: int | None = None, padding: float | None = None):
        """The evaluation grid: axes (3 arrays of length R) in the GPIS frame.

        Spans the training points' bounding box grown by ``padding`` on every side.
        """
        resolution = int(resolution or self.params.get("resolution", DEFAULTS["resolution"]))
        padding = float(self.params.get("padding", DEFAULTS["padding"]) if padding is None else padding)
        lo = self.train_x.min(axis=0) - padding
        hi = self.train_x.max(axis=0) + padding
        return [np.linspace(lo[i], hi[i], resolution) for i in range(3)]

    def mesh(self, resolution: int | None = None, padding: float | None = None,
             level: float | None = None) -> trimesh.Trimesh:
        """Zero level set of the predictive mean, metres, world frame.

        Marching cubes (scikit-image) on the ``grid``; raises :class:`GPISError` when the mean
        does not cross ``level`` on the grid.
        """
        from skimage.measure import marching_cubes

        level = float(self.params.get("level", DEFAULTS["level"]) if level is None else level)
        axes = self.grid(resolution, padding)
        gx, gy, gz = np.meshgrid(*axes, indexing="ij")
        pts = np.stack([gx.ravel(), gy.ravel(), gz.ravel()], axis=1)
        values = self.predict_frame(pts, return_std=False).reshape(gx.shape)
        if not (values.min() < level < values.max()):
            raise GPISError(
                f"GPIS mean has no {level} crossing on the grid (range {values.min():.3g}..{values.max():.3g})")
        spacing = tuple(float(a[1] - a[0]) for a in axes)
        verts, faces, _, _ = marching_cubes(values, level=level, spacing=spacing)
        verts = verts + np.array([a[0] for a in axes])
        # Negative inside: skimage orients faces towards increasing values, i.e. outwards.
        mesh = trimesh.Trimesh(self.to_metres(verts), faces, process=True)
        return mesh


def fit_gpis(points_m: np.ndarray, normals_m: np.ndarray, seed: int = 0, **params) -> GPIS:
    """Fit a GPIS to a cloud with outward normals.

    Parameters
    ----------
    points_m : (n, 3) float, metres, world frame.
    normals_m : (n, 3) float, unit outward normals (any length is normalised; zero rows are an error).
    seed : int, used by the ``"random"`` subsample and the optimiser restarts.
    **params : overrides of :data:`DEFAULTS` (``max_points, offset, noise, length_scale, signal_std,
        optimise, subsample, resolution, padding, level, batch``).

    Returns a fitted :class:`GPIS`. Raises :class:`GPISError` for fewer than 4 points, shape
    mismatch, non-finite values or zero normals, or unknown parameters.
    """
    unknown = set(params) - set(DEFAULTS)
    if unknown:
        raise GPISError(f"unknown gpis parameter(s) {sorted(unknown)}; known: {sorted(DEFAULTS)}")
    p = {**DEFAULTS, **params}
    points_m = np.asarray(points_m, dtype=float)
    normals_m = np.asarray(normals_m, dtype=float)
    if points_m.ndim != 2 or points_m.shape[1] != 3 or normals_m.shape != points_m.shape:
        raise GPISError(f"gpis needs points (n, 3) and normals of the same shape, got "
                        f"{points_m.shape} and {normals_m.shape}")
    if len(points_m) < 4:
        raise GPISError(f"gpis needs at least 4 points, got {len(points_m)}")
    if not (np.isfinite(points_m).all() and np.isfinite(normals_m).all()):
        raise GPISError("gpis input has non-finite points or normals")
    lengths = np.linalg.norm(normals_m, axis=1)
    if (lengths < 1e-12).any():
        raise GPISError(f"gpis input has {(lengths < 1e-12).sum()} zero-length normals")
    normals_m = normals_m / lengths[:, None]

    idx = subsample_indices(len(points_m), int(p["max_points"]), p["subsample"], seed)
    pts, nrm = points_m[idx], normals_m[idx]
    centre = pts.mean(axis=0)
    extent = float((pts.max(axis=0) - pts.min(axis=0)).max())
    if extent <= 0:
        raise GPISError("gpis input points are all identical")
    scale = 2.0 / extent
    xs = to_norm(pts, NormFrame(centre, scale))
    d = float(p["offset"])
    train_x = np.concatenate([xs, xs + d * nrm, xs - d * nrm])
    train_y = np.concatenate([np.zeros(len(xs)), np.full(len(xs), d), np.full(len(xs), -d)])
    prior_mean = float(train_y.mean())

    initial_theta = np.log(np.hstack([float(p["signal_std"]) ** 2, [float(p["length_scale"])] * 3]))
    gp = ExponentialGP(float(p["noise"]) ** 2).fit(train_x, train_y - prior_mean, initial_theta, bool(p["optimise"]))
    log.info("GPIS fitted on %d points (%d surface): kernel %s, log-ML %.1f",
             len(train_x), len(xs), gp, gp.log_marginal_likelihood_value_)
    return GPIS(gp=gp, centre_m=centre, scale=scale, prior_mean=prior_mean,
                train_x=train_x, train_y=train_y, params=p)
