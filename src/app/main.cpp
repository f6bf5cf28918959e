// src/app/main.cpp: the program behind the vkprt executable (libvkprt-cli.so, which src/app/launcher.cpp loads).
// Everything lives in vkprt_core; this only catches what escapes.
#include <cstdio>
#include <exception>
#include <string>
#include <vector>

#include "app/commands.h"
#include "core/check.h"
#include "core/exit_status.h"
#include "core/log.h"

// The program, run by the launcher (src/app/launcher.cpp) once it has loaded the Vulkan loader.
extern "C" __attribute__((visibility("default"))) int vkprt_main(int argc, char** argv) {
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
