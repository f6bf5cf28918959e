#!/usr/bin/env python3
"""Bake benchmark: runs `vkprt bake --json` and prints medians of samples/s and traced rays/s.

Cases: the default scene (scenes/sphere_cube.gltf, 10,450 vertices) at 400 and 10,000 samples per vertex and
the chess set (scenes/chess_set/chess_set.gltf, 49,150 vertices) at 1,024, on the Vulkan device, and the CPU
reference path on the default scene at 400 beside them: the device-to-CPU ratio of traced rays/s holds on any
machine, where absolute figures do not. Targets (issue 4, 2-core CPU through lavapipe): the default scene at
400 samples under 1 s of bake time, at 10,000 under 20 s.

Beside them, the yardstick: the independent Embree reference tracer (build/tools/bench_reference, built with the
tests) on the same scenes and estimator, and vkprt's ratio to it.

Usage: tools/bench_bake.py [--vkprt build/vkprt] [--reference build/tools/bench_reference] [--runs N]
       [--device INDEX|NAME] [--quick]
The last line of stdout is one JSON object with every figure.
"""

import argparse
import json
import os
import statistics
import subprocess
import sys

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))


def bake(vkprt, scene, samples, extra):
    cmd = [vkprt, "bake", os.path.join(ROOT, scene), "--samples", str(samples), "--json"] + extra
    out = subprocess.run(cmd, check=True, capture_output=True, text=True).stdout
    return json.loads(out.strip().splitlines()[-1])


def case(vkprt, name, scene, samples, runs, extra):
    results = [bake(vkprt, scene, samples, extra) for _ in range(runs)]
    row = {
        "case": name,
        "device": results[0]["device"],
        "vertices": results[0]["vertices"],
        "samples_per_vertex": samples,
        "runs": runs,
        "bake_s": statistics.median(r["bake_s"] for r in results),
        "samples_per_s": statistics.median(r["samples_per_s"] for r in results),
        "traced_rays_per_s": statistics.median(r["traced_rays_per_s"] for r in results),
        "bvh_build_s": statistics.median(r["bvh_build_s"] for r in results),
    }
    print(f"{name:34s} {row['device'][:28]:28s} bake {row['bake_s']:8.3f} s   "
          f"{row['samples_per_s'] / 1e6:8.2f} M samples/s   {row['traced_rays_per_s'] / 1e6:7.2f} M rays/s  "
          f"(median of {runs})", flush=True)
    return row


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--vkprt", default=os.path.join(ROOT, "build", "vkprt"))
    parser.add_argument("--reference", default=os.path.join(ROOT, "build", "tools", "bench_reference"))
    parser.add_argument("--runs", type=int, default=3)
    parser.add_argument("--device", default=None)
    parser.add_argument("--quick", action="store_true", help="skip the 10,000-sample case")
    args = parser.parse_args()
    device = ["--device", args.device] if args.device else []
    rows = [
        case(args.vkprt, "default scene, 400 samples", "scenes/sphere_cube.gltf", 400, args.runs, device),
        case(args.vkprt, "CPU reference, default, 400", "scenes/sphere_cube.gltf", 400, args.runs, ["--cpu"]),
    ]
    if not args.quick:
        rows.append(case(args.vkprt, "default scene, 10,000 samples", "scenes/sphere_cube.gltf", 10000,
                         max(1, args.runs // 3), device))
    rows.append(case(args.vkprt, "chess set, 1,024 samples", "scenes/chess_set/chess_set.gltf", 1024,
                     max(1, args.runs // 3), device))
    ratio = rows[0]["traced_rays_per_s"] / rows[1]["traced_rays_per_s"]
    print(f"device / CPU reference traced rays/s on the default scene: {ratio:.2f}x")
    # The yardstick: the independent Embree reference (tests/reference, every core) on the same scenes and
    # estimator, in this same run: a slow day slows it too, a slow change does not.
    yardstick = {}
    if os.path.exists(args.reference):
        for name, scene, samples in [("default scene, 400 samples", "scenes/sphere_cube.gltf", 400),
                                     ("chess set, 1,024 samples", "scenes/chess_set/chess_set.gltf", 1024)]:
            out = subprocess.run([args.reference, os.path.join(ROOT, scene), "--samples", str(samples),
                                  "--runs", str(max(1, args.runs // 3))], check=True, capture_output=True,
                                 text=True).stdout
            ref = json.loads(out.strip().splitlines()[-1])
            vkprt_row = next(r for r in rows if r["case"] == name)
            yardstick[name] = {"embree_rays_per_s": ref["traced_rays_per_s"],
                               "vkprt_to_embree": vkprt_row["traced_rays_per_s"] / ref["traced_rays_per_s"]}
            print(f"{name:34s} Embree reference {ref['traced_rays_per_s'] / 1e6:7.2f} M rays/s; "
                  f"vkprt / Embree {yardstick[name]['vkprt_to_embree']:.2f}x", flush=True)
    else:
        print(f"no yardstick: {args.reference} is not built (it is built with the tests)")
    print(json.dumps({"cases": rows, "device_to_cpu_rays_ratio": ratio, "yardstick": yardstick}))


if __name__ == "__main__":
    sys.exit(main())
