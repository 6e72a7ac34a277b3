#!/usr/bin/python3
"""compare_sklearn.py: proxima's EM against scikit-learn's GaussianMixture on the same samples and K.

Reads the CoM cloud of one end-effector from a learn_proxy samples.csv, fits K full-covariance
Gaussians with scikit-learn (k-means start, as proxima's k-means++ + Lloyd start, one initialisation,
the same tolerance on the mean log-likelihood and the same iteration cap) and with proxima (through
build/examples/fit_gmm), and prints the fit times, their ratio, the iterations and the mean
log-likelihoods on the data. Also times scikit-learn's score_samples (20000 points, and one point).

Needs Debian's python3-sklearn, installed for /usr/bin/python3 only:
    /usr/bin/python3 benchmarks/compare_sklearn.py --dir build/learning/talos --ee rf --components 7 \
        --fit-gmm build/examples/fit_gmm
Goal (docs/benchmarks.md#density): proxima >= 10x faster at an equal or better mean log-likelihood
(within 1e-3).

Regularisation differs by construction: scikit-learn adds reg_covar (1e-6, its default) to every
covariance diagonal; proxima raises covariance eigenvalues below its floor (1e-6 m^2) to it, which
only acts on degenerate components. Both are printed.
"""
import argparse
import json
import os
import subprocess
import sys
import time

import numpy as np


def load_cloud(path, ee):
    with open(path) as f:
        header = f.readline().strip().split(",")
    cols = [header.index(ee + a) for a in ("_x", "_y", "_z")]
    return np.loadtxt(path, delimiter=",", skiprows=1, usecols=cols)


def median_time(fn, repeat):
    times = []
    out = None
    for _ in range(repeat):
        t0 = time.perf_counter()
        out = fn()
        times.append(time.perf_counter() - t0)
    return float(np.median(times)), out


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--dir", required=True, help="a learn_proxy output directory (samples.csv, summary.json)")
    ap.add_argument("--ee", default="rf", choices=["rf", "lf", "rh", "lh"])
    ap.add_argument("--components", type=int, default=0, help="K (default: the K learn_proxy chose)")
    ap.add_argument("--fit-gmm", default="build/examples/fit_gmm", help="path of proxima's fit_gmm")
    ap.add_argument("--tolerance", type=float, default=1e-6)
    ap.add_argument("--max-iterations", type=int, default=1000)
    ap.add_argument("--repeat", type=int, default=3)
    ap.add_argument("--seed", type=int, default=1)
    args = ap.parse_args()

    try:
        import sklearn
        from sklearn.mixture import GaussianMixture
    except ImportError:
        print("compare_sklearn: scikit-learn is missing (apt-get install python3-sklearn; use /usr/bin/python3)",
              file=sys.stderr)
        return 2

    csv = os.path.join(args.dir, "samples.csv")
    X = load_cloud(csv, args.ee)
    K = args.components
    if K <= 0:
        with open(os.path.join(args.dir, "summary.json")) as f:
            K = json.load(f)["end_effectors"][args.ee]["chosen_K"]

    # proxima
    cmd = [args.fit_gmm, "--csv", csv, "--ee", args.ee, "--components", str(K), "--seed", str(args.seed),
           "--tolerance", repr(args.tolerance), "--max-iterations", str(args.max_iterations),
           "--repeat", str(args.repeat)]
    res = subprocess.run(cmd, check=True, capture_output=True, text=True)
    ours = json.loads(res.stdout.strip().splitlines()[-1])

    # scikit-learn: tol is on the change of the mean log-likelihood per sample, as proxima's.
    def fit():
        gm = GaussianMixture(n_components=K, covariance_type="full", tol=args.tolerance,
                             max_iter=args.max_iterations, n_init=1, init_params="kmeans",
                             random_state=args.seed)
        gm.fit(X)
        return gm

    t_sk, gm = median_time(fit, args.repeat)
    ll_sk = float(gm.score(X))
    t_batch, _ = median_time(lambda: gm.score_samples(X), max(3, args.repeat))
    t_one, _ = median_time(lambda: gm.score_samples(X[:1]), 200)

    n = X.shape[0]
    print(f"samples: {n} ({args.ee} of {args.dir}), K = {K}, tolerance {args.tolerance:g}, "
          f"max {args.max_iterations} iterations, median of {args.repeat} fits")
    print(f"scikit-learn {sklearn.__version__}: {t_sk * 1e3:9.1f} ms, {gm.n_iter_:4d} iterations "
          f"({t_sk / max(gm.n_iter_, 1) * 1e3:.2f} ms each, k-means start included), converged {gm.converged_}, "
          f"mean log-likelihood {ll_sk:.6f}")
    print(f"proxima:            {ours['seconds'] * 1e3:9.1f} ms, {ours['iterations']:4d} iterations "
          f"({ours['seconds'] / max(ours['iterations'], 1) * 1e3:.2f} ms each, k-means++ start included), "
          f"{ours['status']}, mean log-likelihood {ours['mean_log_likelihood']:.6f}")
    print(f"fit-time ratio (scikit-learn / proxima): {t_sk / ours['seconds']:.1f}x; "
          f"per iteration: {(t_sk / max(gm.n_iter_, 1)) / (ours['seconds'] / max(ours['iterations'], 1)):.1f}x")
    print(f"mean log-likelihood difference (proxima - scikit-learn): {ours['mean_log_likelihood'] - ll_sk:+.2e}")
    print(f"scikit-learn score_samples: {t_batch / n * 1e9:.0f} ns per point in a batch of {n}, "
          f"{t_one * 1e6:.1f} us for one point")
    return 0


if __name__ == "__main__":
    sys.exit(main())
