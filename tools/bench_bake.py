#!/usr/bin/env python3
"""Bake benchmark: runs `vkprt bake --json` and prints medians of samples/s and traced rays/s, beside the yardstick.

Cases, each at 400 samples per vertex and 5 bands: the default scene (scenes/sphere_cube.gltf, 10,450 vertices),
the chess set (scenes/chess_set/chess_set.gltf, 49,150 vertices) and, where ../shared/data is there, the scenes in
../shared/data/scenes (the flight helmet, the furnished living room, the sample building, the tea set, the Utah
teapot). On each: the Vulkan device, the CPU reference path (`vkprt bake --cpu`, every core) and the yardstick,
plain Embree 3 on every core tracing the same rays of the same estimator (build/tools/bench_embree, built with the
tests; tools/bench_embree.cpp), one after another in this run. Printed: each one's traced rays/s and the device's
and the CPU reference's as ratios to Embree's (issue 12's targets on a 2-core CPU through lavapipe: the device at
least the CPU reference, and at least 0.3x Embree, on every scene). Ratios hold on a slow day; absolute figures
do not. Without --quick, also the default scene at 10,000 samples (issue 4's target: under 20 s of bake time).

Usage: tools/bench_bake.py [--vkprt build/vkprt] [--embree build/tools/bench_embree] [--runs N]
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


SCENES = [("default scene", "scenes/sphere_cube.gltf"), ("chess set", "scenes/chess_set/chess_set.gltf")]
SHARED = os.path.join(os.path.dirname(ROOT), "shared", "data", "scenes")
SHARED_SCENES = [("flight helmet", "flight_helmet/FlightHelmet_geometry_only.gltf"),
                 ("furnished living room", "furnished_living_room/furnished_living_room.gltf"),
                 ("sample building", "sample_building/subpass_scene_opaque.gltf"),
                 ("tea set", "tea_set/tea_set_posed.gltf"),
                 ("Utah teapot", "utah_teapot/teapot.gltf")]


def embree(tool, scene, samples, runs):
    out = subprocess.run([tool, scene, "--samples", str(samples), "--runs", str(runs)], check=True,
                         capture_output=True, text=True).stdout
    return json.loads(out.strip().splitlines()[-1])["traced_rays_per_s"]


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--vkprt", default=os.path.join(ROOT, "build", "vkprt"))
    parser.add_argument("--embree", default=os.path.join(ROOT, "build", "tools", "bench_embree"))
    parser.add_argument("--runs", type=int, default=3)
    parser.add_argument("--device", default=None)
    parser.add_argument("--quick", action="store_true", help="skip the 10,000-sample case")
    args = parser.parse_args()
    if not os.path.exists(args.embree):
        sys.exit(f"bench_bake: {args.embree} is not built (it is built with the tests: make build)")
    device = ["--device", args.device] if args.device else []
    scenes = [(n, os.path.join(ROOT, p)) for n, p in SCENES]
    scenes += [(n, os.path.join(SHARED, p)) for n, p in SHARED_SCENES if os.path.exists(os.path.join(SHARED, p))]
    rows, table = [], []
    for name, scene in scenes:
        dev = case(args.vkprt, f"{name}, 400 samples", scene, 400, args.runs, device)
        cpu = case(args.vkprt, f"{name}, CPU reference", scene, 400, args.runs, ["--cpu"])
        yard = embree(args.embree, scene, 400, args.runs)
        entry = {"scene": name, "vertices": dev["vertices"], "device_rays_per_s": dev["traced_rays_per_s"],
                 "cpu_rays_per_s": cpu["traced_rays_per_s"], "embree_rays_per_s": yard,
                 "device_to_embree": dev["traced_rays_per_s"] / yard,
                 "cpu_to_embree": cpu["traced_rays_per_s"] / yard,
                 "device_to_cpu": dev["traced_rays_per_s"] / cpu["traced_rays_per_s"], "device_bake_s": dev["bake_s"]}
        print(f"{name:34s} Embree {yard / 1e6:7.2f} M rays/s; device / Embree {entry['device_to_embree']:.2f}x, "
              f"CPU reference / Embree {entry['cpu_to_embree']:.2f}x, device / CPU {entry['device_to_cpu']:.2f}x",
              flush=True)
        rows += [dev, cpu]
        table.append(entry)
    if not args.quick:
        rows.append(case(args.vkprt, "default scene, 10,000 samples", os.path.join(ROOT, "scenes/sphere_cube.gltf"),
                         10000, max(1, args.runs // 3), device))
    print(f"{'scene':24s} {'device':>8s} {'CPU ref':>8s} {'Embree':>8s}  {'dev/Emb':>7s} {'CPU/Emb':>7s} {'dev/CPU':>7s}"
          "   (M rays/s, 400 samples)")
    for e in table:
        print(f"{e['scene']:24s} {e['device_rays_per_s'] / 1e6:8.2f} {e['cpu_rays_per_s'] / 1e6:8.2f} "
              f"{e['embree_rays_per_s'] / 1e6:8.2f}  {e['device_to_embree']:7.2f} {e['cpu_to_embree']:7.2f} "
              f"{e['device_to_cpu']:7.2f}")
    print(json.dumps({"cases": rows, "scenes": table, "device": rows[0]["device"]}))


if __name__ == "__main__":
    sys.exit(main())
