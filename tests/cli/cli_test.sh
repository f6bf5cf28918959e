#!/usr/bin/env bash
# tests/cli/cli_test.sh VKPRT SOURCE_DIR: the CLI's contract: --help describes every option, bad input gives
# one line naming the file or argument and exit status 2, and `vkprt render` writes a real image.
set -u
vkprt=$1
src=$2
source "$src/tests/cli/common.sh" # $tmp, $python, fail, expect_error

# Help texts.
"$vkprt" --help >"$tmp/help" || fail "vkprt --help failed"
for c in render bake sh demo devices cache; do grep -q "$c" "$tmp/help" || fail "vkprt --help does not list $c"; done
"$vkprt" render --help >"$tmp/rhelp" || fail "vkprt render --help failed"
for o in --probe --probe-layout --out --width --height --camera --exposure --tonemap --no-background --device --validate; do
  grep -q -- "$o" "$tmp/rhelp" || fail "vkprt render --help does not describe $o"
done

# Bad input: one line, the file or argument named, status 2.
scene=$src/scenes/sphere_cube.gltf
printf 'not a gltf' >"$tmp/broken.gltf"
printf 'garbage' >"$tmp/broken.exr"
: >"$tmp/empty.hdr"
expect_error 2 "$tmp/missing.gltf" render "$tmp/missing.gltf"
expect_error 2 "$tmp/broken.gltf" render "$tmp/broken.gltf"
expect_error 2 "$tmp/missing.exr" render "$scene" --probe "$tmp/missing.exr"
expect_error 2 "$tmp/broken.exr" render "$scene" --probe "$tmp/broken.exr"
expect_error 2 "$tmp/empty.hdr" render "$scene" --probe "$tmp/empty.hdr"
expect_error 2 "--width" render "$scene" --width abc
# A newline or carriage return in a file name or an argument is '?' in the message, which stays one line.
expect_error 2 "$tmp/line?break.gltf: " bake "$tmp/line"$'\n'"break.gltf"
expect_error 2 "--samples: '1?2'" bake "$scene" --samples 1$'\r'2
expect_error 2 "unknown command 'ba?ke'" ba$'\n'ke "$scene"
expect_error 2 "--bogus" render "$scene" --bogus
expect_error 2 "--camera" render "$scene" --camera 1,2,3
expect_error 2 "--tonemap" render "$scene" --tonemap filmic
expect_error 2 "--out" render "$scene" --out "$tmp/x.jpg"
expect_error 2 "--display" render "$scene" --display sepia
expect_error 2 "--ambient" render "$scene" --ambient -1
expect_error 2 "--shown-bands" render "$scene" --shown-bands 9
expect_error 2 "--device" render "$scene" --device no-such-device-anywhere
expect_error 2 "has 1 scene(s)" render "$scene" --scene 1
expect_error 2 "has no camera node of that name (it has no cameras)" render "$scene" --camera-node Eye
expect_error 2 "has 1 scene(s)" bake "$scene" --scene 3
expect_error 2 "--weld: 200 is out of range" bake "$scene" --weld 200

# Device faults: one line, status 1. No Vulkan driver (the loader is pointed at a driver file that is not there):
# the line says what to install. A missing or damaged SPIR-V file (VKPRT_SPIRV_DIR): the file is named.
VK_DRIVER_FILES=$tmp/no-driver.json VK_ICD_FILENAMES=$tmp/no-driver.json \
  expect_error 1 "apt install mesa-vulkan-drivers" bake "$scene" --samples 16
VK_DRIVER_FILES=$tmp/no-driver.json VK_ICD_FILENAMES=$tmp/no-driver.json \
  expect_error 1 "apt install mesa-vulkan-drivers" sh "$src/scenes/probes/lebombo_1k.hdr"
# No Vulkan loader at all (the launcher is pointed at a loader file that is not there): the same hint, status 1,
# where the dynamic linker would have stopped a vkprt linked to libvulkan with status 127.
VKPRT_VULKAN_LOADER=$tmp/no-loader/libvulkan.so.1 expect_error 1 \
  "vkprt: no Vulkan loader ($tmp/no-loader/libvulkan.so.1: cannot open shared object file: No such file or directory); install a Vulkan driver: on Debian and Ubuntu, apt install mesa-vulkan-drivers libvulkan1" \
  bake "$scene" --samples 16
readelf -d "$vkprt" | grep -q 'NEEDED.*libvulkan' && fail "the vkprt executable links libvulkan (so a machine without it cannot start it)"
spirv=$(dirname "$vkprt")/spirv
mkdir -p "$tmp/spv-missing" "$tmp/spv-truncated"
for f in "$spirv"/*.spv; do head -c 64 "$f" >"$tmp/spv-truncated/${f##*/}"; done
VKPRT_SPIRV_DIR=$tmp/spv-missing expect_error 1 "$tmp/spv-missing/transfer_batch.comp.spv: compiled shader not found" \
  bake "$scene" --samples 16
VKPRT_SPIRV_DIR=$tmp/spv-truncated expect_error 1 "$tmp/spv-truncated/transfer_batch.comp.spv: its instruction at word" \
  bake "$scene" --samples 16
# --weld: the cube's 90-degree edges stay hard at 60 degrees and weld at 95 (10,450 vertices to 10,266).
"$vkprt" bake "$scene" --samples 16 --weld 60 | grep -q ": 5 objects, 10450 vertices" || fail "--weld 60 welded a hard edge"
"$vkprt" bake "$scene" --samples 16 --weld 95 | grep -q ": 5 objects, 10266 vertices" || fail "--weld 95 did not weld the cube's edges"
expect_error 2 "--max-edge: 2 is out of range" bake "$scene" --max-edge 2
# --max-edge: the floor's and walls' long edges split; the bake and the render see the same, larger vertex count.
"$vkprt" bake "$scene" --samples 16 --max-edge 0.01 --json >"$tmp/refined" 2>/dev/null || fail "bake --max-edge failed"
"$python" -c 'import json, sys; v = json.loads(open(sys.argv[1]).read().splitlines()[-1])["vertices"]; sys.exit(0 if v > 2 * 10450 else 1)' \
  "$tmp/refined" || fail "--max-edge 0.01 did not refine the floor and the walls"
expect_error 2 "frobnicate" frobnicate
probe=$src/scenes/probes/potsdamer_platz_1k.hdr
expect_error 2 "--bands" sh "$probe" --bands 9
expect_error 2 "--window" sh "$probe" --window blackman
expect_error 2 "$tmp/missing.hdr" sh "$tmp/missing.hdr"
expect_error 2 "--samples" bake "$scene" --samples 0
expect_error 2 "--bands" bake "$scene" --bands 9
expect_error 2 "$tmp/missing.gltf" bake "$tmp/missing.gltf"
"$vkprt" bake --help >"$tmp/bhelp" || fail "vkprt bake --help failed"
for o in --samples --bands --seed --export-npy --cache --json --fp16 --cpu --batch; do
  grep -q -- "$o" "$tmp/bhelp" || fail "vkprt bake --help does not describe $o"
done
[[ ! -e "$tmp/x.jpg" ]] || fail "a rejected --out left a file behind"

# A real headless render, validated: a PNG of the requested size, and an EXR.
"$vkprt" render "$scene" --validate --samples 64 --width 96 --height 54 --out "$tmp/a.png" >"$tmp/out" 2>"$tmp/err" ||
  fail "render to PNG failed: $(cat "$tmp/err")"
[[ -s "$tmp/err" ]] && fail "render printed on stderr: $(cat "$tmp/err")"
"$python" - "$tmp/a.png" <<'PY' || fail "the PNG is not a 96x54 image of the scene"
import sys
import numpy as np
from image_check import read_rgb
img = read_rgb(sys.argv[1])
assert img.shape == (54, 96, 3), img.shape
colours = len(np.unique(img.reshape(-1, 3), axis=0))
assert colours > 50, "only %d colours: not a render of the scene" % colours
PY
ls "$tmp"/xdg-cache/vkprt/sphere_cube-*.b5.s64.seed1.prtcache >/dev/null 2>&1 || fail "render did not cache its bake"
"$vkprt" render "$scene" --validate --samples 64 --width 32 --height 32 --out "$tmp/a.exr" >/dev/null 2>"$tmp/err" ||
  fail "render to EXR failed: $(cat "$tmp/err")"
[[ $(head -c 4 "$tmp/a.exr" | od -An -tx1 | tr -d ' ') == "762f3101" ]] || fail "the EXR lacks the OpenEXR magic"
ls -a "$tmp" | grep -q '\.tmp' && fail "a temporary file was left behind"

# The scene file's camera is the default view: the default scene with a camera node added (at (0, 1, 8), looking
# down -z, yfov 0.5) renders as --camera gives that view by hand, and differently from the framing view.
"$python" - "$src/scenes/sphere_cube.gltf" "$tmp/withcam.gltf" <<'PY' || fail "could not write the camera scene"
import json, os, shutil, sys
g = json.load(open(sys.argv[1]))
for b in g.get("buffers", []):  # the external buffers beside the copy
    if "uri" in b and not b["uri"].startswith("data:"):
        shutil.copy(os.path.join(os.path.dirname(sys.argv[1]), b["uri"]), os.path.dirname(sys.argv[2]))
g["cameras"] = [{"type": "perspective", "perspective": {"yfov": 0.5, "znear": 0.1}}]
g["nodes"].append({"name": "Eye", "camera": 0, "translation": [0, 1, 8]})
g["scenes"][g.get("scene", 0)]["nodes"].append(len(g["nodes"]) - 1)
json.dump(g, open(sys.argv[2], "w"))
PY
fov=$("$python" -c 'import math; print("%.7f" % math.degrees(0.5))')
"$vkprt" render "$tmp/withcam.gltf" --validate --samples 64 --width 96 --height 54 --no-cache --out "$tmp/cam_file.png" >/dev/null 2>"$tmp/err" ||
  fail "render with a file camera failed: $(cat "$tmp/err")"
"$vkprt" render "$tmp/withcam.gltf" --validate --samples 64 --width 96 --height 54 --no-cache --camera-node Eye --out "$tmp/cam_node.png" >/dev/null 2>&1 ||
  fail "render --camera-node Eye failed"
"$vkprt" render "$tmp/withcam.gltf" --validate --samples 64 --width 96 --height 54 --no-cache --camera "0,1,8,0,1,0,0,1,0,$fov" --out "$tmp/cam_hand.png" >/dev/null 2>&1 ||
  fail "render --camera failed"
"$vkprt" render "$scene" --validate --samples 64 --width 96 --height 54 --no-cache --out "$tmp/cam_frame.png" >/dev/null 2>&1 ||
  fail "render of the default scene failed"
"$python" - "$tmp/cam_file.png" "$tmp/cam_node.png" "$tmp/cam_hand.png" "$tmp/cam_frame.png" <<'PY' || fail "the file's camera is not the default view"
import sys
from image_check import read_rgb
f, n, h, framed = (read_rgb(p).astype(int) for p in sys.argv[1:])
assert (f == n).all(), "--camera-node Eye differs from the default view"
d = abs(f - h)
assert d.max() <= 2 and (d > 0).mean() < 0.01, ("the file camera's view differs from --camera by hand", d.max())
assert abs(f - framed).mean() > 5, "the file camera's view looks like the framing view"
PY

# vkprt sh: the last line is one JSON object; the device and the CPU agree; a window leaves band 0 alone and
# lifts the most negative lighting of a sunny probe.
"$vkprt" sh "$src/scenes/probes/rooitou_park_1k.hdr" --bands 5 --validate >"$tmp/sh_gpu" 2>"$tmp/err" || fail "sh failed: $(cat "$tmp/err")"
"$vkprt" sh "$src/scenes/probes/rooitou_park_1k.hdr" --bands 5 --cpu >"$tmp/sh_cpu" || fail "sh --cpu failed"
"$vkprt" sh "$src/scenes/probes/rooitou_park_1k.hdr" --bands 5 --window hanning --window-strength 1 >"$tmp/sh_win" ||
  fail "sh --window failed"
"$python" - "$tmp/sh_gpu" "$tmp/sh_cpu" "$tmp/sh_win" <<'PY' || fail "vkprt sh output is wrong"
import json, sys
gpu, cpu, win = (json.loads(open(p).read().strip().splitlines()[-1]) for p in sys.argv[1:])
assert gpu["bands"] == 5 and len(gpu["coefficients"]) == 25, gpu["bands"]
for a, b in zip(gpu["coefficients"], cpu["coefficients"]):
    for x, y in zip(a, b):
        assert abs(x - y) <= 1e-4 * abs(cpu["coefficients"][0][1]), (x, y)
assert win["coefficients"][0] == gpu["coefficients"][0]
assert gpu["min_lighting"] < 0, "a 5-band sunny probe rings below zero"
assert win["min_lighting"] > gpu["min_lighting"], (win["min_lighting"], gpu["min_lighting"])
assert cpu["device"] == "CPU" and gpu["device"] not in ("", "CPU"), (cpu["device"], gpu["device"])
assert gpu["version"] and gpu["commit"] and gpu["version"] == cpu["version"], gpu
PY

# vkprt bake: the JSON summary, the world-space export, and the cache (loaded, then rebuilt when corrupt).
"$vkprt" bake "$scene" --validate --samples 64 --bands 4 --json --export-npy "$tmp/npy/scene" --cache "$tmp/cache" \
  >"$tmp/bake1" 2>"$tmp/err" || fail "bake failed: $(cat "$tmp/err")"
"$vkprt" bake "$scene" --samples 64 --bands 4 --json --cache "$tmp/cache" >"$tmp/bake2" 2>"$tmp/err2" || fail "cached bake failed"
"$python" - "$tmp/bake1" "$tmp/bake2" "$tmp/npy/scene" <<'PY' || fail "bake output is wrong"
import json, struct, sys
first, second = (json.loads(open(p).read().strip().splitlines()[-1]) for p in sys.argv[1:3])
for key in ("vertices", "samples_per_vertex", "rays_traced", "bvh_build_s", "bake_s", "traced_rays_per_s",
            "samples_per_s", "device"):
    assert key in first, key
assert first["vertices"] == 10450 and first["samples_per_vertex"] == 64, first
assert 0.3 * 10450 * 64 < first["rays_traced"] < 0.7 * 10450 * 64, first["rays_traced"]
assert first["from_cache"] is False and second["from_cache"] is True, (first["from_cache"], second["from_cache"])
def npy(path):
    d = open(path, "rb").read()
    assert d[:8] == b"\x93NUMPY\x01\x00", d[:8]
    n = struct.unpack("<H", d[8:10])[0]
    header = d[10:10 + n].decode()
    assert (10 + n) % 64 == 0 and "'<f4'" in header, header
    shape = tuple(int(x) for x in header.split("(")[1].split(")")[0].split(",") if x.strip())
    assert len(d) == 10 + n + 4 * shape[0] * shape[1], (len(d), shape)
    return shape
assert npy(sys.argv[3] + ".transfer.npy") == (10450, 16)
assert npy(sys.argv[3] + ".positions.npy") == (10450, 6)
PY
# Which vkprt this is: --version, the bake's JSON and the cache header name the project's version and the commit
# the build was configured from.
version=$(sed -n 's/^project(vkprt .*VERSION \([0-9.]*\)).*/\1/p' "$src/CMakeLists.txt")
commit=$(git -C "$src" rev-parse --short=12 HEAD 2>/dev/null || echo unknown)
[[ "$("$vkprt" --version)" == "vkprt $version (commit $commit)" ]] ||
  fail "vkprt --version printed '$("$vkprt" --version)', expected 'vkprt $version (commit $commit)'"
"$python" - "$tmp/bake1" "$version" "$commit" <<'PY' || fail "the bake's JSON does not name the version and commit"
import json, sys
r = json.loads(open(sys.argv[1]).read().strip().splitlines()[-1])
assert (r["version"], r["commit"]) == (sys.argv[2], sys.argv[3]) and r["device"], r
PY
cache=$(ls "$tmp"/cache/*.prtcache)
"$python" - "$cache" "$version" "$commit" "$tmp/bake1" <<'PY' || fail "the cache header does not name its writer and device"
import json, sys
head = open(sys.argv[1], "rb").read(184)
writer, device = (head[a:b].rstrip(b"\0").decode() for a, b in ((72, 120), (120, 184)))
assert writer == "vkprt %s (commit %s)" % (sys.argv[2], sys.argv[3]), writer
assert device == json.loads(open(sys.argv[4]).read().strip().splitlines()[-1])["device"], device
PY
grep -q "baked by vkprt $version (commit $commit) on " "$tmp/bake2" || fail "the cached bake does not say who baked it: $(cat "$tmp/bake2")"
printf '\xff\xff\xff\xff' | dd of="$cache" bs=1 seek=200 conv=notrunc status=none
"$vkprt" bake "$scene" --samples 64 --bands 4 --json --cache "$tmp/cache" >"$tmp/bake3" 2>"$tmp/err3" || fail "bake over a corrupt cache failed"
[[ $(wc -l <"$tmp/err3") -eq 1 ]] && grep -q "corrupt cache" "$tmp/err3" || fail "a corrupt cache was not reported in one line: $(cat "$tmp/err3")"
grep -q '"from_cache": false' "$tmp/bake3" || fail "a corrupt cache was used"
"$vkprt" bake "$scene" --samples 64 --bands 4 --json --cache "$tmp/cache" >"$tmp/bake4" 2>/dev/null
grep -q '"from_cache": true' "$tmp/bake4" || fail "the corrupt cache was not rebuilt"

# More samples than the device's storage buffers can hold per-sample bits for, where updates need them (bench;
# view alike): one line naming the file and the most samples that fit, exit 2, before any bake (lavapipe:
# 128 MiB; the chessboard fits 3,712). bake and render keep no bits and take any count
# (GpuTest.OfflineBakeKeepsNoSampleBitsSoItsSampleCountHasNoBufferLimit).
"$vkprt" bench "$src/scenes/chess/chess.gltf" --samples 65536 --script "$src/scenes/scripts/chess_knight.json" \
  --report "$tmp/limit.json" >"$tmp/limit.out" 2>"$tmp/limit.err"
status=$?
[[ $status -eq 2 && $(wc -l <"$tmp/limit.err") -eq 1 && ! -e "$tmp/limit.json" ]] &&
  grep -q "chess.gltf: 143778 vertices at 65536 samples need .* MiB of per-sample bits, beyond the device's .* storage-buffer range: at most [0-9]* samples on this scene" "$tmp/limit.err" ||
  fail "bench past the storage-buffer range: exit $status: $(cat "$tmp/limit.err")"

if [[ $failures -gt 0 ]]; then
  echo "$failures CLI check(s) failed"
  exit 1
fi
echo "all CLI checks passed"
