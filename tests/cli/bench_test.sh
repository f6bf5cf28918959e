#!/usr/bin/env bash
# tests/cli/bench_test.sh VKPRT SOURCE_DIR: `vkprt bench`'s contract: --help describes every option; a bad
# script, scene or argument gives one line naming it and status 2, and leaves no report; a real scripted run
# (a cube move, in the deterministic budget: --samples-per-frame, --fixed-step) writes a report with the
# documented keys whose update settles in the frames its work takes and whose final transfer equals a fresh
# bake; its captures change where the move changes the picture (the floor where the cube stood brightens,
# where it went darkens, the cube's pixels move) and nowhere else beyond a small tolerance; a second run
# writes the same captures byte for byte and the same frames; every frame's per-pass device times are there and
# fit in its graphics time; --verify says plainly, and fails, when the update has not settled; and
# tools/plot-bench plots the real report, its update shaded.
set -u
vkprt=$1
src=$2
source "$src/tests/cli/python.sh" # $python, with numpy and Pillow; image_check.py on its path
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
         --coarse --target-hz --margin-ms --samples-per-frame --retrace --width --height --no-background --validate \
         --converge-filter --image-error; do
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
expect_error 2 "--samples-per-frame" bench "$scene" --script "$tmp/still.json" --samples-per-frame 0
expect_error 2 "--display" bench "$scene" --script "$tmp/still.json" --display sepia
expect_error 2 "--converge-filter" bench "$scene" --script "$tmp/still.json" --converge-filter maybe
expect_error 2 "$tmp/missing.gltf" bench "$tmp/missing.gltf" --script "$tmp/still.json"

# A real run, deterministic: the camera of viewer_test.sh, the cube moves 1.6 m along +x at t = 0.2; captures
# before the move and well after the update has settled (asserted below from the report).
cat >"$tmp/move.json" <<'JSON'
{"duration": 1.0,
 "events": [{"t": 0.0, "camera": {"eye": [2.0, 3.2, 5.5], "target": [-1.6, 0.2, -0.8], "fov": 45}},
            {"t": 0.2, "object": "Cube", "translate": [1.6, 0, 0]}],
 "captures": [{"t": 0.1, "file": "before.png"}, {"t": 0.95, "file": "after.png"}]}
JSON
real=(--samples 64 --bands 3 --width 480 --height 320 --frame-cap 0 --fixed-step 0.0166667 --samples-per-frame 65536)
"$vkprt" bench "$scene" --script "$tmp/move.json" "${real[@]}" --validate --verify --report "$tmp/report.json" \
  --capture "$tmp/shots" >"$tmp/out" 2>"$tmp/err" || fail "vkprt bench failed: $(cat "$tmp/err")"
grep -q "within 1e-4" "$tmp/out" || fail "bench --verify did not report the final difference: $(cat "$tmp/out")"
"$python" - "$tmp/report.json" <<'PY' || fail "the report does not hold what the README documents"
import json, sys
r = json.load(open(sys.argv[1]))
for k in ("frames", "updates", "idle_ms", "update_ms", "final_max_diff", "target_hz", "device", "settled",
          "settle_frames", "remaining_samples", "samples_per_frame"):
    assert k in r, k
assert r["samples_per_frame"] == 65536, r["samples_per_frame"]
assert r["version"] and r["commit"] and r["device"], (r["version"], r["commit"], r["device"])
assert len(r["frames"]) > 30, len(r["frames"])
for f in r["frames"]:
    for k in ("t", "cpu_ms", "gpu_ms", "frame_ms", "updating", "samples"):
        assert k in f, k
    assert f["samples"] <= 65536, f
assert any(f["updating"] for f in r["frames"]) and not all(f["updating"] for f in r["frames"])
assert len(r["updates"]) == 1, r["updates"]
u = r["updates"][0]
assert 0.2 <= u["start"] <= u["first_visible"] <= u["end"] < 0.95, u  # settled before the after.png capture
assert u["frames_to_first_visible"] <= 3, u
assert u["vertices"] > 0 and u["rays"] > 0, u
# one edit: every vertex's 64 samples once, in the frames that work takes at 65,536 samples a frame: a frame
# leaves less than its largest job (64 vertices x 64 samples, the one step of a chunk) unused, unless every
# incomplete chunk got its job, which can happen once (a chunk has one step)
assert u["samples"] == 64 * u["vertices"], u
assert u["samples"] == sum(f["samples"] for f in r["frames"]), u
least, most = -(-u["samples"] // 65536), u["samples"] // (65536 - 64 * 64 + 1) + 1
assert least <= u["frames"] <= most, (least, u["frames"], most)
assert r["settled"] and r["remaining_samples"] == 0 and r["settle_frames"] == 0, r["settle_frames"]
for s in ("idle_ms", "update_ms"):
    assert r[s]["count"] > 0 and 0 < r[s]["median"] <= r[s]["p95"], r[s]
assert r["final_max_diff"] is not None and r["final_max_diff"] <= 1e-4, r["final_max_diff"]
# Per-pass device times (lavapipe has timestamps): each frame names its passes, every time is non-negative, and
# they add up to no more than the frame's graphics time (they are intervals inside it); every frame has the scene
# pass, and the background pass (its cached image copied in) from the third on (the camera is set at t = 0 and
# holds still: the first frames draw the background with the objects), those that show an update's estimates the show pass and the convergence filter's
# pass (on by default) and the radiance pass, the two capture frames the capture pass. The radiance pass runs in
# the first frame and in those where what it computes changed, never in the frames before the move (t < 0.2:
# only the camera is set); the summaries name the same passes and how many frames ran each.
timed = [f for f in r["frames"] if f["graphics_ms"] > 0]
assert len(timed) >= len(r["frames"]) - 2, "frames without device times"  # the last two are not read back
for f in timed:
    p = f["passes"]
    assert "scene" in p and ("background" in p or f["frame"] <= 2), f
    assert set(p) <= {"show", "filter", "radiance", "background", "scene", "capture"}, f
    assert ("show" in p) == ("filter" in p), f
    assert "radiance" in p if f["frame"] == 1 or "show" in p else f["t"] >= 0.2 - 1e-6 or "radiance" not in p, f
    assert all(ms >= 0 for ms in p.values()), f
    assert sum(p.values()) <= f["graphics_ms"] * (1 + 1e-6) + 1e-6, (sum(p.values()), f["graphics_ms"])
assert any("show" in f["passes"] for f in timed if f["updating"]), "no frame timed showing the update"
assert sum("capture" in f["passes"] for f in r["frames"]) == 2, [f["frame"] for f in r["frames"] if "capture" in f["passes"]]
for s in ("idle_pass_ms", "update_pass_ms"):
    assert {"background", "scene"} <= set(r[s]) and all(v >= 0 for v in r[s].values()), r[s]
assert "radiance" in r["update_pass_ms"], r["update_pass_ms"]
for s, frames in (("idle_pass_frames", [f for f in r["frames"] if not f["updating"]]),
                  ("update_pass_frames", [f for f in r["frames"] if f["updating"]])):
    n = r[s]
    assert set(n) == set(r[s.replace("frames", "ms")]) | {"of"} and 0 < n["of"] <= len(frames), (n, len(frames))
    assert n["scene"] == n["of"] and n.get("radiance", 0) >= n.get("show", 0), n
assert r["idle_pass_frames"].get("radiance", 0) <= 3, r["idle_pass_frames"]  # idle frames reuse the radiance
assert r["idle_graphics_ms"]["count"] == r["idle_ms"]["count"] and r["idle_graphics_ms"]["median"] > 0, r["idle_graphics_ms"]
# The memory figures: a sample after every frame; the heap in use is part of the resident memory; the run's own
# frame records (the session's, by capacity) hold at least ~100 bytes for each frame finished by the warm frame
# (all but the frames still in flight) and do not shrink after it.
m = r["memory"]
assert m["frames"] == len(r["frames"]) and m["warm_frame"] < m["frames"], m
assert 0 < m["heap_warm_bytes"] and 0 < m["heap_end_bytes"], m
assert 0 < m["host_warm_bytes"] <= m["host_most_bytes"] and m["host_end_bytes"] <= m["host_most_bytes"], m
assert m["device_warm_bytes"] > 0 and m["device_end_bytes"] <= m["device_most_bytes"], m
assert m["records_warm_bytes"] >= (m["warm_frame"] - 3) * 100 and m["warm_frame"] > 30, m
assert m["records_end_bytes"] >= m["records_warm_bytes"], m
print("bench_test: the update: %d vertices, %d samples, %d frames (%d to %d from the work)"
      % (u["vertices"], u["samples"], u["frames"], least, most))
PY
for f in before after; do [[ -s "$tmp/shots/$f.png" ]] || fail "bench did not capture $f.png"; done
grep -q "^device time, idle:  graphics .* ms: .*background .*scene " "$tmp/out" ||
  fail "bench printed no per-pass idle device times: $(cat "$tmp/out")"

"$python" - "$tmp/shots/before.png" "$tmp/shots/after.png" <<'PY' || fail "the captures do not change where the move should"
import math, sys

from image_check import project as camera_project, read_rgb

def read_png(path):  # (w, h, rows of [r, g, b] lists)
    img = read_rgb(path)
    return img.shape[1], img.shape[0], img.tolist()

def project(p, eye=(2.0, 3.2, 5.5), target=(-1.6, 0.2, -0.8), fov=45, w=480, h=320):  # as viewer_test.sh
    return camera_project(p, eye, target, fov, w, h)

(w, h, before), (_, _, after) = read_png(sys.argv[1]), read_png(sys.argv[2])
assert (w, h) == (480, 320), (w, h)
lum = lambda q: 0.2126 * q[0] + 0.7152 * q[1] + 0.0722 * q[2]
def patch(img, px, py, r=2):  # mean luminance of a (2r+1)^2 patch
    return sum(lum(img[y][x]) for y in range(int(py) - r, int(py) + r + 1)
               for x in range(int(px) - r, int(px) + r + 1)) / (2 * r + 1) ** 2

# Where the edit changes the picture: the floor just in front of the cube's old place (it leaves) brightens,
# in front of its new place darkens; the cube's front face is at its old place before, at its new one after.
old, new = [-2.7, 0.0, -1.2], [-1.1, 0.0, -1.2]
front = lambda c: [c[0], 0.0, c[2] + 0.47]
po, pn = project(front(old)), project(front(new))
bo, ao, bn, an = patch(before, *po), patch(after, *po), patch(before, *pn), patch(after, *pn)
print("floor in front of the old place: %.1f -> %.1f; of the new place: %.1f -> %.1f" % (bo, ao, bn, an))
assert ao > bo * 1.1, "the floor where the cube was did not brighten"
assert an < bn * 0.9, "the floor where the cube went did not darken"
blue = lambda q: q[2] > q[0] + 20 and q[2] > q[1]
face = lambda c: project([c[0], 0.4, c[2] + 0.4])  # the front face's centre
for img, c, want, name in ((before, old, True, "before, old place"), (before, new, False, "before, new place"),
                           (after, old, False, "after, old place"), (after, new, True, "after, new place")):
    x, y = face(c)
    q = img[int(y)][int(x)]
    assert blue(q) == want, "%s: the cube (blue) %s: %s" % (name, "missing" if want else "there", q)

# Nowhere else beyond a small tolerance (3 of 255 in any channel): the floor and the sphere 2.5 m and more from
# both of the cube's places, the columns right of the sphere (the floor beyond x = 1.5 m, 2.6 m away, and the
# probe), the rows above the walls (the probe). Near the move, between the walls and the sphere, it changes a lot.
def change(x, y):
    return max(abs(a - b) for a, b in zip(before[y][x], after[y][x]))
centres = [[c[0], 0.4, c[2]] for c in (old, new)]
far = [[x, 0.0, z] for x in (-1.0, 0.0, 1.5, 2.5) for z in (-1.5, -0.5, 0.5, 1.2, 1.7)] + \
      [[1.2, 0.6, 0.2], [0.6, 1.2, 0.2], [1.0, 1.0, 0.5]]  # the sphere's right side and top
inside = lambda q: 2 <= q[0] < w - 2 and 2 <= q[1] < h - 2
far = [p for p in far if min(math.dist(p, c) for c in centres) >= 2.5 and inside(project(p))]
assert len(far) >= 12, len(far)
worst = 0
for p in far:
    px, py = map(int, project(p))
    worst = max([worst] + [change(x, y) for y in range(py - 2, py + 3) for x in range(px - 2, px + 3)])
strip = [change(x, y) for y in range(h) for x in range(400, w)] + [change(x, y) for y in range(45) for x in range(w)]
near = [project([x, y, z]) for x in (-3.5, 0.3) for y in (0.0, 0.8) for z in (-2.0, -0.4)]
x0, x1 = int(min(p[0] for p in near)), int(max(p[0] for p in near))
y0, y1 = int(min(p[1] for p in near)), int(max(p[1] for p in near))
changed = sum(change(x, y) > 6 for y in range(y0, y1 + 1) for x in range(x0, x1 + 1))
print("far from the move: %d patches, largest change %d; right columns and top rows: largest %d, mean %.3f; "
      "near it: %d pixels changed by more than 6" % (len(far), worst, max(strip), sum(strip) / len(strip), changed))
assert worst <= 3, "a pixel 2.5 m or more from the move changed by %d" % worst
assert max(strip) <= 3 and sum(strip) / len(strip) < 0.1, "the far columns or rows changed"
assert changed > 2000, "the move changed only %d pixels near it" % changed
PY

# The same run again: the same captures byte for byte and the same frames (the deterministic budget).
"$vkprt" bench "$scene" --script "$tmp/move.json" "${real[@]}" --report "$tmp/report2.json" --capture "$tmp/shots2" \
  >"$tmp/out" 2>"$tmp/err" || fail "vkprt bench (second run) failed: $(cat "$tmp/err")"
for f in before after; do
  cmp -s "$tmp/shots/$f.png" "$tmp/shots2/$f.png" || fail "a second run's $f.png differs from the first's"
done
"$python" - "$tmp/report.json" "$tmp/report2.json" <<'PY' || fail "a second run's frames differ from the first's"
import json, sys
a, b = (json.load(open(p)) for p in sys.argv[1:3])
work = lambda r: [(f["frame"], f["jobs"], f["samples"], f["rays"], f["queued"], f["done"]) for f in r["frames"]]
assert work(a) == work(b), "per-frame jobs, samples, rays or progress differ"
keys = ("start_frame", "first_visible_frame", "end_frame", "vertices", "samples", "rays", "edits")
assert [[u[k] for k in keys] for u in a["updates"]] == [[u[k] for k in keys] for u in b["updates"]]
PY

# A "samples" event recomputes every vertex at the new count: the update it starts traces each of the 10,450
# vertices' 32 samples once, and --verify (a from-scratch bake at 32) agrees with what it settles on.
cat >"$tmp/samples.json" <<'JSON'
{"duration": 0.5, "events": [{"t": 0.1, "samples": 32}]}
JSON
"$vkprt" bench "$scene" --script "$tmp/samples.json" "${real[@]}" --validate --verify --report "$tmp/samples_report.json" \
  >"$tmp/out" 2>"$tmp/err" || fail "bench with a samples event failed: $(cat "$tmp/err")"
grep -q "within 1e-4" "$tmp/out" || fail "bench --verify after a samples event: $(cat "$tmp/out")"
"$python" - "$tmp/samples_report.json" <<'PY' || fail "the samples event's update is not a full 32-sample recompute"
import json, sys
r = json.load(open(sys.argv[1]))
u = r["updates"]
assert len(u) == 1 and u[0]["vertices"] == 10450 and u[0]["samples"] == 10450 * 32, u
PY

# --verify with an update still running when --frames stops the bench: one line that says so, status 1.
"$vkprt" bench "$scene" --script "$tmp/move.json" "${small[@]}" --samples-per-frame 4096 --frames 16 --verify \
  >"$tmp/out" 2>"$tmp/err"
[[ $? -eq 1 ]] || fail "bench --verify with an unsettled update did not exit 1"
[[ $(wc -l <"$tmp/err") -eq 1 ]] && grep -q "did not settle\|had not settled" "$tmp/err" ||
  fail "bench --verify with an unsettled update: $(cat "$tmp/err")"
grep -q "within 1e-4\|ABOVE 1e-4" "$tmp/out" && fail "bench --verify compared an unsettled update"

# --image-error: the run twice, the convergence filter on and then off, the same deterministic frames; each
# curve falls to 0 (its converged image equals the first run's), and while the update converges the filtered
# frames are nearer the converged one than the raw ones. At 256 samples, so that chunks show coarse estimates
# (at 64 every chunk's first estimate has the full count, and the filter shows it as it is).
coarse=(--samples 256 "${real[@]:2}")
"$vkprt" bench "$scene" --script "$tmp/move.json" "${coarse[@]}" --validate --image-error --report "$tmp/error.json" \
  >"$tmp/out" 2>"$tmp/err" || fail "vkprt bench --image-error failed: $(cat "$tmp/err")"
[[ $(grep -c "^image error, convergence filter" "$tmp/out") -eq 2 ]] || fail "bench --image-error summary: $(cat "$tmp/out")"
"$python" - "$tmp/error.json" <<'PY' || fail "the image-error report is wrong"
import json, sys
r = json.load(open(sys.argv[1]))
e = r["image_error"]
assert [run["filter"] for run in e["runs"]] == [True, False], e["runs"]
u = r["updates"][0]
for run in e["runs"]:
    assert run["final_diff"] == 0 and not run["truncated"], run
    pts = run["points"]
    assert pts and all(p["rmse"] >= 0 for p in pts), run
    assert pts[0]["frame"] <= u["start_frame"] + 1 and pts[-1]["frame"] >= u["end_frame"], (pts[0], pts[-1], u)
    assert all(p["rmse"] == 0 for p in pts if p["frame"] > u["end_frame"]), "not settled at the update's end"
    assert any(p["rmse"] > 0 for p in pts), "the update changed nothing on screen"
f, raw = e["runs"]
assert [p["frame"] for p in f["points"]] == [p["frame"] for p in raw["points"]], "the two runs' frames differ"
assert f["mean_rmse"] < raw["mean_rmse"], (f["mean_rmse"], raw["mean_rmse"])
print("bench_test: image error, mean RMSE filtered %.5f, raw %.5f" % (f["mean_rmse"], raw["mean_rmse"]))
PY
"$src/tools/plot-bench" "$tmp/report.json" --out "$tmp/plot" >"$tmp/out" 2>"$tmp/err" ||
  fail "plot-bench on a real report failed: $(cat "$tmp/err")"
for kind in frames convergence passes; do
  [[ -s "$tmp/plot.$kind.png" ]] || { fail "plot-bench wrote no $kind plot"; continue; }
  "$python" "$src/tests/cli/plot_check.py" "$tmp/plot.$kind.png" "$tmp/report.json" 1200 600 shading ||
    fail "plot-bench's $kind plot of the real report does not shade the update alone"
done

# --cache: the first run bakes and writes the cache, the second starts from it; both end as a fresh bake (the
# second's update traces every ray of the chunks it changes: the cache holds no per-sample bits).
for run in 1 2; do
  "$vkprt" bench "$scene" --script "$src/scenes/scripts/move_cube.json" --samples 128 --width 160 --height 90 \
    --samples-per-frame 32768 --frame-cap 0 --fixed-step 0.05 --verify --cache "$tmp/cache" --report "$tmp/cache$run.json" \
    >"$tmp/cache$run.out" 2>"$tmp/cache$run.err" || fail "bench --cache run $run: $(tail -3 "$tmp/cache$run.err")"
done
grep -q "^cache: wrote $tmp/cache/sphere_cube-.*\.prtcache$" "$tmp/cache1.out" || fail "bench did not write the cache: $(cat "$tmp/cache1.out")"
grep -q "^cache: loaded $tmp/cache/sphere_cube-" "$tmp/cache2.out" || fail "bench did not load the cache: $(cat "$tmp/cache2.out")"
grep -q "^cache: wrote" "$tmp/cache2.out" && fail "bench baked again with a matching cache"
"$python" - "$tmp/cache1.json" "$tmp/cache2.json" <<'PY' || fail "the cached bench's update is not the full retrace it must be"
import json, sys
a, b = (json.load(open(p))["updates"][0] for p in sys.argv[1:3])
assert a["vertices"] == b["vertices"] and a["samples"] == b["samples"], (a, b)
assert b["rays"] > a["rays"], (a["rays"], b["rays"])  # no bits from the cache: every ray of the changed chunks
PY

[[ $failures -eq 0 ]] && echo "bench_test: all passed"
exit $((failures > 0))
