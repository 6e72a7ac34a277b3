#!/usr/bin/python3
"""result_figures.py: the figures of docs/results.md from the stairs examples' output folders.

  <example>_com_rf.png     the paper's Fig. 5: the CoM trajectory in the right-foot frame (X-Z
                           projection) at the nodes where the right foot is in contact, over the level
                           sets of the right foot's GMM (its exact X-Z marginal), with the gmm proxy and
                           with none.
  reachable_fraction.png   the fraction of the whole-body check's instants that are reachable, per proxy
                           (none, box, hull, gmm) and example.
  <example>_filmstrip.png  the paper's Figs. 6-8: side views (X-Z) of the robot's collision capsules at
                           snapshot instants of the gmm plan (from wholebody.csv through forward
                           kinematics, wholebody_frames), with the stairs, the handrail's grasps, the CoM
                           trajectory and the contact forces at those instants.

Run by `cmake --build build --target result_figures`, or:
    /usr/bin/python3 examples/plot/result_figures.py --runs DIR --data data --scenarios examples/scenarios \
        --out docs/figures
where DIR/<example>/<proxy>/ hold solution.json, report.json, wholebody.csv and (gmm) frames.csv.
(Debian's matplotlib is installed for /usr/bin/python3 only.)
"""
import argparse
import csv
import json
import os

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

EXAMPLES = [("stairs_hrp2", "hrp2_stairs_10cm.json", "Experiment 1: HRP-2, 10-cm steps"),
            ("stairs_hrp2_handrail", "hrp2_handrail_15cm.json", "Experiment 2: HRP-2, 15-cm steps, handrail"),
            ("stairs_talos_handrail", "talos_handrail_15cm.json", "Experiment 3: TALOS, 15-cm steps, handrail")]
PROXIES = ["none", "box", "hull", "gmm"]
COLORS = {"none": "tab:green", "box": "tab:orange", "hull": "tab:purple", "gmm": "tab:blue"}


def load_json(path):
    with open(path) as f:
        return json.load(f)


def com_in_foot(solution, ee="rf"):
    """The CoM at every node where `ee` is in contact, in that contact's frame."""
    out = []
    for n in solution["nodes"]:
        c = np.array(n["x"][:3])
        for ct in n["contacts"]:
            if ct["end_effector"] == ee:
                R = np.array(ct["placement"]["rotation"])
                p = np.array(ct["placement"]["translation"])
                out.append(R.T @ (c - p))
    return np.array(out)


def gmm_marginal_logpdf(gmm, i, j, X, Y):
    """log of the exact (i, j) marginal of a 3-D GMM on the grid (X, Y)."""
    pts = np.stack([X.ravel(), Y.ravel()], axis=1)
    total = np.zeros(len(pts))
    for w, mu, cov in zip(gmm["weights"], gmm["means"], gmm["covariances"]):
        mu = np.array(mu)[[i, j]]
        S = np.array(cov)[np.ix_([i, j], [i, j])]
        d = pts - mu
        Si = np.linalg.inv(S)
        q = np.einsum("ni,ij,nj->n", d, Si, d)
        total += w * np.exp(-0.5 * q) / (2 * np.pi * np.sqrt(np.linalg.det(S)))
    return np.log(np.maximum(total, 1e-300)).reshape(X.shape)


def fig_com_rf(runs, data, example, title, out):
    path = {p: os.path.join(runs, example, p, "solution.json") for p in ("gmm", "none")}
    if not all(os.path.exists(v) for v in path.values()):
        print("result_figures: %s: missing gmm or none solution, Fig. 5 skipped" % example)
        return
    sols = {p: load_json(v) for p, v in path.items()}
    robot = sols["gmm"]["robot"]
    gmm = load_json(os.path.join(data, robot, "gmm_rf.json"))
    curves = {p: com_in_foot(s) for p, s in sols.items()}
    allpts = np.concatenate(list(curves.values()))
    xs = np.linspace(min(allpts[:, 0].min(), -0.3) - 0.05, max(allpts[:, 0].max(), 0.3) + 0.05, 200)
    zs = np.linspace(min(allpts[:, 2].min(), 0.4) - 0.05, max(allpts[:, 2].max(), 0.9) + 0.05, 200)
    X, Z = np.meshgrid(xs, zs)
    L = gmm_marginal_logpdf(gmm, 0, 2, X, Z)
    fig, ax = plt.subplots(figsize=(6, 5))
    levels = np.linspace(max(L.max() - 8, L.min()), L.max(), 9)
    cs = ax.contourf(X, Z, L, levels=levels, cmap="Greys", alpha=0.8)
    fig.colorbar(cs, ax=ax, label="log density of the right foot's GMM (X-Z marginal)")
    for p in ("none", "gmm"):
        c = curves[p]
        ax.plot(c[:, 0], c[:, 2], ".", ms=2.5, color=COLORS[p], label="proxy %s (%d contact nodes)" % (p, len(c)))
    ax.set_xlabel("X in the right-foot frame (m)")
    ax.set_ylabel("Z in the right-foot frame (m)")
    ax.set_title(title + "\nCoM in the right-foot frame (paper's Fig. 5)", fontsize=10)
    ax.legend(loc="lower left", fontsize=8)
    ax.set_aspect("equal")
    fig.tight_layout()
    fig.savefig(os.path.join(out, example + "_com_rf.png"), dpi=130)
    plt.close(fig)


def fig_reachable(runs, out):
    fig, ax = plt.subplots(figsize=(7, 3.8))
    width = 0.2
    for k, p in enumerate(PROXIES):
        vals = []
        for ex, _, _ in EXAMPLES:
            r = os.path.join(runs, ex, p, "report.json")
            vals.append(load_json(r)["ik"]["reachable_fraction"] * 100 if os.path.exists(r) else np.nan)
        xs = np.arange(len(EXAMPLES)) + (k - 1.5) * width
        bars = ax.bar(xs, vals, width, color=COLORS[p], label=p)
        for x, v in zip(xs, vals):
            if np.isfinite(v):
                ax.text(x, v + 1, "%.0f" % v, ha="center", fontsize=7)
    ax.set_xticks(np.arange(len(EXAMPLES)))
    ax.set_xticklabels(["1: HRP-2", "2: HRP-2 + handrail", "3: TALOS + handrail"])
    ax.set_ylabel("reachable instants (%)")
    ax.set_ylim(0, 110)
    ax.set_title("Whole-body check at 100 Hz: instants the IK reaches, per proxy", fontsize=10)
    ax.legend(ncol=4, fontsize=8, loc="upper right")
    fig.tight_layout()
    fig.savefig(os.path.join(out, "reachable_fraction.png"), dpi=130)
    plt.close(fig)


def read_frames(path):
    frames = {}
    with open(path) as f:
        for row in csv.DictReader(f):
            t = float(row["t"])
            frames.setdefault(t, []).append(
                (int(row["capsule"]), np.array([float(row[k]) for k in ("ax", "ay", "az")]),
                 np.array([float(row[k]) for k in ("bx", "by", "bz")]), float(row["radius"])))
    return frames


def fig_filmstrip(runs, scenarios, example, scenario, title, out, panels=6):
    d = os.path.join(runs, example, "gmm")
    fpath = os.path.join(d, "frames.csv")
    if not os.path.exists(fpath):
        print("result_figures: %s: no frames.csv, filmstrip skipped" % example)
        return
    frames = read_frames(fpath)
    sol = load_json(os.path.join(d, "solution.json"))
    sc = load_json(os.path.join(scenarios, scenario))
    st = sc["stairs"]
    # the stairs: step k's nose at x = start + (k-1) tread, its top at k riser
    x0, prof_x, prof_z = st["start_distance"], [-1.0], [0.0]
    for k in range(1, st["steps"] + 1):
        xn = x0 + (k - 1) * st["tread"]
        prof_x += [xn, xn]
        prof_z += [(k - 1) * st["riser"], k * st["riser"]]
    prof_x.append(x0 + st["steps"] * st["tread"] + 1.0)
    prof_z.append(st["steps"] * st["riser"])
    grasps = np.array(sorted({tuple(ct["placement"]["translation"]) for n in sol["nodes"] for ct in n["contacts"]
                              if ct["end_effector"] in ("rh", "lh")}))
    com = np.array([n["x"][:3] for n in sol["nodes"]])
    node_t = np.array([n["t"] for n in sol["nodes"]])
    times = sorted(frames)
    reach = {}  # instant -> reachable, to mark the snapshots the IK could not reach
    rpath = os.path.join(d, "reachability.csv")
    if os.path.exists(rpath):
        with open(rpath) as fh:
            for row in csv.DictReader(fh):
                reach[float(row["t"])] = row["reachable"] == "1"
    pick = [times[int(round(i * (len(times) - 1) / (panels - 1)))] for i in range(panels)]
    zmax = max(max(max(a[2], b[2]) for _, a, b, _ in frames[t]) for t in pick) + 0.1
    width = 1.3
    fig, axes = plt.subplots(1, panels, figsize=(2.1 * panels, 2.1 * (zmax + 0.05) / width + 0.6), sharey=True)
    for ax, t in zip(axes, pick):
        cx = [a for idx, a, _, _ in frames[t] if idx < 0][0]
        ax.set_xlim(cx[0] - width / 2, cx[0] + width / 2)
        ax.set_ylim(-0.05, zmax)
        ax.set_aspect("equal")
        ax.fill_between(prof_x, prof_z, -0.05, color="0.85", zorder=0)
        ax.plot(prof_x, prof_z, color="0.4", lw=0.8, zorder=1)
        if len(grasps):
            ax.plot(grasps[:, 0], grasps[:, 2], "s", color="tab:brown", ms=3, zorder=2)
            if len(grasps) > 1:
                A = np.polyfit(grasps[:, 0], grasps[:, 2], 1)
                xr = np.array(ax.get_xlim())
                ax.plot(xr, np.polyval(A, xr), color="tab:brown", lw=1.5, alpha=0.5, zorder=2)
        ax.plot(com[:, 0], com[:, 2], color="tab:red", lw=0.6, alpha=0.5, zorder=4)
        fig.canvas.draw()
        ppm = ax.get_window_extent().width / fig.dpi * 72 / width
        # capsules, far side (left, +y) first and lighter, near side (right, -y) last
        caps = sorted([c for c in frames[t] if c[0] >= 0], key=lambda c: -(c[1][1] + c[2][1]))
        ys = [0.5 * (c[1][1] + c[2][1]) for c in caps]
        ymid = 0.5 * (max(ys) + min(ys))
        for (idx, a, b, r), y in zip(caps, ys):
            shade = "tab:blue" if y < ymid else "lightsteelblue"
            ax.plot([a[0], b[0]], [a[2], b[2]], color=shade, lw=max(0.8, 2 * r * ppm), alpha=0.85,
                    solid_capstyle="round", zorder=3)
        ax.plot(cx[0], cx[2], "o", color="tab:red", ms=4, zorder=6)
        node = sol["nodes"][int(np.argmin(np.abs(node_t - t)))]
        for ct in node["contacts"]:
            for p, f in zip(ct["points"], ct["forces"]):
                ax.annotate("", xy=(p[0] + 0.0006 * f[0], p[2] + 0.0006 * f[2]), xytext=(p[0], p[2]),
                            arrowprops=dict(arrowstyle="-|>", color="tab:red", lw=0.8), zorder=5)
        ok = reach[min(reach, key=lambda x: abs(x - t))] if reach else True
        ax.set_title("t = %.1f s" % t + ("" if ok else " (unreachable)"), fontsize=9,
                     color="black" if ok else "tab:red")
        ax.set_xlabel("x (m)", fontsize=8)
        ax.tick_params(labelsize=7)
    axes[0].set_ylabel("z (m)", fontsize=8)
    fig.suptitle(title + ": the whole body along the gmm plan (capsules; dark: right side), CoM (red), "
                 "contact forces (0.6 mm/N), handrail grasps", fontsize=9)
    fig.tight_layout()
    fig.savefig(os.path.join(out, example + "_filmstrip.png"), dpi=120)
    plt.close(fig)


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--runs", required=True)
    ap.add_argument("--data", required=True)
    ap.add_argument("--scenarios", required=True)
    ap.add_argument("--out", required=True)
    a = ap.parse_args()
    os.makedirs(a.out, exist_ok=True)
    for ex, scenario, title in EXAMPLES:
        fig_com_rf(a.runs, a.data, ex, title, a.out)
        fig_filmstrip(a.runs, a.scenarios, ex, scenario, title, a.out)
    fig_reachable(a.runs, a.out)
    print("result_figures: figures written to %s" % a.out)


if __name__ == "__main__":
    main()
