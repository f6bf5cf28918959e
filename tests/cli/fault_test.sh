#!/usr/bin/env bash
# tests/cli/fault_test.sh VKPRT SOURCE_DIR: faults injected through VKPRT_FAULT (src/core/fault.h) on a healthy
# machine: the device lost during a bake, during an update and during a frame each give one line naming
# VK_ERROR_DEVICE_LOST and exit status 1, with no validation message, no half-written output and the cache file
# as it was; a crash (SIGKILL) between a cache's write and its rename leaves the previous cache intact and
# loadable; two bakes of one scene into one cache folder at once both succeed and leave one sound file.
set -u
vkprt=$1
src=$2
source "$src/tests/cli/common.sh" # $tmp, $python, fail, expect_error
export EXPECT_ERROR_WARNINGS=1 # a changed scene's cache is stale, and says so
cache_sum() { sha256sum "$tmp/cache"/*.prtcache | cut -d' ' -f1; }
cache_files() { ls -A "$tmp/cache" | wc -l; }

cp "$src/scenes/sphere_cube.gltf" "$src/scenes/sphere_cube.bin" "$tmp/"
scene=$tmp/sphere_cube.gltf
cp "$scene" "$tmp/original.gltf"
# The same file with its first node moved 1 cm: another cache key, the same cache file name.
"$python" - "$scene" <<'PY'
import json, sys
g = json.load(open(sys.argv[1]))
n = g["nodes"][0]
t = n.get("translation", [0, 0, 0])
n["translation"] = [t[0] + 0.01, t[1], t[2]]
json.dump(g, open(sys.argv[1] + ".moved", "w"))
PY
cp "$tmp/original.gltf" "$scene"

# The cache to keep.
"$vkprt" bake "$scene" --validate --samples 64 --cache "$tmp/cache" >/dev/null 2>"$tmp/err" || fail "bake: $(cat "$tmp/err")"
[[ $(cache_files) -eq 1 ]] || fail "the first bake left $(cache_files) files in the cache folder"
before=$(cache_sum)

# The device lost in the edited scene's bake (its second submit): status 1, the cache untouched, nothing else.
cp "$scene.moved" "$scene"
VKPRT_FAULT=device-lost@2 expect_error 1 VK_ERROR_DEVICE_LOST bake "$scene" --validate --samples 64 --cache "$tmp/cache"
[[ $(cache_sum) == "$before" ]] || fail "a bake that lost its device changed the cache file"
[[ $(cache_files) -eq 1 ]] || fail "a bake that lost its device left files behind: $(ls -A "$tmp/cache")"

# A crash between the new cache's write and its rename: killed (SIGKILL, 128 + 9), the old cache as it was.
VKPRT_FAULT=kill-before-rename "$vkprt" bake "$scene" --samples 64 --cache "$tmp/cache" >/dev/null 2>&1
got=$?
[[ $got -eq 137 ]] || fail "the bake killed before its rename exited $got, expected 137"
[[ $(cache_sum) == "$before" ]] || fail "a crash before the rename changed the cache file"
# ... and it still loads for the scene it was baked from.
cp "$tmp/original.gltf" "$scene"
"$vkprt" bake "$scene" --validate --samples 64 --cache "$tmp/cache" --json >"$tmp/out" 2>"$tmp/err" || fail "bake: $(cat "$tmp/err")"
tail -n 1 "$tmp/out" | "$python" -c 'import json, sys; assert json.loads(sys.stdin.read())["from_cache"]' ||
  fail "the cache a crash left did not load: $(tail -n 1 "$tmp/out")"
[[ $(cache_sum) == "$before" ]] || fail "loading the cache rewrote it"
# The crash's temporary file: listed as left by a process that is gone, and deleted by cache clear.
"$vkprt" cache list --cache "$tmp/cache" --json >"$tmp/list" 2>"$tmp/err" || fail "cache list: $(cat "$tmp/err")"
tail -n 1 "$tmp/list" | "$python" -c '
import json, sys
d = json.loads(sys.stdin.read())
kinds = sorted((f["kind"], f["state"]) for f in d["files"])
assert kinds == [("cache", "sound"), ("temporary", "left")], kinds' || fail "after the crash cache list shows: $(cat "$tmp/list")"
cp -r "$tmp/cache" "$tmp/cache-copy"
"$vkprt" cache clear --cache "$tmp/cache-copy" >"$tmp/clear" 2>"$tmp/err" || fail "cache clear: $(cat "$tmp/err")"
grep -q "left by process .*, which is gone" "$tmp/clear" || fail "cache clear did not delete the crash's file: $(cat "$tmp/clear")"
[[ -z $(ls -A "$tmp/cache-copy") ]] || fail "cache clear left $(ls -A "$tmp/cache-copy")"

# The device lost during an update (bench, the third frame that updates) and during a frame (render from the
# cache, its first submit): status 1, one line, no image.
VKPRT_FAULT=device-lost-in-update@3 expect_error 1 VK_ERROR_DEVICE_LOST bench "$scene" --validate \
  --script "$src/scenes/scripts/move_cube.json" --samples 64 --width 64 --height 36 --frame-cap 0 --fixed-step 0.05 \
  --cache "$tmp/cache" --report "$tmp/report.json"
[[ ! -e $tmp/report.json ]] || fail "a bench that lost its device wrote a report"
VKPRT_FAULT=device-lost@1 expect_error 1 VK_ERROR_DEVICE_LOST render "$scene" --validate --samples 64 --width 64 \
  --height 36 --cache "$tmp/cache" --out "$tmp/lost.png"
[[ ! -e $tmp/lost.png ]] || fail "a render that lost its device wrote its image"
[[ $(cache_sum) == "$before" ]] || fail "an update or a frame that lost its device changed the cache file"

# A scene too large for the device's buffer limit (VKPRT_MAX_STORAGE_BUFFER_RANGE forces a small one): refused
# before its buffer is made, in one line naming the file, the buffer and both sizes, exit status 2; bench and
# view say how many samples would fit their per-sample bits.
VKPRT_MAX_STORAGE_BUFFER_RANGE=2000000 expect_error 2 \
  "$scene: the scene is too large for this device: its transfer sums buffer needs 2.0 MiB (2090000 bytes), beyond the device's storage-buffer range of 1.9 MiB (2000000 bytes" \
  bake "$scene" --validate --samples 64 --bands 5
VKPRT_MAX_STORAGE_BUFFER_RANGE=2000000 "$vkprt" bake "$scene" --validate --samples 64 --bands 3 >/dev/null 2>"$tmp/err" ||
  fail "3 bands (0.7 MiB of sums) did not fit 2 MB: $(cat "$tmp/err")"
VKPRT_MAX_STORAGE_BUFFER_RANGE=2000000 expect_error 2 "at most 736 samples on this scene" bench "$scene" --validate \
  --script "$src/scenes/scripts/move_cube.json" --samples 1000 --bands 3 --width 64 --height 36

# A scene larger than the device's memory (VKPRT_DEVICE_MEMORY_BYTES forces a small one): refused in one line
# naming the file, the buffer, its size and the memory in use, exit status 2, and no cache written.
rm -rf "$tmp/small-memory"
VKPRT_DEVICE_MEMORY_BYTES=4000000 expect_error 2 \
  "$scene: the scene is too large for this device: its transfer outputs buffer needs 2.2 MiB (2340800 bytes) of device memory, and " \
  bake "$scene" --validate --samples 64 --cache "$tmp/small-memory"
[[ -z $(ls -A "$tmp/small-memory" 2>/dev/null) ]] || fail "a bake refused for its memory wrote into its cache folder"

# Two bakes of one scene into one (empty) cache folder at once: both succeed, one sound cache file remains.
rm -rf "$tmp/cache"
"$vkprt" bake "$scene" --samples 128 --cache "$tmp/cache" >"$tmp/a.out" 2>"$tmp/a.err" &
a=$!
"$vkprt" bake "$scene" --samples 128 --cache "$tmp/cache" >"$tmp/b.out" 2>"$tmp/b.err" &
b=$!
wait $a || fail "the first of two concurrent bakes failed: $(cat "$tmp/a.err")"
wait $b || fail "the second of two concurrent bakes failed: $(cat "$tmp/b.err")"
"$vkprt" cache list --cache "$tmp/cache" --json >"$tmp/list" 2>"$tmp/err" || fail "cache list: $(cat "$tmp/err")"
tail -n 1 "$tmp/list" | "$python" -c '
import json, sys
d = json.loads(sys.stdin.read())
assert d["count"] == 1 and d["files"][0]["state"] == "sound" and d["files"][0]["kind"] == "cache", d' ||
  fail "two concurrent bakes left: $(cat "$tmp/list")"
[[ $(cache_files) -eq 1 ]] || fail "two concurrent bakes left $(ls -A "$tmp/cache")"
"$vkprt" bake "$scene" --samples 128 --cache "$tmp/cache" --json 2>/dev/null | tail -n 1 |
  "$python" -c 'import json, sys; assert json.loads(sys.stdin.read())["from_cache"]' ||
  fail "the cache two concurrent bakes left did not load"

if [[ $failures -gt 0 ]]; then echo "$failures failure(s)"; exit 1; fi
echo "faults: ok"
