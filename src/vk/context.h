// src/vk/context.h: the Vulkan instance, the chosen device, its queue(s) with their timeline semaphores,
// and the validation-message counter the tests read. Everything else in src/vk borrows a Context.
//  - Vulkan 1.3 with dynamic rendering, synchronization2 and timeline semaphores is required.
//  - Devices are ranked discrete GPU > integrated GPU > virtual > CPU (lavapipe); --device overrides by
//    index (as listed by `vkprt devices`) or by a case-insensitive substring of the device name.
//  - Every submit signals the next value of its queue's timeline and returns a GpuTicket; waiting for
//    work means waiting for its ticket. No fences.
//  - Not thread-safe: use a Context from the thread that created it (the validation counter excepted).
#pragma once

#include <atomic>
#include <cstdint>
#include <functional>
#include <memory>
#include <mutex>
#include <span>
#include <string>
#include <vector>

#include <vulkan/vulkan.h>

#include "core/error.h"

namespace vkprt::vk {

struct ContextOptions {
    bool validate = false;                  // enable VK_LAYER_KHRONOS_validation and count its messages
    bool synchronizationValidation = false; // also VK_VALIDATION_FEATURE_ENABLE_SYNCHRONIZATION_VALIDATION_EXT
    std::string deviceSelector;             // "" picks the best device; else an index or a name substring
    std::vector<std::string> instanceExtensions; // extra ones, e.g. what GLFW needs for a window surface
    std::vector<std::string> deviceExtensions;   // extra ones, e.g. VK_KHR_swapchain
    bool quietValidation = false;           // count validation messages without printing them (tests that expect one)
    bool asyncCompute = true;               // create a second queue on a compute-only family when there is one
};

struct DeviceInfo {
    uint32_t index = 0;
    std::string name;
    VkPhysicalDeviceType type = VK_PHYSICAL_DEVICE_TYPE_OTHER;
    uint32_t apiVersion = 0;
    std::string driver;       // driver name and info, e.g. "llvmpipe: Mesa 22.3.6 (LLVM 15.0.6)"
    std::string unsuitableBecause; // empty when vkprt can use it
};

const char* deviceTypeName(VkPhysicalDeviceType type);

// Optional features that were found and enabled on the device.
struct OptionalFeatures {
    bool shaderFloat16 = false;
    bool storageBuffer16BitAccess = false;
    bool subgroupSizeControl = false;
    bool hostQueryReset = false;
    bool shaderInt64 = false;
};

// A point on one queue's timeline: the work is done when the semaphore's counter reaches `value`.
// The exit status for a failed Context::create: 2 where --device named no device (an argument to fix), else 1
// (no driver, no device, the device failing: the machine's Vulkan).
int contextFailureStatus(const Error& e);

struct GpuTicket {
    uint32_t queue = 0;
    uint64_t value = 0;
};

struct Queue {
    VkQueue handle = VK_NULL_HANDLE;
    uint32_t family = 0;
    VkSemaphore timeline = VK_NULL_HANDLE;
    uint64_t lastSubmitted = 0;
    uint32_t timestampValidBits = 0; // 0: this queue cannot write timestamps
};

// Counts validation warnings and errors; any non-zero count fails a test.
class ValidationLog {
public:
    void record(const char* message, bool print);
    uint32_t count() const { return count_.load(); }
    std::vector<std::string> messages() const;
    void clear();

private:
    std::atomic<uint32_t> count_{0};
    mutable std::mutex mutex_;
    std::vector<std::string> messages_; // the first kKeep, for test reports
    static constexpr size_t kKeep = 32;
};

class Context {
public:
    // Fails with a user-facing Error when no device fits, the selector matches nothing or the layer is missing.
    static Result<std::unique_ptr<Context>> create(const ContextOptions& options);
    // Lists every physical device with why it is or is not usable (for `vkprt devices` and --device errors).
    static Result<std::vector<DeviceInfo>> listDevices();

    ~Context();
    Context(const Context&) = delete;
    Context& operator=(const Context&) = delete;

    VkInstance instance() const { return instance_; }
    VkPhysicalDevice physicalDevice() const { return physical_; }
    VkDevice device() const { return device_; }
    const DeviceInfo& deviceInfo() const { return info_; }
    const VkPhysicalDeviceProperties& properties() const { return properties_; }
    const OptionalFeatures& optionalFeatures() const { return optional_; }
    Queue& graphicsQueue() { return queues_[0]; }
    // The queue transfer batches go to: a compute-only family's queue when the device has one (async compute,
    // index kComputeQueue), else the graphics queue (index kGraphicsQueue: one queue does everything, as on
    // lavapipe).
    static constexpr uint32_t kGraphicsQueue = 0, kComputeQueue = 1;
    bool hasAsyncCompute() const { return queues_.size() > 1; }
    uint32_t computeQueueIndex() const { return hasAsyncCompute() ? kComputeQueue : kGraphicsQueue; }
    const Queue& queue(uint32_t index) const { return queues_.at(index); }
    bool validationEnabled() const { return validation_ != nullptr; }

    uint32_t validationMessageCount() const { return validation_ ? validation_->count() : 0; }
    std::vector<std::string> validationMessages() const;
    void clearValidationMessages();
    void setQuietValidation(bool quiet) { quietValidation_ = quiet; }

    // A memory type allowed by `typeBits` with all `required` flags, preferring one that also has `preferred`.
    uint32_t findMemoryType(uint32_t typeBits, VkMemoryPropertyFlags required,
                            VkMemoryPropertyFlags preferred = 0) const;
    VkMemoryPropertyFlags memoryTypeFlags(uint32_t type) const { return memory_.memoryTypes[type].propertyFlags; }
    uint32_t memoryHeap(uint32_t type) const { return memory_.memoryTypes[type].heapIndex; }
    // The heap's size (VKPRT_DEVICE_MEMORY_BYTES, a test knob, lowers every heap to that many bytes).
    VkDeviceSize memoryHeapBytes(uint32_t heap) const { return memory_.memoryHeaps[heap].size; }

    // Submits one command buffer to a queue; it waits (on the GPU) for `waits` and signals the returned ticket.
    GpuTicket submit(uint32_t queue, VkCommandBuffer cmd, std::span<const GpuTicket> waits = {});
    // The same with binary semaphores too (a swapchain's acquire and present): `extraWaits` waited for,
    // `extraSignals` signalled beside the timeline.
    GpuTicket submit(uint32_t queue, VkCommandBuffer cmd, std::span<const GpuTicket> waits,
                     std::span<const VkSemaphoreSubmitInfo> extraWaits,
                     std::span<const VkSemaphoreSubmitInfo> extraSignals);
    bool passed(GpuTicket ticket) const;  // reads the counter, never blocks
    void wait(GpuTicket ticket);          // blocks; throws VulkanError on device loss or after timeoutNs
    // Shutdown (destructors, unwinding after a failure): waits as wait() does but never throws; returns at once
    // once the device is lost (lost()).
    void waitAtShutdown(GpuTicket ticket) noexcept;
    // A submit or wait has reported VK_ERROR_DEVICE_LOST (a driver's, or VKPRT_FAULT's: core/fault.h).
    bool lost() const { return lost_; }
    // Fault injection (VKPRT_FAULT, core/fault.h): waits for the device to go idle, then acts as a lost device
    // from here on (every later submit, wait and counter read throws VK_ERROR_DEVICE_LOST), and throws it now, as
    // `call` would have.
    [[noreturn]] void loseDevice(const std::string& call);
    uint64_t waitTimeoutNs = 600'000'000'000ull; // a hung device becomes an error, not a hang

    // Records with `record` into a fresh command buffer, submits it and waits. For set-up and readback.
    void runOnce(const std::function<void(VkCommandBuffer)>& record);

    void setObjectName(VkObjectType type, uint64_t handle, const char* name) const;

private:
    Context() = default;
    Status init(const ContextOptions& options);
    Status createInstance(const ContextOptions& options); // init's steps
    Status createDevice(const ContextOptions& options, uint32_t queueFamily);

    VkInstance instance_ = VK_NULL_HANDLE;
    VkDebugUtilsMessengerEXT messenger_ = VK_NULL_HANDLE;
    bool lost_ = false;         // lost(): a submit or wait reported VK_ERROR_DEVICE_LOST
    bool injectedLoss_ = false; // loseDevice() was called: the device is healthy but must act lost
    VkPhysicalDevice physical_ = VK_NULL_HANDLE;
    VkDevice device_ = VK_NULL_HANDLE;
    VkCommandPool oneShotPool_ = VK_NULL_HANDLE;
    DeviceInfo info_;
    VkPhysicalDeviceProperties properties_{};
    VkPhysicalDeviceMemoryProperties memory_{};
    OptionalFeatures optional_;
    std::vector<Queue> queues_;
    std::unique_ptr<ValidationLog> validation_; // outlives the messenger (destroyed in ~Context first)
    bool quietValidation_ = false;
    PFN_vkSetDebugUtilsObjectNameEXT setObjectName_ = nullptr;

    friend VkBool32 VKAPI_CALL debugCallback(VkDebugUtilsMessageSeverityFlagBitsEXT,
                                             VkDebugUtilsMessageTypeFlagsEXT,
                                             const VkDebugUtilsMessengerCallbackDataEXT*, void*);
};

} // namespace vkprt::vk
