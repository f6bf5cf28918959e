// src/app/main.cpp: the vkprt executable. Everything lives in vkprt_core; this only catches what escapes.
#include <cstdio>
#include <exception>
#include <string>
#include <vector>

#include "app/commands.h"
#include "core/check.h"

int main(int argc, char** argv) {
    std::vector<std::string> args(argv + 1, argv + argc);
    try {
        return vkprt::app::runCli(args);
    } catch (const vkprt::VulkanError& e) {
        std::fprintf(stderr, "vkprt: Vulkan error: %s\n", e.what());
    } catch (const std::exception& e) {
        std::fprintf(stderr, "vkprt: error: %s\n", e.what());
    }
    return vkprt::kExitFailure;
}
