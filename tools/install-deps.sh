#!/usr/bin/env bash
# Installs the Debian 12 packages vkprt builds, tests and runs with (every test's needs included: a test that
# lacks one fails, tests/skip_rule.h), and only those that are missing.
# Quiet when everything is present; runs `apt-get update` only when something must be installed.
#   tools/install-deps.sh        what `make test` and `make run` need
#   tools/install-deps.sh fuzz   that, and clang with libFuzzer for tools/fuzz
set -euo pipefail

packages=(
  cmake ninja-build g++ pkg-config          # build tools
  glslang-tools                             # GLSL -> SPIR-V at build time
  libvulkan-dev mesa-vulkan-drivers         # Vulkan loader and lavapipe (the CPU device)
  vulkan-validationlayers                   # VK_LAYER_KHRONOS_validation, on in every test
  libglfw3-dev libglm-dev                   # window, maths
  libimgui-dev                              # the viewer's heads-up display (Dear ImGui with GLFW/Vulkan backends)
  libtinygltf-dev libopenexr-dev libstb-dev # glTF, EXR, PNG/HDR
  libdraco-dev libmeshoptimizer-dev         # glTF's Draco and meshopt compressed meshes (and the tests' encoders)
  nlohmann-json3-dev                        # JSON for meshopt files' fallback buffers (gltf_decompress.cpp)
  libgtest-dev                              # tests
  python3-numpy                             # tests: numpy reads the .npy export (NpyTest) and, with Pillow, images
  python3-pil                               # tests: the CLI tests read PNGs with Pillow (tests/cli/image_check.py)
  python3-matplotlib                        # tools/plot-bench draws its plots with matplotlib (make run, plot_bench)
  libembree-dev                             # tests: Embree, the independent reference tracer (never linked into vkprt)
  xvfb xdotool                              # a virtual X display and synthetic input for the viewer's test
)
if [[ "${1:-}" == fuzz ]]; then
  packages+=(clang-14 libclang-rt-14-dev)   # tools/fuzz: clang++-14 and libFuzzer (libclang_rt.fuzzer)
elif [[ $# -gt 0 ]]; then
  echo "install-deps: unknown argument '$1' (expected nothing or 'fuzz')" >&2
  exit 2
fi

missing=()
for p in "${packages[@]}"; do
  status=$(dpkg-query -W -f='${Status}' "$p" 2>/dev/null || true)
  [[ "$status" == "install ok installed" ]] || missing+=("$p")
done
[[ ${#missing[@]} -eq 0 ]] && exit 0

if [[ $(id -u) -eq 0 ]]; then
  sudo=()
elif command -v sudo >/dev/null; then
  sudo=(sudo)
else
  echo "install-deps: missing packages (${missing[*]}) and not root; install them or run as root" >&2
  exit 1
fi
echo "install-deps: installing ${missing[*]}"
export DEBIAN_FRONTEND=noninteractive
"${sudo[@]}" apt-get update -qq
"${sudo[@]}" apt-get install -y -qq --no-install-recommends "${missing[@]}" >/dev/null
echo "install-deps: done"
