// src/core/check.cpp: VkResult names and meanings, and the messages of VulkanError and PRT_ASSERT.
#include "core/check.h"

#include <cstdio>
#include <cstdlib>

namespace vkprt {

const char* vkResultName(VkResult r) {
    switch (r) {
#define PRT_CASE(x) \
    case x: return #x;
        PRT_CASE(VK_SUCCESS)
        PRT_CASE(VK_NOT_READY)
        PRT_CASE(VK_TIMEOUT)
        PRT_CASE(VK_EVENT_SET)
        PRT_CASE(VK_EVENT_RESET)
        PRT_CASE(VK_INCOMPLETE)
        PRT_CASE(VK_ERROR_OUT_OF_HOST_MEMORY)
        PRT_CASE(VK_ERROR_OUT_OF_DEVICE_MEMORY)
        PRT_CASE(VK_ERROR_INITIALIZATION_FAILED)
        PRT_CASE(VK_ERROR_DEVICE_LOST)
        PRT_CASE(VK_ERROR_MEMORY_MAP_FAILED)
        PRT_CASE(VK_ERROR_LAYER_NOT_PRESENT)
        PRT_CASE(VK_ERROR_EXTENSION_NOT_PRESENT)
        PRT_CASE(VK_ERROR_FEATURE_NOT_PRESENT)
        PRT_CASE(VK_ERROR_INCOMPATIBLE_DRIVER)
        PRT_CASE(VK_ERROR_TOO_MANY_OBJECTS)
        PRT_CASE(VK_ERROR_FORMAT_NOT_SUPPORTED)
        PRT_CASE(VK_ERROR_FRAGMENTED_POOL)
        PRT_CASE(VK_ERROR_UNKNOWN)
        PRT_CASE(VK_ERROR_OUT_OF_POOL_MEMORY)
        PRT_CASE(VK_ERROR_INVALID_EXTERNAL_HANDLE)
        PRT_CASE(VK_ERROR_FRAGMENTATION)
        PRT_CASE(VK_ERROR_INVALID_OPAQUE_CAPTURE_ADDRESS)
        PRT_CASE(VK_PIPELINE_COMPILE_REQUIRED)
        PRT_CASE(VK_ERROR_SURFACE_LOST_KHR)
        PRT_CASE(VK_ERROR_NATIVE_WINDOW_IN_USE_KHR)
        PRT_CASE(VK_SUBOPTIMAL_KHR)
        PRT_CASE(VK_ERROR_OUT_OF_DATE_KHR)
        PRT_CASE(VK_ERROR_INCOMPATIBLE_DISPLAY_KHR)
        PRT_CASE(VK_ERROR_VALIDATION_FAILED_EXT)
        PRT_CASE(VK_ERROR_INVALID_SHADER_NV)
#undef PRT_CASE
    default: return "VK_RESULT_UNKNOWN";
    }
}

const char* vkResultMeaning(VkResult r) {
    switch (r) {
    case VK_SUCCESS: return "the call succeeded";
    case VK_NOT_READY: return "the result is not ready yet";
    case VK_TIMEOUT: return "the wait timed out before the GPU finished";
    case VK_INCOMPLETE: return "the returned array was too small for all results";
    case VK_ERROR_OUT_OF_HOST_MEMORY: return "the driver ran out of CPU memory";
    case VK_ERROR_OUT_OF_DEVICE_MEMORY: return "the device ran out of memory; try fewer samples or a smaller batch";
    case VK_ERROR_INITIALIZATION_FAILED: return "the driver could not initialise; is a Vulkan driver installed?";
    case VK_ERROR_DEVICE_LOST: return "the device was lost (driver crash, hang or reset); restart vkprt";
    case VK_ERROR_MEMORY_MAP_FAILED: return "device memory could not be mapped";
    case VK_ERROR_LAYER_NOT_PRESENT:
        return "a requested layer is missing; install vulkan-validationlayers for --validate";
    case VK_ERROR_EXTENSION_NOT_PRESENT: return "a required extension is not supported by this driver";
    case VK_ERROR_FEATURE_NOT_PRESENT: return "a required device feature is not supported by this device";
    case VK_ERROR_INCOMPATIBLE_DRIVER: return "no driver supports the Vulkan version vkprt needs (1.3)";
    case VK_ERROR_TOO_MANY_OBJECTS: return "too many objects of this type were created";
    case VK_ERROR_FORMAT_NOT_SUPPORTED: return "this image format is not supported by the device";
    case VK_ERROR_OUT_OF_POOL_MEMORY: return "a descriptor pool ran out of space";
    case VK_ERROR_SURFACE_LOST_KHR: return "the window surface was lost";
    case VK_ERROR_OUT_OF_DATE_KHR: return "the swapchain no longer matches the window and must be recreated";
    case VK_SUBOPTIMAL_KHR: return "the swapchain still works but no longer matches the window exactly";
    default: return "the driver reported an error";
    }
}

VulkanError::VulkanError(const char* file, int line, const char* call, VkResult result)
    : std::runtime_error(std::string(file) + ":" + std::to_string(line) + ": " + call + " returned " +
                         vkResultName(result) + " (" + std::to_string(static_cast<int>(result)) + "): " +
                         vkResultMeaning(result)),
      result_(result) {}

void assertFailed(const char* file, int line, const char* condition, const std::string& why) {
    std::fprintf(stderr, "vkprt: internal error: %s:%d: assertion `%s` failed: %s\n", file, line, condition,
                 why.c_str());
    std::abort();
}

} // namespace vkprt
