// src/vk/pipeline.h: SPIR-V loading by name, and owners for shader modules, descriptor set layouts and pools,
// pipeline layouts and pipelines; builders for dynamic-rendering graphics pipelines and compute pipelines.
// SPIR-V is found where core/paths.h says: the build's spirv/ folder, <prefix>/share/vkprt/spirv for an installed
// vkprt, or the folder VKPRT_SPIRV_DIR names.
#pragma once

#include <cstdint>
#include <span>
#include <string>
#include <vector>

#include <vulkan/vulkan.h>

#include "vk/context.h"

namespace vkprt::vk {

// paths::spirvDir(); throws std::runtime_error when the executable's path cannot be read.
std::string spirvDir();
// Reads <spirvDir>/<name>.spv ("sh_shade.vert"); throws std::runtime_error naming the file when it is missing,
// which means a broken build or install, not a user mistake.
std::vector<uint32_t> loadSpirv(const std::string& name);
// Where `words` (a whole .spv file) breaks SPIR-V's physical layout (a five-word header of magic, version,
// generator, id bound and schema, then instructions whose first word's high half counts their words, one of
// them an OpEntryPoint), or "" where it does not: loadSpirv refuses such a file, naming it, rather than hand the
// driver a truncated or garbled module.
std::string spirvLayoutProblem(std::span<const uint32_t> words);

// A move-only owner of one handle destroyed with vkDestroyX(device, handle, nullptr).
template <class Handle, void (*Destroy)(VkDevice, Handle, const VkAllocationCallbacks*)>
class Owned {
public:
    Owned() = default;
    Owned(VkDevice device, Handle handle) : device_(device), handle_(handle) {}
    Owned(Owned&& o) noexcept : device_(o.device_), handle_(o.handle_) { o.handle_ = VK_NULL_HANDLE; }
    Owned& operator=(Owned&& o) noexcept {
        if (this != &o) {
            reset();
            device_ = o.device_;
            handle_ = o.handle_;
            o.handle_ = VK_NULL_HANDLE;
        }
        return *this;
    }
    Owned(const Owned&) = delete;
    Owned& operator=(const Owned&) = delete;
    ~Owned() { reset(); }
    Handle handle() const { return handle_; }
    explicit operator bool() const { return handle_ != VK_NULL_HANDLE; }
    void reset() {
        if (handle_) Destroy(device_, handle_, nullptr);
        handle_ = VK_NULL_HANDLE;
    }

private:
    VkDevice device_ = VK_NULL_HANDLE;
    Handle handle_ = VK_NULL_HANDLE;
};

using ShaderModule = Owned<VkShaderModule, vkDestroyShaderModule>;
using DescriptorSetLayout = Owned<VkDescriptorSetLayout, vkDestroyDescriptorSetLayout>;
using DescriptorPool = Owned<VkDescriptorPool, vkDestroyDescriptorPool>;
using PipelineLayout = Owned<VkPipelineLayout, vkDestroyPipelineLayout>;
using Pipeline = Owned<VkPipeline, vkDestroyPipeline>;
using BufferView = Owned<VkBufferView, vkDestroyBufferView>;

// A texel view of `buffer` (a uniform or storage texel buffer) in `format`, over [offset, offset + range).
BufferView createBufferView(Context& ctx, VkBuffer buffer, VkFormat format, VkDeviceSize offset = 0,
                            VkDeviceSize range = VK_WHOLE_SIZE);

ShaderModule createShaderModule(Context& ctx, const std::string& name);

struct Binding {
    uint32_t binding;
    VkDescriptorType type;
    VkShaderStageFlags stages;
    uint32_t count = 1;
};
DescriptorSetLayout createDescriptorSetLayout(Context& ctx, std::span<const Binding> bindings);
PipelineLayout createPipelineLayout(Context& ctx, std::span<const VkDescriptorSetLayout> sets,
                                    uint32_t pushConstantBytes = 0,
                                    VkShaderStageFlags pushStages = VK_SHADER_STAGE_ALL);
// A pool with room for `maxSets` sets of the given bindings each.
DescriptorPool createDescriptorPool(Context& ctx, std::span<const Binding> bindings, uint32_t maxSets);
VkDescriptorSet allocateDescriptorSet(Context& ctx, VkDescriptorPool pool, VkDescriptorSetLayout layout);

// Collects descriptor writes for one set, then applies them in one vkUpdateDescriptorSets call.
class DescriptorWriter {
public:
    explicit DescriptorWriter(VkDescriptorSet set) : set_(set) {}
    DescriptorWriter& buffer(uint32_t binding, VkDescriptorType type, VkBuffer buffer,
                             VkDeviceSize offset = 0, VkDeviceSize range = VK_WHOLE_SIZE);
    DescriptorWriter& image(uint32_t binding, VkDescriptorType type, VkImageView view, VkImageLayout layout,
                            VkSampler sampler = VK_NULL_HANDLE);
    DescriptorWriter& texelBuffer(uint32_t binding, VkDescriptorType type, VkBufferView view);
    void update(Context& ctx);

private:
    VkDescriptorSet set_;
    std::vector<VkDescriptorBufferInfo> buffers_;
    std::vector<VkDescriptorImageInfo> images_;
    std::vector<VkBufferView> texelViews_;
    enum class Kind { Buffer, Image, TexelBuffer };
    struct Pending { uint32_t binding; VkDescriptorType type; Kind kind; size_t index; };
    std::vector<Pending> pending_;
};

// Specialization constants: constant_id i takes values[i].
struct GraphicsPipelineDesc {
    std::string vertexShader;   // SPIR-V names, e.g. "sh_shade.vert"
    std::string fragmentShader;
    VkPipelineLayout layout = VK_NULL_HANDLE;
    std::vector<VkFormat> colorFormats;
    VkFormat depthFormat = VK_FORMAT_UNDEFINED;
    bool depthTest = true;
    bool depthWrite = true;
    VkCompareOp depthCompare = VK_COMPARE_OP_LESS;
    VkCullModeFlags cullMode = VK_CULL_MODE_NONE;
    bool dynamicCulling = false; // cull mode and front face set per draw (vkCmdSetCullMode, vkCmdSetFrontFace)
    std::vector<VkVertexInputBindingDescription> vertexBindings;
    std::vector<VkVertexInputAttributeDescription> vertexAttributes;
    std::vector<uint32_t> specialization;
};
Pipeline createGraphicsPipeline(Context& ctx, const GraphicsPipelineDesc& desc);
Pipeline createComputePipeline(Context& ctx, const std::string& shader, VkPipelineLayout layout,
                               std::span<const uint32_t> specialization = {});

} // namespace vkprt::vk
