#!/usr/bin/env bash
# tests/cli/viewer_test.sh VKPRT SOURCE_DIR: the real viewer (`vkprt view`) under Xvfb on lavapipe, with
# validation on, plays a script that turns the lighting and moves the cube; once the viewer reports that the
# update settled, a screenshot (the P key) shows the cube's shadow moved: the floor in front of its old place is
# brighter than in the capture before, in front of its new place darker, and the cube is where the camera puts
# it. Then, driven by xdotool, a click selects the cube and a drag moves it (picking and dragging through the real
# window), and the screenshot after the drag's update shows it at its new place. Also: without a display the
# viewer says so in one line (status 2), and --present takes only its three modes.
# Nothing here waits on the clock: each step waits for the line the viewer prints for the event it needs
# (src/viewer/viewer.cpp, printEvent), session time advances by --fixed-step per frame, and a generous deadline
# (300 s a run) only guards against hangs.
set -u
vkprt=$1
src=$2
source "$src/tests/cli/python.sh" # $python, with numpy and Pillow; image_check.py on its path
tmp=$(mktemp -d)
xvfb_pid=
viewer=
cleanup() {
  [[ -n $viewer ]] && kill "$viewer" 2>/dev/null
  [[ -n $xvfb_pid ]] && kill "$xvfb_pid" 2>/dev/null
  rm -rf "$tmp"
}
trap cleanup EXIT
export XDG_CACHE_HOME=$tmp/xdg-cache
failures=0
fail() { echo "FAIL: $*"; failures=$((failures + 1)); }
scene=$src/scenes/sphere_cube.gltf

# No display: one line naming the problem.
env -u DISPLAY -u WAYLAND_DISPLAY "$vkprt" view "$scene" >"$tmp/out" 2>"$tmp/err"
[[ $? -eq 2 ]] || fail "view without a display did not exit 2"
[[ $(wc -l <"$tmp/err") -eq 1 ]] && grep -q "no display" "$tmp/err" || fail "view without a display: $(cat "$tmp/err")"
DISPLAY=:0 "$vkprt" view "$scene" --present sometimes >"$tmp/out" 2>"$tmp/err"
[[ $? -eq 2 ]] && grep -q -- "--present" "$tmp/err" || fail "view --present sometimes: $(cat "$tmp/err")"

command -v Xvfb >/dev/null || { fail "Xvfb is not installed (tools/install-deps.sh installs it)"; exit 1; }
# -displayfd: Xvfb takes a free display number itself and writes it once it accepts clients, so that two runs
# side by side (ctest -j, two checkouts) never share a display.
Xvfb -displayfd 3 -screen 0 1024x768x24 -nolisten tcp 3>"$tmp/display" >"$tmp/xvfb.log" 2>&1 &
xvfb_pid=$!
for _ in $(seq 300); do [[ -s "$tmp/display" ]] && break; kill -0 $xvfb_pid 2>/dev/null || break; sleep 0.1; done
n=$(head -n1 "$tmp/display" 2>/dev/null)
[[ -n "$n" ]] || { fail "Xvfb did not start: $(cat "$tmp/xvfb.log")"; exit 1; }
export DISPLAY=:$n

# wait_for OUT FROM PATTERN: waits until a line of OUT after its first FROM lines matches PATTERN (grep -E) and
# puts that line in $got; fails (status 1) when the viewer ($viewer) exits first or the run's deadline passes.
deadline=0
got=
wait_for() {
  local out=$1 from=$2 pattern=$3 alive=1
  while :; do
    kill -0 "$viewer" 2>/dev/null || alive=0
    got=$(tail -n +$((from + 1)) "$out" | grep -E -m1 -- "$pattern") && return 0
    if ((!alive)); then
      fail "the viewer exited before printing '$pattern'; stdout: $(tail -5 "$out"); stderr: $(tail -5 "${out%.out}.err")"
      return 1
    fi
    if ((SECONDS > deadline)); then
      fail "no '$pattern' from the viewer within 300 s (hung?); stdout: $(tail -5 "$out")"
      return 1
    fi
    sleep 0.05 # polls the file; no step depends on how long this takes
  done
}
lines() { wc -l <"$1"; }
# find_window ERR: the viewer's window in $wid (xdotool's keys go to the window under the pointer, with the focus)
find_window() {
  while :; do
    wid=$(xdotool search --onlyvisible --name "^vkprt" 2>/dev/null | head -1)
    [[ -n $wid ]] && return 0
    if ! kill -0 "$viewer" 2>/dev/null; then
      fail "the viewer exited before its window appeared: $(tail -5 "$1")"
      return 1
    fi
    if ((SECONDS > deadline)); then
      fail "the viewer's window did not appear within 300 s"
      return 1
    fi
    sleep 0.05
  done
}
# screenshot OUT: P (the scene without the HUD); the PNG's path in $shot once the viewer has written it
shot=
screenshot() {
  local from
  from=$(lines "$1")
  xdotool mousemove --window "$wid" 5 5 windowfocus "$wid" key p
  wait_for "$1" "$from" "^capture [0-9]+ written: .*vkprt-screenshot-[0-9]+\.png$" || return 1
  shot=${got#*written: }
}
# quit ERR: Esc, then checks the exit status; stop: ends a viewer that is still running after a failure
quit() {
  xdotool mousemove --window "$wid" 5 5 windowfocus "$wid" key Escape
  wait "$viewer"
  local status=$?
  viewer=
  [[ $status -eq 0 ]] || fail "vkprt view exited $status: $(tail -5 "$1")"
}
stop() {
  [[ -n $viewer ]] || return 0
  kill "$viewer" 2>/dev/null
  wait "$viewer" 2>/dev/null
  viewer=
}

# A script: the lighting turns, then the cube moves 1.6 m; the capture before comes first (session time 0.7 s is
# frame 14 at 0.05 s a frame). The screenshot after waits for the update to settle.
cat >"$tmp/move.json" <<'JSON'
{"duration": 1.5,
 "events": [{"t": 0.0, "camera": {"eye": [2.0, 3.2, 5.5], "target": [-1.6, 0.2, -0.8], "fov": 45}},
            {"t": 0.8, "lighting_rotate": [0, 1, 0, 30]},
            {"t": 0.9, "object": "Cube", "translate": [1.6, 0, 0]}],
 "captures": [{"t": 0.7, "file": "before.png"}]}
JSON
deadline=$((SECONDS + 300))
timeout 600 "$vkprt" view "$scene" --script "$tmp/move.json" --capture "$tmp/shots" --validate --fixed-step 0.05 --samples-per-frame 32768 \
  --samples 128 --width 480 --height 320 --target-hz 20 --report "$tmp/report.json" >"$tmp/run.out" 2>"$tmp/run.err" &
viewer=$!
after=
if find_window "$tmp/run.err" && wait_for "$tmp/run.out" 0 "^capture 1 written: .*/before\.png$" &&
   wait_for "$tmp/run.out" 0 "^update settled" && screenshot "$tmp/run.out"; then
  after=$shot
  quit "$tmp/run.err"
fi
stop
[[ -s "$tmp/run.err" ]] && fail "vkprt view printed on stderr: $(head -5 "$tmp/run.err")"
[[ -s "$tmp/shots/before.png" ]] || fail "no before.png"
[[ -n $after && -s $after ]] || fail "no screenshot after the update: $(cat "$tmp/run.out")"
[[ -s "$tmp/report.json" ]] || fail "no report"

[[ -n $after ]] && "$python" - "$tmp/shots/before.png" "$after" "$tmp/report.json" <<'PY' || fail "the shadow did not move as it should"
import json, math, sys

from image_check import project, read_rgb

def patch(img, px, py, r=2):  # mean luminance (sRGB values) of a (2r+1)^2 patch
    x, y = int(px), int(py)
    assert r <= x < img.shape[1] - r and r <= y < img.shape[0] - r, "point outside the image"
    return float((img[y - r:y + r + 1, x - r:x + r + 1].astype(float) @ [0.2126, 0.7152, 0.0722]).mean())

def colour(img, px, py):
    return [int(v) for v in img[int(py), int(px)]]

before, after = read_rgb(sys.argv[1]), read_rgb(sys.argv[2])
h, w = before.shape[:2]
eye, target, fov = [2.0, 3.2, 5.5], [-1.6, 0.2, -0.8], 45
old, new = [-2.7, 0.0, -1.2], [-1.1, 0.0, -1.2]  # the cube's footprint centre, before and after (half size 0.4)
front = lambda c: [c[0], 0.0, c[2] + 0.47]        # the floor just in front of the cube (toward the camera)
po, pn = project(front(old), eye, target, fov, w, h), project(front(new), eye, target, fov, w, h)
bo, ao, bn, an = patch(before, *po), patch(after, *po), patch(before, *pn), patch(after, *pn)
print("floor in front of the old place: %.1f -> %.1f; of the new place: %.1f -> %.1f" % (bo, ao, bn, an))
assert ao > bo * 1.1, "the floor where the cube was did not brighten"
assert an < bn * 0.9, "the floor where the cube went did not darken"
for img, c, name in ((before, old, "before"), (after, new, "after")):
    r, g, b = colour(img, *project([c[0], 0.4, c[2] + 0.4], eye, target, fov, w, h))  # the front face's centre
    assert b > r + 20 and b > g, "%s: the cube (blue) is not where it should be: %s" % (name, (r, g, b))
rep = json.load(open(sys.argv[3]))
# how many frames the first estimate takes depends on the machine's speed (tools/bench_update.py measures it);
# here only that the update showed, ended and was reported
assert len(rep["updates"]) >= 1 and rep["updates"][0]["frames_to_first_visible"] >= 1, rep["updates"]
assert rep["updates"][0]["end"] > rep["updates"][0]["start"], rep["updates"]
assert rep["idle_ms"]["count"] > 0 and rep["update_ms"]["count"] > 0
# the scene's counts, as `vkprt bench` reports them (the default scene: 5 objects, 10,450 vertices)
assert (rep["objects"], rep["vertices"]) == (5, 10450) and rep["triangles"] > 0, rep
PY

# Interaction in the real window (xdotool): click the cube to select it, drag it 1.2 m along +x on the
# ground plane; the viewer's report shows the edit's update, and once it settled the cube is at its new place.
command -v xdotool >/dev/null || { fail "xdotool is not installed (tools/install-deps.sh installs it)"; exit 1; }
cat >"$tmp/idle.json" <<'JSON'
{"duration": 1.0,
 "events": [{"t": 0.0, "camera": {"eye": [2.0, 3.2, 5.5], "target": [-1.6, 0.2, -0.8], "fov": 45}}],
 "captures": [{"t": 0.5, "file": "before.png"}]}
JSON
read -r cx cy dx dy < <("$python" - <<'PY'
from image_check import project as camera_project
def project(p, eye=(2.0, 3.2, 5.5), target=(-1.6, 0.2, -0.8), fov=45, w=480, h=320):
    x, y = camera_project(p, eye, target, fov, w, h)
    return int(round(x)), int(round(y))
a = project([-2.7, 0.4, -0.8])   # the cube's front face, facing the camera
b = project([-1.5, 0.4, -0.8])   # 1.2 m along +x at the same height
print(a[0], a[1], b[0], b[1])
PY
)
deadline=$((SECONDS + 300))
timeout 600 "$vkprt" view "$scene" --script "$tmp/idle.json" --capture "$tmp/ishots" --validate --fixed-step 0.05 --samples-per-frame 32768 \
  --samples 128 --width 480 --height 320 --no-hud --report "$tmp/ireport.json" >"$tmp/drag.out" 2>"$tmp/drag.err" &
viewer=$!
iafter=
ended=
# the camera event is applied and shown once the capture after it is written
if find_window "$tmp/drag.err" && wait_for "$tmp/drag.out" 0 "^capture 1 written: .*/before\.png$"; then
  from=$(lines "$tmp/drag.out")
  # select: the release 0.4 s after the press, in a later poll than it (a click's motion to where it clicks
  # must not turn the camera while the button is down, or the next press misses the cube)
  xdotool mousemove --window "$wid" "$cx" "$cy" mousedown 1 sleep 0.4 mouseup 1
  if wait_for "$tmp/drag.out" "$from" "^(selected|selection cleared)"; then
    [[ $got == "selected Cube" ]] || fail "the click did not select the cube: $got"
    from=$(lines "$tmp/drag.out")
    xdotool mousemove --window "$wid" "$cx" "$cy" mousedown 1
    if wait_for "$tmp/drag.out" "$from" "^drag started: Cube$"; then
      from=$(lines "$tmp/drag.out")
      xdotool mousemove --window "$wid" $(((cx + dx) / 2)) $(((cy + dy) / 2)) mousemove --window "$wid" "$dx" "$dy" \
        mouseup 1
      if wait_for "$tmp/drag.out" "$from" "^drag ended: Cube at "; then
        ended=$got
        from=$(lines "$tmp/drag.out")
        wait_for "$tmp/drag.out" "$from" "^update settled" && screenshot "$tmp/drag.out" && iafter=$shot
      fi
    fi
  fi
  [[ -n $iafter ]] && quit "$tmp/drag.err"
fi
stop
[[ -s "$tmp/drag.err" ]] && fail "vkprt view (interaction) printed on stderr: $(head -5 "$tmp/drag.err")"
# the drag ends where the cursor went: 1.2 m along +x at the cube's height
[[ -n $ended ]] && "$python" - "$ended" <<'PY' || fail "the drag did not end where the cursor went: $ended"
import re, sys
m = re.fullmatch(r"drag ended: Cube at \((\S+), (\S+), (\S+)\)", sys.argv[1])
x, y, z = map(float, m.groups())
assert abs(x - (-2.7 + 1.2)) < 0.05 and abs(y - 0.4) < 1e-4 and abs(z - (-1.2)) < 0.05, (x, y, z)
PY
grep -q "^wrote .*vkprt-screenshot-1.png" "$tmp/drag.out" ||
  fail "the interaction run did not list its screenshot: $(cat "$tmp/drag.out" "$tmp/drag.err")"
[[ -n $iafter && -s $iafter ]] || fail "no screenshot after the drag's update"
[[ -n $iafter ]] && "$python" - "$tmp/ishots/before.png" "$iafter" "$tmp/ireport.json" "$cx" "$cy" "$dx" "$dy" <<'PY' ||
import json, sys
from image_check import read_rgb
def read_png(path):
    img = read_rgb(path)
    return lambda x, y: [int(v) for v in img[y, x]]
before, after = read_png(sys.argv[1]), read_png(sys.argv[2])
cx, cy, dx, dy = map(int, sys.argv[4:8])
blue = lambda c: c[2] > c[0] + 20 and c[2] > c[1]
assert blue(before(cx, cy)), "before: no cube at the click %s" % before(cx, cy)
assert not blue(before(dx, dy)), "before: something blue where the cube goes"
assert blue(after(dx, dy)), "after: the cube is not where it was dragged to: %s" % after(dx, dy)
assert not blue(after(cx, cy)), "after: the cube is still at its old place"
rep = json.load(open(sys.argv[3]))
assert rep["updates"] and sum(u["edits"] for u in rep["updates"]) >= 1, rep["updates"]
PY
  fail "the drag did not move the cube"

# No script: the window's first frame comes before the bake, which runs behind the frames. On the chessboard
# (143,778 vertices) the first frame shows the bake not yet done; how long it took is printed, not asserted.
timeout 600 "$vkprt" view "$src/scenes/chess/chess.gltf" --no-cache --validate --screenshot-after 0.2 \
  --screenshot "$tmp/chess.png" --width 640 --height 360 >"$tmp/chess.out" 2>"$tmp/chess.err"
status=$?
[[ $status -eq 0 && ! -s "$tmp/chess.err" ]] || fail "view on the chessboard: exit $status: $(head -3 "$tmp/chess.err")"
first=$(grep -E -m1 "^first frame: [0-9.]+ s after start, the first bake [0-9]+% done$" "$tmp/chess.out")
if [[ $first =~ first\ frame:\ ([0-9.]+)\ s.*bake\ ([0-9]+)% ]]; then
  echo "viewer_test: the chessboard's first frame ${BASH_REMATCH[1]} s after start, its bake ${BASH_REMATCH[2]}% done"
  ((BASH_REMATCH[2] < 100)) || fail "the chessboard's first frame waited for its bake: $first"
else
  fail "no first-frame line on the chessboard: $(cat "$tmp/chess.out")"
fi
[[ -s "$tmp/chess.png" ]] || fail "no screenshot of the chessboard before its bake"

# The bake cache: the first run bakes behind its frames and writes the cache once the bake settles; the second
# loads it and shows the whole bake from its first frame.
for run in 1 2; do
  timeout 600 "$vkprt" view "$scene" --validate --exit-after-script --samples 128 --width 320 --height 240 \
    >"$tmp/cache$run.out" 2>"$tmp/cache$run.err"
  status=$?
  [[ $status -eq 0 && ! -s "$tmp/cache$run.err" ]] || fail "view, cache run $run: exit $status: $(head -3 "$tmp/cache$run.err")"
done
grep -q "^cache: none yet at $XDG_CACHE_HOME/vkprt/sphere_cube-" "$tmp/cache1.out" || fail "run 1 found a cache: $(cat "$tmp/cache1.out")"
grep -q "^first frame: .*, the first bake [0-9]% done$" "$tmp/cache1.out" ||
  fail "run 1's first frame did not come before its bake: $(cat "$tmp/cache1.out")"
grep -q "^first bake settled: 10450 vertices in .* s; wrote $XDG_CACHE_HOME/vkprt/sphere_cube-.*\.prtcache$" "$tmp/cache1.out" ||
  fail "run 1 did not write the cache: $(cat "$tmp/cache1.out")"
grep -q "^cache: loaded $XDG_CACHE_HOME/vkprt/sphere_cube-" "$tmp/cache2.out" || fail "run 2 did not load the cache: $(cat "$tmp/cache2.out")"
grep -q "^first frame: .*, the first bake 100% done$" "$tmp/cache2.out" || fail "run 2's first frame lacked the bake: $(cat "$tmp/cache2.out")"
grep -q "^first bake settled" "$tmp/cache2.out" && fail "run 2 baked again"

[[ $failures -eq 0 ]] && echo "viewer_test: all passed"
exit $((failures > 0))
