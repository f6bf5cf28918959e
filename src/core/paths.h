// src/core/paths.h: where vkprt finds its compiled SPIR-V and its bundled data (the default scene, the probes,
// the demo's script). A binary inside the build tree it was built in (PRT_BINARY_DIR: vkprt, the tests, the
// tools) reads the build's spirv/ folder and the source tree. Any other binary, installed by `cmake --install`
// or moved with its whole prefix, reads <its folder>/../share/vkprt (PRT_DATA_FROM_BIN): spirv/ and scenes/
// there, and never the tree it was built from. VKPRT_SPIRV_DIR, when set, names the SPIR-V folder instead.
#pragma once

#include <string>

#include "core/error.h"

namespace vkprt::paths {

// The running executable (/proc/self/exe, links resolved), or an Error saying it cannot be read.
Result<std::string> executable();

// True when the executable lies inside the build tree.
bool inBuildTree();

// The folder bundled data paths ("scenes/...") are relative to: the source tree or <prefix>/share/vkprt.
Result<std::string> dataRoot();

// The SPIR-V folder: VKPRT_SPIRV_DIR, else the build's spirv/ or <prefix>/share/vkprt/spirv.
Result<std::string> spirvDir();

// Where those folders come from, for the one-line error that names a missing file ("a vkprt in its build
// tree reads the source tree").
std::string spirvOrigin();
std::string dataOrigin();

// <dataRoot>/<relative>, or an Error naming the full path that is missing and where it was looked for.
Result<std::string> dataFile(const std::string& relative);

// A bundled data file (the default scene or probe): `relative` as given if it exists (from the working
// folder), else dataFile(relative).
Result<std::string> resolveDataPath(const std::string& relative);

inline const char* kDefaultScene = "scenes/sphere_cube.gltf";
inline const char* kDefaultProbe = "scenes/probes/immenstadter_horn_1k.hdr";

} // namespace vkprt::paths
