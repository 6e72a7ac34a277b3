#!/usr/bin/python3
"""learning_figures.py: the figures of docs/learning.md from two learn_proxy output directories.

  <robot>_rf_density.png  the paper's Fig. 2 (HRP-2) and Fig. 4 (TALOS): the density of the CoM in the
                          right-foot frame, projected (marginalised) on the Y-Z, X-Z and X-Y planes; top
                          row the KDE of the samples (the ground truth), bottom row the chosen GMM.
                          Both robots are drawn on the same axes, as in the paper.
  <robot>_kl.png          the paper's Fig. 3: KL(KDE || GMM) against K for the 4 end-effectors, with one
                          standard error bars and the chosen K marked.
  kl_bandwidth.png        (with --sensitivity) the same curves for the right foot and the right gripper
                          when the KDE has other bandwidths: where the curves turn up depends on it.

The marginals are exact: the projection of an isotropic Gaussian KDE on a plane is the 2-D KDE of the
projected samples with the same bandwidth; that of a GMM is the GMM of the projected means and
covariances.

Run by `cmake --build build --target learning_figures`, or:
    /usr/bin/python3 examples/plot/learning_figures.py --talos DIR --hrp2 DIR --out docs/figures
(Debian's matplotlib is installed for /usr/bin/python3 only.)
"""
import argparse
import csv
import json
import os
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

PLANES = [("Y-Z projection", 1, 2), ("X-Z projection", 0, 2), ("X-Y projection", 0, 1)]
AXES = "XYZ"
NAMES = {"talos": "TALOS", "hrp2": "HRP-2"}
EE_LABELS = {"rf": "right foot", "lf": "left foot", "rh": "right gripper", "lh": "left gripper"}


def load(directory):
    with open(os.path.join(directory, "summary.json")) as f:
        summary = json.load(f)
    with open(os.path.join(directory, "samples.csv")) as f:
        header = f.readline().strip().split(",")
    cols = [header.index("rf" + a) for a in ("_x", "_y", "_z")]
    X = np.loadtxt(os.path.join(directory, "samples.csv"), delimiter=",", skiprows=1, usecols=cols)
    with open(os.path.join(directory, "gmm_rf.json")) as f:
        gmm = json.load(f)
    kl = {}
    with open(os.path.join(directory, "kl.csv")) as f:
        for row in csv.DictReader(f):
            kl.setdefault(row["end_effector"], []).append((int(row["K"]), float(row["kl"]), float(row["stderr"])))
    return {"summary": summary, "X": X, "gmm": gmm, "kl": kl}


def kde_marginal(P, h, U, V):
    """(1/N) sum_n N((u, v); P_n, h^2 I) on the grid (U, V), in chunks of grid points."""
    G = np.stack([U.ravel(), V.ravel()], axis=1)
    out = np.empty(G.shape[0])
    c = 1.0 / (2.0 * np.pi * h * h * P.shape[0])
    for s in range(0, G.shape[0], 256):
        g = G[s:s + 256]
        d2 = ((g[:, None, :] - P[None, :, :]) ** 2).sum(axis=2)
        out[s:s + 256] = c * np.exp(-d2 / (2.0 * h * h)).sum(axis=1)
    return out.reshape(U.shape)


def gmm_marginal(gmm, i, j, U, V):
    G = np.stack([U.ravel(), V.ravel()], axis=1)
    out = np.zeros(G.shape[0])
    for w, mu, S in zip(gmm["weights"], gmm["means"], gmm["covariances"]):
        m = np.array([mu[i], mu[j]])
        C = np.array([[S[i][i], S[i][j]], [S[j][i], S[j][j]]])
        Ci = np.linalg.inv(C)
        d = G - m
        maha = np.einsum("ni,ij,nj->n", d, Ci, d)
        out += w * np.exp(-0.5 * maha) / (2.0 * np.pi * np.sqrt(np.linalg.det(C)))
    return out.reshape(U.shape)


def density_figure(name, data, limits, path, n_grid):
    X = data["X"]
    h = data["summary"]["end_effectors"]["rf"]["bandwidth"]
    K = len(data["gmm"]["weights"])
    fig, axes = plt.subplots(2, 3, figsize=(12, 7.6), constrained_layout=True)
    for col, (title, i, j) in enumerate(PLANES):
        u = np.linspace(limits[i][0], limits[i][1], n_grid)
        v = np.linspace(limits[j][0], limits[j][1], n_grid)
        U, Vg = np.meshgrid(u, v)
        kde = kde_marginal(X[:, [i, j]], h, U, Vg)
        gmm = gmm_marginal(data["gmm"], i, j, U, Vg)
        vmax = max(kde.max(), gmm.max())
        for row, (Z, label) in enumerate([(kde, f"KDE ({X.shape[0]} points, h = {h * 100:.1f} cm)"),
                                          (gmm, f"GMM, K = {K}")]):
            ax = axes[row, col]
            im = ax.pcolormesh(U, Vg, Z, cmap="jet", shading="auto", vmin=0.0, vmax=vmax)
            ax.set_aspect("equal")
            ax.set_xlabel(f"{AXES[i]} (m)")
            ax.set_ylabel(f"{AXES[j]} (m)")
            ax.set_title(f"{title}\n{label}" if row == 0 else label, fontsize=10)
        fig.colorbar(im, ax=axes[:, col], shrink=0.6, label="marginal density (1/m$^2$)")
    frame = data["gmm"]["frame"]
    fig.suptitle(f"{NAMES.get(name, name)}: CoM density in the right-foot frame ({frame})")
    fig.savefig(path, dpi=110)
    plt.close(fig)


def kl_figure(name, data, path):
    fig, ax = plt.subplots(figsize=(7.5, 4.8), constrained_layout=True)
    ees = data["summary"]["end_effectors"]
    for ee, color in zip(["rf", "lf", "rh", "lh"], ["tab:blue", "tab:orange", "tab:green", "tab:red"]):
        rows = sorted(data["kl"][ee])
        K = np.array([r[0] for r in rows])
        kl = np.array([r[1] for r in rows])
        se = np.array([r[2] for r in rows])
        chosen = ees[ee]["chosen_K"]
        ax.errorbar(K, kl, yerr=se, color=color, marker="o", ms=3, capsize=2, lw=1.2,
                    label=f"{EE_LABELS[ee]} (K = {chosen})")
        ax.plot([chosen], [kl[K == chosen][0]], marker="*", ms=14, color=color, mec="k")
    ax.set_xlabel("number of Gaussians K")
    ax.set_ylabel("KL(KDE || GMM) (nats)")
    ax.set_yscale("log")
    ax.set_xticks(range(1, int(K.max()) + 1))
    ax.grid(True, which="both", alpha=0.3)
    ax.legend()
    ax.set_title(f"{NAMES.get(name, name)}: KL(KDE || GMM) against K (star: chosen by the 1-SE rule)",
                 fontsize=10)
    fig.savefig(path, dpi=110)
    plt.close(fig)


def sensitivity_figure(entries, path):
    """entries: (robot, label, directory); one panel per robot, rf solid and rh dashed per bandwidth."""
    robots = []
    for r, _, _ in entries:
        if r not in robots:
            robots.append(r)
    fig, axes = plt.subplots(1, len(robots), figsize=(6.5 * len(robots), 4.6), constrained_layout=True, squeeze=False)
    colors = ["tab:blue", "tab:orange", "tab:green", "tab:purple", "tab:brown"]
    for ax, robot in zip(axes[0], robots):
        mine = [(label, d) for r, label, d in entries if r == robot]
        for (label, d), color in zip(mine, colors):
            data = load(d)
            for ee, style in [("rf", "-"), ("rh", "--")]:
                rows = sorted(data["kl"][ee])
                K = np.array([q[0] for q in rows])
                kl = np.array([q[1] for q in rows])
                chosen = data["summary"]["end_effectors"][ee]["chosen_K"]
                h = data["summary"]["end_effectors"][ee]["bandwidth"]
                ax.plot(K, kl, style, color=color, marker="o", ms=2.5, lw=1.2,
                        label=f"{EE_LABELS[ee]}, h = {h * 100:.1f} cm ({label}): K = {chosen}")
                ax.plot([chosen], [kl[K == chosen][0]], marker="*", ms=12, color=color, mec="k")
        ax.set_yscale("log")
        ax.set_xlabel("number of Gaussians K")
        ax.set_ylabel("KL(KDE || GMM) (nats)")
        ax.set_xticks(range(1, int(K.max()) + 1))
        ax.grid(True, which="both", alpha=0.3)
        ax.legend(fontsize=7)
        ax.set_title(f"{NAMES.get(robot, robot)}: the KL curve depends on the KDE bandwidth h", fontsize=10)
    fig.savefig(path, dpi=110)
    plt.close(fig)


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--talos", required=True)
    ap.add_argument("--hrp2", required=True)
    ap.add_argument("--out", required=True)
    ap.add_argument("--grid", type=int, default=140, help="grid points per axis")
    ap.add_argument("--sensitivity", nargs="*", default=[],
                    help="robot:label=DIR entries for kl_bandwidth.png (the default runs are included)")
    args = ap.parse_args()
    os.makedirs(args.out, exist_ok=True)
    runs = {"talos": load(args.talos), "hrp2": load(args.hrp2)}
    # Common axes for both robots (as the paper's Figs. 2 and 4): the 0.2 - 99.8 % range of both clouds.
    both = np.vstack([runs["talos"]["X"], runs["hrp2"]["X"]])
    lo, hi = np.percentile(both, 0.2, axis=0), np.percentile(both, 99.8, axis=0)
    pad = 0.05 * (hi - lo)
    limits = [(lo[i] - pad[i], hi[i] + pad[i]) for i in range(3)]
    for name, data in runs.items():
        density_figure(name, data, limits, os.path.join(args.out, f"{name}_rf_density.png"), args.grid)
        kl_figure(name, data, os.path.join(args.out, f"{name}_kl.png"))
        print(f"wrote {args.out}/{name}_rf_density.png, {args.out}/{name}_kl.png")
    if args.sensitivity:
        entries = [("hrp2", "Scott", args.hrp2), ("talos", "Scott", args.talos)]
        for e in args.sensitivity:
            robot, rest = e.split(":", 1)
            label, d = rest.split("=", 1)
            entries.append((robot, label, d))
        sensitivity_figure(entries, os.path.join(args.out, "kl_bandwidth.png"))
        print(f"wrote {args.out}/kl_bandwidth.png")
    return 0


if __name__ == "__main__":
    sys.exit(main())
