#!/usr/bin/python3
"""Renders the performance report from the raw benchmark outputs that
deploy/perf-report.sh collects: docs/perf/report.md (every figure beside its
DESIGN §7 target, met / not met) and docs/perf/report.json (the same figures,
plus the soak's per-slice table and RSS timeline).

    perf_report.py --raw DIR --mode full|quick --out DIR
"""
import argparse
import datetime
import glob
import json
import os
import platform
import statistics


def load(path):
    with open(path) as f:
        return json.load(f)


def median(values):
    values = [v for v in values if v is not None]
    return statistics.median(values) if values else None


def gbench_medians(path):
    """name -> {field: median over repetitions} of a Google Benchmark JSON
    (aggregates when present, else the median of the individual runs)."""
    runs = {}
    aggregates = {}
    for b in load(path)["benchmarks"]:
        base = b.get("run_name", b["name"])
        if b.get("run_type") == "aggregate":
            if b.get("aggregate_name") == "median":
                aggregates[base] = b
        else:
            runs.setdefault(base, []).append(b)
    out = {}
    for name in set(runs) | set(aggregates):
        if name in aggregates:
            out[name] = aggregates[name]
        else:
            rs = runs[name]
            out[name] = {k: median([r[k] for r in rs]) for k in rs[0]
                         if isinstance(rs[0][k], (int, float))}
    return out


def cpu_seconds(b):
    scale = {"ns": 1e-9, "us": 1e-6, "ms": 1e-3, "s": 1.0}[b.get("time_unit", "ns")]
    return b["cpu_time"] * scale


def fmt(v, digits=2, unit=""):
    if v is None:
        return "n/a"
    return f"{v:.{digits}f}{unit}"


class Report:
    def __init__(self):
        self.rows = []  # (area, figure, value text, target text, met: True/False/None)
        self.figures = {}

    def add(self, area, key, figure, value, text, target, met):
        self.rows.append((area, figure, text, target, met))
        self.figures[key] = {"figure": figure, "value": value, "target": target,
                             "met": met}


def frontend(r, raw):
    b = gbench_medians(os.path.join(raw, "csi_bench.json"))
    rate = {name: 1.0 / cpu_seconds(v) for name, v in b.items()}
    cov, pcab = rate.get("BM_Covariance/234"), rate.get("BM_PcabPerPacket/234")
    fft, fft_all = rate.get("BM_Fft2dPerPacket/234"), rate.get("BM_Fft2dAllDelaysPerPacket/234")
    pcab52, fft52 = rate.get("BM_PcabPerPacket/52"), rate.get("BM_Fft2dPerPacket/52")
    r.add("CSI frontend", "covariance_update_per_s_4x234",
          "per-packet update (checks + R_i + window), 4×234, one core", cov,
          fmt(cov / 1e3, 0, "k packets/s"), "≥ 300k packets/s", cov >= 300e3)
    r.add("CSI frontend", "pcab_bearings_per_s_4x234",
          "PCAB bearing for every packet, 4×234", pcab, fmt(pcab / 1e3, 0, "k bearings/s"),
          "— (worst case; default emits 10/s per AP)", None)
    ratio = pcab / fft
    r.add("CSI frontend", "pcab_vs_fft2d_ratio_4x234",
          "PCAB ÷ 2D-FFT throughput, a bearing per packet, 4×234 (delays ±400 ns)", ratio,
          fmt(ratio, 1, "×"), "≥ 50×", ratio >= 50)
    ratio_all = pcab / fft_all
    r.add("CSI frontend", "pcab_vs_fft2d_all_delays_ratio_4x234",
          "PCAB ÷ full 2D-FFT (every delay bin), 4×234", ratio_all, fmt(ratio_all, 1, "×"),
          "≥ 50×", ratio_all >= 50)
    ratio52 = pcab52 / fft52
    r.add("CSI frontend", "pcab_vs_fft2d_ratio_4x52",
          "PCAB ÷ 2D-FFT throughput, 4×52 (20 MHz)", ratio52, fmt(ratio52, 1, "×"), "≥ 50×",
          ratio52 >= 50)
    acc = load(os.path.join(raw, "csi_accuracy.json"))
    better, total, detail = 0, 0, []
    for regime in acc["regimes"]:
        if regime["regime"].endswith("nlos"):
            continue  # nothing finds the direct path 20 dB down
        res = {x["name"]: x["median_deg"] for x in regime["results"]}
        total += 1
        if res["pcab_window"] <= res["fft2d_single_strongest"]:
            better += 1
        if regime["regime"] in ("square80_resolvable", "square80_close"):
            detail.append(f"{regime['regime']} {res['pcab_window']:.1f}° vs "
                          f"{res['fft2d_single_strongest']:.1f}°")
    r.add("CSI frontend", "pcab_median_not_worse_regimes",
          "median bearing error, PCAB (0.5 s window) vs 2D-FFT (per packet, strongest), "
          "multipath regimes", {"not_worse": better, "regimes": total},
          f"not worse in {better} of {total} ({'; '.join(detail)})",
          "equal or better", better == total)


def estimator(r, raw):
    b = gbench_medians(os.path.join(raw, "estimator_latency.json"))
    for aps in (4, 8):
        # iters:0 = the default iteration cap (the bench's other caps are variants).
        name = f"BM_UpdateLatency/window_s:20/aps:{aps}/iters:0/places:1/iterations:1"
        v = b.get(name, {})
        med, p99 = v.get("median_ms"), v.get("p99_ms")
        r.add("Estimator", f"update_ms_median_20s_{aps}aps",
              f"update latency median, 20 s window, {aps} APs, one core", med, fmt(med, 2, " ms"),
              "≤ 5 ms", med is not None and med <= 5)
        r.add("Estimator", f"update_ms_p99_20s_{aps}aps",
              f"update latency p99, 20 s window, {aps} APs", p99, fmt(p99, 2, " ms"), "≤ 10 ms",
              p99 is not None and p99 <= 10)
    rows = load(os.path.join(raw, "estimator_accuracy.json"))
    by = {}
    for row in rows:
        family = row["scenario"].rsplit("/", 1)[0]
        by.setdefault((family, row["config"]), []).append(row)
    seeds = len(by.get(("vio/square", "viwid"), []))
    vio = by.get(("vio/square", "viwid"), [])
    if vio:
        med = median([x["xy_median_m"] for x in vio])
        p90 = median([x["xy_p90_m"] for x in vio])
        worst = max(x["xy_p90_m"] for x in vio)
        r.add("Estimator", "vio_xy_median_m",
              f"online XY error median, VIO-like odometry, 23 min office (median of {seeds} seeds)",
              med, fmt(med, 2, " m"), "≤ 0.3 m", med <= 0.3)
        r.add("Estimator", "vio_xy_p90_m", f"online XY error p90, VIO-like (worst seed {worst:.2f} m)",
              p90, fmt(p90, 2, " m"), "≤ 0.6 m", p90 <= 0.6)
    wheel = by.get(("wheel/square", "viwid"), [])
    odo = {x["scenario"]: x for x in by.get(("wheel/square", "odometry"), [])}
    if wheel:
        ratios = [odo[x["scenario"]]["xy_p90_m"] / x["xy_p90_m"] for x in wheel
                  if x["scenario"] in odo and x["xy_p90_m"] > 0]
        ratio = median(ratios)
        aligned = median([x["xy_aligned_median_m"] for x in wheel])
        r.add("Estimator", "wheel_p90_improvement",
              f"wheel odometry (~2% drift): odometry p90 ÷ viwid p90 (median of {seeds} seeds)",
              ratio, fmt(ratio, 1, "×"), "≥ 2×", ratio is not None and ratio >= 2)
        r.add("Estimator", "wheel_aligned_median_m", "wheel: SE(2)-aligned XY median", aligned,
              fmt(aligned, 2, " m"), "≤ 0.8 m", aligned <= 0.8)


def daemon(r, raw):
    runs = [load(p) for p in sorted(glob.glob(os.path.join(raw, "daemon_bench_*.json")))]
    if not runs:
        return
    n = len(runs)
    core = median([x["core_percent_at_real_time"] for x in runs])
    cpu_h = median([x["cpu_s_per_data_hour"] for x in runs])
    peak = max(x["peak_rss_mb"] for x in runs)
    p99 = median([x["latency_ms_p99"] for x in runs])
    med = median([x["latency_ms_median"] for x in runs])
    drops = sum(x.get("dropped", 0) for x in runs)
    setting = (f"100 Hz odometry + 4 APs × 100 CSI/s (80 MHz), real time, "
               f"median of {n} × {runs[0]['data_s']:.0f} s")
    r.add("Daemon", "daemon_core_percent", f"CPU, % of one core: {setting}", core,
          f"{core:.2f}% ({cpu_h:.0f} CPU s per hour of data)", "≤ 5% (the paper: 72%)",
          core <= 5)
    r.add("Daemon", "daemon_peak_rss_mb", "peak RSS (VmHWM), same load, max of the runs", peak,
          fmt(peak, 1, " MB"), "≤ 64 MB", peak <= 64)
    r.add("Daemon", "daemon_pose_latency_ms_p99",
          f"pose latency, odometry sent → pose received, p99 (median {med:.2f} ms; "
          f"{drops} messages dropped)", p99, fmt(p99, 2, " ms"), "≤ 20 ms", p99 <= 20)
    rep = load(os.path.join(raw, "replay.json"))
    r.add("Daemon", "replay_25min_wall_s",
          "`viwid replay --fast` of a 25-min recording (raw CSI 4 APs × 20/s at 20 MHz) "
          "through viwidd, default configuration", rep["wall_s"], fmt(rep["wall_s"], 1, " s"),
          "< 30 s", rep["wall_s"] < 30)


def soak(r, raw):
    s = load(os.path.join(raw, "soak.json"))
    hours = s["data_s"] / 3600
    r.add("Soak", "soak_rss_growth_mb_per_hour",
          f"RSS growth after {s['warmup_s'] / 60:.0f} min warm-up, {hours:.1f} h of data with raw "
          f"CSI (heap in use: {fmt(s['heap_growth_mb_per_hour'], 3)} MB/h)",
          s["rss_growth_mb_per_hour"], fmt(s["rss_growth_mb_per_hour"], 3, " MB/h"),
          "≤ 1 MB/h (the paper: 720 MB/h)", s["growth_ok"])
    r.add("Soak", "soak_peak_rss_mb", "peak RSS over the soak", s["peak_rss_mb"],
          fmt(s["peak_rss_mb"], 1, " MB"), "≤ 64 MB", s["peak_rss_mb"] <= 64)
    n = len(s["slices"])
    slower, tail = s["slower_slices"], s.get("slower_tail_slices", [])
    r.add("Soak", "soak_slower_slices",
          f"slices (of {n}) slower than the first by > 20% (solve median, daemon CPU time; "
          f"not judged, tails > 20% above the first's: {', '.join(map(str, tail)) or 'none'})",
          slower, ", ".join(map(str, slower)) or "none", "none", not slower)
    worse = s["less_accurate_slices"]
    first = s["slices"][0]
    r.add("Soak", "soak_less_accurate_slices",
          f"slices less accurate than the first by > 20% (viwid XY median or p90; first: "
          f"{first['viwid_xy_median_m']:.2f} / {first['viwid_xy_p90_m']:.2f} m)", worse,
          ", ".join(map(str, worse)) or "none", "none", not worse)
    r.add("Soak", "soak_viwid_xy_median_m",
          f"online XY error median through viwidd, whole soak, VIO-like odometry (odometry "
          f"alone: {s['odometry_xy_median_m']:.2f} m)", s["viwid_xy_median_m"],
          fmt(s["viwid_xy_median_m"], 2, " m"), "≤ 0.3 m", s["viwid_xy_median_m"] <= 0.3)
    r.add("Soak", "soak_viwid_xy_p90_m",
          f"online XY error p90, whole soak (odometry alone: {s['odometry_xy_p90_m']:.2f} m)",
          s["viwid_xy_p90_m"], fmt(s["viwid_xy_p90_m"], 2, " m"), "≤ 0.6 m",
          s["viwid_xy_p90_m"] <= 0.6)
    if "last_hour_ok" in s:
        r.add("Soak", "soak_last_vs_first_hour",
              "last hour vs first hour, viwid XY median / p90", s["last_hour_ok"],
              f"{s['last_hour_xy_median_m']:.2f} / {s['last_hour_xy_p90_m']:.2f} m vs "
              f"{s['first_hour_xy_median_m']:.2f} / {s['first_hour_xy_p90_m']:.2f} m",
              "no worse", s["last_hour_ok"])
    return s


def machine():
    model = ""
    try:
        with open("/proc/cpuinfo") as f:
            for line in f:
                if line.startswith("model name"):
                    model = line.split(":", 1)[1].strip()
                    break
    except OSError:
        pass
    return f"{os.cpu_count()} cores, {model}, {platform.system()} {platform.release()}"


def soak_table(s):
    lines = ["| slice | sensor min | wall s | daemon CPU s | load | solves | solve med / p99 ms | "
             "pose latency med / p99 ms | viwid XY med / p90 m | odometry XY med / p90 m | "
             "SE(2)-aligned med m / fit yaw ° / shift m | AP map XY err med / max m | RSS MB |",
             "|---|---|---|---|---|---|---|---|---|---|---|---|---|"]
    for i, x in enumerate(s["slices"]):
        start = x["start_s"] / 60
        end = min(x["start_s"] + (s["slices"][1]["start_s"] if len(s["slices"]) > 1 else
                                  s["data_s"]), s["data_s"]) / 60
        lines.append(
            f"| {i} | {start:.0f}–{end:.0f} | {fmt(x['wall_s'], 1)} | {fmt(x['cpu_s'], 2)} | "
            f"{fmt(x['load_average_1min'], 1)} | {x['solves']} | {fmt(x['solve_ms_median'])} / "
            f"{fmt(x['solve_ms_p99'])} | {fmt(x['pose_latency_ms_median'])} / "
            f"{fmt(x['pose_latency_ms_p99'])} | {fmt(x['viwid_xy_median_m'], 3)} / "
            f"{fmt(x['viwid_xy_p90_m'], 3)} | {fmt(x['odometry_xy_median_m'], 3)} / "
            f"{fmt(x['odometry_xy_p90_m'], 3)} | {fmt(x.get('viwid_xy_aligned_median_m'), 3)} / "
            f"{fmt(x.get('alignment_yaw_deg'), 1)} / {fmt(x.get('alignment_shift_m'), 2)} | "
            f"{fmt(x.get('ap_xy_err_median_m'))} / {fmt(x.get('ap_xy_err_max_m'))} | "
            f"{fmt(x['rss_mb_end'], 1)} |")
    return "\n".join(lines)


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--raw", required=True)
    ap.add_argument("--mode", default="full")
    ap.add_argument("--out", required=True)
    a = ap.parse_args()
    r = Report()
    frontend(r, a.raw)
    estimator(r, a.raw)
    daemon(r, a.raw)
    s = soak(r, a.raw)
    with open(os.path.join(a.raw, "commit")) as f:
        commit = f.read().strip()
    now = datetime.datetime.now(datetime.timezone.utc).strftime("%Y-%m-%d %H:%M UTC")
    loads = []
    if os.path.exists(os.path.join(a.raw, "load.txt")):
        with open(os.path.join(a.raw, "load.txt")) as f:
            loads = [line.strip() for line in f if line.strip()]
    met = sum(1 for x in r.rows if x[4] is True)
    judged = sum(1 for x in r.rows if x[4] is not None)

    md = [f"# viwid performance report ({a.mode})", "",
          f"Generated by `deploy/perf-report.sh{' --quick' if a.mode == 'quick' else ''}` "
          f"on {now}, commit {commit}; machine: {machine()}. Release build, everything under "
          "`nice`; timings are medians of repetitions (the machine is shared: the load average "
          "during the soak is in its table). Targets: DESIGN §7 and issues 5 and 8.", "",
          "Load average (1 min) when each step started: " + ("; ".join(loads) or "n/a") + ".",
          "", f"**{met} of {judged} targets met.**", "",
          "| area | figure | measured | target | met |", "|---|---|---|---|---|"]
    for area, figure, text, target, ok in r.rows:
        mark = "—" if ok is None else ("**yes**" if ok else "**no**")
        md.append(f"| {area} | {figure} | {text} | {target} | {mark} |")
    md += ["", f"## Soak: {s['data_s'] / 3600:.1f} h of data, per "
           f"{(s['slices'][1]['start_s'] if len(s['slices']) > 1 else s['data_s']) / 60:.0f}-min "
           "slice of sensor time", "",
           f"{s['input']} input, {s['odometry']} odometry at {s['odometry_rate_hz']:.0f} Hz, "
           f"replayed in {s['wall_s']:.0f} s ({s['data_s'] / s['wall_s']:.0f}× real time) with at "
           f"most {s['max_outstanding']} odometry message(s) ahead of the poses; "
           f"{s['odometry_sent']} odometry sent, {s['poses_received']} poses received, "
           f"{s['dropped']} dropped, {s['rejected']} rejected ({s['rejections'] or 'none'}). "
           "Solve figures are the daemon's status at the slice's end (its last 1000 solves); pose "
           "latency is the daemon's own receive → publish time of each pose; errors are XY "
           "against the ground truth, the odometry beside them. The slices' accuracy is compared "
           "with viwid's own first slice, not with odometry, whose error grows with time. The "
           "SE(2)-aligned column fits each slice's track to the truth (rotation + shift): a "
           "small aligned error with a growing shift means the estimate's frame moved, not "
           "that it got noisier. The AP map column is the daemon's map (get_map) at the "
           "slice's end against the true APs. The "
           "full RSS timeline is in `docs/perf/soak.txt` and `report.json`.", "",
           soak_table(s), "",
           "## Reproduce", "", "```",
           "deploy/perf-report.sh           # full (~25-35 min on 2 shared cores)",
           "deploy/perf-report.sh --quick   # ~5 min, indicative only", "```", "",
           "The script lists each benchmark's exact command line; raw outputs land in "
           "`<build dir>/perf-raw/` (default `build-perf/perf-raw/`). Single benchmarks: "
           "`csi_bench`, `csi_accuracy` (docs/csi_frontend.md), "
           "`viwid_bench_estimator_latency`, `viwid_bench_estimator_accuracy` "
           "(docs/estimator.md), `daemon_bench` (docs/daemon.md), "
           "`test/bench/soak/viwid_soak --help`.", ""]
    os.makedirs(a.out, exist_ok=True)
    with open(os.path.join(a.out, "report.md"), "w") as f:
        f.write("\n".join(md))
    with open(os.path.join(a.out, "report.json"), "w") as f:
        json.dump({"mode": a.mode, "generated": now, "commit": commit, "machine": machine(),
                   "targets_met": met, "targets_judged": judged, "figures": r.figures,
                   "soak": s}, f, indent=1)
        f.write("\n")


if __name__ == "__main__":
    main()
