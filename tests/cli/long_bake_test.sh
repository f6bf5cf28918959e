#!/usr/bin/env bash
# tests/cli/long_bake_test.sh VKPRT SOURCE_DIR: long bakes from the command line: the progress line (on a
# terminal by default, anywhere with --progress, never with --quiet) ends at 100% with a newline; a bake stopped
# by SIGINT exits 130 with one line saying so, and leaves the cache file an earlier bake wrote byte for byte as it
# was, with no temporary file beside it, still loadable; its finished part is kept beside it as a partial bake,
# which `vkprt cache list` shows and the next bake of that scene resumes (and removes once it wrote the cache).
# Nothing here waits a fixed time: it polls for what the bake reports, with a generous deadline against hangs.
set -u
set -m # job control: a background job keeps SIGINT's default disposition (a script's `&` would ignore it)
vkprt=$1
src=$2
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
source "$src/tests/cli/python.sh"
failures=0
fail() { echo "FAIL: $*"; failures=$((failures + 1)); }

mkdir -p "$tmp/scene"
cp "$src/scenes/sphere_cube.gltf" "$src/scenes/sphere_cube.bin" "$tmp/scene/"
scene=$tmp/scene/sphere_cube.gltf
cp "$scene" "$tmp/original.gltf"

"$vkprt" bake --help >"$tmp/bhelp" && "$vkprt" render --help >"$tmp/rhelp" || fail "--help failed"
for o in --progress --quiet; do
  grep -q -- "$o" "$tmp/bhelp" || fail "vkprt bake --help does not describe $o"
  grep -q -- "$o" "$tmp/rhelp" || fail "vkprt render --help does not describe $o"
done

# The last of the \r-separated progress updates in a file.
last_update() { tr '\r' '\n' <"$1" | grep -v '^ *$' | tail -n 1; }
final_pattern='^bake: 100% \([0-9.]+ M vertex samples\), [0-9.]+ M rays/s, [0-9.]+( s| min [0-9]+ s| h [0-9]+ min) *$'

# --progress: one line on stderr (updates joined by \r) that ends at 100%; stdout as without it.
"$vkprt" bake "$scene" --samples 256 --cache "$tmp/cache" --progress >"$tmp/out1" 2>"$tmp/err1" ||
  fail "bake --progress failed: $(cat "$tmp/err1")"
[[ $(wc -l <"$tmp/err1") -eq 1 ]] || fail "bake --progress printed $(wc -l <"$tmp/err1") lines on stderr: $(cat "$tmp/err1")"
last_update "$tmp/err1" | grep -Eq "$final_pattern" || fail "the progress line does not end at 100%: '$(last_update "$tmp/err1")'"
grep -q "^cache: no cache yet; wrote " "$tmp/out1" || fail "the first bake did not write the cache: $(cat "$tmp/out1")"
# Not a terminal, or --quiet (the later of the two wins): nothing on stderr.
"$vkprt" bake "$scene" --samples 64 >/dev/null 2>"$tmp/err2" || fail "bake failed"
[[ -s "$tmp/err2" ]] && fail "a bake printed on stderr that is no terminal: $(cat "$tmp/err2")"
"$vkprt" bake "$scene" --samples 64 --progress --quiet >/dev/null 2>"$tmp/err2" || fail "bake --quiet failed"
[[ -s "$tmp/err2" ]] && fail "bake --progress --quiet printed on stderr: $(cat "$tmp/err2")"
# A terminal: the progress line by default, and none with --quiet.
"$python" - "$vkprt" "$scene" "$final_pattern" <<'PY' || fail "the progress line on a terminal is wrong"
import os, pty, re, subprocess, sys
def stderr_on_a_terminal(args):
    master, slave = pty.openpty()
    p = subprocess.Popen(args, stdin=subprocess.DEVNULL, stdout=subprocess.DEVNULL, stderr=slave)
    os.close(slave)
    data = b""
    while True:
        try:
            chunk = os.read(master, 4096)
        except OSError: # EIO: the program's end closed the terminal
            break
        if not chunk:
            break
        data += chunk
    os.close(master)
    assert p.wait() == 0, (args, data)
    return data.decode()
vkprt, scene, final = sys.argv[1:]
shown = stderr_on_a_terminal([vkprt, "bake", scene, "--samples", "64"])
updates = [u.strip() for u in shown.replace("\r\n", "\n").split("\r") if u.strip()]
assert updates and re.match(final, updates[-1]) and shown.endswith("\n"), repr(shown)
quiet = stderr_on_a_terminal([vkprt, "bake", scene, "--samples", "64", "--quiet"])
assert quiet == "", repr(quiet)
PY

# SIGINT. The cache file of the first bake, then the scene edited in place (every node copied 40 times, side by
# side): the cache is stale, and the bake, about 40 times longer, would rewrite the same file.
cache=$(ls "$tmp"/cache/*.prtcache)
[[ $(ls -A "$tmp/cache" | wc -l) -eq 1 ]] || fail "the cache folder holds more than the cache: $(ls -A "$tmp/cache")"
sum_before=$(sha256sum <"$cache")
# edit_scene: the scene file becomes the original with every node copied 40 times, side by side.
edit_scene() {
  "$python" - "$tmp/original.gltf" "$scene" <<'PY'
import copy, json, sys
g = json.load(open(sys.argv[1]))
nodes = g["nodes"]
for k in range(1, 40):
    for n in nodes[:5]:
        c = copy.deepcopy(n)
        t = c.get("translation", [0.0, 0.0, 0.0])
        c["translation"] = [t[0] + 8.0 * (k % 8), t[1], t[2] + 6.0 * (k // 8)]
        c["name"] = "%s_%d" % (n["name"], k)
        g["scenes"][0]["nodes"].append(len(g["nodes"]))
        g["nodes"].append(c)
json.dump(g, open(sys.argv[2], "w"))
PY
}
edit_scene || fail "could not edit the scene"
"$vkprt" bake "$scene" --samples 256 --cache "$tmp/cache" --progress >"$tmp/out3" 2>"$tmp/err3" &
pid=$!
# Until a progress update shows that the bake is under way (120 s at most).
for ((i = 0; i < 1200; i++)); do
  grep -Eq 'bake: [0-9]+% \(' "$tmp/err3" && break
  kill -0 "$pid" 2>/dev/null || break
  sleep 0.1
done
kill -INT "$pid" 2>/dev/null || fail "the bake ended before it could be interrupted: $(cat "$tmp/err3")"
wait "$pid"
status=$?
[[ $status -eq 130 ]] || fail "an interrupted bake exited $status, expected 130: $(cat "$tmp/err3")"
[[ $(grep -c interrupted "$tmp/err3") -eq 1 ]] || fail "the interruption was not reported in one line: $(cat "$tmp/err3")"
partial=$cache.partial
tail -n 1 "$tmp/err3" | grep -Fxq "vkprt: $scene: $(tail -n 1 "$tmp/err3" | grep -Eo 'bake interrupted at [0-9]+% \([0-9.]+ M of [0-9.]+ M vertex samples\)'); the cache was not written; its finished part is in $partial, where the next bake resumes" ||
  fail "the last line does not report the interruption: '$(tail -n 1 "$tmp/err3")'"
[[ -s "$tmp/out3" ]] && fail "an interrupted bake printed a summary: $(cat "$tmp/out3")"
[[ "$(sha256sum <"$cache")" == "$sum_before" ]] || fail "the interrupted bake changed the cache file"
[[ "$(ls -A "$tmp/cache")" == "$(basename "$cache")"$'\n'"$(basename "$partial")" ]] ||
  fail "the interrupted bake left other files than the cache and its partial bake: $(ls -A "$tmp/cache")"
"$vkprt" cache list --cache "$tmp/cache" >"$tmp/list" 2>&1
grep -Eq "^$(basename "$partial"): [0-9.]+ (KiB|MiB), partial bake, [0-9]+% done \(the next bake resumes it\), scene $scene \(exists\), 256 samples, 5 bands, seed 1, 418000 vertices$" "$tmp/list" ||
  fail "cache list does not show the partial bake: $(cat "$tmp/list")"
cp "$partial" "$tmp/partial.copy"
# The scene as it was: its cache loads (the edited scene's partial bake is not its own).
cp "$tmp/original.gltf" "$scene"
"$vkprt" bake "$scene" --samples 256 --cache "$tmp/cache" --json >"$tmp/out4" 2>"$tmp/err4" ||
  fail "the bake after the interruption failed: $(cat "$tmp/err4")"
grep -q '"from_cache": true' "$tmp/out4" && grep -q "^loaded $cache" "$tmp/out4" ||
  fail "the cache did not load after the interrupted bake: $(cat "$tmp/out4" "$tmp/err4")"
# The edited scene again: the bake resumes where it stopped, writes the cache, and the partial bake is gone.
edit_scene || fail "could not edit the scene again"
"$vkprt" bake "$scene" --samples 256 --cache "$tmp/cache" --json >"$tmp/out5" 2>"$tmp/err5" ||
  fail "the resumed bake failed: $(cat "$tmp/err5")"
grep -q '"resumed": true' "$tmp/out5" && grep -Eq "^cache: .*; resumed $partial \(stopped at [0-9]+%\); wrote $cache$" "$tmp/out5" ||
  fail "the bake did not resume: $(cat "$tmp/out5" "$tmp/err5")"
[[ -e $partial ]] && fail "the partial bake outlived the cache it became"
"$vkprt" bake "$scene" --samples 256 --cache "$tmp/cache" --json >"$tmp/out6" 2>"$tmp/err6" &&
  grep -q '"from_cache": true' "$tmp/out6" || fail "the resumed bake's cache did not load: $(cat "$tmp/out6" "$tmp/err6")"

# cache clear deletes partial bakes with the caches, naming them.
cp "$tmp/partial.copy" "$partial"
"$vkprt" cache clear --cache "$tmp/cache" >"$tmp/clear" 2>&1
grep -q "^deleted $(basename "$partial"): partial bake of scene $scene$" "$tmp/clear" &&
  grep -q "^deleted $(basename "$cache"): scene $scene$" "$tmp/clear" && [[ -z "$(ls -A "$tmp/cache")" ]] ||
  fail "cache clear did not delete the partial bake and the cache: $(cat "$tmp/clear"; ls -A "$tmp/cache")"

if [[ $failures -gt 0 ]]; then
  echo "$failures long-bake check(s) failed"
  exit 1
fi
echo "all long-bake checks passed"
