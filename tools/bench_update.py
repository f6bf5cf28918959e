#!/usr/bin/env python3
"""Progressive-update benchmark (issue 5's frame-rate test): runs `vkprt bench` on the default scene with
scenes/scripts/move_cube.json (the cube moves at t = 1 s) and reports, as medians over the runs, the frame
times while idle and while the update runs (median and 95th percentile, and their update/idle ratios), the
update's duration (edit to the frame that shows its last estimate) and the frames from the edit to the first
visible change. Two cases: the frame cap at 60 Hz (the thesis's criterion: update frame times within 5% of
idle, the update done in under 1.5 s, the first change within 3 frames) and uncapped.

Frame times are device times between the ends of successive frames' graphics work (what a display would show
them at). Every run also verifies that the final transfer equals a from-scratch bake (1e-4): `vkprt bench
--verify` runs frames until the update has settled, however long that takes while frames make progress, and
fails otherwise, so whether an update settles is not a time criterion; the times above are the only ones.

Usage: tools/bench_update.py [--vkprt build/vkprt] [--runs N] [--width W --height H] [--plots PREFIX]
                             [--device INDEX|NAME] [--quick] [--drag]
--drag adds scenes/scripts/drag_cube.json (the cube dragged for 1 s) through vkprt bench and, when a display
is there, through the real viewer with its HUD: the viewer's own report beside the bench's.
--plots PREFIX writes PREFIX.capped.{frames,convergence,passes}.png and PREFIX.uncapped.* (tools/plot-bench) of the
run whose update time is the median. --image-error adds, capped at 60 Hz, `vkprt bench --image-error` on the
move (and with --drag on the drag): the error of each shown frame against the converged one with the
convergence filter on and off, their means over the update and the ratio (and with --plots PREFIX.error.png,
PREFIX.drag.error.png). The last line of stdout is one JSON object with every figure.
"""

import argparse
import json
import os
import statistics
import subprocess
import sys
import tempfile

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
SCENE = os.path.join(ROOT, "scenes", "sphere_cube.gltf")
SCRIPT = os.path.join(ROOT, "scenes", "scripts", "move_cube.json")
DRAG = os.path.join(ROOT, "scenes", "scripts", "drag_cube.json")


def run(vkprt, cap, args, report, script=SCRIPT, viewer=False):
    if viewer:  # the real viewer (HUD on), paced like the bench, writing the same report
        cmd = [vkprt, "view", SCENE, "--script", script, "--frame-cap", str(cap), "--width", str(args.width),
               "--height", str(args.height), "--exit-after-script", "--report", report,
               "--capture", os.path.dirname(report)]
    else:
        cmd = [vkprt, "bench", SCENE, "--script", script, "--frame-cap", str(cap), "--width", str(args.width),
               "--height", str(args.height), "--verify", "--report", report]
    if args.device:
        cmd += ["--device", args.device]
    subprocess.run(cmd, check=True, capture_output=True, text=True)
    with open(report) as f:
        r = json.load(f)
    if not r.get("settled", False) or not r["updates"]:  # the viewer's report; the bench's --verify fails first
        sys.exit(f"bench_update: {' '.join(cmd)}: the update did not settle "
                 f"({r.get('remaining_samples', '?')} vertex samples left)")
    u = r["updates"][0]
    return {
        "report": report,
        "device": r["device"],
        "idle_median_ms": r["idle_ms"]["median"], "idle_p95_ms": r["idle_ms"]["p95"],
        "update_median_ms": r["update_ms"]["median"], "update_p95_ms": r["update_ms"]["p95"],
        "update_s": u["seconds"], "frames_to_first_visible": u["frames_to_first_visible"],
        "update_frames": u.get("frames", u["end_frame"] - u["start_frame"]),
        "rays": u["rays"], "vertices": u["vertices"],
        "final_max_diff": r["final_max_diff"] if r["final_max_diff"] is not None else 0.0,
    }


def case(vkprt, name, cap, args, tmp, script=SCRIPT, viewer=False):
    rows = [run(vkprt, cap, args, os.path.join(tmp, f"{name}.{i}.json"), script, viewer) for i in range(args.runs)]
    keys = ["idle_median_ms", "idle_p95_ms", "update_median_ms", "update_p95_ms", "update_s",
            "frames_to_first_visible", "update_frames"]
    out = {"case": name, "frame_cap_hz": cap, "runs": args.runs, "device": rows[0]["device"],
           "vertices": rows[0]["vertices"], "rays": rows[0]["rays"],
           "final_max_diff": max(r["final_max_diff"] for r in rows)}
    for k in keys:
        out[k] = statistics.median(r[k] for r in rows)
    # Ratios per run, then their median: one run's idle and update frames share the machine's state.
    out["update_s_min"] = min(r["update_s"] for r in rows)
    out["update_s_max"] = max(r["update_s"] for r in rows)
    out["median_ratio"] = statistics.median(r["update_median_ms"] / r["idle_median_ms"] for r in rows)
    out["p95_ratio"] = statistics.median(r["update_p95_ms"] / r["idle_p95_ms"] for r in rows)
    middle = sorted(rows, key=lambda r: r["update_s"])[len(rows) // 2]
    out["median_report"] = middle["report"]
    return out


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--vkprt", default=os.path.join(ROOT, "build", "vkprt"))
    ap.add_argument("--runs", type=int, default=5)
    ap.add_argument("--width", type=int, default=640)
    ap.add_argument("--height", type=int, default=360)
    ap.add_argument("--plots", metavar="PREFIX")
    ap.add_argument("--device")
    ap.add_argument("--quick", action="store_true", help="one run per case")
    ap.add_argument("--image-error", action="store_true",
                    help="also the shown frames' error against the converged one, convergence filter on and off")
    ap.add_argument("--drag", action="store_true",
                    help="also scenes/scripts/drag_cube.json (a 1 s drag) through vkprt bench and, with a display, "
                         "through the real viewer (vkprt view, HUD on), both capped at 60 Hz")
    args = ap.parse_args()
    if args.quick:
        args.runs = 1
    results = []
    cases = [("capped", 60, SCRIPT, False), ("uncapped", 0, SCRIPT, False)]
    if args.drag:
        cases.append(("drag bench", 60, DRAG, False))
        if os.environ.get("DISPLAY") or os.environ.get("WAYLAND_DISPLAY"):
            cases.append(("drag viewer", 60, DRAG, True))
        else:
            print("no display: the viewer's drag case is left out")
    with tempfile.TemporaryDirectory() as tmp:
        for name, cap, script, viewer in cases:
            try:
                c = case(args.vkprt, name.replace(" ", "_"), cap, args, tmp, script, viewer)
            except subprocess.CalledProcessError as e:
                sys.exit(f"bench_update: {' '.join(e.cmd)} failed: {e.stderr.strip()}")
            results.append(c)
            print(f"{name:11s} idle {c['idle_median_ms']:.2f} / {c['idle_p95_ms']:.2f} ms (median / p95), "
                  f"updating {c['update_median_ms']:.2f} / {c['update_p95_ms']:.2f} ms: ratios "
                  f"{c['median_ratio']:.3f} / {c['p95_ratio']:.3f}; update {c['update_s']:.2f} s "
                  f"({c['update_s_min']:.2f}-{c['update_s_max']:.2f}), first change "
                  f"after {c['frames_to_first_visible']:.0f} frame(s); max diff {c['final_max_diff']:.2g}")
            c["case"] = name
            if args.plots and not args.drag:
                subprocess.run([os.path.join(ROOT, "tools", "plot-bench"), c["median_report"], "--out",
                                f"{args.plots}.{name}"], check=True, capture_output=True)
            del c["median_report"]
        errors = []
        if args.image_error:
            for name, script in [("move", SCRIPT)] + ([("drag", DRAG)] if args.drag else []):
                report = os.path.join(tmp, f"error.{name}.json")
                cmd = [args.vkprt, "bench", SCENE, "--script", script, "--frame-cap", "60", "--width",
                       str(args.width), "--height", str(args.height), "--image-error", "--report", report]
                if args.device:
                    cmd += ["--device", args.device]
                try:
                    subprocess.run(cmd, check=True, capture_output=True, text=True)
                except subprocess.CalledProcessError as e:
                    sys.exit(f"bench_update: {' '.join(e.cmd)} failed: {e.stderr.strip()}")
                with open(report) as f:
                    r = json.load(f)
                runs = {run["filter"]: run for run in r["image_error"]["runs"]}
                e = {"case": name, "filtered_mean_rmse": runs[True]["mean_rmse"],
                     "raw_mean_rmse": runs[False]["mean_rmse"],
                     "ratio": runs[True]["mean_rmse"] / runs[False]["mean_rmse"] if runs[False]["mean_rmse"] else None,
                     "idle_median_ms": r["idle_ms"]["median"]}
                errors.append(e)
                print(f"image error ({name}, 60 Hz): mean RMSE over the update filtered {e['filtered_mean_rmse']:.5f}, "
                      f"raw {e['raw_mean_rmse']:.5f} (ratio {e['ratio']:.3f})")
                if args.plots:
                    out = args.plots if name == "move" else f"{args.plots}.{name}"
                    subprocess.run([os.path.join(ROOT, "tools", "plot-bench"), report, "--out", out], check=True,
                                   capture_output=True)
                    for kind in ("frames", "convergence", "passes"):  # those of the plain runs are the ones above
                        os.remove(f"{out}.{kind}.png")
    print(f"{args.runs} run(s) per case at {args.width}x{args.height} on {results[0]['device']}; criteria at "
          f"60 Hz: ratios <= 1.05, update < 1.5 s, first change <= 3 frames")
    print(json.dumps({"width": args.width, "height": args.height, "cases": results, "image_error": errors}))


if __name__ == "__main__":
    main()
