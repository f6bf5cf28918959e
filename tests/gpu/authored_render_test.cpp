// tests/gpu/authored_render_test.cpp: glTF features as authored, rendered on the device from generated files:
// vertex colours multiply the base colour in every display mode; a single-sided surface seen from behind is
// culled while a double-sided one shows its back sheet, lit and shadowed as its own side.
#include "gpu_fixture.h"

#include <unistd.h>

#include <cmath>
#include <filesystem>
#include <fstream>

#include "gltf_builder.h"
#include "render/renderer.h"
#include "transfer/bake.h"

using namespace vkprt;
using vkprt::test::GltfBuilder;
using vkprt::test::GpuTest;
namespace fs = std::filesystem;

namespace {

Scene loadWritten(const std::string& name, const std::string& text, const LoadOptions& options = {}) {
    const fs::path& dir = vkprt::test::scratchDir("vkprt_authored_gpu_");
    fs::path path = dir / (name + ".gltf");
    std::ofstream(path, std::ios::binary) << text;
    Result<Scene> s = loadScene(path.string(), options);
    if (!s) throw std::runtime_error(s.error().message);
    return std::move(s.value());
}

// A 2 x 2 quad in the xy plane facing +z, 3 x 3 vertices (so a colour can change across it), with `colors` as its
// COLOR_0 (none when empty), baseColorFactor `factor` and `doubleSided`.
// `faceUp`: the node turns it to face +y.
std::string quadFile(const std::vector<glm::vec4>& colors, glm::vec4 factor, bool doubleSided = false,
                     bool faceUp = false) {
    std::vector<glm::vec3> p;
    std::vector<glm::vec2> uv;
    for (int y = 0; y < 3; ++y)
        for (int x = 0; x < 3; ++x) {
            p.push_back(glm::vec3(x - 1.0f, y - 1.0f, 0.0f));
            uv.push_back(glm::vec2(x * 0.5f, 1.0f - y * 0.5f));
        }
    std::vector<uint16_t> idx;
    for (int y = 0; y < 2; ++y)
        for (int x = 0; x < 2; ++x) {
            const uint16_t a = uint16_t(y * 3 + x), b = uint16_t(a + 1), c = uint16_t(a + 3), d = uint16_t(a + 4);
            idx.insert(idx.end(), {a, b, c, c, b, d});
        }
    GltfBuilder b;
    const int pos = b.positions(p), ind = b.indices(idx);
    std::string attributes = "\"POSITION\":" + std::to_string(pos);
    if (!colors.empty()) attributes += ",\"COLOR_0\":" + std::to_string(b.colors(colors));
    char material[256];
    std::snprintf(material, sizeof material,
                  "{\"pbrMetallicRoughness\":{\"baseColorFactor\":[%g,%g,%g,%g]},\"doubleSided\":%s}", factor.r,
                  factor.g, factor.b, factor.a, doubleSided ? "true" : "false");
    return b.json("\"meshes\":[{\"primitives\":[{\"attributes\":{" + attributes + "},\"indices\":" +
                  std::to_string(ind) + ",\"material\":0}]}],\"materials\":[" + material +
                  "],\"nodes\":[{\"mesh\":0,\"name\":\"Quad\"" +
                  (faceUp ? ",\"rotation\":[-0.70710678,0,0,0.70710678]" : "") +
                  "}],\"scenes\":[{\"nodes\":[0]}],\"scene\":0");
}

// Renders `scene` baked on the device (64 samples, 3 bands) in `mode` under a sky brighter above, from `eye`
// looking at the origin, without background.
struct Rendered {
    RenderedFrame frame;
    ViewSettings view;
    glm::vec3 at(glm::vec3 world) const {
        glm::vec4 c = view.camera.clipFromWorld(1.0f) * glm::vec4(world, 1.0f);
        glm::vec2 ndc = glm::vec2(c) / c.w;
        uint32_t x = uint32_t((ndc.x * 0.5f + 0.5f) * view.width), y = uint32_t((ndc.y * 0.5f + 0.5f) * view.height);
        const float* px = &frame.hdr.rgba[4 * (size_t(y) * view.width + x)];
        return glm::vec3(px[0], px[1], px[2]);
    }
};

Rendered render(vk::Context& ctx, const Scene& scene, ScenePass::DisplayMode mode, glm::vec3 eye,
               glm::vec3 up = glm::vec3(0, 1, 0)) {
    transfer::BakeRequest request;
    request.settings = {64, 3, 1, false};
    Result<transfer::Baked> baked = transfer::bakeScene(&ctx, scene, request);
    if (!baked) throw std::runtime_error(baked.error().message);
    GpuScene gpuScene(ctx, scene);
    ScenePass pass(ctx);
    Probe sky = makeConstantProbe(glm::vec3(1.0f), 128, 64);
    for (uint32_t y = 0; y < sky.height; ++y)
        for (uint32_t x = 0; x < sky.width; ++x)
            for (int c = 0; c < 3; ++c)
                sky.rgb[3 * (size_t(y) * sky.width + x) + c] = 1.5f + std::cos((y + 0.5f) / sky.height * 3.14159265f);
    pass.setProbe(sky);
    pass.setTransfer({&baked->pass->shownTransfer(), 3, false, baked->pass->shownStrideBytes()});
    pass.setDisplayMode(mode);
    ToneMapPass toneMap(ctx);
    Rendered r;
    r.view.width = r.view.height = 48;
    r.view.camera.eye = eye;
    r.view.camera.target = glm::vec3(0.0f);
    r.view.camera.up = up;
    r.view.camera.nearPlane = 0.1f;
    r.view.camera.farPlane = 20.0f;
    r.view.background = false;
    r.frame = renderOffscreen(ctx, gpuScene, pass, toneMap, r.view, 0.0f, TONEMAP_CLAMP);
    return r;
}

const ScenePass::DisplayMode kColourModes[] = {ScenePass::DisplayMode::Diffuse, ScenePass::DisplayMode::Unshadowed,
                                               ScenePass::DisplayMode::Textured};

} // namespace

// A uniform COLOR_0 looks exactly like the same colour given as baseColorFactor, in every mode that shows colour
// (to within the 10-bit packing of vertex colours and the half-float image); a COLOR_0 that runs from red (left) to blue (right) shows red
// on the left and blue on the right.
TEST_F(GpuTest, VertexColoursMultiplyTheBaseColour) {
    vk::Context& ctx = context();
    const glm::vec4 colour(0.2f, 0.5f, 0.9f, 1.0f);
    Scene withColors = loadWritten("uniform_color", quadFile(std::vector<glm::vec4>(9, colour), glm::vec4(1.0f)));
    Scene withFactor = loadWritten("factor", quadFile({}, colour));
    ASSERT_EQ(withColors.meshes[0].colors.size(), 9u);
    ASSERT_TRUE(withFactor.meshes[0].colors.empty());
    const glm::vec3 eye(0.0f, 0.0f, 3.0f);
    for (ScenePass::DisplayMode mode : kColourModes) {
        Rendered a = render(ctx, withColors, mode, eye), b = render(ctx, withFactor, mode, eye);
        size_t lit = 0;
        for (size_t i = 0; i < a.frame.hdr.rgba.size(); ++i) {
            const float x = a.frame.hdr.rgba[i], y = b.frame.hdr.rgba[i];
            ASSERT_NEAR(x, y, 3e-3f * std::abs(y) + 5e-4f) << ScenePass::displayModeLabel(mode) << " at " << i;
            lit += i % 4 != 3 && y > 0.05f;
        }
        EXPECT_GT(lit, a.frame.hdr.rgba.size() / 8) << "the quad covers the view";
    }
    std::vector<glm::vec4> ramp;
    for (int y = 0; y < 3; ++y)
        for (int x = 0; x < 3; ++x) ramp.push_back(x == 0 ? glm::vec4(1, 0, 0, 1) : x == 2 ? glm::vec4(0, 0, 1, 1)
                                                                                      : glm::vec4(0.5f, 0, 0.5f, 1));
    Scene varying = loadWritten("ramp", quadFile(ramp, glm::vec4(1.0f)));
    for (ScenePass::DisplayMode mode : kColourModes) {
        Rendered r = render(ctx, varying, mode, eye);
        const glm::vec3 left = r.at(glm::vec3(-0.8f, 0.0f, 0.0f)), right = r.at(glm::vec3(0.8f, 0.0f, 0.0f));
        EXPECT_GT(left.r, 5.0f * left.b) << ScenePass::displayModeLabel(mode);
        EXPECT_GT(right.b, 5.0f * right.r) << ScenePass::displayModeLabel(mode);
        EXPECT_LT(left.g + right.g, 1e-3f) << "no green anywhere";
    }
}

// A horizontal quad seen from below under a sky brighter above (L = 1.5 + cos theta: the upper side's radiance
// is 1.5 + 2/3, the lower side's 1.5 - 2/3): single-sided, its back face is culled (nothing drawn); double-sided
// as one sheet, the back shows the front's radiance; as two sheets (--double-sided-sheets), the back shows its
// own, lit from below.
TEST_F(GpuTest, DoubleSidedSurfacesShowTheirBackSide) {
    vk::Context& ctx = context();
    const glm::vec3 below(0.0f, -3.0f, 0.0f), above(0.0f, 3.0f, 0.0f), up(0, 0, -1);
    const glm::vec4 white(1.0f);
    LoadOptions sheets;
    sheets.doubleSidedSheets = true;
    const Scene single = loadWritten("single", quadFile({}, white, false, true));
    const Scene shared = loadWritten("double", quadFile({}, white, true, true));
    const Scene split = loadWritten("sheets", quadFile({}, white, true, true), sheets);
    ASSERT_EQ(split.meshes[0].positions.size(), 18u);
    const auto mode = ScenePass::DisplayMode::Diffuse;
    const glm::vec3 centre(0.3f, 0.0f, 0.2f);
    const float top = 1.5f + 2.0f / 3.0f, bottom = 1.5f - 2.0f / 3.0f;
    Rendered r = render(ctx, single, mode, below, up);
    for (float v : r.frame.hdr.rgba) ASSERT_TRUE(v == 0.0f || v == 1.0f) << "nothing drawn: only clear and alpha";
    EXPECT_NEAR(render(ctx, single, mode, above, up).at(centre).g, top, 0.08f * top) << "its front is drawn";
    EXPECT_NEAR(render(ctx, shared, mode, below, up).at(centre).g, top, 0.08f * top) << "one sheet: the front's";
    EXPECT_NEAR(render(ctx, split, mode, below, up).at(centre).g, bottom, 0.08f * bottom) << "its own back";
    EXPECT_NEAR(render(ctx, split, mode, above, up).at(centre).g, top, 0.08f * top) << "and its front";
    EXPECT_NEAR(render(ctx, split, ScenePass::DisplayMode::Unshadowed, below, up).at(centre).g, bottom, 0.03f * bottom);
}
