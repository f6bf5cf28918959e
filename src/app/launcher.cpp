// src/app/launcher.cpp: the vkprt executable. It links no Vulkan, so that a machine without the Vulkan loader
// gets one line saying what to install and exit status 1, where the dynamic linker would stop the program
// before main() (status 127, "libvulkan.so.1: cannot open shared object file"). It loads the loader
// (libvulkan.so.1), then the program itself, libvkprt-cli.so (beside it in the build tree, PRT_LIB_FROM_BIN from
// it when installed), and runs its vkprt_main (src/app/main.cpp). VKPRT_VULKAN_LOADER names another loader file:
// the test of a machine without one (tests/cli/cli_test.sh) points it at nothing. It links prt_core alone (no
// Vulkan there) for its messages.
#include <dlfcn.h>
#include <malloc.h>
#include <unistd.h>

#include <climits>
#include <cstdio>
#include <cstdlib>
#include <string>

#include "core/exit_status.h"
#include "core/log.h"

namespace {

const char* dlerrorText() {
    const char* text = ::dlerror();
    return text ? text : "unknown error";
}

std::string executableFolder() {
    char path[PATH_MAX];
    const ssize_t n = ::readlink("/proc/self/exe", path, sizeof path - 1);
    if (n <= 0) return ".";
    path[n] = '\0';
    const std::string p(path);
    const size_t slash = p.rfind('/');
    return slash == std::string::npos ? "." : p.substr(0, slash);
}

} // namespace

int main(int argc, char** argv) {
    // glibc raises its mmap threshold to the size of each large block freed (up to 32 MiB); such blocks then come
    // from the heap and fragment it, and the heap keeps what they leave. A deformation rebuilds the scene's device
    // buffers every frame (lavapipe allocates device memory with malloc), so the resident size of a 1,800-frame
    // deforming run grew 23% while its heap in use grew 0.8%. Fixing the threshold at glibc's initial 128 KiB
    // turns that adjustment off: large blocks are mapped and unmapped, and the same run grew 2.3%.
    mallopt(M_MMAP_THRESHOLD, 128 * 1024);

    const char* loader = std::getenv("VKPRT_VULKAN_LOADER");
    if (!loader || !*loader) loader = "libvulkan.so.1";
    if (!::dlopen(loader, RTLD_NOW | RTLD_GLOBAL)) {
        std::fprintf(stderr, "vkprt: no Vulkan loader (%s); %s\n", vkprt::log::printable(dlerrorText()).c_str(),
                     vkprt::kVulkanInstallHint);
        return vkprt::kExitFailure;
    }
    const std::string folder = executableFolder();
    std::string problems;
    void* program = nullptr;
    for (const std::string& candidate : {folder + "/libvkprt-cli.so", folder + "/" PRT_LIB_FROM_BIN "/libvkprt-cli.so"}) {
        program = ::dlopen(candidate.c_str(), RTLD_NOW | RTLD_LOCAL);
        if (program) break;
        problems += (problems.empty() ? "" : "; ") + vkprt::log::printable(dlerrorText());
    }
    if (!program) {
        std::fprintf(stderr, "vkprt: cannot load the program's library libvkprt-cli.so (%s)\n", problems.c_str());
        return vkprt::kExitFailure;
    }
    using Main = int (*)(int, char**);
    const Main run = reinterpret_cast<Main>(::dlsym(program, "vkprt_main"));
    if (!run) {
        std::fprintf(stderr, "vkprt: %s/libvkprt-cli.so has no vkprt_main (%s)\n", folder.c_str(),
                     vkprt::log::printable(dlerrorText()).c_str());
        return vkprt::kExitFailure;
    }
    return run(argc, argv);
}
