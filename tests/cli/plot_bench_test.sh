#!/usr/bin/env bash
# tests/cli/plot_bench_test.sh SOURCE_DIR: tools/plot-bench turns a synthetic `vkprt bench` report into PNGs of
# the requested size that show what the report holds, read by their pixels (tests/cli/plot_check.py): the update
# intervals shaded and nothing else; each series in its colour where its data puts it, with its legend entry; the
# dashed series (the frame budget, samples traced, the raw run's image error) with gaps along them, the solid ones
# without. Frames, convergence and passes always (the passes plot still comes out, with a note, on a device
# without timestamps), error only for a report with "image_error". Bad input, a malformed "passes" or
# "image_error" included, gives one line on stderr naming the file, exit status 2 and no output files; a Python
# without matplotlib, one line saying so and status 1.
set -u
src=$1
tool=$src/tools/plot-bench
source "$src/tests/cli/python.sh" # $python, with numpy and Pillow; image_check.py on its path
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
failures=0
fail() { echo "FAIL: $*"; failures=$((failures + 1)); }

# A synthetic report: 10 s at 60 Hz with one update over t in [3, 7] (its 10,450 vertices' 400 samples traced by
# t = 4), per-pass times (capture in two frames only, background missing for a second) and the image error of a
# filtered and a raw run, a point each frame from t = 3; the same without the update
# and without image_error (idle.json); the first with no per-pass times at all (untimed.json: "passes" {} or
# missing, no idle_pass_ms).
"$python" - "$tmp" <<'PY' || { echo "FAIL: could not write the synthetic reports"; exit 1; }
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
                   "done": int(4000 * (t - 3.0) / 4.0) if upd else 0,
                   "samples": 69667 if 3.0 <= t < 4.0 else 0, "passes": passes})
error = {"metric": "rmse of 8-bit sRGB values / 255 over the whole frame, against the settled frame", "runs": [
    {"filter": True, "points": [{"frame": 180 + k, "t": 3.0 + k / 60, "rmse": 0.05 * max(0.0, 1 - k / 300)}
                                for k in range(420)]},
    {"filter": False, "points": [{"frame": 180 + k, "t": 3.0 + k / 60,
                                  "rmse": 0.08 * max(0.0, 1 - k / 360)} for k in range(420)]}]}
rep = {"scene": "scenes/sphere_cube.gltf", "device": "synthetic device", "frame_cap_hz": None, "target_hz": 60.0,
       "samples": 400,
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
    f.update(updating=False, queued=0, done=0, samples=0)
    f["passes"]["show"] = 0.5
json.dump(rep, open(os.path.join(sys.argv[1], "idle.json"), "w"))
PY

# check PLOT REPORT W H CHECK...: tests/cli/plot_check.py (the plot's pixels against its report).
check() { "$python" "$src/tests/cli/plot_check.py" "$@"; }

# The series' colours: tools/plot-bench's PALETTE (matplotlib's tab10), each pass's by its place in PASS_ORDER.
blue=#1f77b4 orange=#ff7f0e green=#2ca02c red=#d62728 purple=#9467bd brown=#8c564b shade=#d6e4f7 note=#595959
# show, radiance, background, scene, capture (filter, PASS_ORDER's second, is in no frame)
pass_colours=($blue $green $red $purple $brown)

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

# What each plot shows, at both sizes: the update interval (t = 3..7) shaded and nothing else; frames: the frame
# time, the GPU time (a line in every column), the budget dashed (gaps along it), the first visible change at
# t = 3.05; convergence: the update's lines only over its interval, the samples traced dashed along the top
# (their fraction reaches 1 at t = 4) above the vertices' solid line; passes: each pass in its colour, the filter
# (in no frame) nowhere; error: the raw run dashed (its points a frame apart: one dash pattern along the whole
# series, not restarted at each point), the filtered one solid. Each series has its entry in the legend.
for size in "report 1200 600" "sized 640 360"; do
  read -r name w h <<<"$size"
  f=$tmp/$name
  [[ -f $f.frames.png ]] && { check "$f.frames.png" "$tmp/report.json" "$w" "$h" shading line=$blue \
    solid=$orange:3.2:9.9 dashed=$red:0.2:9.8 vline=$green:3.05 absent=$purple \
    legend=$blue legend=$orange legend=$red legend=$green legend=$shade || fail "$name.frames.png is wrong"; }
  [[ -f $f.convergence.png ]] && { check "$f.convergence.png" "$tmp/report.json" "$w" "$h" shading within=$blue \
    dashed=$blue:4.2:6.5:0.88:1 solid=$blue:3.3:6.7 legend=$blue legend=$shade absent=$orange ||
    fail "$name.convergence.png is wrong"; }
  [[ -f $f.passes.png ]] && { check "$f.passes.png" "$tmp/report.json" "$w" "$h" shading \
    "${pass_colours[@]/#/line=}" "${pass_colours[@]/#/legend=}" absent=$orange || fail "$name.passes.png is wrong"; }
  [[ -f $f.error.png ]] && { check "$f.error.png" "$tmp/report.json" "$w" "$h" --error shading \
    dashed=$orange:3.1:8.9 solid=$blue:3.1:7.9 legend=$blue legend=$orange legend=$shade ||
    fail "$name.error.png is wrong"; }
done
for kind in frames convergence passes; do
  [[ -f "$tmp/sized.$kind.png" ]] || fail "plot-bench --out did not write sized.$kind.png"
  [[ -f "$tmp/idle.$kind.png" ]] || { fail "plot-bench did not write idle.$kind.png"; continue; }
  check "$tmp/idle.$kind.png" "$tmp/idle.json" 640 360 shading || fail "idle.$kind.png is wrong"
done
[[ -f "$tmp/sized.error.png" ]] || fail "plot-bench --out did not write sized.error.png"
[[ -f "$tmp/idle.frames.png" ]] && { check "$tmp/idle.frames.png" "$tmp/idle.json" 640 360 line=$blue \
  dashed=$red:0.2:9.8 absent=$green || fail "idle.frames.png is wrong"; }
[[ -f "$tmp/idle.convergence.png" ]] && { check "$tmp/idle.convergence.png" "$tmp/idle.json" 640 360 absent=$blue \
  note=$note || fail "idle.convergence.png does not say 'no updates'"; }

# No per-pass timestamps: the passes plot is still written, with no pass drawn and its note instead.
"$tool" "$tmp/untimed.json" --out "$tmp/untimed" --width 640 --height 360 >"$tmp/out" 2>"$tmp/err" ||
  fail "plot-bench on a report without per-pass times failed: $(cat "$tmp/err")"
grep -qxF "$tmp/untimed.passes.png" "$tmp/out" || fail "plot-bench did not print $tmp/untimed.passes.png"
if [[ -f "$tmp/untimed.passes.png" ]]; then
  check "$tmp/untimed.passes.png" "$tmp/untimed.json" 640 360 shading "${pass_colours[@]/#/absent=}" note=$note ||
    fail "untimed.passes.png is wrong"
else
  fail "plot-bench did not write untimed.passes.png"
fi
ls -a "$tmp" | grep -q '\.tmp' && fail "a temporary file was left behind"

# A Python without matplotlib (one that fails to import it, first on PYTHONPATH; plot-bench tries Debian's
# /usr/bin/python3 too, which sees the same path): one line saying what to install, status 1, nothing written.
mkdir -p "$tmp/nompl/matplotlib"
echo 'raise ImportError("no matplotlib in this test")' >"$tmp/nompl/matplotlib/__init__.py"
PYTHONPATH=$tmp/nompl "$tool" "$tmp/report.json" --out "$tmp/nompl/plot" >"$tmp/out" 2>"$tmp/err"
got=$?
[[ $got -eq 1 ]] || fail "plot-bench without matplotlib exited $got, expected 1"
[[ $(wc -l <"$tmp/err") -eq 1 ]] && grep -q "matplotlib is not installed.*python3-matplotlib" "$tmp/err" ||
  fail "plot-bench without matplotlib: $(cat "$tmp/err")"
ls "$tmp/nompl" | grep -q '\.png' && fail "plot-bench without matplotlib wrote $(ls "$tmp/nompl")"

# Bad input: one line naming the file, status 2, nothing written.
mkdir "$tmp/bad"
printf '{"scene": "x", "frames": [' >"$tmp/bad/malformed.json"
"$python" -c 'import json,sys; r=json.load(open(sys.argv[1])); r["frames"]=[]; json.dump(r, open(sys.argv[2],"w"))' \
  "$tmp/report.json" "$tmp/bad/empty.json"
"$python" -c 'import json,sys; r=json.load(open(sys.argv[1])); del r["frames"]; json.dump(r, open(sys.argv[2],"w"))' \
  "$tmp/report.json" "$tmp/bad/noframes.json"
# mutate NAME STATEMENT: bad/NAME.json is report.json with STATEMENT applied to it (as r).
mutate() {
  "$python" -c 'import json,sys; r=json.load(open(sys.argv[1])); exec(sys.argv[3]); json.dump(r, open(sys.argv[2],"w"))' \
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
