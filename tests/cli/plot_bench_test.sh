#!/usr/bin/env bash
# tests/cli/plot_bench_test.sh SOURCE_DIR: tools/plot-bench turns a synthetic `vkprt bench` report into two real
# PNGs of the requested size (signature, IHDR, CRCs, zlib data of the right length) with the update intervals
# shaded, and bad input gives one line on stderr naming the file, exit status 2 and no output files.
set -u
src=$1
tool=$src/tools/plot-bench
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
failures=0
fail() { echo "FAIL: $*"; failures=$((failures + 1)); }

# A synthetic report: 10 s at 60 Hz with one update over t in [3, 7]; the same without the update.
python3 - "$tmp" <<'PY' || { echo "FAIL: could not write the synthetic reports"; exit 1; }
import json, os, sys
frames = []
for i in range(600):
    t = i / 60.0
    upd = 3.0 <= t <= 7.0
    frames.append({"t": t, "wall": t, "frame_ms": 16.7 + (0.4 if upd else 0.0) + (i % 3) * 0.1, "cpu_ms": 2.1,
                   "gpu_ms": 12.0 if upd else 9.5, "updating": upd, "queued": 4000 if upd else 0,
                   "done": int(4000 * (t - 3.0) / 4.0) if upd else 0})
rep = {"scene": "scenes/sphere_cube.gltf", "device": "synthetic device", "frame_cap_hz": None, "target_hz": 60.0,
       "frames": frames, "updates": [{"start": 3.0, "first_visible": 3.05, "end": 7.0, "vertices": 10450,
                                      "rays": 2100000}],
       "idle_ms": {"median": 16.7, "p95": 17.0}, "update_ms": {"median": 16.8, "p95": 17.2},
       "final_max_diff": 0.0, "some_future_key": [1, 2, 3]}
json.dump(rep, open(os.path.join(sys.argv[1], "report.json"), "w"))
rep["updates"] = []
for f in rep["frames"]:
    f.update(updating=False, queued=0, done=0)
json.dump(rep, open(os.path.join(sys.argv[1], "idle.json"), "w"))
PY

# check_png FILE W H [REFERENCE]: a valid W x H 8-bit RGB PNG; with REFERENCE (the same plot of a report without
# updates), the middle of the plot (inside the update, t = 3..7 of 0..10) is mostly not background here and mostly
# background there.
check_png() {
  python3 - "$@" <<'PY'
import struct, sys, zlib

def decode(path):
    d = open(path, "rb").read()
    assert d[:8] == b"\x89PNG\r\n\x1a\n", "no PNG signature"
    pos, chunks = 8, []
    while pos < len(d):
        n, kind = struct.unpack(">I4s", d[pos:pos + 8])
        body = d[pos + 8:pos + 8 + n]
        assert struct.unpack(">I", d[pos + 8 + n:pos + 12 + n])[0] == zlib.crc32(kind + body), "bad CRC"
        chunks.append((kind, body))
        pos += 12 + n
    assert chunks[0][0] == b"IHDR" and chunks[-1][0] == b"IEND", [k for k, _ in chunks]
    w, h, depth, colour, _, _, interlace = struct.unpack(">IIBBBBB", chunks[0][1])
    assert (depth, colour, interlace) == (8, 2, 0), (depth, colour, interlace)
    raw = zlib.decompress(b"".join(b for k, b in chunks if k == b"IDAT"))
    assert len(raw) == h * (1 + 3 * w), "IDAT holds %d bytes, expected %d" % (len(raw), h * (1 + 3 * w))
    rows = [raw[y * (1 + 3 * w):(y + 1) * (1 + 3 * w)] for y in range(h)]
    assert all(r[0] == 0 for r in rows), "a row uses a filter other than 0"
    return w, h, [r[1:] for r in rows]

def pixel(rows, x, y):
    return tuple(rows[y][3 * x:3 * x + 3])

def off_background(rows, w, h):
    bg = pixel(rows, 0, h - 1)  # the bottom-left corner lies outside the plot area
    box = [(x, y) for x in range(w // 2 - 5, w // 2 + 6) for y in range(int(h * 0.4), int(h * 0.6))]
    return sum(pixel(rows, x, y) != bg for x, y in box) / len(box)

path, want = sys.argv[1], (int(sys.argv[2]), int(sys.argv[3]))
w, h, rows = decode(path)
assert (w, h) == want, "%s is %dx%d, expected %dx%d" % ((path, w, h) + want)
assert len(set(pixel(rows, x, y) for x in range(0, w, 7) for y in range(0, h, 7))) > 3, "the image is blank"
if len(sys.argv) > 4:
    ref_w, ref_h, ref = decode(sys.argv[4])
    shaded, plain = off_background(rows, w, h), off_background(ref, ref_w, ref_h)
    assert shaded > 0.8, "%s: only %.0f%% of the update region differs from the background" % (path, 100 * shaded)
    assert plain < 0.3, "%s: %.0f%% of the same region differs without an update" % (sys.argv[4], 100 * plain)
PY
}

# The default prefix and size, then an explicit prefix and size.
"$tool" "$tmp/report.json" >"$tmp/out" 2>"$tmp/err" || fail "plot-bench report.json failed: $(cat "$tmp/err")"
[[ -s "$tmp/err" ]] && fail "plot-bench printed on stderr: $(cat "$tmp/err")"
for kind in frames convergence; do
  grep -qxF "$tmp/report.$kind.png" "$tmp/out" || fail "plot-bench did not print $tmp/report.$kind.png"
  [[ -f "$tmp/report.$kind.png" ]] || fail "plot-bench did not write report.$kind.png"
done
"$tool" "$tmp/report.json" --out "$tmp/sized" --width 640 --height 360 >"$tmp/out" 2>"$tmp/err" ||
  fail "plot-bench --out --width --height failed: $(cat "$tmp/err")"
[[ $(wc -l <"$tmp/out") -eq 2 ]] || fail "plot-bench printed $(wc -l <"$tmp/out") lines, expected 2"
"$tool" "$tmp/idle.json" --out "$tmp/idle" --width 640 --height 360 >/dev/null 2>"$tmp/err" ||
  fail "plot-bench on a report without updates failed: $(cat "$tmp/err")"
for kind in frames convergence; do
  [[ -f "$tmp/sized.$kind.png" ]] || { fail "plot-bench --out did not write sized.$kind.png"; continue; }
  check_png "$tmp/sized.$kind.png" 640 360 "$tmp/idle.$kind.png" || fail "sized.$kind.png is wrong"
  [[ -f "$tmp/report.$kind.png" ]] && { check_png "$tmp/report.$kind.png" 1200 600 || fail "report.$kind.png is wrong"; }
done
ls -a "$tmp" | grep -q '\.tmp' && fail "a temporary file was left behind"

# Bad input: one line naming the file, status 2, nothing written.
mkdir "$tmp/bad"
printf '{"scene": "x", "frames": [' >"$tmp/bad/malformed.json"
python3 -c 'import json,sys; r=json.load(open(sys.argv[1])); r["frames"]=[]; json.dump(r, open(sys.argv[2],"w"))' \
  "$tmp/report.json" "$tmp/bad/empty.json"
python3 -c 'import json,sys; r=json.load(open(sys.argv[1])); del r["frames"]; json.dump(r, open(sys.argv[2],"w"))' \
  "$tmp/report.json" "$tmp/bad/noframes.json"
for name in missing malformed empty noframes; do
  f=$tmp/bad/$name.json
  "$tool" "$f" >"$tmp/out" 2>"$tmp/err"
  got=$?
  [[ $got -eq 2 ]] || fail "plot-bench $name.json exited $got, expected 2"
  [[ $(wc -l <"$tmp/err") -eq 1 ]] || fail "plot-bench $name.json printed $(wc -l <"$tmp/err") lines on stderr: $(cat "$tmp/err")"
  grep -qF -- "$f" "$tmp/err" || fail "plot-bench $name.json: stderr does not name the file: $(cat "$tmp/err")"
  [[ -s "$tmp/out" ]] && fail "plot-bench $name.json printed on stdout: $(cat "$tmp/out")"
done
leftover=$(ls -A "$tmp/bad" | grep -v '^\(malformed\|empty\|noframes\)\.json$')
[[ -z $leftover ]] || fail "bad input left files behind: $leftover"

if [[ $failures -gt 0 ]]; then
  echo "$failures failure(s)"
  exit 1
fi
echo "plot-bench: all checks passed"
