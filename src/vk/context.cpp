// src/vk/context.cpp: instance, validation messenger, device choice and creation, timeline submits.
#include "vk/context.h"

#include <dlfcn.h>

#include <algorithm>
#include <cctype>
#include <cstdio>
#include <cstdlib>
#include <cstring>

#include "core/check.h"
#include "core/exit_status.h"
#include "core/fault.h"
#include "core/log.h"

namespace vkprt::vk {

namespace {
const std::string kInstallHint = std::string("; ") + kVulkanInstallHint;
} // namespace

const char* deviceTypeName(VkPhysicalDeviceType type) {
    switch (type) {
    case VK_PHYSICAL_DEVICE_TYPE_DISCRETE_GPU: return "discrete GPU";
    case VK_PHYSICAL_DEVICE_TYPE_INTEGRATED_GPU: return "integrated GPU";
    case VK_PHYSICAL_DEVICE_TYPE_VIRTUAL_GPU: return "virtual GPU";
    case VK_PHYSICAL_DEVICE_TYPE_CPU: return "CPU";
    default: return "other";
    }
}

void ValidationLog::record(const char* message, bool print) {
    count_.fetch_add(1);
    std::lock_guard lock(mutex_);
    if (messages_.size() < kKeep) messages_.emplace_back(message);
    if (print) log::error(std::string("validation: ") + message);
}

std::vector<std::string> ValidationLog::messages() const {
    std::lock_guard lock(mutex_);
    return messages_;
}

void ValidationLog::clear() {
    std::lock_guard lock(mutex_);
    messages_.clear();
    count_.store(0);
}

VkBool32 VKAPI_CALL debugCallback(VkDebugUtilsMessageSeverityFlagBitsEXT severity,
                                  VkDebugUtilsMessageTypeFlagsEXT type,
                                  const VkDebugUtilsMessengerCallbackDataEXT* data, void* user) {
    auto* ctx = static_cast<Context*>(user);
    const char* text = data && data->pMessage ? data->pMessage : "(no message)";
    bool counted = (type & (VK_DEBUG_UTILS_MESSAGE_TYPE_VALIDATION_BIT_EXT |
                            VK_DEBUG_UTILS_MESSAGE_TYPE_PERFORMANCE_BIT_EXT)) != 0 &&
                   severity >= VK_DEBUG_UTILS_MESSAGE_SEVERITY_WARNING_BIT_EXT;
    if (counted)
        ctx->validation_->record(text, !ctx->quietValidation_);
    else
        log::debug(std::string("vulkan: ") + text);
    return VK_FALSE;
}

namespace {

constexpr uint32_t kRequiredApi = VK_API_VERSION_1_3;

std::string lower(std::string s) {
    for (char& c : s) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
    return s;
}

std::string versionString(uint32_t v) {
    return std::to_string(VK_API_VERSION_MAJOR(v)) + "." + std::to_string(VK_API_VERSION_MINOR(v)) + "." +
           std::to_string(VK_API_VERSION_PATCH(v));
}

bool hasInstanceLayer(const char* name) {
    uint32_t count = 0;
    vkEnumerateInstanceLayerProperties(&count, nullptr);
    std::vector<VkLayerProperties> layers(count);
    vkEnumerateInstanceLayerProperties(&count, layers.data());
    return std::any_of(layers.begin(), layers.end(), [&](auto& l) { return std::strcmp(l.layerName, name) == 0; });
}

bool hasInstanceExtension(const char* name, const char* layer) {
    uint32_t count = 0;
    vkEnumerateInstanceExtensionProperties(layer, &count, nullptr);
    std::vector<VkExtensionProperties> exts(count);
    vkEnumerateInstanceExtensionProperties(layer, &count, exts.data());
    return std::any_of(exts.begin(), exts.end(), [&](auto& e) { return std::strcmp(e.extensionName, name) == 0; });
}

struct Candidate {
    VkPhysicalDevice handle = VK_NULL_HANDLE;
    DeviceInfo info;
    uint32_t queueFamily = 0;
};

int typeRank(VkPhysicalDeviceType t) {
    switch (t) {
    case VK_PHYSICAL_DEVICE_TYPE_DISCRETE_GPU: return 4;
    case VK_PHYSICAL_DEVICE_TYPE_INTEGRATED_GPU: return 3;
    case VK_PHYSICAL_DEVICE_TYPE_VIRTUAL_GPU: return 2;
    case VK_PHYSICAL_DEVICE_TYPE_CPU: return 1;
    default: return 0;
    }
}

// Fills in what vkprt needs to know of each device, and why it cannot use it when it cannot.
std::vector<Candidate> describeDevices(VkInstance instance, const std::vector<std::string>& deviceExtensions) {
    uint32_t count = 0;
    VK_CHECK(vkEnumeratePhysicalDevices(instance, &count, nullptr));
    std::vector<VkPhysicalDevice> devices(count);
    VK_CHECK(vkEnumeratePhysicalDevices(instance, &count, devices.data()));

    std::vector<Candidate> out;
    for (uint32_t i = 0; i < count; ++i) {
        Candidate c;
        c.handle = devices[i];
        VkPhysicalDeviceDriverProperties driver{VK_STRUCTURE_TYPE_PHYSICAL_DEVICE_DRIVER_PROPERTIES};
        VkPhysicalDeviceProperties2 props{VK_STRUCTURE_TYPE_PHYSICAL_DEVICE_PROPERTIES_2, &driver};
        vkGetPhysicalDeviceProperties2(devices[i], &props);
        c.info.index = i;
        c.info.name = props.properties.deviceName;
        c.info.type = props.properties.deviceType;
        c.info.apiVersion = props.properties.apiVersion;
        c.info.driver = std::string(driver.driverName) + ": " + driver.driverInfo;

        VkPhysicalDeviceVulkan13Features f13{VK_STRUCTURE_TYPE_PHYSICAL_DEVICE_VULKAN_1_3_FEATURES};
        VkPhysicalDeviceVulkan12Features f12{VK_STRUCTURE_TYPE_PHYSICAL_DEVICE_VULKAN_1_2_FEATURES, &f13};
        VkPhysicalDeviceFeatures2 features{VK_STRUCTURE_TYPE_PHYSICAL_DEVICE_FEATURES_2, &f12};
        if (c.info.apiVersion >= kRequiredApi) vkGetPhysicalDeviceFeatures2(devices[i], &features);

        uint32_t familyCount = 0;
        vkGetPhysicalDeviceQueueFamilyProperties(devices[i], &familyCount, nullptr);
        std::vector<VkQueueFamilyProperties> families(familyCount);
        vkGetPhysicalDeviceQueueFamilyProperties(devices[i], &familyCount, families.data());
        int family = -1;
        for (uint32_t q = 0; q < familyCount && family < 0; ++q) {
            VkQueueFlags need = VK_QUEUE_GRAPHICS_BIT | VK_QUEUE_COMPUTE_BIT;
            if ((families[q].queueFlags & need) == need) family = static_cast<int>(q);
        }

        uint32_t extCount = 0;
        vkEnumerateDeviceExtensionProperties(devices[i], nullptr, &extCount, nullptr);
        std::vector<VkExtensionProperties> exts(extCount);
        vkEnumerateDeviceExtensionProperties(devices[i], nullptr, &extCount, exts.data());
        std::string missingExt;
        for (auto& want : deviceExtensions) {
            bool found = std::any_of(exts.begin(), exts.end(),
                                     [&](auto& e) { return want == e.extensionName; });
            if (!found) missingExt += (missingExt.empty() ? "" : ", ") + want;
        }

        if (c.info.apiVersion < kRequiredApi)
            c.info.unsuitableBecause = "supports Vulkan " + versionString(c.info.apiVersion) + ", vkprt needs 1.3";
        else if (!f13.dynamicRendering || !f13.synchronization2 || !f13.maintenance4 || !f12.timelineSemaphore)
            c.info.unsuitableBecause = "lacks dynamic rendering, synchronization2, maintenance4 or timeline semaphores";
        else if (family < 0)
            c.info.unsuitableBecause = "has no queue family that does both graphics and compute";
        else if (!missingExt.empty())
            c.info.unsuitableBecause = "lacks " + missingExt;
        c.queueFamily = family < 0 ? 0 : static_cast<uint32_t>(family);
        out.push_back(std::move(c));
    }
    return out;
}

std::string deviceList(const std::vector<Candidate>& cs) {
    std::string s;
    for (auto& c : cs) s += (s.empty() ? "" : "; ") + std::to_string(c.info.index) + ": " + c.info.name;
    return s.empty() ? "none" : s;
}

constexpr const char* kNoSuchDevice = "--device "; // chooseDevice's message for a selector that matches none

Result<Candidate> chooseDevice(const std::vector<Candidate>& cs, const std::string& selector) {
    if (cs.empty()) return Error{std::string("no Vulkan device found") + kInstallHint};
    if (!selector.empty()) {
        bool isIndex = std::all_of(selector.begin(), selector.end(), [](char ch) { return std::isdigit(ch); });
        const Candidate* hit = nullptr;
        for (auto& c : cs) {
            bool match = isIndex ? std::to_string(c.info.index) == selector
                                 : lower(c.info.name).find(lower(selector)) != std::string::npos;
            if (match) { hit = &c; break; }
        }
        if (!hit) return Error{kNoSuchDevice + selector + ": no Vulkan device matches (devices: " + deviceList(cs) + ")"};
        if (!hit->info.unsuitableBecause.empty())
            return Error{"--device " + selector + ": " + hit->info.name + " " + hit->info.unsuitableBecause};
        return *hit;
    }
    const Candidate* best = nullptr;
    for (auto& c : cs)
        if (c.info.unsuitableBecause.empty() && (!best || typeRank(c.info.type) > typeRank(best->info.type)))
            best = &c;
    if (!best) {
        std::string why;
        for (auto& c : cs) why += (why.empty() ? "" : "; ") + c.info.name + " " + c.info.unsuitableBecause;
        return Error{"no usable Vulkan device: " + why};
    }
    return *best;
}

VkInstance createBareInstance(const std::vector<const char*>& layers, const std::vector<const char*>& extensions,
                              const void* pNext, VkResult* result) {
    VkApplicationInfo app{VK_STRUCTURE_TYPE_APPLICATION_INFO};
    app.pApplicationName = "vkprt";
    app.pEngineName = "vkprt";
    app.apiVersion = kRequiredApi;
    VkInstanceCreateInfo info{VK_STRUCTURE_TYPE_INSTANCE_CREATE_INFO, pNext};
    info.pApplicationInfo = &app;
    info.enabledLayerCount = static_cast<uint32_t>(layers.size());
    info.ppEnabledLayerNames = layers.data();
    info.enabledExtensionCount = static_cast<uint32_t>(extensions.size());
    info.ppEnabledExtensionNames = extensions.data();
    VkInstance instance = VK_NULL_HANDLE;
    *result = vkCreateInstance(&info, nullptr, &instance);
    return *result == VK_SUCCESS ? instance : VK_NULL_HANDLE;
}

Status checkLoaderVersion() {
    uint32_t version = 0;
    if (vkEnumerateInstanceVersion(&version) != VK_SUCCESS || version < kRequiredApi)
        return Error{"the Vulkan loader supports " + versionString(version) + ", vkprt needs 1.3"};
    return {};
}

} // namespace

Result<std::vector<DeviceInfo>> Context::listDevices() {
    if (Status s = checkLoaderVersion(); !s) return s.error();
    VkResult r;
    VkInstance instance = createBareInstance({}, {}, nullptr, &r);
    if (!instance) return Error{std::string("vkCreateInstance failed: ") + vkResultName(r) + ": " + vkResultMeaning(r)};
    std::vector<DeviceInfo> out;
    for (auto& c : describeDevices(instance, {})) out.push_back(c.info);
    vkDestroyInstance(instance, nullptr);
    return out;
}

Result<std::unique_ptr<Context>> Context::create(const ContextOptions& options) {
    std::unique_ptr<Context> ctx(new Context());
    if (Status s = ctx->init(options); !s) return s.error();
    return ctx;
}

// The instance, with the validation layer and its messenger (chained to vkCreateInstance, so that its own
// messages count too) when options.validate.
Status Context::createInstance(const ContextOptions& options) {
    constexpr const char* kLayer = "VK_LAYER_KHRONOS_validation";
    std::vector<const char*> layers;
    std::vector<const char*> extensions;
    for (auto& e : options.instanceExtensions) extensions.push_back(e.c_str());
    if (options.validate) {
        if (!hasInstanceLayer(kLayer))
            return Error{"--validate: VK_LAYER_KHRONOS_validation is not installed (Debian: vulkan-validationlayers)"};
        if (!hasInstanceExtension(VK_EXT_DEBUG_UTILS_EXTENSION_NAME, kLayer) &&
            !hasInstanceExtension(VK_EXT_DEBUG_UTILS_EXTENSION_NAME, nullptr))
            return Error{"--validate: VK_EXT_debug_utils is not available"};
        layers.push_back(kLayer);
        extensions.push_back(VK_EXT_DEBUG_UTILS_EXTENSION_NAME);
        validation_ = std::make_unique<ValidationLog>();
        quietValidation_ = options.quietValidation;
    }

    VkDebugUtilsMessengerCreateInfoEXT messengerInfo{VK_STRUCTURE_TYPE_DEBUG_UTILS_MESSENGER_CREATE_INFO_EXT};
    messengerInfo.messageSeverity = VK_DEBUG_UTILS_MESSAGE_SEVERITY_WARNING_BIT_EXT |
                                    VK_DEBUG_UTILS_MESSAGE_SEVERITY_ERROR_BIT_EXT;
    messengerInfo.messageType = VK_DEBUG_UTILS_MESSAGE_TYPE_GENERAL_BIT_EXT |
                                VK_DEBUG_UTILS_MESSAGE_TYPE_VALIDATION_BIT_EXT |
                                VK_DEBUG_UTILS_MESSAGE_TYPE_PERFORMANCE_BIT_EXT;
    messengerInfo.pfnUserCallback = debugCallback;
    messengerInfo.pUserData = this;

    VkValidationFeatureEnableEXT syncValidation = VK_VALIDATION_FEATURE_ENABLE_SYNCHRONIZATION_VALIDATION_EXT;
    VkValidationFeaturesEXT features{VK_STRUCTURE_TYPE_VALIDATION_FEATURES_EXT};
    features.enabledValidationFeatureCount = 1;
    features.pEnabledValidationFeatures = &syncValidation;
    const void* instanceNext = nullptr;
    if (options.validate) {
        // Chained to instance creation so that messages from vkCreateInstance itself are counted too.
        if (options.synchronizationValidation) {
            features.pNext = &messengerInfo;
            instanceNext = &features;
        } else {
            instanceNext = &messengerInfo;
        }
    }

    VkResult r;
    instance_ = createBareInstance(layers, extensions, instanceNext, &r);
    if (!instance_)
        return Error{std::string("could not create a Vulkan instance: vkCreateInstance returned ") + vkResultName(r) +
                     ": " + vkResultMeaning(r) + kInstallHint};
    if (options.validate) {
        auto createMessenger = reinterpret_cast<PFN_vkCreateDebugUtilsMessengerEXT>(
            vkGetInstanceProcAddr(instance_, "vkCreateDebugUtilsMessengerEXT"));
        VK_CHECK(createMessenger(instance_, &messengerInfo, nullptr, &messenger_));
        setObjectName_ = reinterpret_cast<PFN_vkSetDebugUtilsObjectNameEXT>(
            vkGetInstanceProcAddr(instance_, "vkSetDebugUtilsObjectNameEXT"));
    }
    return {};
}

// The device on physical_: the required features and the optional ones it has (optional_), the queue of
// `queueFamily`, and a compute-only queue beside it where there is one (options.asyncCompute), each with its
// timeline semaphore.
Status Context::createDevice(const ContextOptions& options, uint32_t queueFamily) {
    // Required features, plus optional ones later issues use when the device has them.
    VkPhysicalDeviceVulkan13Features have13{VK_STRUCTURE_TYPE_PHYSICAL_DEVICE_VULKAN_1_3_FEATURES};
    VkPhysicalDeviceVulkan12Features have12{VK_STRUCTURE_TYPE_PHYSICAL_DEVICE_VULKAN_1_2_FEATURES, &have13};
    VkPhysicalDeviceVulkan11Features have11{VK_STRUCTURE_TYPE_PHYSICAL_DEVICE_VULKAN_1_1_FEATURES, &have12};
    VkPhysicalDeviceFeatures2 have{VK_STRUCTURE_TYPE_PHYSICAL_DEVICE_FEATURES_2, &have11};
    vkGetPhysicalDeviceFeatures2(physical_, &have);

    VkPhysicalDeviceVulkan13Features want13{VK_STRUCTURE_TYPE_PHYSICAL_DEVICE_VULKAN_1_3_FEATURES};
    VkPhysicalDeviceVulkan12Features want12{VK_STRUCTURE_TYPE_PHYSICAL_DEVICE_VULKAN_1_2_FEATURES, &want13};
    VkPhysicalDeviceVulkan11Features want11{VK_STRUCTURE_TYPE_PHYSICAL_DEVICE_VULKAN_1_1_FEATURES, &want12};
    VkPhysicalDeviceFeatures2 want{VK_STRUCTURE_TYPE_PHYSICAL_DEVICE_FEATURES_2, &want11};
    want13.dynamicRendering = VK_TRUE;
    want13.synchronization2 = VK_TRUE;
    want13.maintenance4 = VK_TRUE; // glslang's SPIR-V for Vulkan 1.3 uses LocalSizeId; required of every 1.3 device
    want12.timelineSemaphore = VK_TRUE;
    want13.subgroupSizeControl = have13.subgroupSizeControl;
    want12.shaderFloat16 = have12.shaderFloat16;
    want12.hostQueryReset = have12.hostQueryReset;
    want11.storageBuffer16BitAccess = have11.storageBuffer16BitAccess;
    want.features.shaderInt64 = have.features.shaderInt64;
    optional_.subgroupSizeControl = have13.subgroupSizeControl;
    optional_.shaderFloat16 = have12.shaderFloat16;
    optional_.hostQueryReset = have12.hostQueryReset;
    optional_.storageBuffer16BitAccess = have11.storageBuffer16BitAccess;
    optional_.shaderInt64 = have.features.shaderInt64;

    uint32_t familyCount = 0;
    vkGetPhysicalDeviceQueueFamilyProperties(physical_, &familyCount, nullptr);
    std::vector<VkQueueFamilyProperties> families(familyCount);
    vkGetPhysicalDeviceQueueFamilyProperties(physical_, &familyCount, families.data());
    // A compute family without graphics, when there is one, runs the transfer batches beside the frames.
    int computeFamily = -1;
    for (uint32_t f = 0; f < familyCount && options.asyncCompute; ++f)
        if ((families[f].queueFlags & VK_QUEUE_COMPUTE_BIT) && !(families[f].queueFlags & VK_QUEUE_GRAPHICS_BIT) &&
            families[f].timestampValidBits > 0) {
            computeFamily = int(f);
            break;
        }
    float priority = 1.0f;
    VkDeviceQueueCreateInfo queueInfos[2] = {{VK_STRUCTURE_TYPE_DEVICE_QUEUE_CREATE_INFO},
                                             {VK_STRUCTURE_TYPE_DEVICE_QUEUE_CREATE_INFO}};
    queueInfos[0].queueFamilyIndex = queueFamily;
    queueInfos[0].queueCount = 1;
    queueInfos[0].pQueuePriorities = &priority;
    queueInfos[1].queueFamilyIndex = uint32_t(computeFamily);
    queueInfos[1].queueCount = 1;
    queueInfos[1].pQueuePriorities = &priority;
    std::vector<const char*> deviceExtensions;
    for (auto& e : options.deviceExtensions) deviceExtensions.push_back(e.c_str());
    VkDeviceCreateInfo deviceInfo{VK_STRUCTURE_TYPE_DEVICE_CREATE_INFO, &want};
    deviceInfo.queueCreateInfoCount = computeFamily >= 0 ? 2 : 1;
    deviceInfo.pQueueCreateInfos = queueInfos;
    deviceInfo.enabledExtensionCount = static_cast<uint32_t>(deviceExtensions.size());
    deviceInfo.ppEnabledExtensionNames = deviceExtensions.data();
    VK_CHECK(vkCreateDevice(physical_, &deviceInfo, nullptr, &device_));

    for (int family : {int(queueFamily), computeFamily}) {
        if (family < 0) continue;
        Queue q;
        q.family = uint32_t(family);
        q.timestampValidBits = families[q.family].timestampValidBits;
        vkGetDeviceQueue(device_, q.family, 0, &q.handle);
        VkSemaphoreTypeCreateInfo timelineInfo{VK_STRUCTURE_TYPE_SEMAPHORE_TYPE_CREATE_INFO};
        timelineInfo.semaphoreType = VK_SEMAPHORE_TYPE_TIMELINE;
        VkSemaphoreCreateInfo semInfo{VK_STRUCTURE_TYPE_SEMAPHORE_CREATE_INFO, &timelineInfo};
        VK_CHECK(vkCreateSemaphore(device_, &semInfo, nullptr, &q.timeline));
        queues_.push_back(q);
    }
    return {};
}

int contextFailureStatus(const Error& e) {
    return e.message.rfind(kNoSuchDevice, 0) == 0 ? kExitUsage : kExitFailure;
}

#ifdef PRT_SANITIZE
namespace {
// Sanitizer builds only: keeps the Vulkan driver and layer libraries mapped after the loader unloads them, so
// that LeakSanitizer's report at exit can name them (an unloaded library's frames read "<unknown module>", which
// no suppression can match; tools/sanitizers/lsan.supp names these libraries).
void pinVulkanLibraries() {
    std::FILE* maps = std::fopen("/proc/self/maps", "r");
    if (!maps) return;
    char line[4096];
    while (std::fgets(line, sizeof line, maps)) {
        const char* path = std::strchr(line, '/');
        if (!path) continue;
        std::string file(path);
        if (!file.empty() && file.back() == '\n') file.pop_back();
        if (file.find("libvulkan_") == std::string::npos && file.find("libVkLayer") == std::string::npos) continue;
        dlopen(file.c_str(), RTLD_NOW | RTLD_NOLOAD | RTLD_NODELETE); // a reference that is never dropped
    }
    std::fclose(maps);
}
} // namespace
#endif

Status Context::init(const ContextOptions& options) {
    if (Status s = checkLoaderVersion(); !s) return s;
    if (Status s = createInstance(options); !s) return s;
#ifdef PRT_SANITIZE
    pinVulkanLibraries(); // the loader has loaded the layers and the drivers by now
#endif
    Result<Candidate> chosen = chooseDevice(describeDevices(instance_, options.deviceExtensions),
                                            options.deviceSelector);
    if (!chosen) return chosen.error();
    physical_ = chosen->handle;
    info_ = chosen->info;
    vkGetPhysicalDeviceProperties(physical_, &properties_);
    vkGetPhysicalDeviceMemoryProperties(physical_, &memory_);
    // A test knob: VKPRT_MAX_STORAGE_BUFFER_RANGE=BYTES lowers the device's storage-buffer range, so that a small
    // scene meets the limit a big one meets on a real device (what checks the limit reads it from here).
    if (const char* forced = std::getenv("VKPRT_MAX_STORAGE_BUFFER_RANGE"); forced && *forced) {
        const unsigned long long bytes = std::strtoull(forced, nullptr, 10);
        if (bytes > 0 && bytes < properties_.limits.maxStorageBufferRange)
            properties_.limits.maxStorageBufferRange = uint32_t(bytes);
    }
    // Another: VKPRT_DEVICE_MEMORY_BYTES=BYTES makes every memory heap that small (what fills a real device's
    // memory fills this one), for the test of a scene larger than the device's memory.
    if (const char* forced = std::getenv("VKPRT_DEVICE_MEMORY_BYTES"); forced && *forced) {
        const unsigned long long bytes = std::strtoull(forced, nullptr, 10);
        for (uint32_t h = 0; h < memory_.memoryHeapCount; ++h)
            if (bytes > 0 && bytes < memory_.memoryHeaps[h].size) memory_.memoryHeaps[h].size = bytes;
    }

    if (Status s = createDevice(options, chosen->queueFamily); !s) return s;
    VkCommandPoolCreateInfo poolInfo{VK_STRUCTURE_TYPE_COMMAND_POOL_CREATE_INFO};
    poolInfo.flags = VK_COMMAND_POOL_CREATE_TRANSIENT_BIT;
    poolInfo.queueFamilyIndex = queues_[0].family;
    VK_CHECK(vkCreateCommandPool(device_, &poolInfo, nullptr, &oneShotPool_));
    log::info("device: " + info_.name + " (" + deviceTypeName(info_.type) + ", " + info_.driver + ")");
    return {};
}

Context::~Context() {
    if (device_) {
        vkDeviceWaitIdle(device_); // shutdown only: every ticket must have passed before objects go
        if (oneShotPool_) vkDestroyCommandPool(device_, oneShotPool_, nullptr);
        for (auto& q : queues_) vkDestroySemaphore(device_, q.timeline, nullptr);
        vkDestroyDevice(device_, nullptr);
    }
    if (messenger_) {
        auto destroy = reinterpret_cast<PFN_vkDestroyDebugUtilsMessengerEXT>(
            vkGetInstanceProcAddr(instance_, "vkDestroyDebugUtilsMessengerEXT"));
        destroy(instance_, messenger_, nullptr);
    }
    if (instance_) vkDestroyInstance(instance_, nullptr);
}

std::vector<std::string> Context::validationMessages() const {
    return validation_ ? validation_->messages() : std::vector<std::string>{};
}

void Context::clearValidationMessages() {
    if (validation_) validation_->clear();
}

uint32_t Context::findMemoryType(uint32_t typeBits, VkMemoryPropertyFlags required,
                                 VkMemoryPropertyFlags preferred) const {
    int fallback = -1;
    for (uint32_t i = 0; i < memory_.memoryTypeCount; ++i) {
        if (!(typeBits & (1u << i))) continue;
        VkMemoryPropertyFlags f = memory_.memoryTypes[i].propertyFlags;
        if ((f & required) != required) continue;
        if ((f & preferred) == preferred) return i;
        if (fallback < 0) fallback = static_cast<int>(i);
    }
    if (fallback < 0) throw VulkanError(__FILE__, __LINE__, "findMemoryType", VK_ERROR_OUT_OF_DEVICE_MEMORY);
    return static_cast<uint32_t>(fallback);
}

GpuTicket Context::submit(uint32_t queue, VkCommandBuffer cmd, std::span<const GpuTicket> waits) {
    return submit(queue, cmd, waits, {}, {});
}

GpuTicket Context::submit(uint32_t queue, VkCommandBuffer cmd, std::span<const GpuTicket> waits,
                          std::span<const VkSemaphoreSubmitInfo> extraWaits,
                          std::span<const VkSemaphoreSubmitInfo> extraSignals) {
    Queue& q = queues_.at(queue);
    std::vector<VkSemaphoreSubmitInfo> waitInfos;
    for (const GpuTicket& t : waits) {
        VkSemaphoreSubmitInfo w{VK_STRUCTURE_TYPE_SEMAPHORE_SUBMIT_INFO};
        w.semaphore = queues_.at(t.queue).timeline;
        w.value = t.value;
        w.stageMask = VK_PIPELINE_STAGE_2_ALL_COMMANDS_BIT;
        waitInfos.push_back(w);
    }
    waitInfos.insert(waitInfos.end(), extraWaits.begin(), extraWaits.end());
    std::vector<VkSemaphoreSubmitInfo> signals(1, {VK_STRUCTURE_TYPE_SEMAPHORE_SUBMIT_INFO});
    VkSemaphoreSubmitInfo& signal = signals[0];
    signal.semaphore = q.timeline;
    signal.value = q.lastSubmitted + 1;
    signal.stageMask = VK_PIPELINE_STAGE_2_ALL_COMMANDS_BIT;
    signals.insert(signals.end(), extraSignals.begin(), extraSignals.end());
    VkCommandBufferSubmitInfo cmdInfo{VK_STRUCTURE_TYPE_COMMAND_BUFFER_SUBMIT_INFO};
    cmdInfo.commandBuffer = cmd;
    VkSubmitInfo2 submit{VK_STRUCTURE_TYPE_SUBMIT_INFO_2};
    submit.waitSemaphoreInfoCount = static_cast<uint32_t>(waitInfos.size());
    submit.pWaitSemaphoreInfos = waitInfos.data();
    submit.commandBufferInfoCount = cmd ? 1 : 0;
    submit.pCommandBufferInfos = &cmdInfo;
    submit.signalSemaphoreInfoCount = static_cast<uint32_t>(signals.size());
    submit.pSignalSemaphoreInfos = signals.data();
    if (injectedLoss_ || fault::hit("device-lost")) loseDevice("vkQueueSubmit2(queue, 1, &submit, VK_NULL_HANDLE)");
    if (VkResult r = vkQueueSubmit2(q.handle, 1, &submit, VK_NULL_HANDLE); r != VK_SUCCESS) {
        lost_ = lost_ || r == VK_ERROR_DEVICE_LOST;
        throw VulkanError(__FILE__, __LINE__, "vkQueueSubmit2(queue, 1, &submit, VK_NULL_HANDLE)", r);
    }
    q.lastSubmitted = signals[0].value;
    return GpuTicket{queue, q.lastSubmitted};
}

bool Context::passed(GpuTicket ticket) const {
    if (injectedLoss_)
        throw VulkanError(__FILE__, __LINE__, "vkGetSemaphoreCounterValue(device, timeline, &value) [VKPRT_FAULT]",
                          VK_ERROR_DEVICE_LOST);
    uint64_t value = 0;
    VK_CHECK(vkGetSemaphoreCounterValue(device_, queues_.at(ticket.queue).timeline, &value));
    return value >= ticket.value;
}

void Context::wait(GpuTicket ticket) {
    if (injectedLoss_)
        throw VulkanError(__FILE__, __LINE__, "vkWaitSemaphores(device, &info, waitTimeoutNs) [VKPRT_FAULT]",
                          VK_ERROR_DEVICE_LOST);
    VkSemaphoreWaitInfo info{VK_STRUCTURE_TYPE_SEMAPHORE_WAIT_INFO};
    info.semaphoreCount = 1;
    info.pSemaphores = &queues_.at(ticket.queue).timeline;
    info.pValues = &ticket.value;
    VkResult r = vkWaitSemaphores(device_, &info, waitTimeoutNs);
    switch (r) {
    case VK_SUCCESS: return;
    case VK_ERROR_DEVICE_LOST: lost_ = true; [[fallthrough]];
    case VK_TIMEOUT: // a hang is reported like any other failure, with the call that saw it
    default: throw VulkanError(__FILE__, __LINE__, "vkWaitSemaphores(device, &info, waitTimeoutNs)", r);
    }
}

void Context::loseDevice(const std::string& call) {
    // From here on the device acts lost. What was submitted has finished (a lost device runs nothing more, and a
    // healthy one must not touch what unwinding frees); every later submit and wait fails (injectedLoss_).
    vkDeviceWaitIdle(device_);
    lost_ = true;
    injectedLoss_ = true;
    throw VulkanError(__FILE__, __LINE__, (call + " [VKPRT_FAULT]").c_str(), VK_ERROR_DEVICE_LOST);
}

void Context::waitAtShutdown(GpuTicket ticket) noexcept {
    if (lost_ || ticket.value == 0) return; // a lost device runs nothing more
    VkSemaphoreWaitInfo info{VK_STRUCTURE_TYPE_SEMAPHORE_WAIT_INFO};
    info.semaphoreCount = 1;
    info.pSemaphores = &queues_.at(ticket.queue).timeline;
    info.pValues = &ticket.value;
    if (vkWaitSemaphores(device_, &info, waitTimeoutNs) != VK_SUCCESS) lost_ = true;
}

void Context::runOnce(const std::function<void(VkCommandBuffer)>& record) {
    VkCommandBufferAllocateInfo alloc{VK_STRUCTURE_TYPE_COMMAND_BUFFER_ALLOCATE_INFO};
    alloc.commandPool = oneShotPool_;
    alloc.level = VK_COMMAND_BUFFER_LEVEL_PRIMARY;
    alloc.commandBufferCount = 1;
    VkCommandBuffer cmd = VK_NULL_HANDLE;
    VK_CHECK(vkAllocateCommandBuffers(device_, &alloc, &cmd));
    struct Free {
        VkDevice d; VkCommandPool p; VkCommandBuffer c;
        ~Free() { vkFreeCommandBuffers(d, p, 1, &c); }
    } freeLater{device_, oneShotPool_, cmd};
    VkCommandBufferBeginInfo begin{VK_STRUCTURE_TYPE_COMMAND_BUFFER_BEGIN_INFO};
    begin.flags = VK_COMMAND_BUFFER_USAGE_ONE_TIME_SUBMIT_BIT;
    VK_CHECK(vkBeginCommandBuffer(cmd, &begin));
    record(cmd);
    VK_CHECK(vkEndCommandBuffer(cmd));
    wait(submit(0, cmd));
}

void Context::setObjectName(VkObjectType type, uint64_t handle, const char* name) const {
    if (!setObjectName_) return;
    VkDebugUtilsObjectNameInfoEXT info{VK_STRUCTURE_TYPE_DEBUG_UTILS_OBJECT_NAME_INFO_EXT};
    info.objectType = type;
    info.objectHandle = handle;
    info.pObjectName = name;
    setObjectName_(device_, &info);
}

} // namespace vkprt::vk
