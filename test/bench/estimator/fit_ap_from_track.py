#!/usr/bin/python3
"""What one AP's own bearings say about where it is, from a given track.

  test/bench/estimator/fit_ap_from_track.py RUN_DIR AP_ID [--from S] [--until S]
      [--track groundtruth|odometry|FILE.tum] [--bias] [--min-rssi DBM]
      [--ambiguous] [--scale RAD] [--grid M]

RUN_DIR is a validation-format directory, as `viwid_bench_validation --dir`
reads it: bearings.csv (t, ap_id, bearing_rad, rssi_dbm; the azimuth in the
body frame), aps.csv (ap_id, x, y, z) and the TUM tracks groundtruth.tum and
odometry.tum (t x y z qx qy qz qw). The AP's bearings in [from, until)
with an RSSI of at least --min-rssi (the estimator's filter, -65 dBm) are
taken from the track's pose at their time (position and yaw interpolated)
and fitted by Cauchy-weighted Gauss-Newton (scale --scale, the estimator's
bearing sigma by default), started from a grid (--grid m) over the track's
bounding box widened by 5 m; the lowest Cauchy cost wins. With --bias a
constant azimuth bias is fitted as well (the estimator's per-AP bias, without
its prior). --ambiguous folds each report to the nearer of z and pi - z (a
linear array's front/back ambiguity, the estimator's max-mixture).

Prints the fit, the bias, the number of bearings and the fit's horizontal
distance to the true AP (aps.csv).

Why: an AP the online estimate places badly may be placed badly by its own
data, e.g. NLOS bearings seen from one side. A fit from the true poses over
the data available at that time tells the two apart: when it is as far off
as the estimate, no online estimator with this measurement model would do
better there (docs/notes/2026-12-25-own-data-bias-and-frame.md). A fit from
a dumped online estimate (`viwid_bench_validation --dump DIR`) tells whether
the map and the poses agree with each other.
"""
import argparse
import math
import os

import numpy as np


def yaw_of(q):
    x, y, z, w = q.T
    return np.arctan2(2.0 * (w * z + x * y), 1.0 - 2.0 * (y * y + z * z))


def wrap(a):
    return np.angle(np.exp(1j * a))


def residuals(p, px, py, yaw, z, bias, ambiguous):
    """Predicted minus reported azimuth (rad) and its Jacobian rows (x, y, bias)."""
    dx, dy = p[0] - px, p[1] - py
    h = wrap(np.arctan2(dy, dx) - yaw)
    r = wrap(h - (z - p[2]))
    if ambiguous:
        mirrored = wrap(h - ((math.pi - z) - p[2]))
        r = np.where(np.abs(mirrored) < np.abs(r), mirrored, r)
    r2 = np.maximum(dx * dx + dy * dy, 1e-6)
    J = np.stack([-dy / r2, dx / r2, np.full_like(dx, 1.0 if bias else 0.0)], axis=1)
    return r, J


def fit(px, py, yaw, z, start, scale, bias, ambiguous, iterations=25):
    p = np.array([start[0], start[1], 0.0])
    damping = np.diag([1e-9, 1e-9, 1e-9 if bias else 1e12])
    for _ in range(iterations):
        r, J = residuals(p, px, py, yaw, z, bias, ambiguous)
        w = 1.0 / (1.0 + (r / scale) ** 2)  # Cauchy IRLS weights
        H = (J * w[:, None]).T @ J + damping
        step = np.linalg.solve(H, (J * w[:, None]).T @ r)
        p = p - step
        if np.linalg.norm(step[:2]) < 1e-4:
            break
    r, _ = residuals(p, px, py, yaw, z, bias, ambiguous)
    return p, float(np.sum(np.log1p((r / scale) ** 2)))


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("run_dir")
    ap.add_argument("ap_id", type=int)
    ap.add_argument("--from", dest="t_from", type=float, default=0.0)
    ap.add_argument("--until", type=float, default=float("inf"))
    ap.add_argument("--track", default="groundtruth",
                    help="groundtruth, odometry, or a TUM file (e.g. a --dump estimate)")
    ap.add_argument("--bias", action="store_true")
    ap.add_argument("--min-rssi", type=float, default=-65.0)
    ap.add_argument("--ambiguous", action="store_true")
    ap.add_argument("--scale", type=float, default=0.17)
    ap.add_argument("--grid", type=float, default=1.0)
    args = ap.parse_args()

    b = np.genfromtxt(os.path.join(args.run_dir, "bearings.csv"), delimiter=",", names=True)
    keep = ((b["ap_id"] == args.ap_id) & (b["t"] >= args.t_from) & (b["t"] < args.until) &
            (b["rssi_dbm"] >= args.min_rssi))
    b = b[keep]
    if len(b) < 3:
        raise SystemExit(f"AP {args.ap_id}: {len(b)} bearings in the interval, too few to fit")
    track_file = args.track
    if args.track in ("groundtruth", "odometry"):
        track_file = os.path.join(args.run_dir, args.track + ".tum")
    track = np.loadtxt(track_file, ndmin=2)
    t = b["t"]
    px = np.interp(t, track[:, 0], track[:, 1])
    py = np.interp(t, track[:, 0], track[:, 2])
    yaw = np.interp(t, track[:, 0], np.unwrap(yaw_of(track[:, 4:8])))
    z = b["bearing_rad"]

    lo = np.array([px.min(), py.min()]) - 5.0
    hi = np.array([px.max(), py.max()]) + 5.0
    best = None
    for gx in np.arange(lo[0], hi[0] + 1e-9, args.grid):
        for gy in np.arange(lo[1], hi[1] + 1e-9, args.grid):
            p, cost = fit(px, py, yaw, z, (gx, gy), args.scale, args.bias, args.ambiguous)
            if np.all(np.isfinite(p)) and (best is None or cost < best[1]):
                best = (p, cost)
    p = best[0]
    line = (f"AP {args.ap_id} [{args.t_from:g}, {args.until:g}) s, {len(b)} bearings, "
            f"track {os.path.basename(track_file)}: fit ({p[0]:.2f}, {p[1]:.2f})")
    if args.bias:
        line += f", bias {math.degrees(p[2]):+.1f} deg"
    aps = np.genfromtxt(os.path.join(args.run_dir, "aps.csv"), delimiter=",", names=True)
    true = aps[aps["ap_id"] == args.ap_id]
    if len(true):
        line += (f", true ({true['x'][0]:.2f}, {true['y'][0]:.2f}), "
                 f"off {math.hypot(p[0] - true['x'][0], p[1] - true['y'][0]):.2f} m")
    print(line)


if __name__ == "__main__":
    main()
