// src/core/version.h: which vkprt this is: the project's version (CMakeLists.txt's project()) and the git commit
// it was configured from ("unknown" outside a git checkout), for `vkprt --version`, every JSON report and the
// bake cache's header.
#pragma once

namespace vkprt {

const char* version(); // "0.1.0"
const char* commit();  // "1f39ff6c0a3b" (12 hex digits) or "unknown"
const char* versionLine(); // "vkprt 0.1.0 (commit 1f39ff6c0a3b)"

} // namespace vkprt
