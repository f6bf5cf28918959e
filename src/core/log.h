// src/core/log.h: the one place diagnostics go (stderr), with a global level the CLI sets.
#pragma once

#include <cstdio>
#include <string_view>

namespace vkprt::log {

enum class Level { Error = 0, Warning = 1, Info = 2, Debug = 3 };

Level level();
void setLevel(Level level);

void write(Level level, std::string_view message);

inline void error(std::string_view m) { write(Level::Error, m); }
inline void warning(std::string_view m) { write(Level::Warning, m); }
inline void info(std::string_view m) { write(Level::Info, m); }
inline void debug(std::string_view m) { write(Level::Debug, m); }

} // namespace vkprt::log
