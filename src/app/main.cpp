// src/app/main.cpp: the vkprt executable. Everything lives in vkprt_core; this sets the allocator up and catches what escapes.
#include <malloc.h>

#include <cstdio>
#include <exception>
#include <string>
#include <vector>

#include "app/commands.h"
#include "core/check.h"
#include "core/exit_status.h"
#include "core/log.h"

int main(int argc, char** argv) {
    // glibc raises its mmap threshold to the size of each large block freed (up to 32 MiB); such blocks then come
    // from the heap and fragment it, and the heap keeps what they leave. A deformation rebuilds the scene's device
    // buffers every frame (lavapipe allocates device memory with malloc), so the resident size of a 1,800-frame
    // deforming run grew 23% while its heap in use grew 0.8%. Fixing the threshold at glibc's initial 128 KiB
    // turns that adjustment off: large blocks are mapped and unmapped, and the same run grew 2.3%.
    mallopt(M_MMAP_THRESHOLD, 128 * 1024);
    std::vector<std::string> args(argv + 1, argv + argc);
    try {
        return vkprt::app::runCli(args);
    } catch (const vkprt::LimitError& e) {
        vkprt::log::failure(e.what());
        return vkprt::kExitUsage;
    } catch (const vkprt::VulkanError& e) {
        vkprt::log::failure(std::string("Vulkan error: ") + e.what());
    } catch (const std::exception& e) {
        vkprt::log::failure(std::string("error: ") + e.what());
    }
    return vkprt::kExitFailure;
}
