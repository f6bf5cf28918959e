// src/core/check.h: PRT_ASSERT for broken invariants (always on) and VK_CHECK, which turns any result other
// than VK_SUCCESS into a VulkanError naming the source line, the call, the VkResult and a plain sentence.
#pragma once

#include <stdexcept>
#include <string>

#include <vulkan/vulkan.h>

namespace vkprt {

// Name of a VkResult ("VK_ERROR_DEVICE_LOST") and one sentence on what it means.
const char* vkResultName(VkResult result);
const char* vkResultMeaning(VkResult result);

class VulkanError : public std::runtime_error {
public:
    VulkanError(const char* file, int line, const char* call, VkResult result);
    VkResult result() const { return result_; }

private:
    VkResult result_;
};

// The work does not fit the device (a buffer beyond its limits): something the user can change (a smaller scene,
// fewer samples or bands), so vkprt exits with status 2, the message naming the sizes.
class LimitError : public std::runtime_error {
public:
    using std::runtime_error::runtime_error;
};

[[noreturn]] void assertFailed(const char* file, int line, const char* condition, const std::string& why);

} // namespace vkprt

#define VK_CHECK(call)                                                                                       \
    do {                                                                                                     \
        VkResult vkCheckResult_ = (call);                                                                    \
        if (vkCheckResult_ != VK_SUCCESS) throw ::vkprt::VulkanError(__FILE__, __LINE__, #call, vkCheckResult_); \
    } while (0)

// Checks stay on in every build: they guard invariants whose failure would corrupt results silently.
#define PRT_ASSERT(cond, why)                                                                                \
    do {                                                                                                     \
        if (!(cond)) ::vkprt::assertFailed(__FILE__, __LINE__, #cond, (why));                               \
    } while (0)
