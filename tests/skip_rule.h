// tests/skip_rule.h: the one rule for a test that cannot run here (no Vulkan device, no validation layer, no
// numpy): it fails and says what is missing, unless PRT_ALLOW_SKIP=1, which makes it skip instead (still saying
// why). Plain `ctest` therefore fails where a test could not run. Data from outside the repository
// (../shared/data) is the one exception: the tests of it skip without it, and say so.
#pragma once

#include <gtest/gtest.h>

#include <cstdlib>
#include <cstring>

namespace vkprt::test {

inline bool skipAllowed() {
    const char* allow = std::getenv("PRT_ALLOW_SKIP");
    return allow && std::strcmp(allow, "1") == 0;
}

} // namespace vkprt::test

// In a test body (or SetUp): fails, or with PRT_ALLOW_SKIP=1 skips, the test; either way it returns. `why` may
// stream: PRT_CANNOT_RUN("no Vulkan device: " << reason).
#define PRT_CANNOT_RUN(why)                                                                                    \
    do {                                                                                                       \
        if (::vkprt::test::skipAllowed()) GTEST_SKIP() << why << " (skipped: PRT_ALLOW_SKIP=1)";              \
        else FAIL() << why << " (set PRT_ALLOW_SKIP=1 to skip such tests instead)";                          \
    } while (0)
