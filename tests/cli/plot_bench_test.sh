#!/usr/bin/env bash
# tests/cli/plot_bench_test.sh SOURCE_DIR: tools/plot-bench turns a synthetic `vkprt bench` report into real PNGs
# of the requested size (signature, IHDR, CRCs, zlib data of the right length) with the update intervals shaded:
# frames, convergence and passes always (the passes plot draws each pass in its colour, and still comes out on a
# device without timestamps), error only for a report with "image_error" (its filtered and raw runs drawn). Bad
# input, a malformed "passes" or "image_error" included, gives one line on stderr naming the file, exit status 2
# and no output files.
set -u
src=$1
tool=$src/tools/plot-bench
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
failures=0
fail() { echo "FAIL: $*"; failures=$((failures + 1)); }

# A synthetic report: 10 s at 60 Hz with one update over t in [3, 7], per-pass times (capture in two frames only,
# background missing for a second) and the image error of a filtered and a raw run; the same without the update
# and without image_error (idle.json); the first with no per-pass times at all (untimed.json: "passes" {} or
# missing, no idle_pass_ms).
python3 - "$tmp" <<'PY' || { echo "FAIL: could not write the synthetic reports"; exit 1; }
import json, os, sys
frames = []
for i in range(600):
    t = i / 60.0
    upd = 3.0 <= t <= 7.0
    passes = {"show": 2.0 if upd else 0.5, "radiance": 1.0 + (i % 4) * 0.05, "background": 0.2, "scene": 3.0}
    if i in (100, 400):
        passes["capture"] = 4.0
    if 500 <= i < 560:
        del passes["background"]
    frames.append({"t": t, "wall": t, "frame_ms": 16.7 + (0.4 if upd else 0.0) + (i % 3) * 0.1, "cpu_ms": 2.1,
                   "gpu_ms": 12.0 if upd else 9.5, "updating": upd, "queued": 4000 if upd else 0,
                   "done": int(4000 * (t - 3.0) / 4.0) if upd else 0, "passes": passes})
error = {"metric": "rmse of 8-bit sRGB values / 255 over the whole frame, against the settled frame", "runs": [
    {"filter": True, "points": [{"frame": 180 + 15 * k, "t": 3.0 + 0.25 * k, "rmse": 0.05 * max(0.0, 1 - k / 20)}
                                for k in range(29)]},
    {"filter": False, "points": [{"frame": 180 + 15 * k, "t": 3.0 + 0.25 * k,
                                  "rmse": 0.08 * max(0.0, 1 - k / 24) + 0.002 * (k % 3)} for k in range(29)]}]}
rep = {"scene": "scenes/sphere_cube.gltf", "device": "synthetic device", "frame_cap_hz": None, "target_hz": 60.0,
       "frames": frames, "updates": [{"start": 3.0, "first_visible": 3.05, "end": 7.0, "vertices": 10450,
                                      "rays": 2100000}],
       "idle_ms": {"median": 16.7, "p95": 17.0}, "update_ms": {"median": 16.8, "p95": 17.2},
       "idle_pass_ms": {"show": 0.5, "radiance": 1.05, "background": 0.2, "scene": 3.0, "capture": 4.0},
       "update_pass_ms": {"show": 2.0, "radiance": 1.05, "background": 0.2, "scene": 3.0},
       "image_error": error, "final_max_diff": 0.0, "some_future_key": [1, 2, 3]}
json.dump(rep, open(os.path.join(sys.argv[1], "report.json"), "w"))
untimed = json.loads(json.dumps(rep))
del untimed["idle_pass_ms"], untimed["update_pass_ms"]
for i, f in enumerate(untimed["frames"]):
    if i % 2:
        del f["passes"]
    else:
        f["passes"] = {}
json.dump(untimed, open(os.path.join(sys.argv[1], "untimed.json"), "w"))
rep["updates"] = []
del rep["image_error"]
for f in rep["frames"]:
    f.update(updating=False, queued=0, done=0)
    f["passes"]["show"] = 0.5
json.dump(rep, open(os.path.join(sys.argv[1], "idle.json"), "w"))
PY

# check_png FILE W H [REFERENCE] [has=R,G,B ...] [lacks=R,G,B ...] [middle=R,G,B]: a valid W x H 8-bit RGB PNG;
# with REFERENCE (the same plot of a report without updates), the middle of the plot (inside the update, t = 3..7
# of 0..10) is mostly not background here and mostly background there; has=: at least 4 pixels of that colour
# below the top quarter (the title and legend lie above it, so these are the data's lines); lacks=: none anywhere;
# middle=: at least 4 in that middle region (where a note is written).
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

def middle(w, h):
    return [(x, y) for x in range(w // 2 - 5, w // 2 + 6) for y in range(int(h * 0.4), int(h * 0.6))]

def off_background(rows, w, h):
    bg = pixel(rows, 0, h - 1)  # the bottom-left corner lies outside the plot area
    box = middle(w, h)
    return sum(pixel(rows, x, y) != bg for x, y in box) / len(box)

path, want = sys.argv[1], (int(sys.argv[2]), int(sys.argv[3]))
refs = [a for a in sys.argv[4:] if "=" not in a]
colours = [(a.split("=")[0], tuple(int(v) for v in a.split("=")[1].split(","))) for a in sys.argv[4:] if "=" in a]
w, h, rows = decode(path)
assert (w, h) == want, "%s is %dx%d, expected %dx%d" % ((path, w, h) + want)
assert len(set(pixel(rows, x, y) for x in range(0, w, 7) for y in range(0, h, 7))) > 3, "the image is blank"
if refs:
    ref_w, ref_h, ref = decode(refs[0])
    shaded, plain = off_background(rows, w, h), off_background(ref, ref_w, ref_h)
    assert shaded > 0.8, "%s: only %.0f%% of the update region differs from the background" % (path, 100 * shaded)
    assert plain < 0.3, "%s: %.0f%% of the same region differs without an update" % (refs[0], 100 * plain)
for mode, c in colours:
    if mode == "has":
        n = sum(pixel(rows, x, y) == c for x in range(w) for y in range(h // 4, h))
        assert n >= 4, "%s: %d pixels of colour %s in the plot, expected a line of it" % (path, n, c)
    elif mode == "middle":
        n = sum(pixel(rows, x, y) == c for x, y in middle(w, h))
        assert n >= 4, "%s: %d pixels of colour %s in the middle of the plot, expected a note" % (path, n, c)
    else:
        n = sum(pixel(rows, x, y) == c for x in range(w) for y in range(h))
        assert n == 0, "%s: %d pixels of colour %s, expected none" % (path, n, c)
PY
}

# The line colours of tools/plot-bench's PALETTE: the passes in their recording order (show, radiance, background,
# scene, capture); the image error's filtered run is the first, its raw run the second.
pass_colours=(31,100,180 240,120,10 30,150,50 148,80,190 140,86,75)

# The default prefix and size, then an explicit prefix and size.
"$tool" "$tmp/report.json" >"$tmp/out" 2>"$tmp/err" || fail "plot-bench report.json failed: $(cat "$tmp/err")"
[[ -s "$tmp/err" ]] && fail "plot-bench printed on stderr: $(cat "$tmp/err")"
for kind in frames convergence passes error; do
  grep -qxF "$tmp/report.$kind.png" "$tmp/out" || fail "plot-bench did not print $tmp/report.$kind.png"
  [[ -f "$tmp/report.$kind.png" ]] || fail "plot-bench did not write report.$kind.png"
done
"$tool" "$tmp/report.json" --out "$tmp/sized" --width 640 --height 360 >"$tmp/out" 2>"$tmp/err" ||
  fail "plot-bench --out --width --height failed: $(cat "$tmp/err")"
[[ $(wc -l <"$tmp/out") -eq 4 ]] || fail "plot-bench printed $(wc -l <"$tmp/out") lines, expected 4"
"$tool" "$tmp/idle.json" --out "$tmp/idle" --width 640 --height 360 >"$tmp/out" 2>"$tmp/err" ||
  fail "plot-bench on a report without updates failed: $(cat "$tmp/err")"
[[ $(wc -l <"$tmp/out") -eq 3 ]] || fail "plot-bench on idle.json printed $(wc -l <"$tmp/out") lines, expected 3"
grep -q 'error\.png' "$tmp/out" && fail "plot-bench printed an error plot for a report without image_error"
[[ -e "$tmp/idle.error.png" ]] && fail "plot-bench wrote idle.error.png for a report without image_error"
for kind in frames convergence passes; do
  [[ -f "$tmp/sized.$kind.png" ]] || { fail "plot-bench --out did not write sized.$kind.png"; continue; }
  check_png "$tmp/sized.$kind.png" 640 360 "$tmp/idle.$kind.png" || fail "sized.$kind.png is wrong"
done
for kind in frames convergence passes error; do
  [[ -f "$tmp/report.$kind.png" ]] && { check_png "$tmp/report.$kind.png" 1200 600 || fail "report.$kind.png is wrong"; }
done
# The lines themselves: every pass in its colour, both image-error runs.
if [[ -f "$tmp/sized.passes.png" ]]; then
  check_png "$tmp/sized.passes.png" 640 360 "${pass_colours[@]/#/has=}" || fail "sized.passes.png lacks a pass's line"
fi
if [[ -f "$tmp/sized.error.png" ]]; then
  check_png "$tmp/sized.error.png" 640 360 has=31,100,180 has=240,120,10 || fail "sized.error.png is wrong"
else
  fail "plot-bench --out did not write sized.error.png"
fi
# No per-pass timestamps: the passes plot is still written, with no pass drawn and its note (grey) instead.
"$tool" "$tmp/untimed.json" --out "$tmp/untimed" --width 640 --height 360 >"$tmp/out" 2>"$tmp/err" ||
  fail "plot-bench on a report without per-pass times failed: $(cat "$tmp/err")"
grep -qxF "$tmp/untimed.passes.png" "$tmp/out" || fail "plot-bench did not print $tmp/untimed.passes.png"
if [[ -f "$tmp/untimed.passes.png" ]]; then
  check_png "$tmp/untimed.passes.png" 640 360 "${pass_colours[@]/#/lacks=}" middle=90,90,90 ||
    fail "untimed.passes.png is wrong"
else
  fail "plot-bench did not write untimed.passes.png"
fi
ls -a "$tmp" | grep -q '\.tmp' && fail "a temporary file was left behind"

# Bad input: one line naming the file, status 2, nothing written.
mkdir "$tmp/bad"
printf '{"scene": "x", "frames": [' >"$tmp/bad/malformed.json"
python3 -c 'import json,sys; r=json.load(open(sys.argv[1])); r["frames"]=[]; json.dump(r, open(sys.argv[2],"w"))' \
  "$tmp/report.json" "$tmp/bad/empty.json"
python3 -c 'import json,sys; r=json.load(open(sys.argv[1])); del r["frames"]; json.dump(r, open(sys.argv[2],"w"))' \
  "$tmp/report.json" "$tmp/bad/noframes.json"
# mutate NAME STATEMENT: bad/NAME.json is report.json with STATEMENT applied to it (as r).
mutate() {
  python3 -c 'import json,sys; r=json.load(open(sys.argv[1])); exec(sys.argv[3]); json.dump(r, open(sys.argv[2],"w"))' \
    "$tmp/report.json" "$tmp/bad/$1.json" "$2"
}
mutate error_list 'r["image_error"] = [1, 2]'
mutate error_noruns 'del r["image_error"]["runs"]'
mutate error_nofilter 'del r["image_error"]["runs"][1]["filter"]'
mutate error_rmse 'r["image_error"]["runs"][0]["points"][3]["rmse"] = "small"'
mutate error_not 'del r["image_error"]["runs"][1]["points"][2]["t"]'
mutate passes_ms 'r["frames"][7]["passes"]["radiance"] = "fast"'
mutate passes_idle 'r["idle_pass_ms"] = [0.5]'
bad=(missing malformed empty noframes error_list error_noruns error_nofilter error_rmse error_not passes_ms passes_idle)
for name in "${bad[@]}"; do
  f=$tmp/bad/$name.json
  "$tool" "$f" >"$tmp/out" 2>"$tmp/err"
  got=$?
  [[ $got -eq 2 ]] || fail "plot-bench $name.json exited $got, expected 2"
  [[ $(wc -l <"$tmp/err") -eq 1 ]] || fail "plot-bench $name.json printed $(wc -l <"$tmp/err") lines on stderr: $(cat "$tmp/err")"
  grep -qF -- "$f" "$tmp/err" || fail "plot-bench $name.json: stderr does not name the file: $(cat "$tmp/err")"
  [[ -s "$tmp/out" ]] && fail "plot-bench $name.json printed on stdout: $(cat "$tmp/out")"
done
leftover=$(ls -A "$tmp/bad" | grep -v '\.json$')
[[ -z $leftover ]] || fail "bad input left files behind: $leftover"

if [[ $failures -gt 0 ]]; then
  echo "$failures failure(s)"
  exit 1
fi
echo "plot-bench: all checks passed"
