#!/usr/bin/env bash
# tests/cli/viewer_test.sh VKPRT SOURCE_DIR: the real viewer (`vkprt view`) under Xvfb on lavapipe, with
# validation on, plays a script that moves the cube and turns the lighting, captures the frames before and
# after, and exits; the pixels show the cube's shadow moved: the floor in front of its old place is brighter
# after, in front of its new place darker, and the cube is where the camera puts it. Then, driven by xdotool, a
# click selects the cube and a drag moves it (picking and dragging through the real window). Also: without a
# display the viewer says so in one line (status 2), and --present takes only its three modes.
set -u
vkprt=$1
src=$2
tmp=$(mktemp -d)
xvfb_pid=
cleanup() { [[ -n $xvfb_pid ]] && kill "$xvfb_pid" 2>/dev/null; rm -rf "$tmp"; }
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
for n in $(seq 90 140); do [[ -e /tmp/.X11-unix/X$n || -e /tmp/.X$n-lock ]] || break; done
Xvfb ":$n" -screen 0 1024x768x24 -nolisten tcp >"$tmp/xvfb.log" 2>&1 &
xvfb_pid=$!
for _ in $(seq 50); do [[ -e /tmp/.X11-unix/X$n ]] && break; sleep 0.1; done
[[ -e /tmp/.X11-unix/X$n ]] || { fail "Xvfb :$n did not start: $(cat "$tmp/xvfb.log")"; exit 1; }
export DISPLAY=:$n

cat >"$tmp/move.json" <<'JSON'
{"duration": 4.0,
 "events": [{"t": 0.0, "camera": {"eye": [2.0, 3.2, 5.5], "target": [-1.6, 0.2, -0.8], "fov": 45}},
            {"t": 0.9, "object": "Cube", "translate": [1.6, 0, 0]},
            {"t": 1.0, "lighting_rotate": [0, 1, 0, 30]}],
 "captures": [{"t": 0.7, "file": "before.png"}, {"t": 3.9, "file": "after.png"}]}
JSON
timeout 300 "$vkprt" view "$scene" --script "$tmp/move.json" --capture "$tmp/shots" --exit-after-script --validate \
  --samples 128 --width 480 --height 320 --target-hz 20 --report "$tmp/report.json" >"$tmp/out" 2>"$tmp/err"
status=$?
[[ $status -eq 0 ]] || fail "vkprt view exited $status: $(tail -5 "$tmp/err")"
[[ -s "$tmp/err" ]] && fail "vkprt view printed on stderr: $(head -5 "$tmp/err")"
for f in before after; do [[ -s "$tmp/shots/$f.png" ]] || fail "no $f.png"; done
[[ -s "$tmp/report.json" ]] || fail "no report"

python3 - "$tmp/shots/before.png" "$tmp/shots/after.png" "$tmp/report.json" <<'PY' || fail "the shadow did not move as it should"
import json, math, struct, sys, zlib

def read_png(path):  # 8-bit RGB or RGBA, non-interlaced: what vkprt writes
    data = open(path, "rb").read()
    assert data[:8] == b"\x89PNG\r\n\x1a\n", "not a PNG"
    pos, idat, w = 8, b"", 0
    while pos < len(data):
        n, kind = struct.unpack(">I4s", data[pos:pos + 8])
        body = data[pos + 8:pos + 8 + n]
        if kind == b"IHDR":
            w, h, depth, ctype, _, _, interlace = struct.unpack(">IIBBBBB", body)
            assert depth == 8 and ctype in (2, 6) and interlace == 0, "unexpected PNG format"
            bpp = 3 if ctype == 2 else 4
        elif kind == b"IDAT":
            idat += body
        pos += 12 + n
    raw, rows, prev = zlib.decompress(idat), [], bytearray(w * bpp)
    stride = w * bpp
    for y in range(h):
        f, line = raw[y * (stride + 1)], bytearray(raw[y * (stride + 1) + 1:(y + 1) * (stride + 1)])
        for i in range(stride):
            a = line[i - bpp] if i >= bpp else 0
            b, c = prev[i], prev[i - bpp] if i >= bpp else 0
            if f == 1: line[i] = (line[i] + a) & 255
            elif f == 2: line[i] = (line[i] + b) & 255
            elif f == 3: line[i] = (line[i] + (a + b) // 2) & 255
            elif f == 4:
                p = a + b - c
                pa, pb, pc = abs(p - a), abs(p - b), abs(p - c)
                line[i] = (line[i] + (a if pa <= pb and pa <= pc else b if pb <= pc else c)) & 255
        rows.append(line)
        prev = line
    return w, h, bpp, rows

def project(p, eye, target, fov, w, h):  # as src/render/camera.cpp: glm::lookAt, perspective, Vulkan y down
    sub = lambda a, b: [a[i] - b[i] for i in range(3)]
    dot = lambda a, b: sum(a[i] * b[i] for i in range(3))
    cross = lambda a, b: [a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]]
    norm = lambda a: [x / math.sqrt(dot(a, a)) for x in a]
    f = norm(sub(target, eye)); s = norm(cross(f, [0, 1, 0])); u = cross(s, f)
    d = sub(p, eye)
    x, y, z = dot(d, s), dot(d, u), dot(d, f)  # z: the clip w, the distance along the view direction
    t = 1 / math.tan(math.radians(fov) / 2)
    ndc_x, ndc_y = x * t / (w / h) / z, -y * t / z
    return (ndc_x + 1) / 2 * w, (ndc_y + 1) / 2 * h

def patch(img, px, py, r=2):  # mean luminance (sRGB values) of a (2r+1)^2 patch
    w, h, bpp, rows = img
    vals = []
    for y in range(int(py) - r, int(py) + r + 1):
        for x in range(int(px) - r, int(px) + r + 1):
            assert 0 <= x < w and 0 <= y < h, "point outside the image"
            q = rows[y][x * bpp:x * bpp + 3]
            vals.append(0.2126 * q[0] + 0.7152 * q[1] + 0.0722 * q[2])
    return sum(vals) / len(vals)

def colour(img, px, py):
    w, h, bpp, rows = img
    return list(rows[int(py)][int(px) * bpp:int(px) * bpp + 3])

before, after = read_png(sys.argv[1]), read_png(sys.argv[2])
w, h = before[0], before[1]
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
assert len(rep["updates"]) >= 1 and rep["updates"][0]["frames_to_first_visible"] <= 3, rep["updates"]
assert rep["idle_ms"]["count"] > 0 and rep["update_ms"]["count"] > 0
PY

# Interaction in the real window (xdotool): click the cube to select it, drag it 1.2 m along +x on the
# ground plane; the viewer's report shows the edit's update, and the cube is at its new place afterwards.
command -v xdotool >/dev/null || { fail "xdotool is not installed (tools/install-deps.sh installs it)"; exit 1; }
cat >"$tmp/idle.json" <<'JSON'
{"duration": 10.0,
 "events": [{"t": 0.0, "camera": {"eye": [2.0, 3.2, 5.5], "target": [-1.6, 0.2, -0.8], "fov": 45}}],
 "captures": [{"t": 0.5, "file": "before.png"}, {"t": 9.9, "file": "after.png"}]}
JSON
read -r cx cy dx dy < <(python3 - <<'PY'
import math
def project(p, eye=(2.0, 3.2, 5.5), target=(-1.6, 0.2, -0.8), fov=45, w=480, h=320):
    sub = lambda a, b: [a[i] - b[i] for i in range(3)]
    dot = lambda a, b: sum(a[i] * b[i] for i in range(3))
    cross = lambda a, b: [a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]]
    norm = lambda a: [x / math.sqrt(dot(a, a)) for x in a]
    f = norm(sub(target, eye)); s = norm(cross(f, [0, 1, 0])); u = cross(s, f)
    d = sub(p, eye); t = 1 / math.tan(math.radians(fov) / 2)
    x, y, z = dot(d, s), dot(d, u), dot(d, f)
    return int(round((x * t / (w / h) / z + 1) / 2 * w)), int(round((-y * t / z + 1) / 2 * h))
a = project([-2.7, 0.4, -0.8])   # the cube's front face, facing the camera
b = project([-1.5, 0.4, -0.8])   # 1.2 m along +x at the same height
print(a[0], a[1], b[0], b[1])
PY
)
timeout 300 "$vkprt" view "$scene" --script "$tmp/idle.json" --capture "$tmp/ishots" --exit-after-script --validate \
  --samples 128 --width 480 --height 320 --no-hud --report "$tmp/ireport.json" >"$tmp/iout" 2>"$tmp/ierr" &
viewer=$!
wid=$(timeout 60 xdotool search --sync --onlyvisible --name "^vkprt" | head -1)
if [[ -z $wid ]]; then
  fail "the viewer's window did not appear"
else
  # the viewer prints its first line once the bake is done and frames begin; then a little for the first
  # frames (the camera event), on a machine that may be running other tests beside this one
  for _ in $(seq 600); do grep -q "press H" "$tmp/iout" && break; sleep 0.1; done
  sleep 2
  xdotool mousemove --window "$wid" "$cx" "$cy" click 1   # select
  sleep 1
  xdotool mousemove --window "$wid" "$cx" "$cy" mousedown 1
  sleep 0.8
  xdotool mousemove --window "$wid" $(( (cx + dx) / 2 )) $(( (cy + dy) / 2 ))
  sleep 0.8
  xdotool mousemove --window "$wid" "$dx" "$dy"
  sleep 0.8
  xdotool mouseup 1
fi
wait "$viewer"
status=$?
[[ $status -eq 0 ]] || fail "vkprt view (interaction) exited $status: $(tail -5 "$tmp/ierr")"
grep -q "selected Cube" "$tmp/iout" || fail "the click did not select the cube: $(cat "$tmp/iout")"
grep -q "^wrote .*after.png" "$tmp/iout" || fail "the interaction run wrote no after.png: $(cat "$tmp/iout" "$tmp/ierr")"
python3 - "$tmp/ishots/before.png" "$tmp/ishots/after.png" "$tmp/ireport.json" "$cx" "$cy" "$dx" "$dy" <<'PY' ||
import json, struct, sys, zlib
def read_png(path):
    data = open(path, "rb").read(); pos, idat = 8, b""
    while pos < len(data):
        n, kind = struct.unpack(">I4s", data[pos:pos + 8]); body = data[pos + 8:pos + 8 + n]
        if kind == b"IHDR": w, h, _, ctype = struct.unpack(">IIBB", body[:10]); bpp = 3 if ctype == 2 else 4
        elif kind == b"IDAT": idat += body
        pos += 12 + n
    raw, rows, prev, stride = zlib.decompress(idat), [], bytearray(w * bpp), w * bpp
    for y in range(h):
        f, line = raw[y * (stride + 1)], bytearray(raw[y * (stride + 1) + 1:(y + 1) * (stride + 1)])
        for i in range(stride):
            a = line[i - bpp] if i >= bpp else 0; b = prev[i]; c = prev[i - bpp] if i >= bpp else 0
            p = a + b - c
            pred = [0, a, b, (a + b) // 2, a if abs(p - a) <= abs(p - b) and abs(p - a) <= abs(p - c) else b if abs(p - b) <= abs(p - c) else c][f]
            line[i] = (line[i] + pred) & 255
        rows.append(line); prev = line
    return lambda x, y: list(rows[y][x * bpp:x * bpp + 3])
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

[[ $failures -eq 0 ]] && echo "viewer_test: all passed"
exit $((failures > 0))
