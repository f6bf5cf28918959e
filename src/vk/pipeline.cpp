// src/vk/pipeline.cpp: SPIR-V loading, descriptor plumbing and pipeline creation.
#include "vk/pipeline.h"

#include <fstream>
#include <span>
#include <stdexcept>

#include "core/check.h"
#include "core/paths.h"

namespace vkprt::vk {

std::string spirvDir() {
    Result<std::string> dir = paths::spirvDir();
    if (!dir) throw std::runtime_error(dir.error().message);
    return *dir;
}

namespace {
std::string spirvPath(const std::string& name) { return spirvDir() + "/" + name + ".spv"; }

} // namespace

// The specification's section 2.3. A driver handed a truncated or garbled module may crash.
std::string spirvLayoutProblem(std::span<const uint32_t> words) {
    if (words.size() < 5) return "shorter than SPIR-V's five-word header";
    if (words[0] != 0x07230203u) return "not a SPIR-V file (bad magic number)";
    const uint32_t version = words[1];
    if ((version & 0xFF0000FFu) != 0 || version < 0x00010000u || version > 0x00010600u)
        return "unknown SPIR-V version word " + std::to_string(version);
    if (words[3] == 0) return "its id bound is 0";
    bool entryPoint = false;
    for (size_t i = 5; i < words.size();) {
        const uint32_t count = words[i] >> 16, opcode = words[i] & 0xFFFFu;
        if (count == 0) return "an instruction of 0 words at word " + std::to_string(i);
        if (count > words.size() - i)
            return "its instruction at word " + std::to_string(i) + " runs past the end (truncated?)";
        entryPoint = entryPoint || opcode == 15; // OpEntryPoint
        i += count;
    }
    if (!entryPoint) return "no entry point";
    return "";
}

namespace {
// A pipeline the driver would not build, named by its shaders' files.
[[noreturn]] void pipelineFailed(VkResult r, const std::string& shaders) {
    throw std::runtime_error(shaders + ": the driver could not build a pipeline from it (" + vkResultName(r) + ": " +
                             vkResultMeaning(r) + "); if the file is damaged, rebuild it (make)");
}
} // namespace

std::vector<uint32_t> loadSpirv(const std::string& name) {
    std::string path = spirvPath(name);
    std::ifstream in(path, std::ios::binary | std::ios::ate);
    if (!in) throw std::runtime_error(path + ": compiled shader not found (" + paths::spirvOrigin() + ")");
    auto size = static_cast<size_t>(in.tellg());
    if (size == 0 || size % 4 != 0) throw std::runtime_error(path + ": not a SPIR-V file (size " + std::to_string(size) + ")");
    std::vector<uint32_t> words(size / 4);
    in.seekg(0);
    in.read(reinterpret_cast<char*>(words.data()), static_cast<std::streamsize>(size));
    if (!in) throw std::runtime_error(path + ": could not be read");
    if (std::string problem = spirvLayoutProblem(words); !problem.empty())
        throw std::runtime_error(path + ": " + problem + "; rebuild it (make)");
    return words;
}

ShaderModule createShaderModule(Context& ctx, const std::string& name) {
    std::vector<uint32_t> words = loadSpirv(name);
    VkShaderModuleCreateInfo info{VK_STRUCTURE_TYPE_SHADER_MODULE_CREATE_INFO};
    info.codeSize = words.size() * 4;
    info.pCode = words.data();
    VkShaderModule module;
    VK_CHECK(vkCreateShaderModule(ctx.device(), &info, nullptr, &module));
    ctx.setObjectName(VK_OBJECT_TYPE_SHADER_MODULE, reinterpret_cast<uint64_t>(module), name.c_str());
    return ShaderModule(ctx.device(), module);
}

DescriptorSetLayout createDescriptorSetLayout(Context& ctx, std::span<const Binding> bindings) {
    std::vector<VkDescriptorSetLayoutBinding> vkBindings;
    for (const Binding& b : bindings) vkBindings.push_back({b.binding, b.type, b.count, b.stages, nullptr});
    VkDescriptorSetLayoutCreateInfo info{VK_STRUCTURE_TYPE_DESCRIPTOR_SET_LAYOUT_CREATE_INFO};
    info.bindingCount = static_cast<uint32_t>(vkBindings.size());
    info.pBindings = vkBindings.data();
    VkDescriptorSetLayout layout;
    VK_CHECK(vkCreateDescriptorSetLayout(ctx.device(), &info, nullptr, &layout));
    return DescriptorSetLayout(ctx.device(), layout);
}

PipelineLayout createPipelineLayout(Context& ctx, std::span<const VkDescriptorSetLayout> sets,
                                    uint32_t pushConstantBytes, VkShaderStageFlags pushStages) {
    VkPushConstantRange range{pushStages, 0, pushConstantBytes};
    VkPipelineLayoutCreateInfo info{VK_STRUCTURE_TYPE_PIPELINE_LAYOUT_CREATE_INFO};
    info.setLayoutCount = static_cast<uint32_t>(sets.size());
    info.pSetLayouts = sets.data();
    info.pushConstantRangeCount = pushConstantBytes ? 1 : 0;
    info.pPushConstantRanges = &range;
    VkPipelineLayout layout;
    VK_CHECK(vkCreatePipelineLayout(ctx.device(), &info, nullptr, &layout));
    return PipelineLayout(ctx.device(), layout);
}

DescriptorPool createDescriptorPool(Context& ctx, std::span<const Binding> bindings, uint32_t maxSets) {
    std::vector<VkDescriptorPoolSize> sizes;
    for (const Binding& b : bindings) sizes.push_back({b.type, b.count * maxSets});
    VkDescriptorPoolCreateInfo info{VK_STRUCTURE_TYPE_DESCRIPTOR_POOL_CREATE_INFO};
    info.maxSets = maxSets;
    info.poolSizeCount = static_cast<uint32_t>(sizes.size());
    info.pPoolSizes = sizes.data();
    VkDescriptorPool pool;
    VK_CHECK(vkCreateDescriptorPool(ctx.device(), &info, nullptr, &pool));
    return DescriptorPool(ctx.device(), pool);
}

VkDescriptorSet allocateDescriptorSet(Context& ctx, VkDescriptorPool pool, VkDescriptorSetLayout layout) {
    VkDescriptorSetAllocateInfo info{VK_STRUCTURE_TYPE_DESCRIPTOR_SET_ALLOCATE_INFO};
    info.descriptorPool = pool;
    info.descriptorSetCount = 1;
    info.pSetLayouts = &layout;
    VkDescriptorSet set;
    VK_CHECK(vkAllocateDescriptorSets(ctx.device(), &info, &set));
    return set;
}

DescriptorWriter& DescriptorWriter::buffer(uint32_t binding, VkDescriptorType type, VkBuffer buffer,
                                           VkDeviceSize offset, VkDeviceSize range) {
    pending_.push_back({binding, type, Kind::Buffer, buffers_.size()});
    buffers_.push_back({buffer, offset, range});
    return *this;
}

DescriptorWriter& DescriptorWriter::image(uint32_t binding, VkDescriptorType type, VkImageView view,
                                          VkImageLayout layout, VkSampler sampler) {
    pending_.push_back({binding, type, Kind::Image, images_.size()});
    images_.push_back({sampler, view, layout});
    return *this;
}

DescriptorWriter& DescriptorWriter::texelBuffer(uint32_t binding, VkDescriptorType type, VkBufferView view) {
    pending_.push_back({binding, type, Kind::TexelBuffer, texelViews_.size()});
    texelViews_.push_back(view);
    return *this;
}

BufferView createBufferView(Context& ctx, VkBuffer buffer, VkFormat format, VkDeviceSize offset, VkDeviceSize range) {
    VkBufferViewCreateInfo info{VK_STRUCTURE_TYPE_BUFFER_VIEW_CREATE_INFO};
    info.buffer = buffer;
    info.format = format;
    info.offset = offset;
    info.range = range;
    VkBufferView view;
    VK_CHECK(vkCreateBufferView(ctx.device(), &info, nullptr, &view));
    return BufferView(ctx.device(), view);
}

void DescriptorWriter::update(Context& ctx) {
    std::vector<VkWriteDescriptorSet> writes;
    for (const Pending& p : pending_) {
        VkWriteDescriptorSet w{VK_STRUCTURE_TYPE_WRITE_DESCRIPTOR_SET};
        w.dstSet = set_;
        w.dstBinding = p.binding;
        w.descriptorCount = 1;
        w.descriptorType = p.type;
        switch (p.kind) {
        case Kind::Image: w.pImageInfo = &images_[p.index]; break;
        case Kind::Buffer: w.pBufferInfo = &buffers_[p.index]; break;
        case Kind::TexelBuffer: w.pTexelBufferView = &texelViews_[p.index]; break;
        }
        writes.push_back(w);
    }
    vkUpdateDescriptorSets(ctx.device(), static_cast<uint32_t>(writes.size()), writes.data(), 0, nullptr);
}

namespace {
struct Specialization {
    std::vector<VkSpecializationMapEntry> entries;
    VkSpecializationInfo info{};
    explicit Specialization(std::span<const uint32_t> values) {
        for (uint32_t i = 0; i < values.size(); ++i) entries.push_back({i, i * 4, 4});
        info.mapEntryCount = static_cast<uint32_t>(entries.size());
        info.pMapEntries = entries.data();
        info.dataSize = values.size_bytes();
        info.pData = values.data();
    }
    const VkSpecializationInfo* get() const { return entries.empty() ? nullptr : &info; }
};
} // namespace

Pipeline createGraphicsPipeline(Context& ctx, const GraphicsPipelineDesc& d) {
    ShaderModule vert = createShaderModule(ctx, d.vertexShader);
    ShaderModule frag = createShaderModule(ctx, d.fragmentShader);
    Specialization spec(d.specialization);
    VkPipelineShaderStageCreateInfo stages[2] = {
        {VK_STRUCTURE_TYPE_PIPELINE_SHADER_STAGE_CREATE_INFO, nullptr, 0, VK_SHADER_STAGE_VERTEX_BIT, vert.handle(),
         "main", spec.get()},
        {VK_STRUCTURE_TYPE_PIPELINE_SHADER_STAGE_CREATE_INFO, nullptr, 0, VK_SHADER_STAGE_FRAGMENT_BIT,
         frag.handle(), "main", spec.get()}};

    VkPipelineVertexInputStateCreateInfo vertexInput{VK_STRUCTURE_TYPE_PIPELINE_VERTEX_INPUT_STATE_CREATE_INFO};
    vertexInput.vertexBindingDescriptionCount = static_cast<uint32_t>(d.vertexBindings.size());
    vertexInput.pVertexBindingDescriptions = d.vertexBindings.data();
    vertexInput.vertexAttributeDescriptionCount = static_cast<uint32_t>(d.vertexAttributes.size());
    vertexInput.pVertexAttributeDescriptions = d.vertexAttributes.data();
    VkPipelineInputAssemblyStateCreateInfo assembly{VK_STRUCTURE_TYPE_PIPELINE_INPUT_ASSEMBLY_STATE_CREATE_INFO};
    assembly.topology = VK_PRIMITIVE_TOPOLOGY_TRIANGLE_LIST;
    VkPipelineViewportStateCreateInfo viewport{VK_STRUCTURE_TYPE_PIPELINE_VIEWPORT_STATE_CREATE_INFO};
    viewport.viewportCount = 1;
    viewport.scissorCount = 1;
    VkPipelineRasterizationStateCreateInfo raster{VK_STRUCTURE_TYPE_PIPELINE_RASTERIZATION_STATE_CREATE_INFO};
    raster.polygonMode = VK_POLYGON_MODE_FILL;
    raster.cullMode = d.cullMode;
    raster.frontFace = VK_FRONT_FACE_COUNTER_CLOCKWISE;
    raster.lineWidth = 1.0f;
    VkPipelineMultisampleStateCreateInfo multisample{VK_STRUCTURE_TYPE_PIPELINE_MULTISAMPLE_STATE_CREATE_INFO};
    multisample.rasterizationSamples = VK_SAMPLE_COUNT_1_BIT;
    VkPipelineDepthStencilStateCreateInfo depth{VK_STRUCTURE_TYPE_PIPELINE_DEPTH_STENCIL_STATE_CREATE_INFO};
    depth.depthTestEnable = d.depthTest;
    depth.depthWriteEnable = d.depthWrite;
    depth.depthCompareOp = d.depthCompare;
    std::vector<VkPipelineColorBlendAttachmentState> blends(d.colorFormats.size());
    for (auto& b : blends) b.colorWriteMask = 0xF;
    VkPipelineColorBlendStateCreateInfo blend{VK_STRUCTURE_TYPE_PIPELINE_COLOR_BLEND_STATE_CREATE_INFO};
    blend.attachmentCount = static_cast<uint32_t>(blends.size());
    blend.pAttachments = blends.data();
    VkDynamicState dynamicStates[] = {VK_DYNAMIC_STATE_VIEWPORT, VK_DYNAMIC_STATE_SCISSOR, VK_DYNAMIC_STATE_CULL_MODE,
                                      VK_DYNAMIC_STATE_FRONT_FACE};
    VkPipelineDynamicStateCreateInfo dynamic{VK_STRUCTURE_TYPE_PIPELINE_DYNAMIC_STATE_CREATE_INFO};
    dynamic.dynamicStateCount = d.dynamicCulling ? 4 : 2;
    dynamic.pDynamicStates = dynamicStates;
    VkPipelineRenderingCreateInfo rendering{VK_STRUCTURE_TYPE_PIPELINE_RENDERING_CREATE_INFO};
    rendering.colorAttachmentCount = static_cast<uint32_t>(d.colorFormats.size());
    rendering.pColorAttachmentFormats = d.colorFormats.data();
    rendering.depthAttachmentFormat = d.depthFormat;

    VkGraphicsPipelineCreateInfo info{VK_STRUCTURE_TYPE_GRAPHICS_PIPELINE_CREATE_INFO, &rendering};
    info.stageCount = 2;
    info.pStages = stages;
    info.pVertexInputState = &vertexInput;
    info.pInputAssemblyState = &assembly;
    info.pViewportState = &viewport;
    info.pRasterizationState = &raster;
    info.pMultisampleState = &multisample;
    info.pDepthStencilState = d.depthFormat != VK_FORMAT_UNDEFINED ? &depth : nullptr;
    info.pColorBlendState = &blend;
    info.pDynamicState = &dynamic;
    info.layout = d.layout;
    VkPipeline pipeline;
    if (VkResult r = vkCreateGraphicsPipelines(ctx.device(), VK_NULL_HANDLE, 1, &info, nullptr, &pipeline);
        r != VK_SUCCESS)
        pipelineFailed(r, spirvPath(d.vertexShader) + " and " + spirvPath(d.fragmentShader));
    return Pipeline(ctx.device(), pipeline);
}

Pipeline createComputePipeline(Context& ctx, const std::string& shader, VkPipelineLayout layout,
                               std::span<const uint32_t> specialization) {
    ShaderModule module = createShaderModule(ctx, shader);
    Specialization spec(specialization);
    VkComputePipelineCreateInfo info{VK_STRUCTURE_TYPE_COMPUTE_PIPELINE_CREATE_INFO};
    info.stage = {VK_STRUCTURE_TYPE_PIPELINE_SHADER_STAGE_CREATE_INFO, nullptr, 0, VK_SHADER_STAGE_COMPUTE_BIT,
                  module.handle(), "main", spec.get()};
    info.layout = layout;
    VkPipeline pipeline;
    if (VkResult r = vkCreateComputePipelines(ctx.device(), VK_NULL_HANDLE, 1, &info, nullptr, &pipeline); r != VK_SUCCESS)
        pipelineFailed(r, spirvPath(shader));
    ctx.setObjectName(VK_OBJECT_TYPE_PIPELINE, reinterpret_cast<uint64_t>(pipeline), shader.c_str());
    return Pipeline(ctx.device(), pipeline);
}

} // namespace vkprt::vk
