"""Plots of `viwid eval` (embedded into the tool at build time).

Reads the plot data JSON the tool writes and saves three PNGs beside it:
trajectory.png (estimate and odometry over ground truth, with APs),
error_over_time.png and error_cdf.png (XY error, unaligned).
Usage: python3 viwid_plots.py DATA.json OUTDIR
"""
import json
import os
import sys

import matplotlib

matplotlib.use("Agg")  # no display needed
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402


def main(data_path, out_dir):
    with open(data_path) as f:
        d = json.load(f)
    written = []

    fig, ax = plt.subplots(figsize=(8, 8))
    gt = np.array(d["groundtruth_xy"])
    ax.plot(gt[:, 0], gt[:, 1], color="black", lw=1.0, label="ground truth")
    if d.get("odometry_xy"):
        od = np.array(d["odometry_xy"])
        ax.plot(od[:, 0], od[:, 1], color="tab:orange", lw=0.8, alpha=0.8, label="odometry")
    es = np.array(d["estimate_xy"])
    ax.plot(es[:, 0], es[:, 1], color="tab:blue", lw=0.8, label="viwid")
    if d.get("aps_truth"):
        at = np.array([a[1:] for a in d["aps_truth"]], dtype=float)
        ax.scatter(at[:, 0], at[:, 1], marker="^", s=90, color="black", label="AP truth")
    if d.get("aps_estimate"):
        ae = np.array([a[1:] for a in d["aps_estimate"]], dtype=float)
        ax.scatter(ae[:, 0], ae[:, 1], marker="x", s=90, color="tab:red", label="AP estimate")
    ax.set_aspect("equal")
    ax.set_xlabel("x [m]")
    ax.set_ylabel("y [m]")
    ax.grid(alpha=0.3)
    ax.legend(loc="best")
    ax.set_title("Trajectory (map frame, unaligned)")
    p = os.path.join(out_dir, "trajectory.png")
    fig.savefig(p, dpi=110, bbox_inches="tight")
    plt.close(fig)
    written.append(p)

    series = [("viwid", d["estimate_error"], "tab:blue")]
    if d.get("odometry_error"):
        series.append(("odometry", d["odometry_error"], "tab:orange"))

    fig, ax = plt.subplots(figsize=(10, 4))
    for name, e, color in series:
        t = np.array(e["t_s"])
        ax.plot(t - d["t0_s"], e["xy_m"], color=color, lw=0.8, label=name)
    ax.set_xlabel("time [s]")
    ax.set_ylabel("XY error [m]")
    ax.grid(alpha=0.3)
    ax.legend(loc="best")
    ax.set_title("Position error over time (unaligned)")
    p = os.path.join(out_dir, "error_over_time.png")
    fig.savefig(p, dpi=110, bbox_inches="tight")
    plt.close(fig)
    written.append(p)

    fig, ax = plt.subplots(figsize=(6, 4.5))
    for name, e, color in series:
        v = np.sort(np.array(e["xy_m"]))
        ax.plot(v, np.arange(1, len(v) + 1) / len(v), color=color, label=name)
    ax.set_xlabel("XY error [m]")
    ax.set_ylabel("fraction of poses")
    ax.set_ylim(0, 1)
    ax.grid(alpha=0.3)
    ax.legend(loc="lower right")
    ax.set_title("Error CDF (unaligned)")
    p = os.path.join(out_dir, "error_cdf.png")
    fig.savefig(p, dpi=110, bbox_inches="tight")
    plt.close(fig)
    written.append(p)
    return written


if __name__ == "__main__":
    if len(sys.argv) != 3:
        sys.exit("usage: viwid_plots.py DATA.json OUTDIR")
    main(sys.argv[1], sys.argv[2])
