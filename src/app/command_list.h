// src/app/command_list.h: each command's declaration (its options and help) and its front, one file each
// (src/app/<name>_command.cpp), gathered by the command table (commands.cpp).
#pragma once

#include "app/cli.h"

namespace vkprt::app {

extern const cli::Command kBakeSpec;
int runBake(const cli::Args& args);
extern const cli::Command kRenderSpec;
int runRender(const cli::Args& args);
extern const cli::Command kBenchSpec;
int runBench(const cli::Args& args);
extern const cli::Command kViewSpec;
int runView(const cli::Args& args);
extern const cli::Command kDemoSpec;
int runDemo(const cli::Args& args);
extern const cli::Command kShSpec;
int runSh(const cli::Args& args);
extern const cli::Command kDevicesSpec;
int runDevices(const cli::Args& args);

} // namespace vkprt::app
