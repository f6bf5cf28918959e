#!/usr/bin/env python3
"""Frame-cost sweep (issue 12): what an idle frame costs and what that cost grows with. Runs `vkprt bench` with
an empty script, uncapped, on the default scene (scenes/sphere_cube.gltf) and the chess set
(scenes/chess_set/chess_set.gltf) at 160x90, 640x360 and 1280x720, and prints per case the median idle frame
time (device time between the ends of successive frames' graphics work, the report's idle_ms), the median graphics
time and its split into passes (the report's idle_pass_ms: radiance, background, scene), with the scene's
pixels, objects and triangles; then a least-squares fit per scene of frame time against pixels (the fixed cost
and the cost per megapixel). An idle frame reuses the last frame's per-vertex radiance (ScenePass::record), so
each scene also runs at 640x360 with the lighting turning all the time ("turning"): every frame then computes
it, and the radiance column shows what that pass costs.

Each case runs --runs times (default 3), the cases interleaved so that a slow spell of the machine spreads over all
of them; a case's figures are the medians over its runs. The transfer is baked at --samples 64 (a frame reads the
same 5 bands whatever the sample count, so the frame does not depend on it; the bake is the slow part of a run).
The machine's speed drifts (a loaded or slow day runs everything up to 2x slower), so the yardstick beside the
figures is the default scene's 160x90 frame measured in the same run, at its start and at its end: compare
figures from different runs as ratios to it, never as they are. Where build/tools/bench_embree exists (the test
build with Debian's libembree-dev), Embree's traced rays/s on the default scene at the run's start and end are
printed too: a yardstick that no change to vkprt moves (14-21 M rays/s on a quiet day of the 2-core CI machine).

Usage: tools/bench_frame.py [--vkprt build/vkprt] [--embree build/tools/bench_embree] [--runs N] [--frames N]
                            [--device INDEX|NAME] [--quick]
--quick: one run of each case, 80 frames. The last line of stdout is one JSON object with every figure.
"""

import argparse
import json
import os
import statistics
import subprocess
import sys
import tempfile

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
SCENES = [("default", os.path.join(ROOT, "scenes", "sphere_cube.gltf")),
          ("chess", os.path.join(ROOT, "scenes", "chess_set", "chess_set.gltf"))]
SIZES = [(160, 90), (640, 360), (1280, 720)]
PASSES = ("radiance", "background", "scene")


def bench(args, scene, width, height, tmp, turning=False):
    script = os.path.join(tmp, "turning.json" if turning else "empty.json")
    with open(script, "w") as f:  # frames run until --frames stops them: no edit, no update
        f.write('{"duration": 1000.0, "events": [%s]}'
                % ('{"t": 0.0, "lighting_rotate": [0, 1, 0, 36000], "over": 1000.0}' if turning else ""))
    report = os.path.join(tmp, "report.json")
    cmd = [args.vkprt, "bench", scene, "--script", script, "--frames", str(args.frames), "--frame-cap", "0",
           "--samples", "64", "--width", str(width), "--height", str(height), "--report", report]
    if args.device:
        cmd += ["--device", args.device]
    done = subprocess.run(cmd, capture_output=True, text=True)
    if done.returncode != 0:
        sys.exit(f"bench_frame: {' '.join(cmd)} failed ({done.returncode}): {done.stderr.strip()}")
    with open(report) as f:
        r = json.load(f)
    if not r["idle_pass_ms"]:
        sys.exit(f"bench_frame: {r['device']} reports no timestamps: no per-pass times to show")
    return r


def fit(xs, ys):  # least squares y = a + b x
    mx, my = statistics.fmean(xs), statistics.fmean(ys)
    sxx = sum((x - mx) ** 2 for x in xs)
    b = sum((x - mx) * (y - my) for x, y in zip(xs, ys)) / sxx if sxx else 0.0
    return my - b * mx, b


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--vkprt", default=os.path.join(ROOT, "build", "vkprt"))
    ap.add_argument("--runs", type=int, default=3)
    ap.add_argument("--frames", type=int, default=150)
    ap.add_argument("--device")
    ap.add_argument("--embree", default=os.path.join(ROOT, "build", "tools", "bench_embree"))
    ap.add_argument("--quick", action="store_true")
    args = ap.parse_args()
    if args.quick:
        args.runs, args.frames = 1, 80
    cases = [(name, path, w, h, False) for name, path in SCENES for w, h in SIZES]
    cases += [(name, path, 640, 360, True) for name, path in SCENES]
    runs = {c[:1] + c[2:]: [] for c in cases}
    yardstick, embree = [], []
    with tempfile.TemporaryDirectory() as tmp:
        def measure_yardstick():
            yardstick.append(bench(args, SCENES[0][1], *SIZES[0], tmp)["idle_ms"]["median"])
            if os.access(args.embree, os.X_OK):
                out = subprocess.run([args.embree, SCENES[0][1], "--samples", "400", "--runs", "3"], check=True,
                                     capture_output=True, text=True).stdout
                embree.append(json.loads(out.strip().splitlines()[-1])["traced_rays_per_s"])

        measure_yardstick()
        for _ in range(args.runs):
            for name, path, w, h, turning in cases:
                runs[(name, w, h, turning)].append(bench(args, path, w, h, tmp, turning))
        measure_yardstick()

    first = next(iter(runs.values()))[0]
    device = first["device"]
    print(f"bench_frame on {device}: idle frames, uncapped, medians of {args.runs} run(s) of {args.frames} frames")
    print(f"yardstick: the default scene's 160x90 frame, {yardstick[0]:.2f} ms at the start of this run, "
          f"{yardstick[1]:.2f} ms at its end"
          + (f"; Embree (2 threads) {embree[0] / 1e6:.1f} and {embree[1] / 1e6:.1f} M rays/s" if embree else ""))
    print(f"{'scene':15} {'size':>9} {'pixels':>8} {'objects':>7} {'triangles':>9} {'frame ms':>9} {'graphics':>9} "
          + " ".join(f"{p:>10}" for p in PASSES) + f" {'vs yardstick':>12}")
    figures = []
    ystick = statistics.median(yardstick)
    for (name, w, h, turning), rs in runs.items():
        med = lambda get: statistics.median(get(r) for r in rs)
        row = {"scene": name, "turning": turning, "width": w, "height": h, "pixels": w * h, "objects": rs[0]["objects"],
               "vertices": rs[0]["vertices"], "triangles": rs[0]["triangles"],
               "frame_ms": med(lambda r: r["idle_ms"]["median"]),
               "graphics_ms": med(lambda r: r["idle_graphics_ms"]["median"]),
               "passes_ms": {p: med(lambda r: r["idle_pass_ms"].get(p, 0.0)) for p in PASSES}}
        figures.append(row)
        label = name + (" turning" if turning else "")
        print(f"{label:15} {w:>4}x{h:<4} {w * h:>8} {row['objects']:>7} {row['triangles']:>9} {row['frame_ms']:>9.2f} "
              f"{row['graphics_ms']:>9.2f} " + " ".join(f"{row['passes_ms'][p]:>10.2f}" for p in PASSES)
              + f" {row['frame_ms'] / ystick:>11.2f}x")
    print("what the frame grows with (least squares over the sizes, frame ms = fixed + per megapixel x pixels):")
    fits = {}
    for name, _ in SCENES:
        rows = [f for f in figures if f["scene"] == name and not f["turning"]]
        a, b = fit([f["pixels"] * 1e-6 for f in rows], [f["frame_ms"] for f in rows])
        sa, sb = fit([f["pixels"] * 1e-6 for f in rows], [f["passes_ms"]["scene"] for f in rows])
        fits[name] = {"fixed_ms": a, "ms_per_megapixel": b, "scene_pass_fixed_ms": sa,
                      "scene_pass_ms_per_megapixel": sb, "triangles": rows[0]["triangles"],
                      "objects": rows[0]["objects"], "vertices": rows[0]["vertices"]}
        print(f"  {name:8} fixed {a:6.2f} ms + {b:6.2f} ms per megapixel ({rows[0]['triangles']} triangles, "
              f"{rows[0]['vertices']} vertices, {rows[0]['objects']} objects; the scene pass alone: {sa:.2f} ms + "
              f"{sb:.2f} ms per megapixel)")
    if "default" in fits and "chess" in fits:
        d, c = fits["default"], fits["chess"]
        dt = c["triangles"] - d["triangles"]
        if dt:
            print(f"  between the two scenes: {1e3 * (c['fixed_ms'] - d['fixed_ms']) / dt * 1e3:.1f} us of fixed cost per "
                  f"thousand triangles, {1e3 * (c['ms_per_megapixel'] - d['ms_per_megapixel']) / dt:.3f} ms per "
                  f"megapixel per thousand triangles")
    print(json.dumps({"device": device, "runs": args.runs, "frames": args.frames, "yardstick_ms": yardstick,
                      "embree_rays_per_s": embree,
                      "figures": figures, "fits": fits}))


if __name__ == "__main__":
    main()
