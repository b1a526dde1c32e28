#!/usr/bin/env python3
"""scikit-learn's GaussianProcessRegressor on the cases that tests/search/test_gaussian_process.cpp
writes: usage sklearn_gp.py INPUT.json OUTPUT.json.

Each case gives the training data (y with the constant mean already subtracted: sklearn's prior
mean is zero with normalize_y=False), the per-point noise variances (sklearn's alpha), the kernel
and its hyperparameters in calidem's parameterisation, which is sklearn's: ConstantKernel(sf2) *
RBF(l) or Matern(l, nu=2.5), plus WhiteKernel(nugget) when the nugget is positive. Without
"optimize" it answers the posterior mean, std and log marginal likelihood at those
hyperparameters; with it, sklearn's own optimiser starts there (and from random restarts) within
the given bounds and answers the best log marginal likelihood it finds.
"""
import json
import sys

try:
    import numpy as np
    from sklearn.gaussian_process import GaussianProcessRegressor
    from sklearn.gaussian_process.kernels import RBF, ConstantKernel, Matern, WhiteKernel
except ImportError as e:
    sys.exit(f"{e}: install python3-sklearn (scripts/install-deps.sh)")


def kernel_of(case):
    b = case.get("bounds", {})
    sv = ConstantKernel(case["signal_variance"], constant_value_bounds=tuple(b.get("signal_variance", (1e-5, 1e5))))
    ls = np.array(case["length_scales"])
    lb = tuple(b.get("length_scales", (1e-5, 1e5)))
    if case["kernel"] == "squared_exponential":
        k = sv * RBF(length_scale=ls, length_scale_bounds=lb)
    else:
        k = sv * Matern(length_scale=ls, length_scale_bounds=lb, nu=2.5)
    if case["nugget"] > 0:
        k = k + WhiteKernel(case["nugget"], noise_level_bounds=tuple(b.get("nugget", (1e-5, 1e5))))
    return k


def run(case):
    x = np.array(case["x"], dtype=float)
    y = np.array(case["y"], dtype=float)
    optimize = case.get("optimize", False)
    gp = GaussianProcessRegressor(kernel=kernel_of(case), alpha=np.array(case["noise_variance"]),
                                  optimizer="fmin_l_bfgs_b" if optimize else None,
                                  n_restarts_optimizer=case.get("restarts", 0), normalize_y=False,
                                  random_state=0)
    gp.fit(x, y)
    out = {"log_marginal_likelihood": float(gp.log_marginal_likelihood_value_),
           "kernel": str(gp.kernel_)}
    if "x_test" in case:
        mean, std = gp.predict(np.array(case["x_test"], dtype=float), return_std=True)
        out["mean"] = mean.tolist()
        out["std"] = std.tolist()
    return out


def main():
    with open(sys.argv[1]) as f:
        cases = json.load(f)["cases"]
    with open(sys.argv[2], "w") as f:
        json.dump({"cases": [run(c) for c in cases]}, f)


if __name__ == "__main__":
    main()
