// src/core/fault.cpp: VKPRT_FAULT (fault.h).
#include "core/fault.h"

#include <cstdlib>
#include <map>
#include <string>

namespace vkprt::fault {
namespace {

struct Point {
    unsigned long from = 1; // the hit that first fails
    unsigned long hits = 0;
    bool failed = false;
};

std::map<std::string, Point, std::less<>>& points() {
    static std::map<std::string, Point, std::less<>> parsed = [] {
        std::map<std::string, Point, std::less<>> out;
        const char* env = std::getenv("VKPRT_FAULT");
        if (!env) return out;
        std::string_view rest(env);
        while (!rest.empty()) {
            const size_t comma = rest.find(',');
            std::string_view item = rest.substr(0, comma);
            rest = comma == std::string_view::npos ? std::string_view() : rest.substr(comma + 1);
            Point p;
            if (const size_t at = item.find('@'); at != std::string_view::npos) {
                p.from = std::strtoul(std::string(item.substr(at + 1)).c_str(), nullptr, 10);
                if (p.from == 0) p.from = 1;
                item = item.substr(0, at);
            }
            if (!item.empty()) out[std::string(item)] = p;
        }
        return out;
    }();
    return parsed;
}

} // namespace

bool hit(std::string_view point) {
    auto& all = points();
    if (all.empty()) return false;
    auto it = all.find(point);
    if (it == all.end()) return false;
    Point& p = it->second;
    if (p.failed) return true;
    p.failed = ++p.hits >= p.from;
    return p.failed;
}

} // namespace vkprt::fault
