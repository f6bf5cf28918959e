#!/usr/bin/env bash
# tests/cli/cli_test.sh VKPRT SOURCE_DIR: the CLI's contract: --help describes every option, bad input gives
# one line naming the file or argument and exit status 2, and `vkprt render` writes a real image.
set -u
vkprt=$1
src=$2
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
failures=0
fail() { echo "FAIL: $*"; failures=$((failures + 1)); }

# expect_error STATUS NEEDLE ARGS...: exits with STATUS and prints exactly one line on stderr containing NEEDLE.
expect_error() {
  local want=$1 needle=$2; shift 2
  "$vkprt" "$@" >"$tmp/out" 2>"$tmp/err"
  local got=$?
  local lines
  lines=$(wc -l <"$tmp/err")
  [[ $got -eq $want ]] || fail "vkprt $* exited $got, expected $want"
  [[ $lines -eq 1 ]] || fail "vkprt $* printed $lines lines on stderr: $(cat "$tmp/err")"
  grep -qF -- "$needle" "$tmp/err" || fail "vkprt $*: stderr lacks '$needle': $(cat "$tmp/err")"
}

# Help texts.
"$vkprt" --help >"$tmp/help" || fail "vkprt --help failed"
for c in render sh demo devices; do grep -q "$c" "$tmp/help" || fail "vkprt --help does not list $c"; done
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
expect_error 2 "--bogus" render "$scene" --bogus
expect_error 2 "--camera" render "$scene" --camera 1,2,3
expect_error 2 "--tonemap" render "$scene" --tonemap filmic
expect_error 2 "--out" render "$scene" --out "$tmp/x.jpg"
expect_error 2 "--device" render "$scene" --device no-such-device-anywhere
expect_error 2 "frobnicate" frobnicate
probe=$src/scenes/probes/potsdamer_platz_1k.hdr
expect_error 2 "--bands" sh "$probe" --bands 9
expect_error 2 "--window" sh "$probe" --window blackman
expect_error 2 "$tmp/missing.hdr" sh "$tmp/missing.hdr"
[[ ! -e "$tmp/x.jpg" ]] || fail "a rejected --out left a file behind"

# A real headless render, validated: a PNG of the requested size, and an EXR.
"$vkprt" render "$scene" --validate --width 96 --height 54 --out "$tmp/a.png" >"$tmp/out" 2>"$tmp/err" ||
  fail "render to PNG failed: $(cat "$tmp/err")"
[[ -s "$tmp/err" ]] && fail "render printed on stderr: $(cat "$tmp/err")"
python3 - "$tmp/a.png" <<'PY' || fail "the PNG is not a 96x54 image"
import struct, sys
d = open(sys.argv[1], 'rb').read()
assert d[:8] == b'\x89PNG\r\n\x1a\n'
w, h = struct.unpack('>II', d[16:24])
assert (w, h) == (96, 54), (w, h)
PY
"$vkprt" render "$scene" --validate --width 32 --height 32 --out "$tmp/a.exr" >/dev/null 2>"$tmp/err" ||
  fail "render to EXR failed: $(cat "$tmp/err")"
[[ $(head -c 4 "$tmp/a.exr" | od -An -tx1 | tr -d ' ') == "762f3101" ]] || fail "the EXR lacks the OpenEXR magic"
ls -a "$tmp" | grep -q '\.tmp' && fail "a temporary file was left behind"

# vkprt sh: the last line is one JSON object; the device and the CPU agree; a window leaves band 0 alone and
# lifts the most negative lighting of a sunny probe.
"$vkprt" sh "$src/scenes/probes/rooitou_park_1k.hdr" --bands 5 --validate >"$tmp/sh_gpu" 2>"$tmp/err" || fail "sh failed: $(cat "$tmp/err")"
"$vkprt" sh "$src/scenes/probes/rooitou_park_1k.hdr" --bands 5 --cpu >"$tmp/sh_cpu" || fail "sh --cpu failed"
"$vkprt" sh "$src/scenes/probes/rooitou_park_1k.hdr" --bands 5 --window hanning --window-strength 1 >"$tmp/sh_win" ||
  fail "sh --window failed"
python3 - "$tmp/sh_gpu" "$tmp/sh_cpu" "$tmp/sh_win" <<'PY' || fail "vkprt sh output is wrong"
import json, sys
gpu, cpu, win = (json.loads(open(p).read().strip().splitlines()[-1]) for p in sys.argv[1:])
assert gpu["bands"] == 5 and len(gpu["coefficients"]) == 25, gpu["bands"]
for a, b in zip(gpu["coefficients"], cpu["coefficients"]):
    for x, y in zip(a, b):
        assert abs(x - y) <= 1e-4 * abs(cpu["coefficients"][0][1]), (x, y)
assert win["coefficients"][0] == gpu["coefficients"][0]
assert gpu["min_lighting"] < 0, "a 5-band sunny probe rings below zero"
assert win["min_lighting"] > gpu["min_lighting"], (win["min_lighting"], gpu["min_lighting"])
PY

if [[ $failures -gt 0 ]]; then
  echo "$failures CLI check(s) failed"
  exit 1
fi
echo "all CLI checks passed"
