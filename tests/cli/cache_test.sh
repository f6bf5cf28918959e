#!/usr/bin/env bash
# tests/cli/cache_test.sh VKPRT SOURCE_DIR: the bake cache's file names and `vkprt cache list|clear`. Two copies of
# the default scene, both named scene.gltf in two folders, get a cache file each (named as cache.h says, from the
# FNV-1a 64 of the scene's real path, computed here independently) and both load from it on the next bake, from
# any spelling of the path; a file of the old format is reported stale in one line and rebuilt; `cache list`
# names each file's scene, settings, writer and device, says when the scene is gone and lists a corrupt file as
# corrupt; `cache clear --scene` deletes only that scene's file, `cache clear` every vkprt cache and nothing else;
# a missing or wrong folder is one line and exit status 2.
set -u
vkprt=$1
src=$2
source "$src/tests/cli/python.sh" # $python
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
export XDG_CACHE_HOME=$tmp/xdg-cache # the default cache folder: keep it out of the user's home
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

# bake NAME SCENE: a validated 64-sample bake into $tmp/c, its stdout in $tmp/NAME.out and stderr in $tmp/NAME.err.
bake() {
  "$vkprt" bake "$2" --validate --samples 64 --json --cache "$tmp/c" >"$tmp/$1.out" 2>"$tmp/$1.err" ||
    fail "bake $2 failed: $(cat "$tmp/$1.err")"
}
from_cache() { tail -n 1 "$tmp/$1.out" | grep -q '"from_cache": true'; }

version=$(sed -n 's/^project(vkprt .*VERSION \([0-9.]*\)).*/\1/p' "$src/CMakeLists.txt")
commit=$(git -C "$src" rev-parse --short=12 HEAD 2>/dev/null || echo unknown)
"$vkprt" --help | grep -q "^  cache " || fail "vkprt --help does not list cache"
"$vkprt" cache --help >"$tmp/help" || fail "vkprt cache --help failed"
for o in list clear --cache --scene; do grep -q -- "$o" "$tmp/help" || fail "vkprt cache --help does not describe $o"; done

for d in one two; do
  mkdir -p "$tmp/$d"
  cp "$src/scenes/sphere_cube.gltf" "$tmp/$d/scene.gltf"
  cp "$src/scenes/sphere_cube.bin" "$tmp/$d/"
done
cd "$tmp" || exit 1

# Two scenes of one file name: two files, both written, then both loaded (never stale), from any spelling.
bake one1 one/scene.gltf
bake two1 "$tmp/two/scene.gltf"
for b in one1 two1; do
  from_cache $b && fail "the first bake ($b) came from a cache"
  [[ -s "$tmp/$b.err" ]] && fail "the first bake ($b) printed on stderr: $(cat "$tmp/$b.err")"
done
[[ $(ls "$tmp/c" | wc -l) -eq 2 ]] || fail "two scenes did not get two cache files: $(ls "$tmp/c")"
"$python" - "$tmp/c" "$tmp/one/scene.gltf" "$tmp/two/scene.gltf" <<'PY' || fail "the cache files are not named and written as documented"
import os, struct, sys
def fnv1a64(data):
    h = 0xcbf29ce484222325
    for byte in data:
        h = ((h ^ byte) * 0x100000001b3) & 0xffffffffffffffff
    return h
assert fnv1a64(b"") == 0xcbf29ce484222325 and fnv1a64(b"a") == 0xaf63dc4c8601ec8c
folder = sys.argv[1]
for scene in sys.argv[2:]:
    real = os.path.realpath(scene).encode()
    name = "scene-%016x.b5.s64.seed1.prtcache" % fnv1a64(real)
    data = open(os.path.join(folder, name), "rb").read()
    assert data[:8] == b"VKPRTC\0\1", data[:8]
    version, header_bytes = struct.unpack("<II", data[8:16])
    assert version == 4 and header_bytes == 184 + len(real), (version, header_bytes)
    assert data[184:header_bytes] == real, data[184:header_bytes]
PY
bake one2 one/scene.gltf
bake two2 ./two/../two/scene.gltf
bake one3 "$tmp/one/./scene.gltf"
for b in one2 two2 one3; do
  from_cache $b || fail "the second bake ($b) did not load its cache: $(cat "$tmp/$b.out" "$tmp/$b.err")"
  grep -q "stale" "$tmp/$b.err" "$tmp/$b.out" && fail "the second bake ($b) found its cache stale: $(cat "$tmp/$b.err")"
done
grep -q "^loaded $tmp/c/scene-.*\.b5\.s64\.seed1\.prtcache (baked by vkprt $version (commit $commit) on " "$tmp/one2.out" ||
  fail "the cached bake does not name its file and writer: $(cat "$tmp/one2.out")"

# A cache of the old format (3) where the new one is looked for: stale in one line, rebaked, then loaded.
one_cache=$(ls "$tmp"/c/scene-*.prtcache | while read -r f; do grep -lq "$tmp/one/scene.gltf" "$f" && echo "$f"; done)
[[ -f "$one_cache" ]] || fail "no cache file records $tmp/one/scene.gltf"
"$python" - "$one_cache" <<'PY'
import struct, sys
path = sys.argv[1]
data = bytearray(open(path, "rb").read())
data[8:12] = struct.pack("<I", 3)
h = 0xcbf29ce484222325
for byte in data[:-8]:
    h = ((h ^ byte) * 0x100000001b3) & 0xffffffffffffffff
data[-8:] = struct.pack("<Q", h)
open(path, "wb").write(data)
PY
bake old one/scene.gltf
from_cache old && fail "a format-3 cache was loaded"
[[ $(wc -l <"$tmp/old.err") -eq 1 ]] &&
  grep -qF "$one_cache: stale cache (written by an older vkprt: format 3, this build reads 4); rebaking" "$tmp/old.err" ||
  fail "a format-3 cache was not reported stale in one line: $(cat "$tmp/old.err")"
bake rebuilt one/scene.gltf
from_cache rebuilt || fail "the format-3 cache was not rebuilt: $(cat "$tmp/rebuilt.err")"

device=$("$python" -c 'import json, sys; print(json.loads(open(sys.argv[1]).read().strip().splitlines()[-1])["device"])' "$tmp/one1.out")
[[ -n $device ]] || fail "the bake's JSON names no device"

# cache list: one line per file, its scene (and whether it still exists), settings, writer and device; foreign,
# corrupt and unrelated files are said to be so, with exit status 0.
echo "not a cache" >"$tmp/c/notes.txt"
printf 'garbage, not a cache at all' >"$tmp/c/fake.prtcache"
cp "$one_cache" "$tmp/c/broken.prtcache"
printf '\xff\xff\xff\xff' | dd of="$tmp/c/broken.prtcache" bs=1 seek=400 conv=notrunc status=none
mv "$tmp/two/scene.gltf" "$tmp/two/moved.gltf"
"$vkprt" cache list --cache "$tmp/c" >"$tmp/list" 2>"$tmp/err" || fail "cache list failed: $(cat "$tmp/err")"
mv "$tmp/two/moved.gltf" "$tmp/two/scene.gltf"
[[ -s "$tmp/err" ]] && fail "cache list printed on stderr: $(cat "$tmp/err")"
[[ $(grep -c '^scene-.*\.prtcache: ' "$tmp/list") -eq 2 ]] || fail "cache list does not list the two caches: $(cat "$tmp/list")"
for d in one two; do
  line=$(grep "scene $tmp/$d/scene.gltf " "$tmp/list")
  [[ -n $line ]] || { fail "cache list does not name $tmp/$d/scene.gltf: $(cat "$tmp/list")"; continue; }
  [[ $line == *", 64 samples, 5 bands, seed 1, 10450 vertices, baked by vkprt $version (commit $commit) on "* ]] ||
    fail "cache list's line lacks the settings or the writer: $line"
  [[ $line == *" on $device" ]] || fail "cache list's line does not end in the bake's device ($device): $line"
done
grep -q "scene $tmp/one/scene.gltf (exists)" "$tmp/list" || fail "cache list does not say that one/scene.gltf exists"
grep -q "scene $tmp/two/scene.gltf (missing)" "$tmp/list" || fail "cache list does not say that two/scene.gltf is gone"
grep -q "^broken.prtcache: .*corrupt (checksum mismatch)" "$tmp/list" || fail "cache list does not list the corrupt file: $(cat "$tmp/list")"
grep -q "^fake.prtcache: .*not a vkprt cache" "$tmp/list" || fail "cache list does not say fake.prtcache is foreign"
grep -q "notes.txt" "$tmp/list" && fail "cache list lists a file that is no cache: $(cat "$tmp/list")"
[[ $(tail -n 1 "$tmp/list") == "$tmp/c: 4 files, "* ]] || fail "cache list's last line: $(tail -n 1 "$tmp/list")"

# The default folder is render's: $XDG_CACHE_HOME/vkprt.
mkdir -p "$XDG_CACHE_HOME/vkprt"
cp "$one_cache" "$XDG_CACHE_HOME/vkprt/"
"$vkprt" cache list >"$tmp/dlist" 2>"$tmp/err" || fail "cache list in the default folder failed: $(cat "$tmp/err")"
grep -q "scene $tmp/one/scene.gltf (exists)" "$tmp/dlist" && [[ $(tail -n 1 "$tmp/dlist") == "$XDG_CACHE_HOME/vkprt: 1 file, "* ]] ||
  fail "cache list does not read \$XDG_CACHE_HOME/vkprt: $(cat "$tmp/dlist")"

# cache clear --scene: only that scene's cache (given as another spelling of its path).
two_cache=$(ls "$tmp"/c/scene-*.prtcache | grep -vxF "$one_cache")
"$vkprt" cache clear --cache "$tmp/c" --scene one/scene.gltf >"$tmp/clear1" 2>"$tmp/err" ||
  fail "cache clear --scene failed: $(cat "$tmp/err")"
[[ ! -e "$one_cache" ]] || fail "cache clear --scene one/scene.gltf did not delete its cache"
for f in "$two_cache" "$tmp/c/broken.prtcache" "$tmp/c/fake.prtcache" "$tmp/c/notes.txt"; do
  [[ -e "$f" ]] || fail "cache clear --scene one/scene.gltf deleted $f"
done
[[ $(grep -c '^deleted ' "$tmp/clear1") -eq 1 ]] && grep -q "^deleted $(basename "$one_cache"): scene $tmp/one/scene.gltf" "$tmp/clear1" ||
  fail "cache clear --scene does not print what it deleted: $(cat "$tmp/clear1")"

# cache clear: every vkprt cache (the corrupt one too), nothing else.
"$vkprt" cache clear --cache "$tmp/c" >"$tmp/clear2" 2>"$tmp/err" || fail "cache clear failed: $(cat "$tmp/err")"
[[ $(ls "$tmp/c" | sort | tr '\n' ' ') == "fake.prtcache notes.txt " ]] || fail "cache clear left: $(ls "$tmp/c")"
[[ $(grep -c '^deleted ' "$tmp/clear2") -eq 2 ]] && grep -q "^deleted broken.prtcache: corrupt" "$tmp/clear2" &&
  grep -q "^kept fake.prtcache: not a vkprt cache" "$tmp/clear2" || fail "cache clear's report: $(cat "$tmp/clear2")"
[[ $(tail -n 1 "$tmp/clear2") == "$tmp/c: deleted 2 cache files, "* ]] || fail "cache clear's last line: $(tail -n 1 "$tmp/clear2")"
[[ "$(cat "$tmp/c/notes.txt")" == "not a cache" ]] || fail "cache clear touched notes.txt"
[[ -d "$tmp/one" && -f "$tmp/one/scene.gltf" ]] || fail "cache clear touched the scene"

# Bad folders and actions: one line, status 2.
expect_error 2 "$tmp/nowhere" cache list --cache "$tmp/nowhere"
expect_error 2 "$tmp/nowhere" cache clear --cache "$tmp/nowhere"
expect_error 2 "$tmp/c/notes.txt: not a folder" cache clear --cache "$tmp/c/notes.txt"
expect_error 2 "'purge' is not list or clear" cache purge --cache "$tmp/c"
expect_error 2 "list|clear" cache --cache "$tmp/c"
[[ -f "$tmp/c/notes.txt" ]] || fail "a rejected cache command deleted notes.txt"

if [[ $failures -gt 0 ]]; then
  echo "$failures cache check(s) failed"
  exit 1
fi
echo "all cache checks passed"
