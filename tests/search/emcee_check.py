#!/usr/bin/env python3
"""emcee's EnsembleSampler (stretch move, a = 2) on the density that
tests/search/test_ensemble_sampler.cpp samples with calidem's: usage emcee_check.py INPUT.json
OUTPUT.json. The input names the density ("gaussian" with its mean and covariance, or "banana":
x0 ~ N(0, 1), x1 | x0 ~ N(b (x0^2 - 1), sigma^2)), the initial walkers, the steps, the burn-in,
the seed of numpy's generator and the probabilities of the quantiles; the output is the sample
mean, covariance and quantiles after the burn-in, emcee's integrated autocorrelation time per
coordinate and the acceptance fraction.
"""
import json
import sys

try:
    import numpy as np
    import emcee
except ImportError as e:
    sys.exit(f"{e}: install python3-emcee (scripts/install-deps.sh)")


def log_density(spec):
    if spec["type"] == "gaussian":
        mean = np.array(spec["mean"])
        precision = np.linalg.inv(np.array(spec["covariance"]))
        return lambda x: -0.5 * np.einsum("ij,jk,ik->i", x - mean, precision, x - mean)
    b, s = spec["b"], spec["sigma"]
    return lambda x: -0.5 * x[:, 0] ** 2 - 0.5 * ((x[:, 1] - b * (x[:, 0] ** 2 - 1)) / s) ** 2


def main():
    with open(sys.argv[1]) as f:
        cfg = json.load(f)
    initial = np.array(cfg["initial"], dtype=float)
    walkers, dim = initial.shape
    np.random.seed(cfg["seed"])  # emcee's generator starts from numpy's global state
    sampler = emcee.EnsembleSampler(walkers, dim, log_density(cfg["density"]), vectorize=True,
                                    moves=emcee.moves.StretchMove(a=2.0))
    sampler.run_mcmc(initial, cfg["steps"], progress=False)
    chain = sampler.get_chain(discard=cfg["burn"])  # steps x walkers x dim
    flat = chain.reshape(-1, dim)
    out = {"mean": flat.mean(axis=0).tolist(),
           "covariance": np.cov(flat.T, bias=True).tolist(),
           "quantiles": np.quantile(flat, cfg["probabilities"], axis=0).T.tolist(),  # dim x probabilities
           "tau": emcee.autocorr.integrated_time(chain, quiet=True).tolist(),
           "acceptance_fraction": float(np.mean(sampler.acceptance_fraction))}
    with open(sys.argv[2], "w") as f:
        json.dump(out, f)


if __name__ == "__main__":
    main()
