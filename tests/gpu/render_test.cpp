// tests/gpu/render_test.cpp: headless renders on the device checked against analytic values: a plane under a
// constant probe is uniform, a linear sky gives the exact irradiance per facing, the background shows the
// probe in the documented orientation, and the default scene renders; its baked shadows are checked against
// ray casting and the CPU reference of prt_reference.h (render_reference_test.cpp checks whole images).
#include "gpu_fixture.h"
#include "prt_reference.h"

#include <cmath>
#include <filesystem>
#include <numbers>

#include <unistd.h>

#include <glm/gtc/matrix_transform.hpp>

#include "reference/cutout_scene.h"
#include "render/renderer.h"
#include "transfer/bake.h"

using namespace vkprt;
using vkprt::test::GpuTest;

namespace {

// A square plane of half-size `half` centred at the origin facing `normal`, as a one-object scene.
Scene planeScene(glm::vec3 normal, glm::vec4 color, float half = 10.0f) {
    glm::vec3 t = std::abs(normal.y) > 0.9f ? glm::vec3(1, 0, 0) : glm::vec3(0, 1, 0);
    glm::vec3 u = glm::normalize(glm::cross(t, normal)), v = glm::cross(normal, u);
    Mesh m;
    m.name = "plane";
    for (int i = 0; i < 4; ++i) {
        float a = (i & 1) ? half : -half, b = (i & 2) ? half : -half;
        m.positions.push_back(a * u + b * v);
        m.normals.push_back(normal);
    }
    m.indices = {0, 1, 3, 0, 3, 2};
    computeBounds(m);
    Scene s;
    s.meshes.push_back(m);
    Object o;
    o.name = "Plane";
    o.baseColor = color;
    s.objects.push_back(o);
    return s;
}

// A camera 2 units in front of the plane looking straight at it: the plane fills the view.
ViewSettings facing(glm::vec3 normal, uint32_t size = 48) {
    ViewSettings v;
    v.width = v.height = size;
    v.camera.eye = 2.0f * normal;
    v.camera.target = glm::vec3(0.0f);
    v.camera.up = std::abs(normal.y) > 0.9f ? glm::vec3(0, 0, -1) : glm::vec3(0, 1, 0);
    v.camera.nearPlane = 0.1f;
    v.camera.farPlane = 10.0f;
    return v;
}

uint8_t srgb8(float linear) {
    return static_cast<uint8_t>(std::lround(gpu::linearToSrgbChannel(std::clamp(linear, 0.0f, 1.0f)) * 255.0f));
}

// A lat-long probe with L(s) = 1 + s.y: exactly representable in bands 0-1.
Probe linearSky() {
    Probe p = makeConstantProbe(glm::vec3(1.0f), 256, 128);
    for (uint32_t y = 0; y < p.height; ++y) {
        float up = std::cos((y + 0.5f) / p.height * std::numbers::pi_v<float>);
        for (uint32_t x = 0; x < p.width; ++x)
            for (int c = 0; c < 3; ++c) p.rgb[3 * (size_t(y) * p.width + x) + c] = 1.0f + up;
    }
    return p;
}

// The default scene baked on the device (3 bands, `samples` per vertex), a ScenePass shading by it under a
// constant white probe, and a view framing it at width x height.
struct BakedDefault {
    Scene scene;
    transfer::Baked baked;
    std::unique_ptr<GpuScene> gpuScene;
    std::unique_ptr<ScenePass> pass;
    ViewSettings view;
    // The HDR pixel that `world` projects to in `frame`.
    glm::vec3 at(const RenderedFrame& frame, glm::vec3 world) const {
        glm::vec4 c = view.camera.clipFromWorld(float(view.width) / float(view.height)) * glm::vec4(world, 1.0f);
        glm::vec2 ndc = glm::vec2(c) / c.w;
        uint32_t x = uint32_t((ndc.x * 0.5f + 0.5f) * view.width), y = uint32_t((ndc.y * 0.5f + 0.5f) * view.height);
        const float* p = &frame.hdr.rgba[4 * (size_t(y) * view.width + x)];
        return glm::vec3(p[0], p[1], p[2]);
    }
};

BakedDefault bakeDefault(vk::Context& ctx, uint32_t samples, uint32_t width, uint32_t height) {
    Result<Scene> scene = loadScene(PRT_SOURCE_DIR "/scenes/sphere_cube.gltf");
    if (!scene) throw std::runtime_error(scene.error().message);
    transfer::BakeRequest request;
    request.settings = {samples, 3, 1, false};
    Result<transfer::Baked> baked = transfer::bakeScene(&ctx, *scene, request);
    if (!baked) throw std::runtime_error(baked.error().message);
    BakedDefault b{std::move(scene.value()), std::move(baked.value()), nullptr, nullptr, {}};
    b.gpuScene = std::make_unique<GpuScene>(ctx, b.scene);
    b.pass = std::make_unique<ScenePass>(ctx);
    b.pass->setProbe(makeConstantProbe(glm::vec3(1.0f), 64, 32));
    b.pass->setTransfer({&b.baked.pass->shownTransfer(), 3, false, b.baked.pass->shownStrideBytes()});
    b.view.width = width;
    b.view.height = height;
    b.view.camera = frameBounds(b.scene.worldBounds(), float(width) / float(height));
    return b;
}

} // namespace

TEST_F(GpuTest, PlaneUnderConstantProbeIsUniform) {
    vk::Context& ctx = context();
    const glm::vec3 radiance(0.8f, 0.6f, 0.4f);
    const glm::vec4 albedo(0.5f, 0.75f, 1.0f, 1.0f);
    Scene scene = planeScene({0, 1, 0}, albedo);
    GpuScene gpuScene(ctx, scene);
    ScenePass pass(ctx);
    pass.setProbe(makeConstantProbe(radiance, 64, 32));
    ToneMapPass toneMap(ctx);
    ViewSettings view = facing({0, 1, 0});
    RenderedFrame frame = renderOffscreen(ctx, gpuScene, pass, toneMap, view, 0.0f, TONEMAP_CLAMP);
    // Unoccluded diffuse under constant radiance L: outgoing radiance = albedo * L.
    glm::vec3 expected = glm::vec3(albedo) * radiance;
    for (uint32_t i = 0; i < view.width * view.height; ++i) {
        for (int c = 0; c < 3; ++c) {
            ASSERT_NEAR(frame.hdr.rgba[4 * i + c], expected[c], 2e-3f) << "pixel " << i << " channel " << c;
            ASSERT_NEAR(int(frame.rgba8[4 * i + c]), int(srgb8(expected[c])), 1) << "pixel " << i << " channel " << c;
        }
        ASSERT_EQ(frame.rgba8[4 * i + 3], 255);
    }
}

// E(n) = pi + (2 pi / 3) n.y under L = 1 + s.y, so albedo * E / pi is 5/3, 1 and 1/3 of the albedo for a
// plane facing up, sideways and down: this pins the SH projection, the irradiance convolution, the y-up
// axes and the shader's normal transform together.
TEST_F(GpuTest, LinearSkyShadesEachFacingExactly) {
    vk::Context& ctx = context();
    ScenePass pass(ctx);
    pass.setProbe(linearSky());
    ToneMapPass toneMap(ctx);
    const float albedo = 0.3f;
    const std::pair<glm::vec3, float> cases[] = {
        {{0, 1, 0}, 5.0f / 3.0f}, {{1, 0, 0}, 1.0f}, {{0, 0, 1}, 1.0f}, {{0, -1, 0}, 1.0f / 3.0f}};
    for (auto [normal, factor] : cases) {
        Scene scene = planeScene(normal, glm::vec4(albedo, albedo, albedo, 1.0f));
        GpuScene gpuScene(ctx, scene);
        ViewSettings view = facing(normal, 16);
        RenderedFrame frame = renderOffscreen(ctx, gpuScene, pass, toneMap, view, 0.0f, TONEMAP_CLAMP);
        for (uint32_t i = 0; i < view.width * view.height; ++i)
            ASSERT_NEAR(frame.hdr.rgba[4 * i + 1], albedo * factor, 2e-3f)
                << "normal " << normal.x << "," << normal.y << "," << normal.z << " pixel " << i;
    }
}

// With no geometry in view the image is the probe: looking along -z at the centre of a lat-long probe whose
// left half is red and right half green, the left of the image is red and the right green (u grows toward +x),
// and looking up sees row 0.
TEST_F(GpuTest, BackgroundShowsTheProbeInItsConvention) {
    vk::Context& ctx = context();
    Probe probe = makeConstantProbe(glm::vec3(0.0f), 64, 32);
    for (uint32_t y = 0; y < probe.height; ++y)
        for (uint32_t x = 0; x < probe.width; ++x) {
            glm::vec3 c = y < 2 ? glm::vec3(0, 0, 1) : (x < probe.width / 2 ? glm::vec3(1, 0, 0) : glm::vec3(0, 1, 0));
            for (int k = 0; k < 3; ++k) probe.rgb[3 * (size_t(y) * probe.width + x) + k] = c[k];
        }
    Scene scene = planeScene({0, 1, 0}, glm::vec4(1.0f), 0.01f);
    scene.objects[0].worldFromObject[3] = glm::vec4(0, -50, 0, 1); // far below, out of view
    GpuScene gpuScene(ctx, scene);
    ScenePass pass(ctx);
    pass.setProbe(probe);
    ToneMapPass toneMap(ctx);
    ViewSettings view;
    view.width = 64;
    view.height = 32;
    view.camera.eye = glm::vec3(0.0f);
    view.camera.target = glm::vec3(0, 0, -1);
    view.camera.fovYDegrees = 40.0f;
    RenderedFrame frame = renderOffscreen(ctx, gpuScene, pass, toneMap, view, 0.0f, TONEMAP_CLAMP);
    auto at = [&](uint32_t x, uint32_t y) { return glm::vec3(frame.hdr.rgba[4 * (y * 64 + x)], frame.hdr.rgba[4 * (y * 64 + x) + 1], frame.hdr.rgba[4 * (y * 64 + x) + 2]); };
    EXPECT_GT(at(8, 16).r, 0.99f);
    EXPECT_LT(at(8, 16).g, 0.01f);
    EXPECT_GT(at(56, 16).g, 0.99f);
    EXPECT_LT(at(56, 16).r, 0.01f);
    view.camera.target = glm::vec3(0, 1, 0);
    view.camera.up = glm::vec3(0, 0, -1);
    frame = renderOffscreen(ctx, gpuScene, pass, toneMap, view, 0.0f, TONEMAP_CLAMP);
    EXPECT_GT(at(32, 16).b, 0.99f) << "looking straight up sees the top rows";
}

TEST_F(GpuTest, DefaultSceneRendersItsObjectsInTheirColours) {
    vk::Context& ctx = context();
    Result<Scene> scene = loadScene(PRT_SOURCE_DIR "/scenes/sphere_cube.gltf");
    ASSERT_TRUE(scene.ok()) << scene.error().message;
    GpuScene gpuScene(ctx, *scene);
    ScenePass pass(ctx);
    pass.setProbe(makeConstantProbe(glm::vec3(1.0f), 64, 32));
    ToneMapPass toneMap(ctx);
    ViewSettings view;
    view.width = 160;
    view.height = 90;
    view.camera = frameBounds(scene->worldBounds(), 160.0f / 90.0f);
    RenderedFrame frame = renderOffscreen(ctx, gpuScene, pass, toneMap, view, 0.0f, TONEMAP_CLAMP);
    // Under a constant white probe, unshadowed diffuse is exactly the base colour: the sphere's centre pixel.
    const Object* sphere = scene->findObject("Sphere");
    glm::vec4 clip = view.camera.clipFromWorld(160.0f / 90.0f) * sphere->worldFromObject * glm::vec4(0, 0, 0, 1);
    glm::vec2 ndc = glm::vec2(clip) / clip.w;
    uint32_t px = uint32_t((ndc.x * 0.5f + 0.5f) * 160), py = uint32_t((ndc.y * 0.5f + 0.5f) * 90);
    const float* p = &frame.hdr.rgba[4 * (py * 160 + px)];
    EXPECT_NEAR(p[0], sphere->baseColor.r, 5e-3f);
    EXPECT_NEAR(p[1], sphere->baseColor.g, 5e-3f);
    EXPECT_NEAR(p[2], sphere->baseColor.b, 5e-3f);
}

// With baked transfer the default scene shows the thesis's shadows, at the right values. Under a constant white
// sky a point's shaded value is albedo x (1/pi) integral of V cos: the fraction of cosine-weighted directions that
// leave the scene. At floor and wall vertices in the sphere's and the cube's shadows and in the open, the bake's
// value (from its world-space export) must equal that fraction found by brute-force ray casting
// (prt_reference.h: every triangle, no BVH, no SH) within the bake's sampling noise, and the render at those
// points must equal the export-based CPU reference image (prt_reference.h) to float and fp16 rounding.
TEST_F(GpuTest, DefaultSceneShowsItsShadowsWithBakedTransfer) {
    vk::Context& ctx = context();
    BakedDefault d = bakeDefault(ctx, 512, 320, 180);
    ToneMapPass toneMap(ctx);
    RenderedFrame frame = renderOffscreen(ctx, *d.gpuScene, *d.pass, toneMap, d.view, 0.0f, TONEMAP_CLAMP);
    const test::WorldExport world = test::exportWorld(d.scene, d.baked.result, "default_shadows");
    const std::vector<glm::vec3> lighting = test::projectLatLongWorld(makeConstantProbe(glm::vec3(1.0f), 64, 32), 3);
    const test::ReferenceImage ref = test::rasterize(d.scene, world, test::vertexRadiance(d.scene, world, lighting),
                                                     d.view.camera, d.view.width, d.view.height);
    struct Point {
        const char* object;
        glm::vec3 at;                // the object's vertex nearest this point is checked
        bool seen = true;            // by the camera, away from creases: the render is checked there too
        glm::vec3 intoRoom{0.0f};    // for a vertex on a crease: where the ray caster's origin moves to be inside
        float visibleFraction = 0.0f;
    };
    // Beside (not behind) the sphere and the cube, and the same surfaces far from them; and where the floor meets
    // the back wall, on either side of the crease (the bake's contact band decides those).
    Point points[] = {{"Floor", {0.6f, 0.0f, 0.9f}},
                      {"Floor", {2.5f, 0.0f, 1.5f}},
                      {"Wall1", {-2.0f, 0.3f, -2.0f}},
                      {"Wall1", {-0.8f, 0.3f, -2.0f}},
                      {"Wall2", {-3.5f, 0.3f, -0.5f}},
                      {"Wall2", {-3.5f, 0.3f, 1.0f}},
                      {"Floor", {-0.5f, 0.0f, -2.0f}, false, {0.0f, 0.0f, 2e-3f}},
                      {"Wall1", {-0.5f, 0.0f, -2.0f}, false, {0.0f, 2e-3f, 0.0f}}};
    for (Point& p : points) {
        SCOPED_TRACE(std::string(p.object) + " at " + std::to_string(p.at.x) + ", " + std::to_string(p.at.y) + ", " +
                     std::to_string(p.at.z));
        const Object* object = d.scene.findObject(p.object);
        const int objectIndex = int(object - d.scene.objects.data());
        // The bake at the object's vertex nearest the point, against ray casting from that vertex.
        uint32_t first = 0;
        for (int o = 0; o < objectIndex; ++o)
            first += uint32_t(d.scene.meshes[d.scene.objects[size_t(o)].mesh].positions.size());
        uint32_t nearest = first;
        for (uint32_t v = first; v < first + d.scene.meshes[object->mesh].positions.size(); ++v)
            if (glm::distance(world.position(v), p.at) < glm::distance(world.position(nearest), p.at)) nearest = v;
        float baked = 0.0f;
        for (int i = 0; i < 9; ++i) baked += lighting[size_t(i)].g * world.transfer[size_t(nearest) * 9 + i];
        p.visibleFraction =
            test::visibleCosineFraction(d.scene, world.position(nearest) + p.intoRoom, world.normal(nearest));
        EXPECT_NEAR(baked, p.visibleFraction, 0.02f) << "the bake's shadow value (vertex " << nearest << ")";
        if (!p.seen) continue;
        // The render at the point against the reference image.
        glm::uvec2 px = ref.pixelOf(p.at);
        const size_t i = size_t(px.y) * ref.width + px.x;
        ASSERT_EQ(ref.object[i], objectIndex) << "the point is seen";
        ASSERT_FALSE(ref.nearCrease[i]);
        for (int k = 0; k < 3; ++k)
            EXPECT_NEAR(frame.hdr.rgba[4 * i + k], ref.radiance[i][k], 3e-3f) << "the render, channel " << k;
    }
    // The points are where the test means them to be: in shadow, and in the open.
    EXPECT_LT(points[0].visibleFraction, 0.85f * points[1].visibleFraction) << "the sphere shadows the floor";
    EXPECT_LT(points[2].visibleFraction, 0.9f * points[3].visibleFraction) << "the cube shadows the back wall";
    EXPECT_LT(points[4].visibleFraction, 0.9f * points[5].visibleFraction) << "the cube shadows the left wall";
    EXPECT_LT(points[6].visibleFraction, 0.75f) << "the back wall hides half the floor's sky at the crease";
    EXPECT_LT(points[7].visibleFraction, 0.75f) << "the floor hides half the wall's sky at the crease";
}

// A frame loop's colour target (TRANSFER_DST) gets the background from the pass's cache: the same pixels as
// drawing it, and never stale: after the camera moves or the lighting turns, both paths agree again and differ
// from before.
TEST_F(GpuTest, CachedBackgroundEqualsDrawnAndFollowsTheView) {
    vk::Context& ctx = context();
    Result<Scene> scene = loadScene(PRT_SOURCE_DIR "/scenes/sphere_cube.gltf");
    ASSERT_TRUE(scene.ok()) << scene.error().message;
    GpuScene gpuScene(ctx, *scene);
    ScenePass pass(ctx, VK_FORMAT_R8G8B8A8_SRGB);
    pass.setToneMap(0.0f, TONEMAP_ACES);
    pass.setProbe(linearSky());
    ViewSettings view;
    view.width = 96;
    view.height = 54;
    view.camera = frameBounds(scene->worldBounds(), 96.0f / 54.0f);
    const VkImageUsageFlags usage = VK_IMAGE_USAGE_COLOR_ATTACHMENT_BIT | VK_IMAGE_USAGE_TRANSFER_SRC_BIT;
    vk::Image drawn(ctx, {view.width, view.height, VK_FORMAT_R8G8B8A8_SRGB, usage}, "drawn");
    vk::Image cached(ctx, {view.width, view.height, VK_FORMAT_R8G8B8A8_SRGB, usage | VK_IMAGE_USAGE_TRANSFER_DST_BIT},
                     "cached");
    vk::Image depth(ctx, {view.width, view.height, kDepthFormat, VK_IMAGE_USAGE_DEPTH_STENCIL_ATTACHMENT_BIT,
                          VK_IMAGE_ASPECT_DEPTH_BIT},
                    "depth");
    const VkDeviceSize bytes = VkDeviceSize(view.width) * view.height * 4;
    vk::Buffer a(ctx, bytes, VK_BUFFER_USAGE_TRANSFER_DST_BIT, vk::MemoryKind::Readback, "a");
    vk::Buffer b(ctx, bytes, VK_BUFFER_USAGE_TRANSFER_DST_BIT, vk::MemoryKind::Readback, "b");
    vk::UploadArena uploads(ctx, 1 << 16, "uploads");
    auto frame = [&](const vk::Image& color, const vk::Buffer& out) {
        uploads.reset();
        ctx.runOnce([&](VkCommandBuffer cmd) {
            pass.record(cmd, uploads, gpuScene, view, color, depth);
            vk::imageBarrier(cmd, color, {VK_IMAGE_LAYOUT_COLOR_ATTACHMENT_OPTIMAL, VK_IMAGE_LAYOUT_TRANSFER_SRC_OPTIMAL,
                                          VK_PIPELINE_STAGE_2_COLOR_ATTACHMENT_OUTPUT_BIT,
                                          VK_ACCESS_2_COLOR_ATTACHMENT_WRITE_BIT, VK_PIPELINE_STAGE_2_COPY_BIT,
                                          VK_ACCESS_2_TRANSFER_READ_BIT});
            vk::copyImageToBuffer(cmd, color, out);
            vk::memoryBarrier(cmd, VK_PIPELINE_STAGE_2_COPY_BIT, VK_ACCESS_2_TRANSFER_WRITE_BIT,
                              VK_PIPELINE_STAGE_2_HOST_BIT, VK_ACCESS_2_HOST_READ_BIT);
        });
        out.invalidate();
        const uint8_t* p = static_cast<const uint8_t*>(out.mapped());
        return std::vector<uint8_t>(p, p + bytes);
    };
    std::vector<uint8_t> first = frame(drawn, a);
    EXPECT_EQ(frame(cached, b), first);
    EXPECT_EQ(frame(cached, b), first) << "the cache reused";
    view.camera.eye += glm::vec3(0.7f, 0.3f, -0.4f);
    std::vector<uint8_t> moved = frame(drawn, a);
    EXPECT_NE(moved, first);
    EXPECT_EQ(frame(cached, b), moved) << "the camera moved: the cache follows";
    pass.setLightingRotation(glm::mat3(1, 0, 0, 0, 0, 1, 0, -1, 0)); // 90 degrees about +x: the sky tilts
    std::vector<uint8_t> turned = frame(drawn, a);
    EXPECT_NE(turned, moved);
    EXPECT_EQ(frame(cached, b), turned) << "the lighting turned: the cache follows";
    // A frame whose background differs from the last frame's draws it behind the objects even where it could
    // copy it; the next one renders the cache and copies it: the same pixels each way.
    pass.setLightingRotation(glm::mat3(0, 0, -1, 0, 1, 0, 1, 0, 0)); // 90 degrees about +y
    std::vector<uint8_t> again = frame(cached, b);
    EXPECT_NE(again, turned);
    EXPECT_EQ(frame(drawn, a), again);
    pass.setLightingRotation(glm::mat3(1.0f));
    EXPECT_EQ(frame(cached, b), frame(drawn, a)) << "drawn behind the objects";
    EXPECT_EQ(frame(cached, b), frame(drawn, a)) << "cached";
}

// The display modes: transfer alone is grey (the cube's albedo gone, its shading kept: diffuse / albedo);
// unshadowed shows the probe's irradiance without the shadows; the update highlight tints the flagged groups
// only.
TEST_F(GpuTest, DisplayModesAndTheUpdateHighlight) {
    vk::Context& ctx = context();
    BakedDefault baked = bakeDefault(ctx, 256, 320, 180);
    const Scene* scene = &baked.scene;
    GpuScene& gpuScene = *baked.gpuScene;
    ScenePass& pass = *baked.pass;
    const ViewSettings& view = baked.view;
    ToneMapPass toneMap(ctx);
    auto at = [&](const RenderedFrame& f, glm::vec3 world) { return baked.at(f, world); };
    const Object* cube = scene->findObject("Cube");
    const glm::vec3 cubeFront = glm::vec3(cube->worldFromObject[3]) + glm::vec3(0.0f, 0.0f, 0.4f);
    const glm::vec3 besideSphere{0.6f, 0.0f, 0.9f}, openFloor{2.5f, 0.0f, 1.5f};

    RenderedFrame diffuse = renderOffscreen(ctx, gpuScene, pass, toneMap, view, 0.0f, TONEMAP_CLAMP);
    pass.setDisplayMode(ScenePass::DisplayMode::Transfer);
    RenderedFrame grey = renderOffscreen(ctx, gpuScene, pass, toneMap, view, 0.0f, TONEMAP_CLAMP);
    pass.setDisplayMode(ScenePass::DisplayMode::Unshadowed);
    RenderedFrame unshadowed = renderOffscreen(ctx, gpuScene, pass, toneMap, view, 0.0f, TONEMAP_CLAMP);
    pass.setDisplayMode(ScenePass::DisplayMode::Diffuse);

    glm::vec3 g = at(grey, cubeFront), d = at(diffuse, cubeFront);
    EXPECT_NEAR(g.r, g.b, 2e-3f) << "transfer alone is grey";
    EXPECT_NEAR(g.g, g.b, 2e-3f);
    for (int k = 0; k < 3; ++k) EXPECT_NEAR(d[k], g[k] * cube->baseColor[k], 5e-3f) << "diffuse = albedo x transfer";
    // Unshadowed: the floor beside the sphere is as bright as open floor (under a constant sky, albedo x 1).
    const float floorAlbedo = scene->findObject("Floor")->baseColor.g;
    EXPECT_NEAR(at(unshadowed, besideSphere).g, floorAlbedo, 5e-3f);
    EXPECT_NEAR(at(unshadowed, openFloor).g, floorAlbedo, 5e-3f);
    // Diffuse keeps the shadow: there it equals the CPU reference from the bake's world-space export, which is
    // well below the unshadowed value.
    const test::WorldExport world = test::exportWorld(*scene, baked.baked.result, "display_modes");
    const std::vector<glm::vec3> lighting = test::projectLatLongWorld(makeConstantProbe(glm::vec3(1.0f), 64, 32), 3);
    const test::ReferenceImage ref = test::rasterize(*scene, world, test::vertexRadiance(*scene, world, lighting),
                                                     view.camera, view.width, view.height);
    const glm::uvec2 q = ref.pixelOf(besideSphere);
    const glm::vec3 expected = ref.at(q.x, q.y);
    ASSERT_EQ(ref.object[size_t(q.y) * ref.width + q.x], int(scene->findObject("Floor") - scene->objects.data()));
    for (int k = 0; k < 3; ++k)
        EXPECT_NEAR(diffuse.hdr.rgba[4 * (size_t(q.y) * view.width + q.x) + k], expected[k], 3e-3f) << "channel " << k;
    EXPECT_LT(expected.g, 0.85f * floorAlbedo) << "the reference point is in the sphere's shadow";

    // Highlight: group 0 = the cube's vertices, group 1 = the rest; only group 0 flagged as queued.
    const uint32_t cubeIndex = uint32_t(cube - scene->objects.data());
    std::vector<uint32_t> groups;
    for (uint32_t o = 0; o < scene->objects.size(); ++o)
        groups.insert(groups.end(), scene->meshes[scene->objects[o].mesh].positions.size(), o == cubeIndex ? 0u : 1u);
    pass.setVertexGroups(groups, 2);
    pass.setGroupFlags({DISPLAY_FLAG_QUEUED, 0u});
    pass.setDisplayFlags(DISPLAY_FLAG_QUEUED | DISPLAY_FLAG_AFFECTED);
    RenderedFrame lit = renderOffscreen(ctx, gpuScene, pass, toneMap, view, 0.0f, TONEMAP_CLAMP);
    glm::vec3 h = at(lit, cubeFront);
    EXPECT_GT(h.r, d.r + 0.1f) << "the queued cube is tinted red";
    EXPECT_LT(h.b, 0.5f * d.b);
    EXPECT_EQ(at(lit, openFloor), at(diffuse, openFloor)) << "the rest is untouched";
}

// The SH order shown: under a constant probe only band 0 of the lighting is non-zero, so showing band 0 alone
// changes nothing; under a sky brighter above, leaving out bands 1 and up changes the shading.
TEST_F(GpuTest, ShownBandsLeaveOutTheHigherOrders) {
    vk::Context& ctx = context();
    BakedDefault d = bakeDefault(ctx, 128, 96, 54);
    GpuScene& gpuScene = *d.gpuScene;
    ScenePass& pass = *d.pass;
    ViewSettings view = d.view;
    view.background = false;
    ToneMapPass toneMap(ctx);
    auto render = [&](int bands) {
        pass.setShownBands(bands);
        return renderOffscreen(ctx, gpuScene, pass, toneMap, view, 0.0f, TONEMAP_CLAMP).hdr.rgba;
    };
    pass.setProbe(makeConstantProbe(glm::vec3(1.0f), 64, 32));
    std::vector<float> all = render(0), band0 = render(1);
    double diff = 0.0;
    for (size_t i = 0; i < all.size(); ++i) diff = std::max(diff, double(std::abs(all[i] - band0[i])));
    EXPECT_LT(diff, 2e-3) << "a constant probe has only band 0";
    pass.setProbe(linearSky());
    all = render(0);
    band0 = render(1);
    diff = 0.0;
    for (size_t i = 0; i < all.size(); ++i) diff = std::max(diff, double(std::abs(all[i] - band0[i])));
    EXPECT_GT(diff, 0.05) << "the linear sky's band 1 shows";
}

// The textured display mode: transfer x baseColorFactor x the texture, per fragment, with glTF's texture
// coordinates ((0, 0) = the image's top-left texel). A plane facing the camera carries an 8 x 8 texture of
// four coloured quadrants; each quadrant's centre shows (textured / diffuse) = texel / the texture's mean,
// since the diffuse mode shades with factor x mean. An object without a texture looks the same in both.
TEST_F(GpuTest, TexturedModeMultipliesTheBaseColourTexture) {
    vk::Context& ctx = context();
    Scene scene = planeScene(glm::vec3(0, 0, 1), glm::vec4(0.5f, 0.8f, 1.0f, 1.0f), 1.0f);
    Mesh& m = scene.meshes[0];
    for (int i = 0; i < 4; ++i) m.uvs.push_back(glm::vec2((i & 1) ? 1.0f : 0.0f, (i & 2) ? 0.0f : 1.0f));
    // planeScene's corners: u = right (+x seen from +z), v = up; uv (0, 0) at the top-left corner.
    const uint8_t quadrant[4][3] = {{230, 40, 40}, {40, 200, 60}, {50, 60, 220}, {250, 250, 250}}; // TL TR BL BR
    Texture t;
    t.width = t.height = 8;
    for (uint32_t y = 0; y < 8; ++y)
        for (uint32_t x = 0; x < 8; ++x) {
            const uint8_t* q = quadrant[(y >= 4 ? 2 : 0) + (x >= 4 ? 1 : 0)];
            t.rgba.insert(t.rgba.end(), {q[0], q[1], q[2], 255});
        }
    auto linear = [](uint8_t c) { return gpu::srgbToLinearChannel(c / 255.0f); };
    glm::vec3 mean(0.0f);
    for (int q = 0; q < 4; ++q) mean += 0.25f * glm::vec3(linear(quadrant[q][0]), linear(quadrant[q][1]), linear(quadrant[q][2]));
    t.meanLinear = mean;
    scene.textures.push_back(t);
    scene.objects[0].baseColorTexture = 0;
    // a second, untextured object beside it (a small plane behind, off to the side, out of the way)
    Scene other = planeScene(glm::vec3(0, 0, 1), glm::vec4(0.3f, 0.6f, 0.9f, 1.0f), 0.2f);
    scene.meshes.push_back(other.meshes[0]);
    Object side = other.objects[0];
    side.name = "Side";
    side.mesh = 1;
    side.worldFromObject = glm::translate(glm::mat4(1.0f), glm::vec3(0.0f, 0.0f, 0.5f));
    scene.objects.push_back(side);

    transfer::BakeRequest request;
    request.settings = {64, 3, 1, false};
    Result<transfer::Baked> baked = transfer::bakeScene(&ctx, scene, request);
    ASSERT_TRUE(baked.ok()) << baked.error().message;
    GpuScene gpuScene(ctx, scene);
    ScenePass pass(ctx);
    pass.setProbe(linearSky());
    pass.setTransfer({&baked->pass->shownTransfer(), 3, false, baked->pass->shownStrideBytes()});
    ToneMapPass toneMap(ctx);
    ViewSettings view = facing(glm::vec3(0, 0, 1), 64);
    view.background = false;
    RenderedFrame diffuse = renderOffscreen(ctx, gpuScene, pass, toneMap, view, 0.0f, TONEMAP_CLAMP);
    pass.setDisplayMode(ScenePass::DisplayMode::Textured);
    RenderedFrame textured = renderOffscreen(ctx, gpuScene, pass, toneMap, view, 0.0f, TONEMAP_CLAMP);
    auto pixel = [&](const RenderedFrame& f, glm::vec3 world) {
        glm::vec4 c = view.camera.clipFromWorld(1.0f) * glm::vec4(world, 1.0f);
        glm::vec2 ndc = glm::vec2(c) / c.w;
        uint32_t x = uint32_t((ndc.x * 0.5f + 0.5f) * view.width), y = uint32_t((ndc.y * 0.5f + 0.5f) * view.height);
        const float* p = &f.hdr.rgba[4 * (size_t(y) * view.width + x)];
        return glm::vec3(p[0], p[1], p[2]);
    };
    // quadrant centres in world space (x right, y up on the plane): TL, TR, BL, BR; skip where "Side" covers
    const glm::vec3 centres[4] = {{-0.6f, 0.6f, 0}, {0.6f, 0.6f, 0}, {-0.6f, -0.6f, 0}, {0.6f, -0.6f, 0}};
    for (int q = 0; q < 4; ++q) {
        glm::vec3 d = pixel(diffuse, centres[q]), x = pixel(textured, centres[q]);
        for (int c = 0; c < 3; ++c) {
            ASSERT_GT(d[c], 0.01f);
            EXPECT_NEAR(x[c] / d[c], linear(quadrant[q][c]) / mean[c], 0.02f * linear(quadrant[q][c]) / mean[c] + 2e-3f)
                << "quadrant " << q << " channel " << c;
        }
    }
    glm::vec3 ds = pixel(diffuse, glm::vec3(0.0f, 0.0f, 0.5f)), xs = pixel(textured, glm::vec3(0.0f, 0.0f, 0.5f));
    for (int c = 0; c < 3; ++c) EXPECT_NEAR(xs[c], ds[c], 1e-3f) << "an untextured object is drawn as in diffuse";
    EXPECT_GT(ds.b, 1.2f * ds.r) << "and that pixel is the side plane's bluish colour";
}

// A cut-out (alphaMode MASK) in the textured display mode: seen from above, the checker quad's opaque cells show its
// texture's colour and its clear cells the grey floor beneath (fragments below the cutoff are discarded), as the
// rays see it, also where COLOR_0's alpha cuts it further; with the same file's material OPAQUE every cell shows
// the texture's colour.
TEST_F(GpuTest, TexturedModeCutsOutMaskSurfaces) {
    vk::Context& ctx = context();
    const std::filesystem::path dir =
        std::filesystem::path(::testing::TempDir()) / ("vkprt_cutout_view_" + std::to_string(::getpid()));
    std::filesystem::create_directories(dir);
    for (const std::string variant : {"MASK", "MASK x COLOR_0 alpha", "OPAQUE"}) {
        const bool vertexAlpha = variant != "MASK" && variant != "OPAQUE";
        const std::string mode = variant == "OPAQUE" ? "OPAQUE" : "MASK";
        Result<Scene> scene = loadScene(test::writeCutoutScene(dir, mode, vertexAlpha));
        ASSERT_TRUE(scene.ok()) << scene.error().message;
        transfer::BakeRequest request;
        request.settings = {64, 3, 1, false};
        Result<transfer::Baked> baked = transfer::bakeScene(&ctx, *scene, request);
        ASSERT_TRUE(baked.ok()) << baked.error().message;
        GpuScene gpuScene(ctx, *scene);
        ScenePass pass(ctx);
        pass.setProbe(makeConstantProbe(glm::vec3(1.0f), 64, 32));
        pass.setTransfer({&baked->pass->shownTransfer(), 3, false, baked->pass->shownStrideBytes()});
        pass.setDisplayMode(ScenePass::DisplayMode::Textured);
        ToneMapPass toneMap(ctx);
        ViewSettings view = facing(glm::vec3(0, 1, 0), 96);
        view.background = false;
        RenderedFrame frame = renderOffscreen(ctx, gpuScene, pass, toneMap, view, 0.0f, TONEMAP_CLAMP);
        for (int j = 0; j < test::kCutoutCells; ++j)
            for (int i = 0; i < test::kCutoutCells; ++i) {
                const glm::vec3 centre((i + 0.5f) / test::kCutoutCells - 0.5f, test::kCutoutHeight,
                                       (j + 0.5f) / test::kCutoutCells - 0.5f);
                glm::vec4 c = view.camera.clipFromWorld(1.0f) * glm::vec4(centre, 1.0f);
                glm::vec2 ndc = glm::vec2(c) / c.w;
                const uint32_t x = uint32_t((ndc.x * 0.5f + 0.5f) * view.width);
                const uint32_t y = uint32_t((ndc.y * 0.5f + 0.5f) * view.height);
                const float* p = &frame.hdr.rgba[4 * (size_t(y) * view.width + x)];
                const bool quad = mode == "OPAQUE" || test::cutoutCellOpaque(i, j, vertexAlpha);
                const std::string where = variant + " cell " + std::to_string(i) + "," + std::to_string(j);
                ASSERT_GT(p[0], 0.01f) << where;
                if (quad) EXPECT_GT(p[0], 2.0f * p[2]) << where << ": the texture's colour (sRGB 200, 180, 120)";
                else EXPECT_NEAR(p[2] / p[0], 1.0f, 0.05f) << where << ": the grey floor through the clear texel";
            }
    }
    std::filesystem::remove_all(dir);
}

// The ambient fill adds strength x the unshadowed term: (diffuse with ambient a) - (diffuse) = a x (the
// unshadowed mode), pixel for pixel, on the default scene under a sky brighter above.
TEST_F(GpuTest, AmbientAddsTheUnshadowedTerm) {
    vk::Context& ctx = context();
    BakedDefault d = bakeDefault(ctx, 64, 96, 54);
    ScenePass& pass = *d.pass;
    ViewSettings view = d.view;
    view.background = false;
    pass.setProbe(linearSky());
    ToneMapPass toneMap(ctx);
    auto render = [&](ScenePass::DisplayMode mode, float ambient) {
        pass.setDisplayMode(mode);
        pass.setAmbient(ambient);
        return renderOffscreen(ctx, *d.gpuScene, pass, toneMap, view, 0.0f, TONEMAP_CLAMP).hdr.rgba;
    };
    std::vector<float> plain = render(ScenePass::DisplayMode::Diffuse, 0.0f);
    std::vector<float> filled = render(ScenePass::DisplayMode::Diffuse, 0.5f);
    std::vector<float> unshadowed = render(ScenePass::DisplayMode::Unshadowed, 0.0f);
    double worst = 0.0, largest = 0.0;
    for (size_t i = 0; i < plain.size(); i += 4)
        for (int c = 0; c < 3; ++c) {
            worst = std::max(worst, double(std::abs(filled[i + c] - plain[i + c] - 0.5f * unshadowed[i + c])));
            largest = std::max(largest, double(unshadowed[i + c]));
        }
    EXPECT_GT(largest, 0.5);
    EXPECT_LT(worst, 4e-3 * largest) << "ambient = 0.5 x unshadowed";
}

// The radiance pass runs only when what it reads changed (ScenePass::record): a frame like the last one reuses
// its radiance, and after each change the pixels equal those of a pass made afresh, which computes it whatever
// came before. A write into the transfer that nobody reports (transferWritten) is not seen: the contract.
TEST_F(GpuTest, RadianceIsComputedAgainOnlyWhenWhatItReadsChanges) {
    vk::Context& ctx = context();
    BakedDefault d = bakeDefault(ctx, 64, 96, 54);
    ToneMapPass toneMap(ctx);
    struct Settings {
        glm::mat3 lightingRotation{1.0f};
        ScenePass::DisplayMode mode = ScenePass::DisplayMode::Diffuse;
        float ambient = 0.0f;
    } settings;
    auto configure = [&](ScenePass& p) {
        p.setLightingRotation(settings.lightingRotation);
        p.setDisplayMode(settings.mode);
        p.setAmbient(settings.ambient);
    };
    ScenePass& pass = *d.pass;
    pass.setProbe(linearSky());
    auto render = [&](ScenePass& p) {
        return renderOffscreen(ctx, *d.gpuScene, p, toneMap, d.view, 0.0f, TONEMAP_CLAMP).hdr.rgba;
    };
    auto fresh = [&] {
        ScenePass p(ctx);
        p.setProbe(linearSky());
        p.setTransfer({&d.baked.pass->shownTransfer(), 3, false, d.baked.pass->shownStrideBytes()});
        configure(p);
        std::vector<float> pixels = render(p);
        EXPECT_EQ(p.radiancePasses(), 1u);
        return pixels;
    };
    uint64_t passes = 0;
    auto expectFrame = [&](const char* what, bool computed) {
        SCOPED_TRACE(what);
        configure(pass);
        std::vector<float> pixels = render(pass);
        passes += computed ? 1 : 0;
        EXPECT_EQ(pass.radiancePasses(), passes) << (computed ? "computed again" : "reused");
        EXPECT_EQ(pixels, fresh());
        return pixels;
    };
    const std::vector<float> first = expectFrame("the first frame", true);
    EXPECT_EQ(expectFrame("the same frame again", false), first);
    d.view.camera.eye += glm::vec3(0.5f, 0.2f, -0.3f);
    EXPECT_NE(expectFrame("the camera moved", false), first);
    settings.lightingRotation = glm::mat3(1, 0, 0, 0, 0, 1, 0, -1, 0); // 90 degrees about +x
    const std::vector<float> turned = expectFrame("the lighting turned", true);
    settings.mode = ScenePass::DisplayMode::Transfer;
    expectFrame("another display mode", true);
    settings.ambient = 0.5f;
    expectFrame("the ambient fill", true);
    const uint32_t cube = uint32_t(d.scene.findObject("Cube") - d.scene.objects.data());
    d.scene.objects[cube].worldFromObject =
        glm::rotate(glm::mat4(1.0f), 0.5f, glm::vec3(0, 1, 0)) * d.scene.objects[cube].worldFromObject;
    d.gpuScene->updateObjects(d.scene);
    const std::vector<float> turnedCube = expectFrame("the cube turned", true);
    // Zero transfer: the objects go black (the background stays).
    ctx.runOnce([&](VkCommandBuffer cmd) {
        vkCmdFillBuffer(cmd, d.baked.pass->shownTransfer().handle(), 0, VK_WHOLE_SIZE, 0);
    });
    configure(pass);
    EXPECT_EQ(render(pass), turnedCube) << "an unreported write: the radiance kept";
    EXPECT_EQ(pass.radiancePasses(), passes);
    pass.transferWritten();
    const std::vector<float> black = expectFrame("the write reported", true);
    EXPECT_NE(black, turnedCube);
    // A write reported with its vertex range: those vertices alone are shaded again. The first half of the
    // vertices gets 0.25 in every coefficient; reported as written elsewhere (the last vertex), the image keeps
    // its old radiance there; reported where it was, it equals a fresh pass's.
    const uint32_t half = d.gpuScene->vertexCount() / 2;
    ctx.runOnce([&](VkCommandBuffer cmd) {
        vkCmdFillBuffer(cmd, d.baked.pass->shownTransfer().handle(), 0,
                        VkDeviceSize(half) * d.baked.pass->shownStrideBytes(), 0x3e800000u);
    });
    const glm::uvec2 elsewhere(d.gpuScene->vertexCount() - 1, 1), written(0, half);
    pass.transferWritten(std::span(&elsewhere, 1));
    configure(pass);
    EXPECT_EQ(render(pass), black) << "only the reported range is shaded again";
    EXPECT_EQ(pass.radiancePasses(), ++passes);
    pass.transferWritten(std::span(&written, 1));
    const std::vector<float> halfWritten = expectFrame("a range's write reported", true);
    EXPECT_NE(halfWritten, black);
    // Scattered ranges, one of them not a multiple of 64 long and one across a 64-vertex boundary, are shaded in
    // one dispatch over their 64-vertex pieces (RadiancePush::ranged): the image equals a fresh pass's.
    const glm::uvec2 scattered[] = {{3, 70}, {half + 100, 130}, {d.gpuScene->vertexCount() - 5, 5}};
    ctx.runOnce([&](VkCommandBuffer cmd) {
        for (const glm::uvec2& r : scattered)
            vkCmdFillBuffer(cmd, d.baked.pass->shownTransfer().handle(),
                            VkDeviceSize(r.x) * d.baked.pass->shownStrideBytes(),
                            VkDeviceSize(r.y) * d.baked.pass->shownStrideBytes(), 0x3f000000u);
    });
    pass.transferWritten(scattered);
    EXPECT_NE(expectFrame("scattered ranges' writes reported", true), halfWritten);
}
