#!/usr/bin/env bash
# tests/cli/bench_test.sh VKPRT SOURCE_DIR: `vkprt bench`'s contract: --help describes every option; a bad
# script, scene or argument gives one line naming it and status 2, and leaves no report; a real scripted run
# (a cube move) writes a report with the documented keys whose final transfer equals a fresh bake, the
# captures before and after the move differ, and tools/plot-bench plots the real report.
set -u
vkprt=$1
src=$2
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
export XDG_CACHE_HOME=$tmp/xdg-cache
failures=0
fail() { echo "FAIL: $*"; failures=$((failures + 1)); }

expect_error() { # STATUS NEEDLE ARGS...: exits with STATUS, exactly one line on stderr containing NEEDLE
  local want=$1 needle=$2; shift 2
  "$vkprt" "$@" >"$tmp/out" 2>"$tmp/err"
  local got=$?
  [[ $got -eq $want ]] || fail "vkprt $* exited $got, expected $want"
  [[ $(wc -l <"$tmp/err") -eq 1 ]] || fail "vkprt $* printed $(wc -l <"$tmp/err") lines on stderr: $(cat "$tmp/err")"
  grep -qF -- "$needle" "$tmp/err" || fail "vkprt $*: stderr lacks '$needle': $(cat "$tmp/err")"
}

"$vkprt" bench --help >"$tmp/help" || fail "vkprt bench --help failed"
for o in --script --report --frames --frame-cap --fixed-step --capture --verify --probe --samples --bands --seed \
         --coarse --target-hz --margin-ms --retrace --width --height --no-background --validate; do
  grep -q -- "$o" "$tmp/help" || fail "vkprt bench --help does not describe $o"
done

scene=$src/scenes/sphere_cube.gltf
small=(--samples 64 --bands 3 --width 64 --height 48 --frame-cap 0 --fixed-step 0.0166667)
printf '{"duration": 1.0, "events": [{"t": 0.5, "object": "Cube", "translate": [1, 0]}]}' >"$tmp/short.json"
printf '{"duration": 1.0, "events": [{"t": 0.5, "object": "Teapot", "translate": [1, 0, 0]}]}' >"$tmp/noobj.json"
printf '{"duration": 1.0,\n "events": [}' >"$tmp/syntax.json"
printf '{"duration": 0.2}' >"$tmp/still.json"
expect_error 2 "--script" bench "$scene" "${small[@]}"
expect_error 2 "$tmp/missing.json" bench "$scene" --script "$tmp/missing.json" "${small[@]}"
expect_error 2 "$tmp/syntax.json: line 2" bench "$scene" --script "$tmp/syntax.json" "${small[@]}"
expect_error 2 "$tmp/short.json: event 1" bench "$scene" --script "$tmp/short.json" "${small[@]}"
expect_error 2 "Teapot" bench "$scene" --script "$tmp/noobj.json" --report "$tmp/bad.json" "${small[@]}"
[[ -e "$tmp/bad.json" ]] && fail "a failed bench left a report"
expect_error 2 "--frame-cap" bench "$scene" --script "$tmp/still.json" --frame-cap fast
expect_error 2 "--retrace" bench "$scene" --script "$tmp/still.json" --retrace some
expect_error 2 "--display" bench "$scene" --script "$tmp/still.json" --display sepia
expect_error 2 "$tmp/missing.gltf" bench "$tmp/missing.gltf" --script "$tmp/still.json"

# A real run: the cube moves at t = 0.2; captures before and after.
cat >"$tmp/move.json" <<'JSON'
{"duration": 1.0,
 "events": [{"t": 0.2, "object": "Cube", "translate": [0.6, 0, 0.3]}],
 "captures": [{"t": 0.1, "file": "before.png"}, {"t": 0.95, "file": "after.png"}]}
JSON
"$vkprt" bench "$scene" --script "$tmp/move.json" "${small[@]}" --validate --verify --report "$tmp/report.json" \
  --capture "$tmp/shots" >"$tmp/out" 2>"$tmp/err" || fail "vkprt bench failed: $(cat "$tmp/err")"
grep -q "within 1e-4" "$tmp/out" || fail "bench --verify did not report the final difference: $(cat "$tmp/out")"
python3 - "$tmp/report.json" <<'PY' || fail "the report does not hold what the README documents"
import json, sys
r = json.load(open(sys.argv[1]))
for k in ("frames", "updates", "idle_ms", "update_ms", "final_max_diff", "target_hz", "device"):
    assert k in r, k
assert len(r["frames"]) > 30, len(r["frames"])
for f in r["frames"]:
    for k in ("t", "cpu_ms", "gpu_ms", "frame_ms", "updating"):
        assert k in f, k
assert any(f["updating"] for f in r["frames"]) and not all(f["updating"] for f in r["frames"])
assert len(r["updates"]) == 1, r["updates"]
u = r["updates"][0]
assert 0.2 <= u["start"] <= u["first_visible"] <= u["end"], u
assert u["frames_to_first_visible"] <= 3, u
assert u["vertices"] > 0 and u["rays"] > 0, u
for s in ("idle_ms", "update_ms"):
    assert r[s]["count"] > 0 and 0 < r[s]["median"] <= r[s]["p95"], r[s]
assert r["final_max_diff"] is not None and r["final_max_diff"] <= 1e-4, r["final_max_diff"]
PY
for f in before after; do [[ -s "$tmp/shots/$f.png" ]] || fail "bench did not capture $f.png"; done
cmp -s "$tmp/shots/before.png" "$tmp/shots/after.png" && fail "the captures before and after the move are equal"
"$src/tools/plot-bench" "$tmp/report.json" --out "$tmp/plot" >"$tmp/out" 2>"$tmp/err" ||
  fail "plot-bench on a real report failed: $(cat "$tmp/err")"
for kind in frames convergence; do [[ -s "$tmp/plot.$kind.png" ]] || fail "plot-bench wrote no $kind plot"; done

[[ $failures -eq 0 ]] && echo "bench_test: all passed"
exit $((failures > 0))
