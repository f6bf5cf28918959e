#!/usr/bin/env python3
"""tools/make_soak_script.py [--duration S] [--out FILE]: writes the soak's session script for the default scene
(scenes/sphere_cube.gltf): over S seconds of session time (default 1000: 20,000 frames at `--fixed-step 0.05`),
with no pause, the cube and the sphere dragged back and forth, the lighting turning, the probe switched among
the bundled ones, the sample count stepped between 64, 128 and 256, and the cube bent and unbent. Deterministic:
the same file every run."""
import argparse
import json
import os

PROBES = ["scenes/probes/immenstadter_horn_1k.hdr", "scenes/probes/lebombo_1k.hdr",
          "scenes/probes/potsdamer_platz_1k.hdr", "scenes/probes/rooitou_park_1k.hdr",
          "scenes/probes/venice_sunset_1k.hdr"]
SAMPLES = [64, 128, 256]


def events(duration):
    out = []
    t = 0.0
    k = 0
    while t + 2.0 <= duration:  # drags: 2 s cycles, there and back, one object then the other
        obj = "Cube" if k % 2 == 0 else "Sphere"
        out.append({"t": round(t, 3), "object": obj, "translate": [0.3, 0, 0.15], "over": 1.0})
        out.append({"t": round(t + 1.0, 3), "object": obj, "translate": [-0.3, 0, -0.15], "over": 1.0})
        t += 2.0
        k += 1
    t = 0.0
    while t + 5.0 <= duration:  # the lighting turns all the time, 5 s a step
        out.append({"t": round(t, 3), "lighting_rotate": [0, 1, 0, 15], "over": 5.0})
        t += 5.0
    for i, t in enumerate(range(25, int(duration), 50)):  # a probe switch every 50 s
        out.append({"t": float(t), "probe": PROBES[i % len(PROBES)]})
    for i, t in enumerate(range(40, int(duration), 100)):  # the sample count every 100 s
        out.append({"t": float(t), "samples": SAMPLES[i % len(SAMPLES)]})
    for i, t in enumerate(range(10, int(duration) - 5, 20)):  # bends: up over 4 s, back over 4 s
        out.append({"t": float(t), "object": "Cube", "deform": "bend", "amount": 0.3, "over": 4.0})
        out.append({"t": float(t + 5), "object": "Cube", "deform": "bend", "amount": 0.0, "over": 4.0})
    out.sort(key=lambda e: e["t"])
    return out


def main():
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--duration", type=float, default=1000.0)
    parser.add_argument("--out", default="scenes/scripts/soak.json")
    args = parser.parse_args()
    script = {"duration": args.duration, "events": events(args.duration)}
    tmp = args.out + ".tmp"
    with open(tmp, "w") as f:
        json.dump(script, f, indent=0)
        f.write("\n")
    os.replace(tmp, args.out)
    print(f"{args.out}: {len(script['events'])} events over {args.duration:g} s")


if __name__ == "__main__":
    main()
