// src/render/renderer.cpp: GpuScene uploads, the scene pass (background + SH-shaded objects), the tone map.
#include "render/renderer.h"

#include <algorithm>
#include <atomic>
#include <bit>
#include <cmath>
#include <cstring>
#include <numbers>

#include <glm/gtc/packing.hpp>

#include "core/check.h"
#include "math/sh_rotation.h"
#include "shared/probe_mapping.h"
#include "transfer/transfer.h"

namespace vkprt {

// ---- GpuScene -----------------------------------------------------------------------------------------

namespace {
std::vector<gpu::ObjectData> objectData(const Scene& scene, const std::vector<GpuScene::Draw>& draws) {
    std::vector<gpu::ObjectData> out;
    for (size_t i = 0; i < scene.objects.size(); ++i) {
        const Object& o = scene.objects[i];
        gpu::ObjectData d{};
        d.worldFromObject = o.worldFromObject;
        d.normalWorldFromObject = glm::mat4(normalWorldFromObject(o.worldFromObject));
        d.baseColorFactor = o.baseColor;
        d.baseColor = o.baseColor;
        if (draws[i].texture >= 0) d.baseColor *= glm::vec4(scene.textures[size_t(draws[i].texture)].meanLinear, 1.0f);
        d.meshFirstVertex = draws[i].meshFirstVertex;
        d.objectFirstVertex = draws[i].objectFirstVertex;
        d.colorFirstVertex = draws[i].colorFirstVertex;
        d.colorStride = draws[i].colorStride;
        out.push_back(d);
    }
    return out;
}
const vk::Binding kSceneBindings[] = {
    {SCENE_BINDING_OBJECTS, VK_DESCRIPTOR_TYPE_STORAGE_BUFFER, VK_SHADER_STAGE_VERTEX_BIT | VK_SHADER_STAGE_COMPUTE_BIT},
    {SCENE_BINDING_VERTEX_OBJECTS, VK_DESCRIPTOR_TYPE_STORAGE_BUFFER, VK_SHADER_STAGE_COMPUTE_BIT},
    {SCENE_BINDING_NORMALS, VK_DESCRIPTOR_TYPE_STORAGE_BUFFER, VK_SHADER_STAGE_COMPUTE_BIT},
    {SCENE_BINDING_COLORS, VK_DESCRIPTOR_TYPE_STORAGE_BUFFER, VK_SHADER_STAGE_VERTEX_BIT | VK_SHADER_STAGE_COMPUTE_BIT},
};
const vk::Binding kMaterialBindings[] = {
    {MATERIAL_BINDING_BASE_COLOR, VK_DESCRIPTOR_TYPE_COMBINED_IMAGE_SAMPLER, VK_SHADER_STAGE_FRAGMENT_BIT},
};

VkSamplerAddressMode addressMode(Texture::Wrap wrap) {
    switch (wrap) {
    case Texture::Wrap::ClampToEdge: return VK_SAMPLER_ADDRESS_MODE_CLAMP_TO_EDGE;
    case Texture::Wrap::MirroredRepeat: return VK_SAMPLER_ADDRESS_MODE_MIRRORED_REPEAT;
    default: return VK_SAMPLER_ADDRESS_MODE_REPEAT;
    }
}

} // namespace

vk::DescriptorSetLayout createSceneSetLayout(vk::Context& ctx) { return vk::createDescriptorSetLayout(ctx, kSceneBindings); }
vk::DescriptorSetLayout createMaterialSetLayout(vk::Context& ctx) {
    return vk::createDescriptorSetLayout(ctx, kMaterialBindings);
}

std::vector<uint8_t> srgbMipChain(const Texture& texture, uint32_t levelsSkipped, uint32_t& levels) {
    // 8 bits all the way (an 8k texture's float copy would be a gigabyte): texels decoded through a table,
    // averaged in linear light, and encoded back by the nearest sRGB code (the decoded midpoints between
    // codes, searched).
    float decode[256], midpoint[255];
    for (int i = 0; i < 256; ++i) decode[i] = gpu::srgbToLinearChannel(i / 255.0f);
    for (int i = 0; i < 255; ++i) midpoint[i] = gpu::srgbToLinearChannel((i + 0.5f) / 255.0f);
    auto encode = [&](float v) { return uint8_t(std::upper_bound(midpoint, midpoint + 255, v) - midpoint); };
    uint32_t w = texture.width, h = texture.height;
    size_t total = 0;
    for (uint32_t l = 0, lw = w, lh = h;; ++l, lw = std::max(lw / 2, 1u), lh = std::max(lh / 2, 1u)) {
        if (l >= levelsSkipped) total += size_t(lw) * lh * 4;
        if (lw == 1 && lh == 1) break;
    }
    std::vector<uint8_t> out, current;
    out.reserve(total);
    const uint8_t* level = texture.rgba.data();
    levels = 0;
    for (uint32_t l = 0;; ++l) {
        if (l >= levelsSkipped) {
            out.insert(out.end(), level, level + size_t(w) * h * 4);
            ++levels;
        }
        if (w == 1 && h == 1) break;
        const uint32_t nw = std::max(w / 2, 1u), nh = std::max(h / 2, 1u);
        std::vector<uint8_t> next(size_t(nw) * nh * 4);
        for (uint32_t y = 0; y < nh; ++y) {
            const uint32_t y0 = std::min(2 * y, h - 1), y1 = std::min(2 * y + 1, h - 1);
            for (uint32_t x = 0; x < nw; ++x) {
                const uint32_t x0 = std::min(2 * x, w - 1), x1 = std::min(2 * x + 1, w - 1);
                const uint8_t* p[4] = {level + (size_t(y0) * w + x0) * 4, level + (size_t(y0) * w + x1) * 4,
                                       level + (size_t(y1) * w + x0) * 4, level + (size_t(y1) * w + x1) * 4};
                uint8_t* q = &next[(size_t(y) * nw + x) * 4];
                for (int c = 0; c < 3; ++c)
                    q[c] = encode(0.25f * (decode[p[0][c]] + decode[p[1][c]] + decode[p[2][c]] + decode[p[3][c]]));
                q[3] = uint8_t((p[0][3] + p[1][3] + p[2][3] + p[3][3] + 2) / 4);
            }
        }
        current = std::move(next);
        level = current.data();
        w = nw;
        h = nh;
    }
    return out;
}

GpuMaterials::GpuMaterials(vk::Context& ctx, const Scene& scene) {
    VkPhysicalDeviceProperties props;
    vkGetPhysicalDeviceProperties(ctx.physicalDevice(), &props);
    const uint32_t maxDim = props.limits.maxImageDimension2D;
    {
        Texture white;
        white.image = vk::Image(ctx, {1, 1, VK_FORMAT_R8G8B8A8_SRGB, VK_IMAGE_USAGE_SAMPLED_BIT |
                                      VK_IMAGE_USAGE_TRANSFER_DST_BIT}, "white texture");
        const uint8_t texel[4] = {255, 255, 255, 255};
        vk::uploadImage(ctx, white.image, texel, 4);
        white.sampler = vk::Sampler(ctx, VK_FILTER_NEAREST, VK_SAMPLER_ADDRESS_MODE_REPEAT, VK_SAMPLER_ADDRESS_MODE_REPEAT);
        textures_.push_back(std::move(white));
    }
    for (const vkprt::Texture& t : scene.textures) {
        uint32_t skip = 0;
        while ((std::max(t.width, t.height) >> skip) > maxDim) ++skip;
        uint32_t levels = 0;
        std::vector<uint8_t> chain = srgbMipChain(t, skip, levels);
        Texture g;
        g.image = vk::Image(ctx, {std::max(t.width >> skip, 1u), std::max(t.height >> skip, 1u), VK_FORMAT_R8G8B8A8_SRGB,
                                  VK_IMAGE_USAGE_SAMPLED_BIT | VK_IMAGE_USAGE_TRANSFER_DST_BIT,
                                  VK_IMAGE_ASPECT_COLOR_BIT, levels},
                            "base colour texture");
        vk::uploadImage(ctx, g.image, chain.data(), chain.size());
        g.sampler = vk::Sampler(ctx, VK_FILTER_LINEAR, addressMode(t.wrapS), addressMode(t.wrapT), float(levels - 1));
        textures_.push_back(std::move(g));
    }
    setLayout_ = createMaterialSetLayout(ctx);
    pool_ = vk::createDescriptorPool(ctx, kMaterialBindings, uint32_t(textures_.size()));
    for (const Texture& t : textures_) {
        VkDescriptorSet set = vk::allocateDescriptorSet(ctx, pool_.handle(), setLayout_.handle());
        vk::DescriptorWriter(set)
            .image(MATERIAL_BINDING_BASE_COLOR, VK_DESCRIPTOR_TYPE_COMBINED_IMAGE_SAMPLER, t.image.view(),
                   VK_IMAGE_LAYOUT_SHADER_READ_ONLY_OPTIMAL, t.sampler.handle())
            .update(ctx);
        sets_.push_back(set);
    }
}

namespace {
std::atomic<uint64_t> sceneRevisions{0}; // GpuScene::revision's counter, over all GpuScenes
} // namespace

GpuScene::GpuScene(vk::Context& ctx, const Scene& scene, std::shared_ptr<const GpuMaterials> materials)
    : ctx_(ctx), revision_(++sceneRevisions),
      materials_(materials ? std::move(materials) : std::make_shared<const GpuMaterials>(ctx, scene)) {
    PRT_ASSERT(materials_->textureCount() == scene.textures.size(), "the materials were made for this scene");
    std::vector<glm::vec3> positions, normals;
    std::vector<glm::vec2> uvs;
    std::vector<uint32_t> indices;
    std::vector<uint32_t> colors{gpu::packVertexColor(glm::vec4(1.0f))}; // [0]: white, for meshes without
    struct Range { uint32_t firstIndex, indexCount, firstVertex; bool closed; uint32_t colorFirst, colorStride; };
    std::vector<Range> ranges;
    for (const Mesh& m : scene.meshes) {
        const bool colored = m.colors.size() == m.positions.size() && !m.colors.empty();
        bool alpha = false; // some alpha below 1: two words a vertex, the packed colour and the alpha
        for (const glm::vec4& c : m.colors) alpha = alpha || c.a < 1.0f;
        ranges.push_back({uint32_t(indices.size()), uint32_t(m.indices.size()), uint32_t(positions.size()),
                          !m.doubleSided || m.backSheet || isOutwardClosedSurface(m), colored ? uint32_t(colors.size()) : 0u,
                          colored ? (alpha ? 2u : 1u) : 0u});
        if (colored)
            for (const glm::vec4& c : m.colors) {
                colors.push_back(gpu::packVertexColor(c));
                if (alpha) colors.push_back(std::bit_cast<uint32_t>(std::clamp(c.a, 0.0f, 1.0f)));
            }
        positions.insert(positions.end(), m.positions.begin(), m.positions.end());
        normals.insert(normals.end(), m.normals.begin(), m.normals.end());
        indices.insert(indices.end(), m.indices.begin(), m.indices.end());
        if (m.uvs.size() == m.positions.size()) uvs.insert(uvs.end(), m.uvs.begin(), m.uvs.end());
        else uvs.resize(positions.size(), glm::vec2(0.0f));
    }
    PRT_ASSERT(!indices.empty(), "a loaded scene has triangles");
    positions_ = vk::uploadBuffer(ctx, std::span<const glm::vec3>(positions), VK_BUFFER_USAGE_VERTEX_BUFFER_BIT |
                                  VK_BUFFER_USAGE_STORAGE_BUFFER_BIT, "positions");
    normals_ = vk::uploadBuffer(ctx, std::span<const glm::vec3>(normals), VK_BUFFER_USAGE_VERTEX_BUFFER_BIT |
                                VK_BUFFER_USAGE_STORAGE_BUFFER_BIT, "normals");
    indices_ = vk::uploadBuffer(ctx, std::span<const uint32_t>(indices), VK_BUFFER_USAGE_INDEX_BUFFER_BIT |
                                VK_BUFFER_USAGE_STORAGE_BUFFER_BIT, "indices");
    uvs_ = vk::uploadBuffer(ctx, std::span<const glm::vec2>(uvs), VK_BUFFER_USAGE_VERTEX_BUFFER_BIT, "uvs");
    colors_ = vk::uploadBuffer(ctx, std::span<const uint32_t>(colors), VK_BUFFER_USAGE_STORAGE_BUFFER_BIT, "colors");
    uint32_t objectFirstVertex = 0;
    std::vector<uint32_t> vertexObjects; // per global vertex, its object
    for (uint32_t i = 0; i < scene.objects.size(); ++i) {
        const Range& r = ranges[scene.objects[i].mesh];
        const int texture = scene.meshes[scene.objects[i].mesh].uvs.empty() ? -1 : scene.objects[i].baseColorTexture;
        const Object& object = scene.objects[i];
        const Mesh& mesh = scene.meshes[object.mesh];
        // A cut-out's back faces show through its holes, closed or not: culled only where glTF says single-sided.
        const bool cull = object.alphaMask ? !mesh.doubleSided || mesh.backSheet : r.closed;
        draws_.push_back({r.indexCount, r.firstIndex, r.firstVertex, objectFirstVertex, i, texture,
                          object.worldFromObject, cull, r.colorFirst, r.colorStride,
                          object.alphaMask ? object.alphaCutoff : 0.0f, object.baseColor.a});
        uint32_t n = uint32_t(scene.meshes[scene.objects[i].mesh].positions.size());
        objectFirstVertex += n;
        vertexObjects.insert(vertexObjects.end(), n, i);
        worldFromFrame_.push_back(transfer::frameRotation(scene.objects[i].worldFromObject));
    }
    vertexCount_ = objectFirstVertex;
    std::vector<gpu::ObjectData> objects = objectData(scene, draws_);
    objects_ = vk::uploadBuffer(ctx, std::span<const gpu::ObjectData>(objects), VK_BUFFER_USAGE_STORAGE_BUFFER_BIT,
                                "objects");
    vertexObjects_ = vk::uploadBuffer(ctx, std::span<const uint32_t>(vertexObjects), VK_BUFFER_USAGE_STORAGE_BUFFER_BIT,
                                      "vertex objects");
    setLayout_ = createSceneSetLayout(ctx);
    pool_ = vk::createDescriptorPool(ctx, kSceneBindings, 1);
    set_ = vk::allocateDescriptorSet(ctx, pool_.handle(), setLayout_.handle());
    vk::DescriptorWriter(set_)
        .buffer(SCENE_BINDING_OBJECTS, VK_DESCRIPTOR_TYPE_STORAGE_BUFFER, objects_.handle())
        .buffer(SCENE_BINDING_VERTEX_OBJECTS, VK_DESCRIPTOR_TYPE_STORAGE_BUFFER, vertexObjects_.handle())
        .buffer(SCENE_BINDING_NORMALS, VK_DESCRIPTOR_TYPE_STORAGE_BUFFER, normals_.handle())
        .buffer(SCENE_BINDING_COLORS, VK_DESCRIPTOR_TYPE_STORAGE_BUFFER, colors_.handle())
        .update(ctx);
}

void GpuScene::recordUpdateObjects(VkCommandBuffer cmd, vk::UploadArena& uploads, const Scene& scene) {
    PRT_ASSERT(scene.objects.size() == draws_.size(), "updateObjects keeps the object count");
    revision_ = ++sceneRevisions;
    for (uint32_t i = 0; i < scene.objects.size(); ++i) {
        worldFromFrame_[i] = transfer::frameRotation(scene.objects[i].worldFromObject);
        draws_[i].worldFromObject = scene.objects[i].worldFromObject;
    }
    std::vector<gpu::ObjectData> objects = objectData(scene, draws_);
    VkDeviceSize bytes = objects.size() * sizeof(gpu::ObjectData);
    vk::UploadArena::Slice staged = uploads.stage(objects.data(), bytes);
    // earlier frames' vertex shaders read the table -> the copy overwrites it
    vk::memoryBarrier(cmd, VK_PIPELINE_STAGE_2_VERTEX_SHADER_BIT | VK_PIPELINE_STAGE_2_COMPUTE_SHADER_BIT, 0,
                      VK_PIPELINE_STAGE_2_COPY_BIT, 0);
    VkBufferCopy copy{staged.offset, 0, bytes};
    vkCmdCopyBuffer(cmd, staged.buffer, objects_.handle(), 1, &copy);
    // the copy writes the table -> later frames read it
    vk::memoryBarrier(cmd, VK_PIPELINE_STAGE_2_COPY_BIT, VK_ACCESS_2_TRANSFER_WRITE_BIT,
                      VK_PIPELINE_STAGE_2_VERTEX_SHADER_BIT | VK_PIPELINE_STAGE_2_COMPUTE_SHADER_BIT,
                      VK_ACCESS_2_SHADER_STORAGE_READ_BIT);
}

void GpuScene::updateObjects(const Scene& scene) {
    vk::UploadArena uploads(ctx_, scene.objects.size() * sizeof(gpu::ObjectData), "objects staging");
    ctx_.runOnce([&](VkCommandBuffer cmd) { recordUpdateObjects(cmd, uploads, scene); });
}

// ---- ScenePass ----------------------------------------------------------------------------------------

namespace {
const vk::Binding kShadeBindings[] = {
    {SHADE_BINDING_FRAME, VK_DESCRIPTOR_TYPE_UNIFORM_BUFFER, VK_SHADER_STAGE_VERTEX_BIT | VK_SHADER_STAGE_FRAGMENT_BIT},
    {SHADE_BINDING_PROBE, VK_DESCRIPTOR_TYPE_COMBINED_IMAGE_SAMPLER, VK_SHADER_STAGE_FRAGMENT_BIT},
};
// compute/prt_radiance.comp's own set
const vk::Binding kRadianceBindings[] = {
    {0, VK_DESCRIPTOR_TYPE_STORAGE_BUFFER, VK_SHADER_STAGE_COMPUTE_BIT}, // shown transfer, as fp32
    {1, VK_DESCRIPTOR_TYPE_STORAGE_BUFFER, VK_SHADER_STAGE_COMPUTE_BIT}, // per object lighting
    {2, VK_DESCRIPTOR_TYPE_STORAGE_BUFFER, VK_SHADER_STAGE_COMPUTE_BIT}, // radiance out
    {3, VK_DESCRIPTOR_TYPE_STORAGE_BUFFER, VK_SHADER_STAGE_COMPUTE_BIT}, // shown transfer, as fp16 pairs
    {4, VK_DESCRIPTOR_TYPE_STORAGE_BUFFER, VK_SHADER_STAGE_COMPUTE_BIT}, // per vertex, its group (update chunk)
    {5, VK_DESCRIPTOR_TYPE_STORAGE_BUFFER, VK_SHADER_STAGE_COMPUTE_BIT}, // per group, DISPLAY_FLAG_* bits
    {6, VK_DESCRIPTOR_TYPE_STORAGE_TEXEL_BUFFER, VK_SHADER_STAGE_COMPUTE_BIT}, // shown transfer, RGBA32F texels
    {7, VK_DESCRIPTOR_TYPE_STORAGE_TEXEL_BUFFER, VK_SHADER_STAGE_COMPUTE_BIT}, // per object lighting, texels
    {8, VK_DESCRIPTOR_TYPE_STORAGE_TEXEL_BUFFER, VK_SHADER_STAGE_COMPUTE_BIT}, // shown transfer, RGBA16F texels
    {9, VK_DESCRIPTOR_TYPE_STORAGE_BUFFER, VK_SHADER_STAGE_COMPUTE_BIT}, // a partial pass's ranges (uvec2)
};

// RGBA32F keeps the full range of a sunny probe; RGBA16F (max 65504) where 32-bit texels cannot be filtered.
VkFormat probeFormat(vk::Context& ctx) {
    VkFormatProperties props;
    vkGetPhysicalDeviceFormatProperties(ctx.physicalDevice(), VK_FORMAT_R32G32B32A32_SFLOAT, &props);
    VkFormatFeatureFlags need = VK_FORMAT_FEATURE_SAMPLED_IMAGE_BIT | VK_FORMAT_FEATURE_SAMPLED_IMAGE_FILTER_LINEAR_BIT;
    return (props.optimalTilingFeatures & need) == need ? VK_FORMAT_R32G32B32A32_SFLOAT
                                                          : VK_FORMAT_R16G16B16A16_SFLOAT;
}
} // namespace

namespace {
uint32_t outputMode(VkFormat format) {
    switch (format) {
    case VK_FORMAT_R8G8B8A8_SRGB:
    case VK_FORMAT_B8G8R8A8_SRGB:
    case VK_FORMAT_A8B8G8R8_SRGB_PACK32: return SHADE_OUTPUT_DISPLAY_SRGB_FORMAT;
    case VK_FORMAT_R8G8B8A8_UNORM:
    case VK_FORMAT_B8G8R8A8_UNORM:
    case VK_FORMAT_A8B8G8R8_UNORM_PACK32:
    case VK_FORMAT_A2B10G10R10_UNORM_PACK32:
    case VK_FORMAT_A2R10G10B10_UNORM_PACK32: return SHADE_OUTPUT_DISPLAY_ENCODE;
    default: return SHADE_OUTPUT_HDR;
    }
}
} // namespace

ScenePass::ScenePass(vk::Context& ctx, VkFormat colorFormat)
    : ctx_(ctx), colorFormat_(colorFormat), output_(outputMode(colorFormat)) {
    setLayout_ = vk::createDescriptorSetLayout(ctx, kShadeBindings);
    sceneSetLayout_ = createSceneSetLayout(ctx);
    materialSetLayout_ = createMaterialSetLayout(ctx);
    // SHADE_SET_FRAME, SHADE_SET_SCENE, SHADE_SET_MATERIAL
    VkDescriptorSetLayout sets[] = {setLayout_.handle(), sceneSetLayout_.handle(), materialSetLayout_.handle()};
    layout_ = vk::createPipelineLayout(ctx, sets, sizeof(gpu::DrawPush),
                                       VK_SHADER_STAGE_VERTEX_BIT | VK_SHADER_STAGE_FRAGMENT_BIT);
    radianceSetLayout_ = vk::createDescriptorSetLayout(ctx, kRadianceBindings);
    VkDescriptorSetLayout radianceSets[] = {radianceSetLayout_.handle(), sceneSetLayout_.handle()};
    radianceLayout_ = vk::createPipelineLayout(ctx, radianceSets, sizeof(gpu::RadiancePush), VK_SHADER_STAGE_COMPUTE_BIT);
    const uint32_t zero[4] = {0, 0, 0, 0};
    groups_ = vk::uploadBuffer(ctx, zero, sizeof(zero), VK_BUFFER_USAGE_STORAGE_BUFFER_BIT, "vertex groups");
    groupFlags_ = vk::Buffer(ctx, 16, VK_BUFFER_USAGE_STORAGE_BUFFER_BIT | VK_BUFFER_USAGE_TRANSFER_DST_BIT,
                             vk::MemoryKind::DeviceLocal, "group flags");
    frameBuffer_ = vk::Buffer(ctx, sizeof(gpu::FrameUniforms),
                              VK_BUFFER_USAGE_UNIFORM_BUFFER_BIT | VK_BUFFER_USAGE_TRANSFER_DST_BIT,
                              vk::MemoryKind::DeviceLocal, "frame uniforms");
    setProbe(makeConstantProbe(glm::vec3(1.0f), 8, 4));
}

void ScenePass::setProbe(const Probe& probe) {
    VkFormat format = probeFormat(ctx_);
    size_t texels = size_t(probe.width) * probe.height;
    std::vector<uint8_t> bytes;
    if (format == VK_FORMAT_R32G32B32A32_SFLOAT) {
        std::vector<float> rgba(texels * 4, 1.0f);
        for (size_t i = 0; i < texels; ++i)
            for (int c = 0; c < 3; ++c) rgba[4 * i + c] = probe.rgb[3 * i + c];
        bytes.assign(reinterpret_cast<uint8_t*>(rgba.data()), reinterpret_cast<uint8_t*>(rgba.data() + rgba.size()));
    } else {
        std::vector<uint16_t> rgba(texels * 4, glm::packHalf1x16(1.0f));
        for (size_t i = 0; i < texels; ++i)
            for (int c = 0; c < 3; ++c) rgba[4 * i + c] = glm::packHalf1x16(std::min(probe.rgb[3 * i + c], 65504.0f));
        bytes.assign(reinterpret_cast<uint8_t*>(rgba.data()), reinterpret_cast<uint8_t*>(rgba.data() + rgba.size()));
    }
    auto texture = std::make_shared<ProbeTexture>();
    texture->image = vk::Image(ctx_, {probe.width, probe.height, format,
                                      VK_IMAGE_USAGE_SAMPLED_BIT | VK_IMAGE_USAGE_TRANSFER_DST_BIT},
                               "probe");
    vk::uploadImage(ctx_, texture->image, bytes.data(), bytes.size());
    // Lat-long wraps around in u; the angular map's outside is never looked up.
    VkSamplerAddressMode u = probe.layout == ProbeLayout::LatLong ? VK_SAMPLER_ADDRESS_MODE_REPEAT
                                                                  : VK_SAMPLER_ADDRESS_MODE_CLAMP_TO_EDGE;
    texture->sampler = vk::Sampler(ctx_, VK_FILTER_LINEAR, u, VK_SAMPLER_ADDRESS_MODE_CLAMP_TO_EDGE);
    probeLayout_ = probe.layout;
    ++probesSet_;
    radiance_ = sh::projectProbe(probe, sh::kMaxBands);
    rebind(std::move(texture), bindings_ ? bindings_->lighting : nullptr, bindings_ ? bindings_->radiance : nullptr);
}

void ScenePass::setProbe(const Probe& probe, const sh::ShRgb& radiance) {
    PRT_ASSERT(radiance.bands == sh::kMaxBands, "the given lighting has every band");
    setProbe(probe);
    radiance_ = radiance;
}

void ScenePass::rebind(std::shared_ptr<ProbeTexture> probe, std::shared_ptr<vk::Buffer> lighting,
                       std::shared_ptr<vk::Buffer> radiance) {
    auto b = std::make_shared<Bindings>();
    b->id = ++bindingsMade_;
    b->probe = std::move(probe);
    b->lighting = std::move(lighting);
    b->radiance = std::move(radiance);
    // one pool for both sets: the frame set's bindings and the radiance set's
    std::vector<vk::Binding> all(std::begin(kShadeBindings), std::end(kShadeBindings));
    all.insert(all.end(), std::begin(kRadianceBindings), std::end(kRadianceBindings));
    b->pool = vk::createDescriptorPool(ctx_, all, 2);
    b->set = vk::allocateDescriptorSet(ctx_, b->pool.handle(), setLayout_.handle());
    vk::DescriptorWriter(b->set)
        .buffer(SHADE_BINDING_FRAME, VK_DESCRIPTOR_TYPE_UNIFORM_BUFFER, frameBuffer_.handle())
        .image(SHADE_BINDING_PROBE, VK_DESCRIPTOR_TYPE_COMBINED_IMAGE_SAMPLER, b->probe->image.view(),
               VK_IMAGE_LAYOUT_SHADER_READ_ONLY_OPTIMAL, b->probe->sampler.handle())
        .update(ctx_);
    if (transfer_.buffer && b->lighting && b->radiance) {
        // Storage texel views over at most maxTexelBufferElements texels: whole buffers where they fit
        // (radianceTexels_), else valid views the shader does not read. Both formats of the transfer are bound
        // (views of one buffer); the pipeline reads the one of its precision.
        const VkDeviceSize maxTexels = ctx_.properties().limits.maxTexelBufferElements;
        const VkDeviceSize transferTexel = transfer_.halfPrecision ? 8 : 16;
        auto view = [&](const vk::Buffer& buffer, VkFormat format, VkDeviceSize texel) {
            const VkDeviceSize texels = std::max<VkDeviceSize>(std::min(buffer.size() / texel, maxTexels), 1);
            return vk::createBufferView(ctx_, buffer.handle(), format, 0, texels * texel);
        };
        b->transferView = view(*transfer_.buffer, VK_FORMAT_R32G32B32A32_SFLOAT, 16);
        b->transferHalfView = view(*transfer_.buffer, VK_FORMAT_R16G16B16A16_SFLOAT, 8);
        b->lightingView = view(*b->lighting, VK_FORMAT_R32G32B32A32_SFLOAT, 16);
        VkFormatProperties halfProps{};
        vkGetPhysicalDeviceFormatProperties(ctx_.physicalDevice(), VK_FORMAT_R16G16B16A16_SFLOAT, &halfProps);
        const bool halfTexels = (halfProps.bufferFeatures & VK_FORMAT_FEATURE_STORAGE_TEXEL_BUFFER_BIT) != 0;
        radianceTexels_ = transfer_.buffer->size() / transferTexel <= maxTexels &&
                          b->lighting->size() / 16 <= maxTexels && (!transfer_.halfPrecision || halfTexels);
        b->radianceSet = vk::allocateDescriptorSet(ctx_, b->pool.handle(), radianceSetLayout_.handle());
        vk::DescriptorWriter(b->radianceSet)
            .buffer(0, VK_DESCRIPTOR_TYPE_STORAGE_BUFFER, transfer_.buffer->handle())
            .buffer(1, VK_DESCRIPTOR_TYPE_STORAGE_BUFFER, b->lighting->handle())
            .buffer(2, VK_DESCRIPTOR_TYPE_STORAGE_BUFFER, b->radiance->handle())
            .buffer(3, VK_DESCRIPTOR_TYPE_STORAGE_BUFFER, transfer_.buffer->handle())
            .buffer(4, VK_DESCRIPTOR_TYPE_STORAGE_BUFFER, groups_.handle())
            .buffer(5, VK_DESCRIPTOR_TYPE_STORAGE_BUFFER, groupFlags_.handle())
            .texelBuffer(6, VK_DESCRIPTOR_TYPE_STORAGE_TEXEL_BUFFER, b->transferView.handle())
            .texelBuffer(7, VK_DESCRIPTOR_TYPE_STORAGE_TEXEL_BUFFER, b->lightingView.handle())
            .texelBuffer(8, VK_DESCRIPTOR_TYPE_STORAGE_TEXEL_BUFFER, b->transferHalfView.handle())
            .buffer(9, VK_DESCRIPTOR_TYPE_STORAGE_BUFFER, radianceRanges_->handle())
            .update(ctx_);
    }
    if (bindings_) retire_(std::move(bindings_));
    bindings_ = std::move(b);
}

void ScenePass::setTransfer(const TransferView& transfer) {
    transfer_ = transfer;
    retirePipeline(pipelines_[size_t(Draw::Prt)]);
    retirePipeline(pipelines_[size_t(Draw::PrtTextured)]);
    retirePipeline(pipelines_[size_t(Draw::PrtCutout)]);
    for (vk::Pipeline& p : radiancePipelines_) retirePipeline(p);
    if (!transfer.buffer) {
        rebind(bindings_->probe, bindings_->lighting, nullptr);
        return;
    }
    PRT_ASSERT(transfer.bands >= 1 && transfer.bands <= sh::kMaxBands, "transfer band count out of range");
    PRT_ASSERT(transfer.strideBytes > 0, "a transfer view has its stride");
    const VkDeviceSize vertices = transfer.buffer->size() / transfer.strideBytes;
    // a partial pass's 64-vertex ranges: every vertex's, and as many again for ranges cut short
    const VkDeviceSize ranges = 2 * ((vertices + 63) / 64) + 64;
    if (radianceRanges_) retire_(std::move(radianceRanges_));
    radianceRanges_ = std::make_shared<vk::Buffer>(ctx_, ranges * sizeof(glm::uvec2),
                                                   VK_BUFFER_USAGE_STORAGE_BUFFER_BIT | VK_BUFFER_USAGE_TRANSFER_DST_BIT,
                                                   vk::MemoryKind::DeviceLocal, "radiance ranges");
    auto radiance = std::make_shared<vk::Buffer>(ctx_, std::max<VkDeviceSize>(vertices, 1) * sizeof(glm::vec4),
                                                 VK_BUFFER_USAGE_STORAGE_BUFFER_BIT | VK_BUFFER_USAGE_VERTEX_BUFFER_BIT,
                                                 vk::MemoryKind::DeviceLocal, "vertex radiance");
    rebind(bindings_->probe, bindings_->lighting, std::move(radiance));
}

void ScenePass::retirePipeline(vk::Pipeline& pipeline) {
    if (pipeline) retire_(std::make_shared<vk::Pipeline>(std::move(pipeline)));
}

const vk::Pipeline& ScenePass::pipeline(Draw kind) {
    // The tone curve is a specialization constant (lavapipe would evaluate every curve per fragment otherwise):
    // a new curve makes new pipelines. HDR output has none.
    const uint32_t curve = output_ == SHADE_OUTPUT_HDR ? TONEMAP_CLAMP : curve_;
    if (curve != pipelineCurve_) {
        for (vk::Pipeline& p : pipelines_) retirePipeline(p);
        pipelineCurve_ = curve;
    }
    vk::Pipeline& p = pipelines_[size_t(kind)];
    if (p) return p;
    vk::GraphicsPipelineDesc d;
    d.layout = layout_.handle();
    d.colorFormats = {colorFormat_};
    d.depthFormat = kDepthFormat;
    d.dynamicCulling = kind != Draw::Background;
    switch (kind) {
    case Draw::Unshadowed:
        d.vertexShader = "sh_shade.vert";
        d.fragmentShader = "sh_shade.frag";
        d.specialization = {0u, output_, curve};
        d.vertexBindings = {{0, sizeof(glm::vec3), VK_VERTEX_INPUT_RATE_VERTEX},
                            {1, sizeof(glm::vec3), VK_VERTEX_INPUT_RATE_VERTEX}};
        d.vertexAttributes = {{0, 0, VK_FORMAT_R32G32B32_SFLOAT, 0}, {1, 1, VK_FORMAT_R32G32B32_SFLOAT, 0}};
        break;
    case Draw::Background:
        d.vertexShader = "background.vert";
        d.fragmentShader = "background.frag";
        d.specialization = {0u, output_, curve};
        // Drawn last, at the far plane, where no object is: the depth test rejects the covered pixels before
        // their fragments run (a lat-long lookup and a tone map each).
        d.depthTest = true;
        d.depthCompare = VK_COMPARE_OP_LESS_OR_EQUAL;
        d.depthWrite = false;
        break;
    case Draw::Prt:
    case Draw::PrtTextured:
    case Draw::PrtCutout: {
        const bool textured = kind != Draw::Prt;
        d.vertexShader = textured ? "prt_textured.vert" : "prt_shade.vert";
        d.fragmentShader = textured ? "prt_textured.frag" : "sh_shade.frag";
        d.vertexBindings = {{0, sizeof(glm::vec3), VK_VERTEX_INPUT_RATE_VERTEX},
                            {1, sizeof(glm::vec4), VK_VERTEX_INPUT_RATE_VERTEX}};
        d.vertexAttributes = {{0, 0, VK_FORMAT_R32G32B32_SFLOAT, 0}, {1, 1, VK_FORMAT_R32G32B32A32_SFLOAT, 0}};
        if (textured) {
            d.vertexBindings.push_back({2, sizeof(glm::vec2), VK_VERTEX_INPUT_RATE_VERTEX});
            d.vertexAttributes.push_back({2, 2, VK_FORMAT_R32G32_SFLOAT, 0});
        }
        d.specialization = {uint32_t(transfer_.bands), output_, curve};
        if (textured) d.specialization.push_back(kind == Draw::PrtCutout ? 1u : 0u);
        break;
    }
    }
    p = vk::createGraphicsPipeline(ctx_, d);
    return p;
}

void ScenePass::transferWritten(std::span<const glm::uvec2> ranges) {
    ++transferRevision_;
    if (!dirtyAll_) dirtyRanges_.insert(dirtyRanges_.end(), ranges.begin(), ranges.end());
    if (dirtyRanges_.size() > 65536) { // frames that never shade (the unshadowed display) do not pile them up
        dirtyRanges_.clear();
        dirtyAll_ = true;
    }
}

ScenePass::RadianceWork ScenePass::recordLighting(VkCommandBuffer cmd, vk::UploadArena& uploads,
                                                  const GpuScene& scene) {
    const int n = transfer_.bands * transfer_.bands;
    const size_t objects = scene.worldFromFrame().size();
    VkDeviceSize bytes = VkDeviceSize(objects) * n * 16;
    if (!bindings_->lighting || bindings_->lighting->size() < bytes) {
        auto lighting = std::make_shared<vk::Buffer>(ctx_, bytes, VK_BUFFER_USAGE_STORAGE_BUFFER_BIT |
                                                     VK_BUFFER_USAGE_STORAGE_TEXEL_BUFFER_BIT |
                                                     VK_BUFFER_USAGE_TRANSFER_DST_BIT,
                                                     vk::MemoryKind::DeviceLocal, "object lighting");
        rebind(bindings_->probe, std::move(lighting), bindings_->radiance);
    }
    // Lighting seen from an object's frame: L_frame(s) = L_world(R s), i.e. rotated by R^T (sh_rotation.h), and
    // the world's is the probe's turned by worldFromProbe: together, frame from probe = R^T worldFromProbe.
    std::vector<glm::mat3> frameFromProbe;
    for (const glm::mat3& r : scene.worldFromFrame()) frameFromProbe.push_back(glm::transpose(r) * worldFromProbe_);
    sh::ShRgb lighting(transfer_.bands);
    std::copy(radiance_.c.begin(), radiance_.c.begin() + n, lighting.c.begin());
    lighting = sh::applyWindow(lighting, window_, windowStrength_); // per band: commutes with the rotation
    std::vector<glm::vec3> rotated(objects * n);
    sh::rotateRgbMany(frameFromProbe, transfer_.bands, lighting.c.data(), rotated.data());
    if (shownBands_ > 0 && shownBands_ < transfer_.bands) // the SH order in use, shown: higher bands left out
        for (size_t o = 0; o < objects; ++o)
            for (int i = shownBands_ * shownBands_; i < n; ++i) rotated[o * n + i] = glm::vec3(0.0f);
    const RadianceKey key{bindings_->id, scene.revision(), transferRevision_, radiancePipelineIndex(),
                          scene.vertexCount(), radianceHighlights() ? displayFlags_ : 0u, ambient_};
    const bool sameLighting = rotated == radianceLighting_ && groupFlagValues_ == radianceGroupFlags_;
    if (key == radianceKey_ && sameLighting) return RadianceWork::None;
    // Only the transfer changed, at known vertices: the lighting in the buffer is current, those vertices alone
    // are shaded again.
    RadianceKey onlyTransfer = radianceKey_;
    onlyTransfer.transfer = key.transfer;
    const bool partial = sameLighting && key == onlyTransfer && radianceKey_.bindings != 0 && !dirtyAll_;
    radianceKey_ = key;
    if (partial) return RadianceWork::Partial;
    radianceLighting_ = rotated;
    radianceGroupFlags_ = groupFlagValues_;
    vk::UploadArena::Slice staged = uploads.allocate(bytes);
    glm::vec4* out = static_cast<glm::vec4*>(staged.mapped);
    for (size_t i = 0; i < rotated.size(); ++i) out[i] = glm::vec4(rotated[i], 0.0f);
    // earlier frames' radiance passes read the lighting -> the copy overwrites it
    vk::memoryBarrier(cmd, VK_PIPELINE_STAGE_2_COMPUTE_SHADER_BIT, 0, VK_PIPELINE_STAGE_2_COPY_BIT, 0);
    VkBufferCopy copy{staged.offset, 0, bytes};
    vkCmdCopyBuffer(cmd, staged.buffer, bindings_->lighting->handle(), 1, &copy);
    if (displayFlags_ != 0 && groupCount_ > 0 && groupFlagValues_.size() == groupCount_) {
        vk::UploadArena::Slice flags = uploads.stage(groupFlagValues_.data(), groupFlagValues_.size() * 4);
        VkBufferCopy flagCopy{flags.offset, 0, groupFlagValues_.size() * 4};
        vkCmdCopyBuffer(cmd, flags.buffer, groupFlags_.handle(), 1, &flagCopy);
    }
    // the copies write the lighting (and the group flags) -> this frame's radiance pass reads them (the lighting
    // through its storage texel view)
    vk::memoryBarrier(cmd, VK_PIPELINE_STAGE_2_COPY_BIT, VK_ACCESS_2_TRANSFER_WRITE_BIT,
                      VK_PIPELINE_STAGE_2_COMPUTE_SHADER_BIT, VK_ACCESS_2_SHADER_STORAGE_READ_BIT);
    return RadianceWork::Full;
}

void ScenePass::setVertexGroups(std::span<const uint32_t> vertexGroup, uint32_t groupCount) {
    PRT_ASSERT(groupCount > 0 && !vertexGroup.empty(), "groups need vertices");
    groups_ = vk::uploadBuffer(ctx_, vertexGroup.data(), vertexGroup.size_bytes(), VK_BUFFER_USAGE_STORAGE_BUFFER_BIT,
                               "vertex groups");
    groupFlags_ = vk::Buffer(ctx_, VkDeviceSize(groupCount) * 4,
                             VK_BUFFER_USAGE_STORAGE_BUFFER_BIT | VK_BUFFER_USAGE_TRANSFER_DST_BIT,
                             vk::MemoryKind::DeviceLocal, "group flags");
    groupCount_ = groupCount;
    rebind(bindings_->probe, bindings_->lighting, bindings_->radiance);
}

const char* ScenePass::displayModeLabel(DisplayMode mode) {
    switch (mode) {
    case DisplayMode::Diffuse: return "albedo x transfer";
    case DisplayMode::Transfer: return "transfer alone (grey)";
    case DisplayMode::Unshadowed: return "unshadowed";
    case DisplayMode::Textured: return "transfer x texture";
    }
    return "?";
}

bool ScenePass::radianceHighlights() const {
    return displayFlags_ != 0 && groupCount_ > 0 && !groupFlagValues_.empty();
}

// One pipeline per display mode (albedo, grey, textured), on/off of the ambient fill and of the highlights, and
// texel views or storage buffers.
size_t ScenePass::radiancePipelineIndex() const {
    const uint32_t mode = displayMode_ == DisplayMode::Transfer ? 1u : displayMode_ == DisplayMode::Textured ? 2u : 0u;
    return (radianceTexels_ ? 12 : 0) + mode * 4 + (ambient_ > 0.0f ? 2 : 0) + (radianceHighlights() ? 1 : 0);
}

void ScenePass::recordRadiance(VkCommandBuffer cmd, const GpuScene& scene, bool partial) {
    PRT_ASSERT(bindings_->radianceSet != VK_NULL_HANDLE, "radiance set bound with the transfer");
    PRT_ASSERT(bindings_->radiance->size() >= VkDeviceSize(scene.vertexCount()) * sizeof(glm::vec4),
               "the transfer covers the scene's vertices");
    // earlier frames' vertex fetches read the radiance -> this pass overwrites it
    vk::memoryBarrier(cmd, VK_PIPELINE_STAGE_2_VERTEX_ATTRIBUTE_INPUT_BIT, 0, VK_PIPELINE_STAGE_2_COMPUTE_SHADER_BIT, 0);
    const uint32_t count = scene.vertexCount();
    const bool visualize = radianceHighlights(), ambient = ambient_ > 0.0f;
    vk::Pipeline& pipeline = radiancePipelines_[radiancePipelineIndex()];
    ++radiancePasses_;
    if (!pipeline) {
        const uint32_t spec[] = {uint32_t(transfer_.bands), transfer_.halfPrecision ? 1u : 0u,
                                 uint32_t(displayMode_), ambient ? 1u : 0u, visualize ? 1u : 0u,
                                 radianceTexels_ ? 1u : 0u};
        pipeline = vk::createComputePipeline(ctx_, "prt_radiance.comp", radianceLayout_.handle(), spec);
    }
    vkCmdBindPipeline(cmd, VK_PIPELINE_BIND_POINT_COMPUTE, pipeline.handle());
    VkDescriptorSet sets[] = {bindings_->radianceSet, scene.descriptorSet()};
    vkCmdBindDescriptorSets(cmd, VK_PIPELINE_BIND_POINT_COMPUTE, radianceLayout_.handle(), 0, 2, sets, 0, nullptr);
    std::vector<glm::uvec2> ranges;
    if (partial) { // sorted, overlaps and neighbours merged, clipped to the scene
        std::sort(dirtyRanges_.begin(), dirtyRanges_.end(), [](const glm::uvec2& a, const glm::uvec2& b) { return a.x < b.x; });
        for (const glm::uvec2& r : dirtyRanges_) {
            const uint32_t end = std::min(r.x + r.y, count);
            if (r.x >= end) continue;
            if (!ranges.empty() && r.x <= ranges.back().y) ranges.back().y = std::max(ranges.back().y, end);
            else ranges.emplace_back(r.x, end);
        }
    } else {
        ranges.emplace_back(0u, count);
    }
    dirtyRanges_.clear();
    dirtyAll_ = false;
    // A partial pass: its ranges cut into workgroups of up to 64 vertices, one dispatch for all of them (an
    // update's frame writes chunks scattered over the scene; on lavapipe each dispatch costs ~0.1 ms).
    std::vector<glm::uvec2> groups;
    if (partial)
        for (const glm::uvec2& r : ranges)
            for (uint32_t v = r.x; v < r.y; v += 64) groups.emplace_back(v, std::min(r.y - v, 64u));
    if (partial && groups.size() > 1 && groups.size() * sizeof(glm::uvec2) <= radianceRanges_->size()) {
        // earlier passes read the ranges -> the updates overwrite them
        vk::memoryBarrier(cmd, VK_PIPELINE_STAGE_2_COMPUTE_SHADER_BIT, 0, VK_PIPELINE_STAGE_2_ALL_TRANSFER_BIT, 0);
        const size_t perUpdate = 65536 / sizeof(glm::uvec2); // vkCmdUpdateBuffer's limit
        for (size_t at = 0; at < groups.size(); at += perUpdate) {
            const size_t n = std::min(perUpdate, groups.size() - at);
            vkCmdUpdateBuffer(cmd, radianceRanges_->handle(), at * sizeof(glm::uvec2), n * sizeof(glm::uvec2),
                              groups.data() + at);
        }
        // the updates write the ranges -> the pass reads them
        vk::memoryBarrier(cmd, VK_PIPELINE_STAGE_2_ALL_TRANSFER_BIT, VK_ACCESS_2_TRANSFER_WRITE_BIT,
                          VK_PIPELINE_STAGE_2_COMPUTE_SHADER_BIT, VK_ACCESS_2_SHADER_STORAGE_READ_BIT);
        gpu::RadiancePush push{0, 0, visualize ? displayFlags_ : 0u, ambient_, 1u};
        vkCmdPushConstants(cmd, radianceLayout_.handle(), VK_SHADER_STAGE_COMPUTE_BIT, 0, sizeof(push), &push);
        vkCmdDispatch(cmd, uint32_t(groups.size()), 1, 1);
        ranges.clear();
    }
    for (const glm::uvec2& r : ranges) { // [first, end)
        gpu::RadiancePush push{r.x, r.y - r.x, visualize ? displayFlags_ : 0u, ambient_, 0u};
        vkCmdPushConstants(cmd, radianceLayout_.handle(), VK_SHADER_STAGE_COMPUTE_BIT, 0, sizeof(push), &push);
        vkCmdDispatch(cmd, (r.y - r.x + 63) / 64, 1, 1);
    }
    // the pass writes the radiance -> this frame's vertex fetches read it
    vk::memoryBarrier(cmd, VK_PIPELINE_STAGE_2_COMPUTE_SHADER_BIT, VK_ACCESS_2_SHADER_STORAGE_WRITE_BIT,
                      VK_PIPELINE_STAGE_2_VERTEX_ATTRIBUTE_INPUT_BIT, VK_ACCESS_2_VERTEX_ATTRIBUTE_READ_BIT);
}

namespace {
// Begins dynamic rendering into a colour and a depth attachment (depth cleared to 1, not stored) over the
// whole `extent`, with the viewport and scissor set to it.
void beginColorDepthPass(VkCommandBuffer cmd, VkImageView color, VkImageView depth, VkExtent2D extent,
                         VkAttachmentLoadOp colorLoad) {
    VkRenderingAttachmentInfo colorAttachment{VK_STRUCTURE_TYPE_RENDERING_ATTACHMENT_INFO};
    colorAttachment.imageView = color;
    colorAttachment.imageLayout = VK_IMAGE_LAYOUT_COLOR_ATTACHMENT_OPTIMAL;
    colorAttachment.loadOp = colorLoad;
    colorAttachment.storeOp = VK_ATTACHMENT_STORE_OP_STORE;
    colorAttachment.clearValue.color = {{0.0f, 0.0f, 0.0f, 1.0f}};
    VkRenderingAttachmentInfo depthAttachment{VK_STRUCTURE_TYPE_RENDERING_ATTACHMENT_INFO};
    depthAttachment.imageView = depth;
    depthAttachment.imageLayout = VK_IMAGE_LAYOUT_DEPTH_ATTACHMENT_OPTIMAL;
    depthAttachment.loadOp = VK_ATTACHMENT_LOAD_OP_CLEAR;
    depthAttachment.storeOp = VK_ATTACHMENT_STORE_OP_DONT_CARE;
    depthAttachment.clearValue.depthStencil = {1.0f, 0};
    VkRenderingInfo rendering{VK_STRUCTURE_TYPE_RENDERING_INFO};
    rendering.renderArea = {{0, 0}, extent};
    rendering.layerCount = 1;
    rendering.colorAttachmentCount = 1;
    rendering.pColorAttachments = &colorAttachment;
    rendering.pDepthAttachment = &depthAttachment;
    vkCmdBeginRendering(cmd, &rendering);
    VkViewport viewport{0.0f, 0.0f, float(extent.width), float(extent.height), 0.0f, 1.0f};
    VkRect2D scissor{{0, 0}, extent};
    vkCmdSetViewport(cmd, 0, 1, &viewport);
    vkCmdSetScissor(cmd, 0, 1, &scissor);
}

// Earlier depth tests on `depth` -> a pass that clears it.
void depthForClear(VkCommandBuffer cmd, const vk::Image& depth) {
    vk::imageBarrier(cmd, depth, {VK_IMAGE_LAYOUT_UNDEFINED, VK_IMAGE_LAYOUT_DEPTH_ATTACHMENT_OPTIMAL,
                                  VK_PIPELINE_STAGE_2_LATE_FRAGMENT_TESTS_BIT, 0,
                                  VK_PIPELINE_STAGE_2_EARLY_FRAGMENT_TESTS_BIT |
                                      VK_PIPELINE_STAGE_2_LATE_FRAGMENT_TESTS_BIT,
                                  VK_ACCESS_2_DEPTH_STENCIL_ATTACHMENT_WRITE_BIT |
                                      VK_ACCESS_2_DEPTH_STENCIL_ATTACHMENT_READ_BIT});
}
} // namespace

// The frame's uniforms: the camera, the lighting's turn, the 3-band irradiance the unshadowed mode shades with, the
// background's look and the display's exposure and curve.
gpu::FrameUniforms ScenePass::frameUniforms(const ViewSettings& view) const {
    float aspect = float(view.width) / float(view.height);
    gpu::FrameUniforms frame{};
    frame.clipFromWorld = view.camera.clipFromWorld(aspect);
    frame.worldFromClip = glm::inverse(frame.clipFromWorld);
    frame.probeFromWorld = glm::mat4(glm::transpose(worldFromProbe_));
    sh::ShRgb threeBands(3);
    std::copy(radiance_.c.begin(), radiance_.c.begin() + 9, threeBands.c.begin());
    const glm::mat3 worldFromProbe[] = {worldFromProbe_};
    sh::ShRgb worldThree(3);
    sh::rotateRgbMany(worldFromProbe, 3, threeBands.c.data(), worldThree.c.data());
    sh::ShRgb e = sh::irradiance(worldThree);
    for (int i = 0; i < SHADE_LIGHT_COEFFS; ++i)
        frame.irradiance[i] = glm::vec4(e.c[i] / std::numbers::pi_v<float>, 0.0f);
    frame.probeLayout = static_cast<uint32_t>(probeLayout_);
    frame.backgroundScale = 1.0f;
    frame.exposureScale = std::exp2(exposure_);
    frame.toneCurve = curve_;

    return frame;
}

void ScenePass::record(VkCommandBuffer cmd, vk::UploadArena& uploads, const GpuScene& scene,
                       const ViewSettings& view, const vk::Image& color, const vk::Image& depth,
                       const PassMarker& endPass) {
    const bool prt = transfer_.buffer != nullptr && displayMode_ != DisplayMode::Unshadowed;
    lastRadianceWork_ = prt ? recordLighting(cmd, uploads, scene) : RadianceWork::None;
    if (lastRadianceWork_ != RadianceWork::None) {
        recordRadiance(cmd, scene, lastRadianceWork_ == RadianceWork::Partial);
        if (endPass) endPass(FramePass::Radiance);
    }
    const gpu::FrameUniforms frame = frameUniforms(view);
    // earlier frames' shaders read the uniforms -> this update overwrites them
    vk::memoryBarrier(cmd, VK_PIPELINE_STAGE_2_VERTEX_SHADER_BIT | VK_PIPELINE_STAGE_2_FRAGMENT_SHADER_BIT, 0,
                      VK_PIPELINE_STAGE_2_ALL_TRANSFER_BIT, 0);
    vkCmdUpdateBuffer(cmd, frameBuffer_.handle(), 0, sizeof(frame), &frame);
    // the update writes the uniforms -> this frame's shaders read them
    vk::memoryBarrier(cmd, VK_PIPELINE_STAGE_2_ALL_TRANSFER_BIT, VK_ACCESS_2_TRANSFER_WRITE_BIT,
                      VK_PIPELINE_STAGE_2_VERTEX_SHADER_BIT | VK_PIPELINE_STAGE_2_FRAGMENT_SHADER_BIT,
                      VK_ACCESS_2_UNIFORM_READ_BIT);
    // The cache pays once the background holds still: a frame whose background differs from the last frame's
    // (the camera or the lighting turning) draws it behind the objects, where they leave pixels uncovered,
    // instead of rendering all of it into the cache and copying that (measured: 1.4 -> 0.0 ms of a 640x360
    // frame of the default scene while the lighting turns); the next frame that shows the same renders the cache.
    const BackgroundKey background{frame.worldFromClip, frame.probeFromWorld, probesSet_, frame.exposureScale,
                                   frame.backgroundScale, frame.toneCurve, frame.probeLayout};
    const bool cachedBackground = view.background && (color.desc().usage & VK_IMAGE_USAGE_TRANSFER_DST_BIT) != 0 &&
                                  background == lastBackground_;
    if (view.background) lastBackground_ = background;
    if (cachedBackground) {
        recordBackgroundCache(cmd, background, color, depth);
        // earlier reads of the colour image (copies, tone map) -> the copy of the background overwrites it
        vk::imageBarrier(cmd, color, {VK_IMAGE_LAYOUT_UNDEFINED, VK_IMAGE_LAYOUT_TRANSFER_DST_OPTIMAL,
                                      VK_PIPELINE_STAGE_2_ALL_COMMANDS_BIT, 0, VK_PIPELINE_STAGE_2_COPY_BIT,
                                      VK_ACCESS_2_TRANSFER_WRITE_BIT});
        VkImageCopy region{};
        region.srcSubresource = {VK_IMAGE_ASPECT_COLOR_BIT, 0, 0, 1};
        region.dstSubresource = {VK_IMAGE_ASPECT_COLOR_BIT, 0, 0, 1};
        region.extent = {view.width, view.height, 1};
        vkCmdCopyImage(cmd, backgroundCache_->handle(), VK_IMAGE_LAYOUT_TRANSFER_SRC_OPTIMAL, color.handle(),
                       VK_IMAGE_LAYOUT_TRANSFER_DST_OPTIMAL, 1, &region);
        // the copy writes the background -> the objects draw over it
        vk::imageBarrier(cmd, color, {VK_IMAGE_LAYOUT_TRANSFER_DST_OPTIMAL, VK_IMAGE_LAYOUT_COLOR_ATTACHMENT_OPTIMAL,
                                      VK_PIPELINE_STAGE_2_COPY_BIT, VK_ACCESS_2_TRANSFER_WRITE_BIT,
                                      VK_PIPELINE_STAGE_2_COLOR_ATTACHMENT_OUTPUT_BIT,
                                      VK_ACCESS_2_COLOR_ATTACHMENT_READ_BIT | VK_ACCESS_2_COLOR_ATTACHMENT_WRITE_BIT});
        if (endPass) endPass(FramePass::Background);
    } else {
        // earlier reads of the colour image (copies, tone map) -> this frame overwrites it
        vk::imageBarrier(cmd, color, {VK_IMAGE_LAYOUT_UNDEFINED, VK_IMAGE_LAYOUT_COLOR_ATTACHMENT_OPTIMAL,
                                      VK_PIPELINE_STAGE_2_ALL_COMMANDS_BIT, 0,
                                      VK_PIPELINE_STAGE_2_COLOR_ATTACHMENT_OUTPUT_BIT,
                                      VK_ACCESS_2_COLOR_ATTACHMENT_WRITE_BIT});
    }
    depthForClear(cmd, depth); // the previous frame's depth tests -> this frame's clear

    beginColorDepthPass(cmd, color.view(), depth.view(), {view.width, view.height},
                        cachedBackground ? VK_ATTACHMENT_LOAD_OP_LOAD : VK_ATTACHMENT_LOAD_OP_CLEAR);
    recordDraws(cmd, scene, prt);
    if (view.background && !cachedBackground) {
        vkCmdBindPipeline(cmd, VK_PIPELINE_BIND_POINT_GRAPHICS, pipeline(Draw::Background).handle());
        vkCmdDraw(cmd, 3, 1, 0, 0);
    }
    vkCmdEndRendering(cmd);
    if (endPass) endPass(FramePass::Scene);
}

// The objects' draws, in the current render pass: each with its own ranges of the shared geometry and of the
// per-vertex radiance (or normals), its transform, and back faces culled but for one-sheet double-sided meshes.
void ScenePass::recordDraws(VkCommandBuffer cmd, const GpuScene& scene, bool prt) {
    VkDescriptorSet sets[] = {bindings_->set, scene.descriptorSet()};
    vkCmdBindDescriptorSets(cmd, VK_PIPELINE_BIND_POINT_GRAPHICS, layout_.handle(), 0, 2, sets, 0, nullptr);
    const bool textured = prt && displayMode_ == DisplayMode::Textured;
    VkPipeline bound = pipeline(textured ? Draw::PrtTextured : prt ? Draw::Prt : Draw::Unshadowed).handle();
    vkCmdBindPipeline(cmd, VK_PIPELINE_BIND_POINT_GRAPHICS, bound);
    vkCmdBindIndexBuffer(cmd, scene.indices().handle(), 0, VK_INDEX_TYPE_UINT32);
    VkDescriptorSet boundMaterial = VK_NULL_HANDLE;
    for (const GpuScene::Draw& d : scene.draws()) {
        // Meshes may be shared, transfer is per object: each draw binds its own ranges of both.
        VkBuffer buffers[] = {scene.positions().handle(),
                              prt ? bindings_->radiance->handle() : scene.normals().handle(), scene.uvs().handle()};
        VkDeviceSize offsets[] = {VkDeviceSize(d.meshFirstVertex) * 12,
                                  prt ? VkDeviceSize(d.objectFirstVertex) * sizeof(glm::vec4)
                                      : VkDeviceSize(d.meshFirstVertex) * 12,
                                  VkDeviceSize(d.meshFirstVertex) * sizeof(glm::vec2)};
        vkCmdBindVertexBuffers(cmd, 0, textured ? 3 : 2, buffers, offsets);
        if (textured) { // a cut-out's draws discard fragments (Draw::PrtCutout), the others' do not
            VkPipeline wanted = pipeline(d.alphaCutoff > 0.0f ? Draw::PrtCutout : Draw::PrtTextured).handle();
            if (wanted != bound) vkCmdBindPipeline(cmd, VK_PIPELINE_BIND_POINT_GRAPHICS, bound = wanted);
        }
        if (textured && scene.materials()->set(d.texture) != boundMaterial) {
            boundMaterial = scene.materials()->set(d.texture);
            vkCmdBindDescriptorSets(cmd, VK_PIPELINE_BIND_POINT_GRAPHICS, layout_.handle(), SHADE_SET_MATERIAL, 1,
                                    &boundMaterial, 0, nullptr);
        }
        const gpu::DrawPush push{d.worldFromObject, glm::vec4(d.alphaCutoff, d.alphaFactor, 0.0f, 0.0f)};
        vkCmdPushConstants(cmd, layout_.handle(), VK_SHADER_STAGE_VERTEX_BIT | VK_SHADER_STAGE_FRAGMENT_BIT, 0,
                           sizeof(push), &push);
        // Back faces are culled unless the mesh is double-sided (glTF's doubleSided) and drawn as one sheet,
        // both faces showing the front's radiance; a closed solid's are hidden behind its front faces anyway (and
        // would cost lavapipe their set-up for nothing) unless it is a cut-out. A mirroring transform turns
        // counter-clockwise triangles clockwise on screen.
        vkCmdSetCullMode(cmd, d.cullBackFaces ? VK_CULL_MODE_BACK_BIT : VK_CULL_MODE_NONE);
        vkCmdSetFrontFace(cmd, glm::determinant(glm::mat3(d.worldFromObject)) < 0.0f ? VK_FRONT_FACE_CLOCKWISE
                                                                                      : VK_FRONT_FACE_COUNTER_CLOCKWISE);
        vkCmdDrawIndexed(cmd, d.indexCount, 1, d.firstIndex, 0, d.object);
    }
}

void ScenePass::recordBackgroundCache(VkCommandBuffer cmd, const BackgroundKey& key, const vk::Image& color,
                                      const vk::Image& depth) {
    const vk::ImageDesc& c = color.desc();
    if (!backgroundCache_ || backgroundCache_->desc().width != c.width || backgroundCache_->desc().height != c.height ||
        backgroundCache_->desc().format != c.format) {
        if (backgroundCache_) retire_(std::move(backgroundCache_));
        backgroundCache_ = std::make_shared<vk::Image>(
            ctx_, vk::ImageDesc{c.width, c.height, c.format,
                                VK_IMAGE_USAGE_COLOR_ATTACHMENT_BIT | VK_IMAGE_USAGE_TRANSFER_SRC_BIT},
            "background cache");
        backgroundKey_ = BackgroundKey{};
    }
    if (key == backgroundKey_) return;
    backgroundKey_ = key;
    // earlier frames' copies read the cache -> this render overwrites it
    vk::imageBarrier(cmd, *backgroundCache_, {VK_IMAGE_LAYOUT_UNDEFINED, VK_IMAGE_LAYOUT_COLOR_ATTACHMENT_OPTIMAL,
                                              VK_PIPELINE_STAGE_2_COPY_BIT, 0,
                                              VK_PIPELINE_STAGE_2_COLOR_ATTACHMENT_OUTPUT_BIT,
                                              VK_ACCESS_2_COLOR_ATTACHMENT_WRITE_BIT});
    depthForClear(cmd, depth); // the previous frame's depth tests -> this pass's clear
    beginColorDepthPass(cmd, backgroundCache_->view(), depth.view(), {c.width, c.height},
                        VK_ATTACHMENT_LOAD_OP_DONT_CARE); // the triangle covers every pixel
    VkDescriptorSet sets[] = {bindings_->set};
    vkCmdBindDescriptorSets(cmd, VK_PIPELINE_BIND_POINT_GRAPHICS, layout_.handle(), 0, 1, sets, 0, nullptr);
    vkCmdBindPipeline(cmd, VK_PIPELINE_BIND_POINT_GRAPHICS, pipeline(Draw::Background).handle());
    vkCmdDraw(cmd, 3, 1, 0, 0);
    vkCmdEndRendering(cmd);
    // the render writes the cache -> this and later frames copy from it
    vk::imageBarrier(cmd, *backgroundCache_, {VK_IMAGE_LAYOUT_COLOR_ATTACHMENT_OPTIMAL, VK_IMAGE_LAYOUT_TRANSFER_SRC_OPTIMAL,
                                              VK_PIPELINE_STAGE_2_COLOR_ATTACHMENT_OUTPUT_BIT,
                                              VK_ACCESS_2_COLOR_ATTACHMENT_WRITE_BIT, VK_PIPELINE_STAGE_2_COPY_BIT,
                                              VK_ACCESS_2_TRANSFER_READ_BIT});
}

// ---- ToneMapPass --------------------------------------------------------------------------------------

namespace {
const vk::Binding kToneMapBindings[] = {
    {0, VK_DESCRIPTOR_TYPE_COMBINED_IMAGE_SAMPLER, VK_SHADER_STAGE_COMPUTE_BIT},
    {1, VK_DESCRIPTOR_TYPE_STORAGE_BUFFER, VK_SHADER_STAGE_COMPUTE_BIT},
};
} // namespace

ToneMapPass::ToneMapPass(vk::Context& ctx) : ctx_(ctx) {
    setLayout_ = vk::createDescriptorSetLayout(ctx, kToneMapBindings);
    VkDescriptorSetLayout sets[] = {setLayout_.handle()};
    layout_ = vk::createPipelineLayout(ctx, sets, sizeof(gpu::ToneMapParams), VK_SHADER_STAGE_COMPUTE_BIT);
    pipeline_ = vk::createComputePipeline(ctx, "tonemap.comp", layout_.handle());
    pool_ = vk::createDescriptorPool(ctx, kToneMapBindings, 1);
    set_ = vk::allocateDescriptorSet(ctx, pool_.handle(), setLayout_.handle());
    sampler_ = vk::Sampler(ctx, VK_FILTER_NEAREST, VK_SAMPLER_ADDRESS_MODE_CLAMP_TO_EDGE,
                           VK_SAMPLER_ADDRESS_MODE_CLAMP_TO_EDGE);
}

void ToneMapPass::setTargets(const vk::Image& hdr, const vk::Buffer& pixels) {
    vk::DescriptorWriter(set_)
        .image(0, VK_DESCRIPTOR_TYPE_COMBINED_IMAGE_SAMPLER, hdr.view(), VK_IMAGE_LAYOUT_SHADER_READ_ONLY_OPTIMAL,
               sampler_.handle())
        .buffer(1, VK_DESCRIPTOR_TYPE_STORAGE_BUFFER, pixels.handle())
        .update(ctx_);
    width_ = hdr.desc().width;
    height_ = hdr.desc().height;
}

void ToneMapPass::record(VkCommandBuffer cmd, float exposure, uint32_t curve) {
    PRT_ASSERT(width_ > 0, "ToneMapPass::record before setTargets");
    gpu::ToneMapParams params{width_, height_, std::exp2(exposure), curve};
    vkCmdBindPipeline(cmd, VK_PIPELINE_BIND_POINT_COMPUTE, pipeline_.handle());
    VkDescriptorSet sets[] = {set_};
    vkCmdBindDescriptorSets(cmd, VK_PIPELINE_BIND_POINT_COMPUTE, layout_.handle(), 0, 1, sets, 0, nullptr);
    vkCmdPushConstants(cmd, layout_.handle(), VK_SHADER_STAGE_COMPUTE_BIT, 0, sizeof(params), &params);
    vkCmdDispatch(cmd, (params.width + 7) / 8, (params.height + 7) / 8, 1);
}

// ---- offscreen frame ----------------------------------------------------------------------------------

RenderedFrame renderOffscreen(vk::Context& ctx, const GpuScene& scene, ScenePass& pass, ToneMapPass& toneMap,
                              const ViewSettings& view, float exposure, uint32_t curve) {
    vk::Image color(ctx, {view.width, view.height, kHdrFormat,
                          VK_IMAGE_USAGE_COLOR_ATTACHMENT_BIT | VK_IMAGE_USAGE_SAMPLED_BIT |
                              VK_IMAGE_USAGE_TRANSFER_SRC_BIT},
                    "hdr color");
    vk::Image depth(ctx, {view.width, view.height, kDepthFormat, VK_IMAGE_USAGE_DEPTH_STENCIL_ATTACHMENT_BIT,
                          VK_IMAGE_ASPECT_DEPTH_BIT},
                    "depth");
    size_t pixels = size_t(view.width) * view.height;
    vk::Buffer hdrOut(ctx, pixels * 8, VK_BUFFER_USAGE_TRANSFER_DST_BIT, vk::MemoryKind::Readback, "hdr readback");
    vk::Buffer ldrOut(ctx, pixels * 4, VK_BUFFER_USAGE_STORAGE_BUFFER_BIT, vk::MemoryKind::Readback, "ldr readback");
    vk::UploadArena uploads(ctx, 1 << 16, "frame uploads");
    ctx.runOnce([&](VkCommandBuffer cmd) {
        pass.record(cmd, uploads, scene, view, color, depth);
        // colour writes -> the HDR readback -> the tone map samples the image
        vk::recordColorReadback(cmd, color, hdrOut,
                                {VK_IMAGE_LAYOUT_COLOR_ATTACHMENT_OPTIMAL, VK_PIPELINE_STAGE_2_COLOR_ATTACHMENT_OUTPUT_BIT,
                                 VK_ACCESS_2_COLOR_ATTACHMENT_WRITE_BIT},
                                {VK_IMAGE_LAYOUT_SHADER_READ_ONLY_OPTIMAL, VK_PIPELINE_STAGE_2_COMPUTE_SHADER_BIT,
                                 VK_ACCESS_2_SHADER_SAMPLED_READ_BIT});
        toneMap.record(cmd, color, ldrOut, exposure, curve);
        // the tone map writes the LDR readback -> the host reads it after the wait
        vk::memoryBarrier(cmd, VK_PIPELINE_STAGE_2_COMPUTE_SHADER_BIT, VK_ACCESS_2_SHADER_STORAGE_WRITE_BIT,
                          VK_PIPELINE_STAGE_2_HOST_BIT, VK_ACCESS_2_HOST_READ_BIT);
    });
    hdrOut.invalidate();
    ldrOut.invalidate();

    RenderedFrame out;
    out.hdr.width = view.width;
    out.hdr.height = view.height;
    out.hdr.rgba.resize(pixels * 4);
    const uint16_t* halves = static_cast<const uint16_t*>(hdrOut.mapped());
    for (size_t i = 0; i < pixels * 4; ++i) out.hdr.rgba[i] = glm::unpackHalf1x16(halves[i]);
    const uint8_t* bytes = static_cast<const uint8_t*>(ldrOut.mapped());
    out.rgba8.assign(bytes, bytes + pixels * 4);
    return out;
}

} // namespace vkprt
