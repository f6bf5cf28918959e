// src/app/main.cpp: the vkprt executable. Everything lives in vkprt_core; this only catches what escapes.
#include <cstdio>
#include <exception>
#include <string>
#include <vector>

#include "app/commands.h"
#include "core/check.h"
#include "core/exit_status.h"
#include "core/log.h"

int main(int argc, char** argv) {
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
