#!/usr/bin/env bash
# tests/cli/install_test.sh CMAKE VKPRT BUILD_DIR SOURCE_DIR: `cmake --install` gives a vkprt that runs from anywhere.
# Installs into a temporary prefix, moves that prefix elsewhere (the first place is gone), and from cwd=/ has
# the moved vkprt render the default scene under the default probe, validated, byte for byte as the build
# tree's vkprt renders it, and run the demo (the bundled scene, probes and script). Then proves it reads
# nothing from the build or source tree: with a file taken out of the moved prefix (or the binary copied out
# alone) it fails in one line naming the missing path inside the prefix, where a fallback would have worked.
# VKPRT_SPIRV_DIR still overrides the SPIR-V folder.
set -u
cmake=$1
vkprt=$2
build=$(cd "$3" && pwd -P)
src=$(cd "$4" && pwd -P)
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
tmp=$(cd "$tmp" && pwd -P)
export XDG_CACHE_HOME=$tmp/xdg-cache
unset VKPRT_SPIRV_DIR
source "$src/tests/cli/python.sh" # $python, with numpy and Pillow; image_check.py on its path
failures=0
fail() { echo "FAIL: $*"; failures=$((failures + 1)); }
case $tmp/ in "$build"/* | "$src"/*) echo "FAIL: the temporary folder $tmp lies in the build or source tree"; exit 1 ;; esac

"$cmake" --install "$build" --prefix "$tmp/first" >"$tmp/install.log" 2>&1 ||
  { echo "FAIL: cmake --install: $(cat "$tmp/install.log")"; exit 1; }
mv "$tmp/first" "$tmp/moved"
prefix=$tmp/moved
installed=$prefix/bin/vkprt
data=$prefix/share/vkprt

# The layout: the binary, the product's SPIR-V (as CMakeLists.txt lists it; not the tests' own), the data.
[[ -x $installed ]] || fail "no executable bin/vkprt under the prefix"
[[ -f $prefix/lib/vkprt/libvkprt-cli.so ]] || fail "no lib/vkprt/libvkprt-cli.so (the program the launcher loads)"
shaders() { sed -n "/prt_add_shaders($1/,/)/p" "$2" | grep -o '[a-z_]*\.\(comp\|vert\|frag\)'; }
product=$(shaders vkprt_shaders "$src/CMakeLists.txt")
[[ $(wc -l <<<"$product") -ge 10 ]] || fail "found no product shaders in CMakeLists.txt: $product"
for name in $product; do
  cmp -s "$build/spirv/$name.spv" "$data/spirv/$name.spv" || fail "share/vkprt/spirv/$name.spv missing or not the build's"
done
for name in $(shaders vkprt_test_shaders "$src/tests/CMakeLists.txt"); do
  [[ ! -e $data/spirv/$name.spv ]] || fail "the test shader $name was installed"
done
[[ $(ls "$data/spirv" | wc -l) -eq $(wc -l <<<"$product") ]] || fail "share/vkprt/spirv holds more than the product's shaders"
for f in sphere_cube.gltf sphere_cube.bin README.md probes/LICENSE.md probes/immenstadter_horn_1k.hdr \
  scripts/move_cube.json chess_set/chess_set.gltf chess_set/LICENSE.md; do
  cmp -s "$src/scenes/$f" "$data/scenes/$f" || fail "share/vkprt/scenes/$f missing or not the source's"
done
[[ ! -e $data/scenes/renders ]] || fail "the README's renders were installed"

# run DIR LOG ARGS...: runs ARGS in DIR with stdout and stderr in $tmp/LOG.out and $tmp/LOG.err; the status.
run() {
  local dir=$1 log=$2; shift 2
  (cd "$dir" && "$@") >"$tmp/$log.out" 2>"$tmp/$log.err"
}

# The same render from both binaries, from cwd=/, validated: no message, the same bytes, a real picture.
render=(render --validate --samples 64 --width 96 --height 54 --no-cache)
run / built "$vkprt" "${render[@]}" "$src/scenes/sphere_cube.gltf" --out "$tmp/built.png" ||
  fail "the build tree's render failed: $(cat "$tmp/built.err")"
run / installed "$installed" "${render[@]}" "$data/scenes/sphere_cube.gltf" --out "$tmp/installed.png" ||
  fail "the installed render failed: $(cat "$tmp/installed.err")"
[[ -s $tmp/installed.err ]] && fail "the installed render printed on stderr: $(cat "$tmp/installed.err")"
cmp -s "$tmp/built.png" "$tmp/installed.png" || fail "the installed render differs from the build tree's"
"$python" - "$tmp/installed.png" <<'PY' || fail "the installed render is not a 96x54 picture"
import sys
import numpy as np
from image_check import read_rgb
img = read_rgb(sys.argv[1])
assert img.shape == (54, 96, 3), img.shape
colours = len(np.unique(img.reshape(-1, 3), axis=0))
assert colours > 100, f"{colours} colours"
PY

# The demo reads the default scene, every bundled probe and the cube-move script from the prefix.
run / demo "$installed" demo --validate --out-dir "$tmp/demo" --width 64 --height 36 ||
  fail "the installed demo failed: $(cat "$tmp/demo.err")"
[[ -s $tmp/demo.err ]] && fail "the installed demo printed on stderr: $(cat "$tmp/demo.err")"
for p in immenstadter_horn_1k lebombo_1k potsdamer_platz_1k rooitou_park_1k venice_sunset_1k; do
  [[ -s $tmp/demo/sphere_cube_$p.png ]] || fail "the demo did not render under $p"
done
[[ -s $tmp/demo/move_cube.report.json ]] || fail "the demo wrote no move_cube report"
grep -qF "$data/scenes/sphere_cube.gltf" "$tmp/demo.out" || fail "the demo did not name the installed scene"

# expect_error STATUS NEEDLE DIR ARGS...: run in DIR exits with STATUS and prints one line on stderr containing NEEDLE.
expect_error() {
  local want=$1 needle=$2 dir=$3; shift 3
  run "$dir" err "$@"
  local got=$?
  [[ $got -eq $want ]] || fail "$* exited $got, expected $want: $(cat "$tmp/err.err")"
  [[ $(wc -l <"$tmp/err.err") -eq 1 ]] || fail "$* printed other than one line on stderr: $(cat "$tmp/err.err")"
  grep -qF -- "$needle" "$tmp/err.err" || fail "$*: stderr lacks '$needle': $(cat "$tmp/err.err")"
}
scene=$data/scenes/sphere_cube.gltf
small=(--samples 16 --width 32 --height 18 --no-cache)

# No SPIR-V in the prefix: the moved path is named (the build's spirv/ is still there, unused);
# VKPRT_SPIRV_DIR then points at the hidden folder and the render works.
mv "$data/spirv" "$data/spirv.hidden"
expect_error 1 "$data/spirv/" / "$installed" render "$scene" "${small[@]}" --out "$tmp/x.png"
run / override env VKPRT_SPIRV_DIR="$data/spirv.hidden" "$installed" render "$scene" "${small[@]}" --validate \
  --out "$tmp/override.png" || fail "the render with VKPRT_SPIRV_DIR failed: $(cat "$tmp/override.err")"
[[ -s $tmp/override.err ]] && fail "the render with VKPRT_SPIRV_DIR printed on stderr: $(cat "$tmp/override.err")"
mv "$data/spirv.hidden" "$data/spirv"

# No default probe in the prefix (the source tree still has it): the moved path is named.
mv "$data/scenes/probes/immenstadter_horn_1k.hdr" "$tmp/probe.hdr"
expect_error 2 "$data/scenes/probes/immenstadter_horn_1k.hdr: bundled data not found" / \
  "$installed" render "$scene" "${small[@]}" --out "$tmp/x.png"
expect_error 2 "$data/scenes/probes/immenstadter_horn_1k.hdr: bundled data not found" / \
  "$installed" demo --out-dir "$tmp/demo2"
mv "$tmp/probe.hdr" "$data/scenes/probes/immenstadter_horn_1k.hdr"

# The launcher copied out without its library says so, status 1.
mkdir -p "$tmp/lone/bin"
cp "$installed" "$tmp/lone/bin/vkprt"
expect_error 1 "vkprt: cannot load the program's library libvkprt-cli.so ($tmp/lone/bin/libvkprt-cli.so: cannot open shared object file" / \
  "$tmp/lone/bin/vkprt" render "$scene" "${small[@]}" --out "$tmp/x.png"
# The program (launcher and library) copied out alone finds no share/vkprt beside it and says where it looked.
mkdir -p "$tmp/lone/lib/vkprt"
cp "$prefix/lib/vkprt/libvkprt-cli.so" "$tmp/lone/lib/vkprt/"
expect_error 2 "$tmp/lone/share/vkprt/scenes/probes/immenstadter_horn_1k.hdr: bundled data not found" / \
  "$tmp/lone/bin/vkprt" render "$scene" "${small[@]}" --out "$tmp/x.png"
expect_error 1 "$tmp/lone/share/vkprt/spirv/" / \
  "$tmp/lone/bin/vkprt" render "$scene" "${small[@]}" --probe "$data/scenes/probes/lebombo_1k.hdr" --out "$tmp/x.png"

if [[ $failures -ne 0 ]]; then
  echo "$failures failure(s)"
  exit 1
fi
echo "install test passed"
