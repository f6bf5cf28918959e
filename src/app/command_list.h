// src/app/command_list.h: each command's declaration (its help) and the maker of its front (its options and what
// it runs), one file each (src/app/<name>_command.cpp), gathered by the command table (commands.cpp).
#pragma once

#include <memory>

#include "app/cli.h"
#include "app/commands.h"

namespace vkprt::app {

extern const cli::Command kBakeSpec;
std::unique_ptr<Front> makeBakeFront();
extern const cli::Command kRenderSpec;
std::unique_ptr<Front> makeRenderFront();
extern const cli::Command kBenchSpec;
std::unique_ptr<Front> makeBenchFront();
extern const cli::Command kViewSpec;
std::unique_ptr<Front> makeViewFront();
extern const cli::Command kDemoSpec;
std::unique_ptr<Front> makeDemoFront();
extern const cli::Command kShSpec;
std::unique_ptr<Front> makeShFront();
extern const cli::Command kDevicesSpec;
std::unique_ptr<Front> makeDevicesFront();
extern const cli::Command kCacheSpec;
std::unique_ptr<Front> makeCacheFront();

} // namespace vkprt::app
