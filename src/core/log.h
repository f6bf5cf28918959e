// src/core/log.h: the one place diagnostics go (stderr), with a global level the CLI sets. Every message is
// printed as one line: its control characters (a file name or an argument may hold a newline) become '?'.
#pragma once

#include <cstdio>
#include <string>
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

// "vkprt: <message>" on stderr, as printable() spells it: how a command reports the failure it exits with.
void failure(std::string_view message);

// `text` with every control character (below 0x20, and 0x7f) as '?': a path or an argument on a line of its own.
std::string printable(std::string_view text);
// A library's message on one line: newlines, carriage returns and tabs become single spaces, trimmed at the
// ends; "" stays "".
std::string oneLine(std::string_view text);

} // namespace vkprt::log
