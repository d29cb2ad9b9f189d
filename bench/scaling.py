"""Analysis of the scaling case (bench/cases/90_scaling.sh): time per particle-step
against the particle count in 3D and 2D, 2 threads against 1, and memory per particle.

Reads every bench/results/runs/scaling/*/run*/summary.txt and the peak resident set the case
recorded beside it (RUN.rss, kB, from /usr/bin/time); writes scaling.csv, scaling.png and the
report section scaling.md. Everything is measured; the targets quoted are those of
docs/speed.md."""
import argparse
import glob
import os
import re

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

from benchlib import read_summary  # noqa: E402


def load(runs):
    """Every run directory's row; repeats (RUN_rK) of the same run are reduced to the fastest
    (the fastest loop, with the fastest steady cost of the repeats beside it)."""
    rows = []
    for d in sorted(glob.glob(os.path.join(runs, "*"))):
        name = os.path.basename(d)
        for path in sorted(glob.glob(os.path.join(d, "run*"))):
            m = re.fullmatch(r"(run(?:_1t|_cpu\d+)?)(?:_r(\d+))?", os.path.basename(path))
            if not m or not os.path.isdir(path):
                continue
            run, rep = m.group(1), int(m.group(2) or 1)
            s = read_summary(path)
            if not s:
                continue
            rss = None
            p = os.path.join(d, f"{os.path.basename(path)}.rss")
            if os.path.isfile(p):
                with open(p) as f:
                    last = [ln for ln in f.read().split() if ln.isdigit()]
                    rss = int(last[-1]) * 1024 if last else None
            n, steps = int(s["particles"]), int(s["steps"])
            loop = s["wall_s"] - s.get("output_wall_s", 0.0)
            # the steady cost: steps 2 .. steps (the first step carries the one-off first touch
            # of the work arrays and the full sort from the generator's order)
            first = s.get("first_step_wall_s", 0.0) if steps > 1 else 0.0
            steady = 1e9 * (loop - first) / ((steps - (1 if first else 0)) * n)
            rows.append(dict(case=name, dim=3 if name.startswith("3d") else 2, run=run,
                             threads=int(s["threads"]), particles=n, steps=steps,
                             loop_s=loop, first_step_s=first,
                             ns_per_pstep=1e9 * loop / (steps * n), ns_steady=steady,
                             psteps_per_s=steps * n / loop,
                             pairs_per_s=s["pair_interactions_per_s"] * s["wall_s"] / loop,
                             rss=rss, repeats=1, repeat=rep,
                             latency_ns=read_latency(os.path.join(d, f"{os.path.basename(path)}.pp"))))
    best = {}
    for r in rows:
        key = (r["case"], r["run"])
        b = best.get(key)
        if b is None:
            best[key] = r
            continue
        keep = r if r["loop_s"] < b["loop_s"] else b
        # the fastest whole loop, and the fastest steady cost (not always the same repeat)
        keep = dict(keep, repeats=b["repeats"] + 1, ns_steady=min(r["ns_steady"], b["ns_steady"]),
                    rss=max(x for x in (r["rss"], b["rss"], 0) if x is not None) or None)
        best[key] = keep
    return [best[k] for k in sorted(best)], rows


def read_latency(path):
    """The core-to-core latencies (ns) bench/pingpong.c wrote around a 2-thread run, [] when
    none were probed"""
    if not os.path.isfile(path):
        return []
    with open(path) as f:
        return [float(ln.split("=")[1]) for ln in f if ln.startswith("one_way_ns")]


def latency_table(raw, case):
    """Markdown lines: each repeat of a thread-comparison size, its 2-thread and 1-thread loops
    and the core-to-core latency around the 2-thread run"""
    reps = sorted({r["repeat"] for r in raw if r["case"] == case})
    lines, ratios = [], []
    for k in reps:
        two = next((r for r in raw if r["case"] == case and r["run"] == "run" and r["repeat"] == k), None)
        one = next((r for r in raw if r["case"] == case and r["run"] == "run_1t" and r["repeat"] == k), None)
        if not two or not one or not two["latency_ns"]:
            continue
        lat = " / ".join(f"{x:.0f}" for x in two["latency_ns"])
        ratios.append(one["loop_s"] / two["loop_s"])
        lines.append(f"| {k} | {lat} | {two['loop_s']:.3f} | {one['loop_s']:.3f} | "
                     f"{ratios[-1]:.2f} |")
    if not lines:
        return []
    ratios.sort()
    mid = len(ratios) // 2
    median = ratios[mid] if len(ratios) % 2 else 0.5 * (ratios[mid - 1] + ratios[mid])
    return ["", f"  Each repeat of {case}: the core-to-core latency just before / after the "
            "2-thread run (bench/pingpong.c), and the speed-up of that repeat's own pair of runs:",
            "", "| repeat | latency (ns) | 2 threads (s) | 1 thread (s) | speed-up |",
            "|---:|---|---:|---:|---:|"] + lines + [
            "", f"  Median of the repeats' own speed-ups: {median:.2f} (from {ratios[0]:.2f} to "
            f"{ratios[-1]:.2f}). The speed-up above pairs the fastest 2-thread run with the "
            "fastest 1-thread run, which need not come from the same repeat.", ""]


def spread(vals):
    return (max(vals) / min(vals) - 1) * 100 if vals else float("nan")


def main():
    ap = argparse.ArgumentParser(description=__doc__)
    ap.add_argument("--runs", required=True)
    ap.add_argument("--out", required=True)
    a = ap.parse_args()
    rows, raw = load(a.runs)
    if not rows:
        raise SystemExit("scaling: no runs with a summary.txt")
    with open(os.path.join(a.out, "scaling.csv"), "w") as f:
        keys = list(rows[0].keys())
        f.write(",".join(keys) + "\n")
        for r in rows:
            f.write(",".join("/".join(f"{x:.0f}" for x in r[k]) if isinstance(r[k], list)
                             else str(r[k]) for k in keys) + "\n")
    md = ["## Scaling: cost per particle-step, threads and memory", "",
          "The 3D SPHERIC Test 2 box (case 50's geometry) and the 2D dam break (case 10's) at "
          "several resolutions, each run from rest for a fixed number of steps with default "
          "physics (bench/cases/90_scaling.sh). Loop = wall_s - output_wall_s: the time loop "
          "less its snapshot and checkpoint writes. Time per particle-step, whole loop = loop / "
          "(steps x particles); steady = (loop - first_step_wall_s) / ((steps - 1) x particles), "
          "without the first step, which carries the one-off first touch of the work arrays and "
          "the full sort from the generator's order (2-3 steady steps' worth; at 10^6 particles "
          "the runs are only 8-14 steps long, so it would weigh 15-25 % there and 1 % at 10^4). "
          "Each figure is the "
          f"fastest of {max(r['repeats'] for r in rows)} repeats (each repeat goes round all the "
          "sizes, and the 1-thread runs follow their 2-thread twins; this machine's speed drifts "
          "within minutes). "
          "Memory: the run's peak resident set (/usr/bin/time).", "",
          "| case | threads | particles | steps | loop (s) | first step (s) | ns per particle-step, "
          "whole loop | steady | particle-steps/s | pair interactions/s | peak RSS (MB) |",
          "|---|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|"]
    for r in rows:
        rss = f"{r['rss'] / 2**20:.0f}" if r["rss"] else ""
        th = f"{r['threads']} (CPU {r['run'][7:]})" if r["run"].startswith("run_cpu") else r["threads"]
        md.append(f"| {r['case']} | {th} | {r['particles']:,} | {r['steps']:,} | "
                  f"{r['loop_s']:.2f} | {r['first_step_s']:.3f} | {r['ns_per_pstep']:.0f} | "
                  f"{r['ns_steady']:.0f} | {r['psteps_per_s'] / 1e6:.2f} M | "
                  f"{r['pairs_per_s'] / 1e6:.1f} M | {rss} |")
    md.append("")
    for dim in (3, 2):
        two = sorted((r for r in rows if r["dim"] == dim and r["run"] == "run"),
                     key=lambda r: r["particles"])
        if len(two) < 2:
            continue
        ns = [r["ns_steady"] for r in two]
        whole = [r["ns_per_pstep"] for r in two]
        md.append(f"{dim}D, 2 threads, {two[0]['particles']:,} to {two[-1]['particles']:,} "
                  f"particles: steady time per particle-step from {min(ns):.0f} to {max(ns):.0f} "
                  f"ns, a spread of {spread(ns):.0f} % (target: within 20 %); over the whole "
                  f"loops, first step included, {min(whole):.0f} to {max(whole):.0f} ns "
                  f"({spread(whole):.0f} %).")
        if all(r["rss"] for r in (two[0], two[-1])):
            slope = (two[-1]["rss"] - two[0]["rss"]) / (two[-1]["particles"] - two[0]["particles"])
            md.append(f"{dim}D memory: {slope:.0f} bytes per particle (peak RSS slope between the "
                      f"smallest and the largest run; target: at most 300 in 3D).")
        md.append("")
    for r1 in (r for r in rows if r["run"] == "run_1t"):
        r2 = next((r for r in rows if r["case"] == r1["case"] and r["run"] == "run"), None)
        if not r2:
            continue
        md.append(f"Threads, {r1['case']} ({r1['particles']:,} particles): 1 thread "
                  f"{r1['psteps_per_s'] / 1e6:.2f} M particle-steps/s, 2 threads "
                  f"{r2['psteps_per_s'] / 1e6:.2f} M: speed-up "
                  f"{r1['loop_s'] / r2['loop_s']:.2f} (target: at least 1.8).")
        pins = sorted((r for r in rows if r["case"] == r1["case"] and r["run"].startswith("run_cpu")),
                      key=lambda r: r["run"])
        if len(pins) >= 2:
            # both CPUs busy all the time with perfect balance: the rates add up
            bound = r1["loop_s"] * sum(1 / r["loop_s"] for r in pins)
            fast = min(r["loop_s"] for r in pins + [r1])
            ideal = 1 / sum(1 / r["loop_s"] for r in pins)
            md.append("  1 thread pinned to each CPU: " + ", ".join(
                f"CPU {r['run'][7:]} {r['loop_s']:.2f} s" for r in pins) +
                f"; the slower runs at {100 * min(r['loop_s'] for r in pins) / max(r['loop_s'] for r in pins):.0f} % "
                f"of the faster's speed, so 2 threads can be at most {bound:.2f} times faster than "
                f"the unpinned 1-thread run (the two CPUs' rates added). Against the fastest "
                f"1-thread run ({fast:.2f} s) the speed-up is {fast / r2['loop_s']:.2f}; the "
                f"2-thread run takes {r2['loop_s']:.2f} s where the two CPUs' rates added would "
                f"take {ideal:.2f} s, a parallel efficiency of {100 * ideal / r2['loop_s']:.0f} % "
                f"(1.8 on two equal cores is 90 %).")
        md += latency_table(raw, r1["case"])
    md.append("")
    fig, ax = plt.subplots(figsize=(6.4, 4))
    for dim, mk in ((3, "o-"), (2, "s-")):
        two = sorted((r for r in rows if r["dim"] == dim and r["run"] == "run"),
                     key=lambda r: r["particles"])
        if two:
            ax.plot([r["particles"] for r in two], [r["ns_steady"] for r in two], mk,
                    label=f"{dim}D, 2 threads, steady")
            ax.plot([r["particles"] for r in two], [r["ns_per_pstep"] for r in two], mk[0] + ":",
                    color=ax.lines[-1].get_color(), alpha=0.6,
                    label=f"{dim}D, whole loop (first step included)")
    ax.set_xscale("log")
    ax.set_ylim(bottom=0)
    ax.set_xlabel("particles")
    ax.set_ylabel("ns per particle-step")
    ax.set_title("spate-solve: cost per particle-step against size")
    ax.grid(True, which="both", alpha=0.3)
    ax.legend()
    fig.tight_layout()
    fig.savefig(os.path.join(a.out, "scaling.png"), dpi=110)
    md.append("![cost per particle-step](img/scaling.png)\n")
    with open(os.path.join(a.out, "scaling.md"), "w") as f:
        f.write("\n".join(md) + "\n")


if __name__ == "__main__":
    main()
