// src/render/renderer.h: drawing a Scene with diffuse SH lighting and the probe as background into an HDR
// colour image, and the compute tone map to 8-bit sRGB. The viewer and the headless CLI share these passes;
// they differ only in where the image goes (a swapchain or a file).
//  - GpuScene owns geometry and per-object data on the GPU; ScenePass owns pipelines, the probe texture and
//    the lighting; ToneMapPass turns an HDR image into packed RGBA8 pixels.
//  - record() calls only record: the caller submits and waits on the returned ticket.
#pragma once

#include <cstdint>
#include <functional>
#include <memory>
#include <span>
#include <vector>

#include "math/sh.h"
#include "math/sh_projection.h"
#include "scene/probe_projection.h"
#include "render/camera.h"
#include "schedule/frame_pass.h"
#include "image/image_io.h"
#include "scene/probe.h"
#include "scene/scene.h"
#include "shared/frame_types.h"
#include "shared/tonemap_types.h"
#include "vk/pipeline.h"
#include "vk/resources.h"

namespace vkprt {

// The layout of descriptor set SHADE_SET_SCENE (the object table), shared by every GpuScene and pipeline.
vk::DescriptorSetLayout createSceneSetLayout(vk::Context& ctx);
// The layout of descriptor set SHADE_SET_MATERIAL (one base-colour texture), shared by GpuMaterials and pipelines.
vk::DescriptorSetLayout createMaterialSetLayout(vk::Context& ctx);

// The scene's base-colour textures on the GPU: sRGB RGBA8 with a full mip chain made on the CPU (box filter in
// linear light; levels above the device's maxImageDimension2D left out), the glTF wrap modes, trilinear
// filtering, and a 1x1 white texture for objects without one. Uploaded once: a GpuScene rebuilt for a
// deformation keeps the same GpuMaterials.
class GpuMaterials {
public:
    GpuMaterials(vk::Context& ctx, const Scene& scene);
    // The SHADE_SET_MATERIAL set of Scene::textures[texture], or of the white texture for -1.
    VkDescriptorSet set(int texture) const { return sets_[size_t(texture + 1)]; }
    size_t textureCount() const { return sets_.size() - 1; }

private:
    struct Texture {
        vk::Image image;
        vk::Sampler sampler;
    };
    std::vector<Texture> textures_; // [0] white, then Scene::textures
    vk::DescriptorSetLayout setLayout_;
    vk::DescriptorPool pool_;
    std::vector<VkDescriptorSet> sets_;
};

// The mip chain of a texture as uploadImage takes it (level after level), from `levelsSkipped` levels down:
// each level is the 2x2 box (a clamped 2x1 / 1x2 at odd edges) of the one above, averaged in linear light.
std::vector<uint8_t> srgbMipChain(const Texture& texture, uint32_t levelsSkipped, uint32_t& levels);

class GpuScene {
public:
    // `materials`: the textures to draw with (a rebuilt scene passes its predecessor's); null uploads them.
    GpuScene(vk::Context& ctx, const Scene& scene, std::shared_ptr<const GpuMaterials> materials = nullptr);
    // Rewrites transforms and colours in place (object count and meshes must be unchanged), ordered after
    // the frames already submitted that read them: recorded into a frame's commands, or submitted and waited.
    void recordUpdateObjects(VkCommandBuffer cmd, vk::UploadArena& uploads, const Scene& scene);
    void updateObjects(const Scene& scene);
    VkDescriptorSet descriptorSet() const { return set_; } // SHADE_SET_SCENE
    // Per object, the rotation from its frame to world (transfer::frameRotation), for rotating lighting.
    const std::vector<glm::mat3>& worldFromFrame() const { return worldFromFrame_; }

    struct Draw {
        uint32_t indexCount;
        uint32_t firstIndex;        // into indices(); indices are mesh-local
        uint32_t meshFirstVertex;   // into positions() and normals()
        uint32_t objectFirstVertex; // global vertex numbering of the bake (transfer::Inputs)
        uint32_t object;            // becomes gl_InstanceIndex
        int texture;                // Scene::textures index of its base colour, or -1
        glm::mat4 worldFromObject;  // as in the object table (gpu::DrawPush)
        bool cullBackFaces;         // but for a double-sided mesh drawn as one sheet (not split by
                                    // LoadOptions::doubleSidedSheets, not a closed solid without a cut-out, whose
                                    // back faces show through its holes): glTF's doubleSided false
        uint32_t colorFirstVertex;  // its mesh's vertex colours (gpu::ObjectData::colorFirstVertex) ...
        uint32_t colorStride;       // ... 1, or 0 without COLOR_0
        float alphaCutoff;          // Object::alphaCutoff for a cut-out (alphaMode MASK), else 0: nothing is cut
        float alphaFactor;          // baseColorFactor's alpha
    };
    const std::vector<Draw>& draws() const { return draws_; }
    const vk::Buffer& positions() const { return positions_; }
    const vk::Buffer& normals() const { return normals_; }
    const vk::Buffer& uvs() const { return uvs_; } // vec2 per position, (0, 0) where a mesh has none
    const std::shared_ptr<const GpuMaterials>& materials() const { return materials_; }
    const vk::Buffer& indices() const { return indices_; }
    const vk::Buffer& objects() const { return objects_; }
    uint32_t vertexCount() const { return vertexCount_; } // in the bake's global numbering
    // Names what the GPU copy holds: a new value from one counter for all GpuScenes at construction and at
    // each update of the objects, so that equal revisions mean equal contents.
    uint64_t revision() const { return revision_; }

private:
    vk::Context& ctx_;
    uint64_t revision_ = 0;
    vk::Buffer positions_, normals_, indices_, objects_, uvs_;
    vk::Buffer colors_; // SCENE_BINDING_COLORS: one uint per vertex of the meshes with COLOR_0, white at [0]
    std::shared_ptr<const GpuMaterials> materials_;
    vk::Buffer vertexObjects_; // SCENE_BINDING_VERTEX_OBJECTS
    uint32_t vertexCount_ = 0;
    vk::DescriptorSetLayout setLayout_;
    vk::DescriptorPool pool_;
    VkDescriptorSet set_ = VK_NULL_HANDLE;
    std::vector<Draw> draws_;
    std::vector<glm::mat3> worldFromFrame_;
};

// Where the shading pass finds precomputed transfer: a buffer of per-vertex records (the bake's shown
// transfer, transfer::coefficientStride(bands) coefficients each, fp32 or fp16), in the bake's vertex order,
// made with VK_BUFFER_USAGE_STORAGE_BUFFER_BIT, VK_BUFFER_USAGE_STORAGE_TEXEL_BUFFER_BIT (the radiance pass reads
// it as RGBA texels) and VK_BUFFER_USAGE_UNIFORM_TEXEL_BUFFER_BIT (the convergence filter's reads).
struct TransferView {
    const vk::Buffer* buffer = nullptr; // null: unshadowed irradiance instead
    int bands = 0;
    bool halfPrecision = false;
    uint32_t strideBytes = 0;
};

struct ViewSettings {
    uint32_t width = 1280;
    uint32_t height = 720;
    Camera camera;
    bool background = true; // show the probe behind the scene
};

constexpr VkFormat kHdrFormat = VK_FORMAT_R16G16B16A16_SFLOAT;
constexpr VkFormat kDepthFormat = VK_FORMAT_D32_SFLOAT;

class ScenePass {
public:
    // `colorFormat`: kHdrFormat (linear radiance, for files and the tone map pass), or an 8-bit display
    // format: the fragment shaders then apply the exposure and tone curve (setToneMap) themselves and an
    // _SRGB format encodes (a _UNORM one is encoded by the shader), which saves lavapipe a whole pass.
    explicit ScenePass(vk::Context& ctx, VkFormat colorFormat = kHdrFormat);
    VkFormat colorFormat() const { return colorFormat_; }
    void setToneMap(float exposure, uint32_t curve) {
        exposure_ = exposure;
        curve_ = curve;
    }
    // Where replaced resources (the old probe texture, bindings, lighting buffer) go while recorded frames
    // may still use them: a Scheduler's retire. By default they are destroyed at once, which is right only
    // when no recorded frame of this pass is pending.
    void setRetire(std::function<void(std::shared_ptr<void>)> retire) { retire_ = std::move(retire); }
    // Uploads the probe as the background texture (waiting for that upload only) and projects it to SH (8
    // bands): the unshadowed mode uses its 3-band irradiance, the transfer mode as many bands as the transfer has.
    void setProbe(const Probe& probe);
    // The same with the lighting's SH given (kMaxBands bands, probe axes) instead of projected from the
    // texels: an analytic light (sh::projectSunSky) whose image is only the background.
    void setProbe(const Probe& probe, const sh::ShRgb& radiance);
    const sh::ShRgb& radiance() const { return radiance_; } // 8-band SH of the current probe, in probe axes
    // Turns the lighting (probe and background together) by `worldFromProbe`: a world direction d sees the
    // probe's radiance from direction transpose(worldFromProbe) * d. Identity by default.
    void setLightingRotation(const glm::mat3& worldFromProbe) { worldFromProbe_ = worldFromProbe; }
    const glm::mat3& lightingRotation() const { return worldFromProbe_; }
    // Shades with precomputed transfer from now on (or unshadowed again with an empty view).
    void setTransfer(const TransferView& transfer);
    // What the objects show (the thesis's Figure 7): Diffuse, albedo x sum L_i T_i, the albedo one colour per
    // object (ObjectData::baseColor); Transfer, sum L_i T_i alone (grey: the shadows only); Unshadowed, albedo x
    // the probe's 3-band irradiance (no transfer); Textured, sum L_i T_i x baseColorFactor x the base-colour
    // texture, per fragment (objects without a texture look as in Diffuse).
    enum class DisplayMode : uint32_t {
        Diffuse = DISPLAY_MODE_DIFFUSE,
        Transfer = DISPLAY_MODE_TRANSFER,
        Unshadowed = DISPLAY_MODE_UNSHADOWED,
        Textured = DISPLAY_MODE_TEXTURED
    };
    static constexpr uint32_t kDisplayModes = DISPLAY_MODE_COUNT;
    static const char* displayModeLabel(DisplayMode mode); // as the viewer's panel names it
    void setDisplayMode(DisplayMode mode) { displayMode_ = mode; }
    DisplayMode displayMode() const { return displayMode_; }
    // Highlighting by vertex group (a Session: its update chunks): each vertex's group, once, then per frame
    // each group's DISPLAY_FLAG_* bits (frame_types.h), shown when setDisplayFlags has them on.
    void setVertexGroups(std::span<const uint32_t> vertexGroup, uint32_t groupCount);
    void setGroupFlags(std::vector<uint32_t> flags) { groupFlagValues_ = std::move(flags); }
    void setDisplayFlags(uint32_t flags) { displayFlags_ = flags; }
    // Adds `strength` x the unshadowed diffuse term (albedo x the lighting's first 3 bands convolved with the
    // clamped cosine, no visibility) to the shadowed one in the transfer modes: an ambient fill that lifts the
    // shadows. 0 (the default) leaves it out.
    void setAmbient(float strength) { ambient_ = strength; }
    float ambient() const { return ambient_; }
    // Shade with the lighting's bands 0 .. bands-1 only (0: all the transfer has): what each SH order adds.
    void setShownBands(int bands) { shownBands_ = bands; }
    int shownBands() const { return shownBands_; }
    uint32_t displayFlags() const { return displayFlags_; }
    // Deringing of the lighting the transfer is shaded with (sh::applyWindow); none by default.
    void setLightingWindow(sh::Window window, double strength) {
        window_ = window;
        windowStrength_ = strength;
    }

    // Records: uniforms and lighting updates (staged in `uploads`), then (color: UNDEFINED ->
    // COLOR_ATTACHMENT) background and objects, leaving `color` in COLOR_ATTACHMENT_OPTIMAL after the colour
    // writes. Every update is ordered after the frames recorded before. When `color` allows TRANSFER_DST the
    // background is rendered into a cached image when what it shows (camera, lighting turn, probe, exposure,
    // curve, size) is what the last frame showed, and copied in while it stays so (a frame loop); a frame whose
    // background changed, and a one-off frame, draw it behind the objects instead.
    // `endPass`, when given, ends FramePass::Radiance (in the transfer modes), Background (when the cached
    // background is copied in) and Scene.
    // The radiance pass runs only in the frames where what it computes may differ from the last frame's: a
    // change of the lighting (its turn, the objects' rotations, the bands shown, the window), of the transfer
    // (setTransfer, or transferWritten), of the scene's objects (GpuScene::revision), of the display mode,
    // ambient fill or highlights, or of the bindings. An idle frame then only draws (see the README: on
    // lavapipe that pass was a tenth of the idle frame).
    void record(VkCommandBuffer cmd, vk::UploadArena& uploads, const GpuScene& scene, const ViewSettings& view,
                const vk::Image& color, const vk::Image& depth, const PassMarker& endPass = {});
    // The commands recorded since the last record() write into the transfer buffer (TransferView::buffer):
    // the next record() computes the radiance again. Whoever writes it outside setTransfer must say so.
    void transferWritten() {
        ++transferRevision_;
        dirtyAll_ = true;
    }
    // ... and wrote only the vertices of `ranges` (first, count): when nothing else changed, the next record()
    // computes the radiance of those vertices alone (an update's frame changes a few chunks of a large scene).
    void transferWritten(std::span<const glm::uvec2> ranges);
    uint64_t radiancePasses() const { return radiancePasses_; } // recorded so far (tests)
    enum class RadianceWork { None, Partial, Full }; // what the radiance pass must compute in a frame
    RadianceWork lastRadianceWork() const { return lastRadianceWork_; } // in the last record()

private:
    struct ProbeTexture {
        vk::Image image;
        vk::Sampler sampler;
    };
    // The pass's descriptor sets and what they point at; replaced as a whole when the probe, the lighting
    // buffer or the transfer changes, the old ones retired.
    struct Bindings {
        vk::DescriptorPool pool;
        uint64_t id = 0;                               // ScenePass::bindingsMade_ when made
        VkDescriptorSet set = VK_NULL_HANDLE;          // SHADE_SET_FRAME
        VkDescriptorSet radianceSet = VK_NULL_HANDLE;  // prt_radiance.comp's set 0 (with transfer and lighting)
        std::shared_ptr<ProbeTexture> probe;
        std::shared_ptr<vk::Buffer> lighting; // per object, bands^2 vec4: the lighting in the object's frame
        std::shared_ptr<vk::Buffer> radiance; // per vertex (global numbering), vec4: this frame's shading
        vk::BufferView transferView, transferHalfView, lightingView; // storage texel views (RGBA32F, RGBA16F)
    };
    void rebind(std::shared_ptr<ProbeTexture> probe, std::shared_ptr<vk::Buffer> lighting,
                std::shared_ptr<vk::Buffer> radiance);
    // Uploads the lighting in each object's frame (and the group flags) and returns true, or returns false and
    // records nothing when the radiance the last recorded pass computed is still current (RadianceKey).
    RadianceWork recordLighting(VkCommandBuffer cmd, vk::UploadArena& uploads, const GpuScene& scene);
    struct BackgroundKey {
        glm::mat4 worldFromClip{0.0f}, probeFromWorld{0.0f};
        uint64_t probe = 0; // probesSet_ when its probe was set (0: none)
        float exposureScale = 0.0f, backgroundScale = 0.0f;
        uint32_t toneCurve = 0, probeLayout = 0;
        bool operator==(const BackgroundKey&) const = default;
    };
    void recordBackgroundCache(VkCommandBuffer cmd, const BackgroundKey& key, const vk::Image& color,
                               const vk::Image& depth);
    // Every vertex, or only dirtyRanges_ (merged and sorted first).
    void recordRadiance(VkCommandBuffer cmd, const GpuScene& scene, bool partial);
    gpu::FrameUniforms frameUniforms(const ViewSettings& view) const;
    void recordDraws(VkCommandBuffer cmd, const GpuScene& scene, bool prt);
    bool radianceHighlights() const;
    size_t radiancePipelineIndex() const;
    // What the radiance buffer was last computed from (besides the lighting and the group flags, kept apart).
    struct RadianceKey {
        uint64_t bindings = 0, scene = 0, transfer = 0;
        size_t pipeline = 0;
        uint32_t vertexCount = 0, visualize = 0;
        float ambient = 0.0f;
        bool operator==(const RadianceKey&) const = default;
    };
    // The graphics pipelines, made when first used for the current transfer's bands, output and tone curve.
    // PrtCutout: PrtTextured for cut-outs (alphaMode MASK), with the fragment shader's discard; kept apart so that
    // the other objects' fragments keep their early depth test.
    enum class Draw { Unshadowed, Background, Prt, PrtTextured, PrtCutout };
    const vk::Pipeline& pipeline(Draw kind);
    void retirePipeline(vk::Pipeline& pipeline); // to retire_, leaving `pipeline` empty

    vk::Context& ctx_;
    VkFormat colorFormat_;
    uint32_t output_ = SHADE_OUTPUT_HDR;
    float exposure_ = 0.0f;
    uint32_t curve_ = TONEMAP_CLAMP;
    vk::DescriptorSetLayout setLayout_, sceneSetLayout_, radianceSetLayout_, materialSetLayout_;
    vk::PipelineLayout layout_, radianceLayout_;
    vk::Pipeline pipelines_[5];          // by Draw
    uint32_t pipelineCurve_ = TONEMAP_CLAMP; // the tone curve pipelines_ were made for
    vk::Pipeline radiancePipelines_[24]; // made when first used: recordRadiance's variants
    bool radianceTexels_ = true;         // its reads go through the texel views (they cover the buffers)
    float ambient_ = 0.0f;
    TransferView transfer_;
    sh::Window window_ = sh::Window::None;
    double windowStrength_ = 1.0;
    std::function<void(std::shared_ptr<void>)> retire_ = [](std::shared_ptr<void>) {};
    std::shared_ptr<Bindings> bindings_;
    std::shared_ptr<vk::Image> backgroundCache_; // TRANSFER_SRC_OPTIMAL between frames
    DisplayMode displayMode_ = DisplayMode::Diffuse;
    vk::Buffer groups_, groupFlags_;
    std::shared_ptr<vk::Buffer> radianceRanges_; // a partial radiance pass's ranges (binding 9), made with the transfer
    uint32_t groupCount_ = 0, displayFlags_ = 0;
    int shownBands_ = 0;
    std::vector<uint32_t> groupFlagValues_;
    BackgroundKey backgroundKey_;  // what the background cache holds
    BackgroundKey lastBackground_; // what the last frame with a background showed
    uint64_t probesSet_ = 0;
    uint64_t bindingsMade_ = 0, transferRevision_ = 0, radiancePasses_ = 0;
    RadianceKey radianceKey_;                  // what the radiance buffer holds (bindings 0: nothing yet)
    std::vector<glm::uvec2> dirtyRanges_;      // the transfer written since, where only that is known
    bool dirtyAll_ = false;                    // ... or written anywhere
    RadianceWork lastRadianceWork_ = RadianceWork::None;
    std::vector<glm::vec3> radianceLighting_;  // ... with the lighting it was computed with
    std::vector<uint32_t> radianceGroupFlags_; // ... and the group flags
    vk::Buffer frameBuffer_;
    ProbeLayout probeLayout_ = ProbeLayout::LatLong;
    sh::ShRgb radiance_{8};
    glm::mat3 worldFromProbe_{1.0f};
};

class ToneMapPass {
public:
    explicit ToneMapPass(vk::Context& ctx);
    // Points the pass at `hdr` and `pixels` (a frame loop does it once: the descriptor set must not change
    // while recorded frames use it).
    void setTargets(const vk::Image& hdr, const vk::Buffer& pixels);
    // Records the tone map of the target image (in SHADER_READ_ONLY_OPTIMAL) into the target pixels
    // (width*height uint32 RGBA8).
    void record(VkCommandBuffer cmd, float exposure, uint32_t curve);
    // Both, for one-off frames.
    void record(VkCommandBuffer cmd, const vk::Image& hdr, const vk::Buffer& pixels, float exposure, uint32_t curve) {
        setTargets(hdr, pixels);
        record(cmd, exposure, curve);
    }

private:
    vk::Context& ctx_;
    vk::DescriptorSetLayout setLayout_;
    vk::PipelineLayout layout_;
    vk::Pipeline pipeline_;
    vk::DescriptorPool pool_;
    VkDescriptorSet set_ = VK_NULL_HANDLE;
    vk::Sampler sampler_;
    uint32_t width_ = 0, height_ = 0;
};

struct RenderedFrame {
    ImageRgba32f hdr;           // linear radiance, row 0 = top
    std::vector<uint8_t> rgba8; // tone-mapped sRGB, row 0 = top
};

// Renders one frame offscreen (no window, no swapchain) and reads back both the HDR and the 8-bit image.
RenderedFrame renderOffscreen(vk::Context& ctx, const GpuScene& scene, ScenePass& pass, ToneMapPass& toneMap,
                              const ViewSettings& view, float exposure, uint32_t curve);

} // namespace vkprt
