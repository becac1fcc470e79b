#!/usr/bin/python3
"""Where a long run's error comes from: per slice of a viwid_bench_estimator_trace CSV.

  viwid_bench_estimator_trace --duration 10800 --step 2 --out trace.csv
  test/bench/estimator/trace_frame.py trace.csv [--slice_s 600]

Per slice: online XY error median / p90; the SE(2) fit of the estimated track
to the truth (aligned median, fitted yaw, shift about the world origin, and
the mean offset truth - estimate); at the slice's end the AP map against the
true APs: a similarity fit (rotation about the APs' centroid, scale, centroid
shift) and the mean estimated-minus-true bias; the prior's σ of a global
rotation (holding the relative structure) and where the prior would turn the
heading from the current state ("pull"). A growing map rotation with a small
aligned error is a frame (gauge) drift, not noise.
"""
import argparse
import csv
import math

import numpy as np


def rigid_fit(P, Q):
    """Q ≈ s·R·(P − mean P) + mean Q; returns (angle rad, scale, R, centroid offset mean Q − mean P)."""
    mp, mq = P.mean(0), Q.mean(0)
    H = (P - mp).T @ (Q - mq)
    a = math.atan2(H[0, 1] - H[1, 0], H[0, 0] + H[1, 1])
    R = np.array([[math.cos(a), -math.sin(a)], [math.sin(a), math.cos(a)]])
    s = np.trace(R.T @ H) / max(((P - mp) ** 2).sum(), 1e-12)
    return a, s, R, mq - mp


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("csv")
    ap.add_argument("--slice_s", type=float, default=600.0)
    args = ap.parse_args()
    rows = list(csv.DictReader(open(args.csv)))
    napc = len([k for k in rows[0] if k.endswith("_state")])
    col = lambda name: np.array([float(r[name]) for r in rows])
    t, err = col("t"), col("err")
    truth, est = np.c_[col("x"), col("y")], np.c_[col("est_x"), col("est_y")]
    print("slice | XY med  p90  | aligned med  fit yaw°  shift m  offset (x, y) | "
          "AP map rot°  scale  centroid (x, y)  bias err° | prior rot σ° pull°")
    firsts = []
    for i in range(int(math.ceil(t[-1] / args.slice_s))):
        m = (t >= i * args.slice_s) & (t < (i + 1) * args.slice_s)
        if m.sum() < 3:
            continue
        a, _, R, _ = rigid_fit(est[m], truth[m])
        shift = truth[m].mean(0) - est[m].mean(0) @ R.T
        aligned = np.linalg.norm(est[m] @ R.T + shift - truth[m], axis=1)
        offset = (truth[m] - est[m]).mean(0)
        last = [r for r, k in zip(rows, m) if k][-1]
        line = (f"{i:5d} | {np.median(err[m]):.3f} {np.percentile(err[m], 90):.3f} | "
                f"{np.median(aligned):.3f} {math.degrees(a):+6.2f} {np.linalg.norm(shift):.2f} "
                f"({offset[0]:+.2f}, {offset[1]:+.2f}) | ")
        known = [j for j in range(napc) if last[f"ap{j}_err"] not in ("nan", "")]
        if len(known) >= 3:
            T = np.array([[float(last[f"ap{j}_true_x"]), float(last[f"ap{j}_true_y"])] for j in known])
            E = T + np.array([[float(last[f"ap{j}_dx"]), float(last[f"ap{j}_dy"])] for j in known])
            ma, sc, _, c = rigid_fit(T, E)
            be = np.mean([float(last[f"ap{j}_bias"]) - float(last[f"ap{j}_true_bias"]) for j in known])
            line += f"{math.degrees(ma):+6.2f} {sc:.4f} ({c[0]:+.2f}, {c[1]:+.2f}) {be:+.2f} | "
        else:
            line += "- | "
        line += f"{float(last['prior_rot_cond_deg']):.2f} {float(last['prior_rot_pull_deg']):+.2f}"
        print(line)
        firsts.append((i, np.median(err[m])))
    worse = [i for i, v in firsts if v > 1.2 * firsts[0][1]]
    print(f"whole run: median {np.median(err):.3f} p90 {np.percentile(err, 90):.3f}; "
          f"slices with a median > 1.2x the first's: {worse}")


if __name__ == "__main__":
    main()
