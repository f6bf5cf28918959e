// tests/gpu/render_reference_test.cpp: the renderer's PRT shading checked pixel by pixel against an independent
// CPU reference (prt_reference.h), under an asymmetric probe, with objects turned about tilted axes and one
// mirrored, over a floor they shadow.
// Why it is independent: the renderer turns the probe's SH lighting into each object's frame (ScenePass,
// sh::rotateRgbMany) and dots it with the frame-space transfer on the device, then rasterizes and tone-maps on
// the device. The reference instead takes the bake's world-space export (transfer::exportNpy, as `vkprt bake
// --export-npy` writes it), projects the probe in world axes by its own quadrature, never rotates lighting, and
// rasterizes, tone-maps and sRGB-encodes on the CPU from the definitions. A wrong lighting rotation (R for R^T in
// the frame, a mirror mishandled) changes the render and not the reference. Both read the same bake, so the bake
// itself is checked elsewhere (transfer_test.cpp, and render_test.cpp's shadow values by ray casting).
#include "gpu_fixture.h"
#include "prt_reference.h"

#include <cmath>

#include <glm/gtc/matrix_transform.hpp>

#include "render/renderer.h"
#include "transfer/bake.h"

using namespace vkprt;
using vkprt::test::GpuTest;

namespace {

// Off-axis lobes of different colours and widths over a dim sky: energy in every band 1-4, no symmetry
// (glTF axes, +y up).
glm::vec3 asymmetricSky(glm::vec3 d) {
    const struct {
        glm::vec3 axis, colour;
        float sharpness;
    } lobes[] = {{{0.5f, 0.75f, 0.45f}, {1.4f, 1.1f, 0.7f}, 6.0f},
                 {{-0.85f, 0.35f, -0.4f}, {0.35f, 0.55f, 1.3f}, 4.0f},
                 {{0.4f, 0.1f, -0.9f}, {0.5f, 0.9f, 0.35f}, 3.0f}};
    glm::vec3 c = glm::vec3(0.10f, 0.12f, 0.16f) + 0.08f * std::max(d.y, 0.0f);
    for (const auto& l : lobes) c += l.colour * std::exp(l.sharpness * (glm::dot(d, glm::normalize(l.axis)) - 1.0f));
    return c;
}

glm::mat4 turned(glm::vec3 at, float degrees, glm::vec3 axis) {
    return glm::rotate(glm::translate(glm::mat4(1.0f), at), glm::radians(degrees), glm::normalize(axis));
}

// The default scene's floor, cube and sphere meshes: a cube turned about a tilted axis, a mirrored cube (a turn
// about another tilted axis times scale(-1, 1, 1)), a sphere turned about a third, all clear of the floor.
Scene tiltedScene() {
    Result<Scene> loaded = loadScene(PRT_SOURCE_DIR "/scenes/sphere_cube.gltf");
    if (!loaded) throw std::runtime_error(loaded.error().message);
    Scene s;
    auto add = [&](const char* mesh, const char* name, glm::mat4 worldFromObject, glm::vec4 colour) {
        const Object* from = loaded->findObject(mesh);
        s.meshes.push_back(loaded->meshes[from->mesh]);
        Object o;
        o.name = name;
        o.mesh = uint32_t(s.meshes.size() - 1);
        o.worldFromObject = worldFromObject;
        o.baseColor = colour;
        s.objects.push_back(o);
    };
    add("Floor", "Floor", glm::mat4(1.0f), {0.8f, 0.8f, 0.8f, 1.0f});
    add("Cube", "TiltedCube", turned({-1.4f, 0.75f, 0.2f}, 40.0f, {1.0f, 1.0f, 0.5f}), {0.2f, 0.4f, 0.8f, 1.0f});
    add("Cube", "MirroredCube",
        turned({1.3f, 0.75f, -0.3f}, 55.0f, {-0.3f, 0.8f, 0.6f}) * glm::scale(glm::mat4(1.0f), {-1.0f, 1.0f, 1.0f}),
        {0.85f, 0.6f, 0.2f, 1.0f});
    add("Sphere", "TiltedSphere",
        turned({0.1f, 0.7f, 1.0f}, 70.0f, {0.7f, 0.2f, -0.7f}) * glm::scale(glm::mat4(1.0f), glm::vec3(0.8f)),
        {0.8f, 0.3f, 0.25f, 1.0f});
    return s;
}

struct Comparison {
    size_t covered = 0, compared = 0, over = 0, coverageMismatch = 0;
    int worst = 0;
    glm::uvec2 worstPixel{0};
    std::vector<size_t> comparedPerObject;
};

// Compares the render's 8-bit pixels with the reference's, over pixels covered by the same object in its whole
// 3x3 neighbourhood (in the reference), covered in the render, and not near a crease: every channel within
// `tolerance`. Silhouettes are left out because the two rasterizers may give a pixel centre on an edge to
// different sides, creases (a cube's edges, seams) because the interpolated value jumps there. Where the
// reference's 3x3 neighbourhood is all one object or all background, the render's coverage must agree.
Comparison compare(const RenderedFrame& frame, const test::ReferenceImage& ref, int tolerance, size_t objects) {
    Comparison c;
    c.comparedPerObject.assign(objects, 0);
    for (uint32_t y = 0; y < ref.height; ++y)
        for (uint32_t x = 0; x < ref.width; ++x) {
            const size_t i = size_t(y) * ref.width + x;
            const int object = ref.object[i];
            bool uniform = true;
            for (int dy = -1; dy <= 1; ++dy)
                for (int dx = -1; dx <= 1; ++dx) {
                    int nx = std::clamp(int(x) + dx, 0, int(ref.width) - 1);
                    int ny = std::clamp(int(y) + dy, 0, int(ref.height) - 1);
                    uniform &= ref.object[size_t(ny) * ref.width + nx] == object;
                }
            const float* hdr = &frame.hdr.rgba[4 * i];
            const bool renderCovered = std::max({hdr[0], hdr[1], hdr[2]}) > 0.0f;
            if (uniform && renderCovered != (object >= 0)) ++c.coverageMismatch;
            if (object < 0) continue;
            ++c.covered;
            if (!uniform || !renderCovered || ref.nearCrease[i]) continue;
            ++c.compared;
            ++c.comparedPerObject[size_t(object)];
            const glm::vec3 r = ref.radiance[i];
            int worst = 0;
            for (int k = 0; k < 3; ++k)
                worst = std::max(worst, std::abs(int(frame.rgba8[4 * i + k]) - int(test::clampToSrgb8(r[k]))));
            if (worst > tolerance) ++c.over;
            if (worst > c.worst) {
                c.worst = worst;
                c.worstPixel = {x, y};
            }
        }
    return c;
}

struct Fixture {
    Scene scene;
    transfer::Baked baked;
    test::WorldExport world;
    std::vector<glm::vec3> lighting; // world axes, from the probe's texels
    Probe probe;
    ViewSettings view;
};

Fixture bakeTilted(vk::Context& ctx) {
    Fixture f{tiltedScene(), {}, {}, {}, {}, {}};
    transfer::BakeRequest request;
    request.settings = {256, 5, 7, false};
    Result<transfer::Baked> baked = transfer::bakeScene(&ctx, f.scene, request);
    if (!baked) throw std::runtime_error(baked.error().message);
    f.baked = std::move(baked.value());
    f.world = test::exportWorld(f.scene, f.baked.result, "tilted");
    f.probe = test::latLongProbe(256, 128, asymmetricSky);
    f.lighting = test::projectLatLongWorld(f.probe, 5);
    f.view.width = 160;
    f.view.height = 90;
    f.view.background = false;
    f.view.camera.eye = {0.5f, 2.6f, 3.9f};
    f.view.camera.target = {0.0f, 0.4f, 0.0f};
    f.view.camera.fovYDegrees = 45.0f;
    f.view.camera.nearPlane = 0.5f;
    f.view.camera.farPlane = 20.0f;
    return f;
}

std::string describe(const Comparison& c, const test::ReferenceImage& ref) {
    std::string s = "compared " + std::to_string(c.compared) + " of " + std::to_string(c.covered) +
                    " covered pixels, " + std::to_string(c.over) + " over the tolerance, worst " + std::to_string(c.worst) +
                    "/255 at (" + std::to_string(c.worstPixel.x) + ", " + std::to_string(c.worstPixel.y) + ") on object " +
                    std::to_string(ref.object[size_t(c.worstPixel.y) * ref.width + c.worstPixel.x]);
    return s;
}

} // namespace

// The Diffuse display mode, albedo x sum L_i T_i, against the reference: the lighting turned into each tilted
// and mirrored object's frame must give what the world-space transfer gives under world lighting. Then the same
// with the ambient fill (the unshadowed term, which the device evaluates from each normal turned into the
// object's frame, the reference from the world normal): the mirrored object's frame must agree there too.
TEST_F(GpuTest, TiltedAndMirroredObjectsMatchTheWorldSpaceReference) {
    vk::Context& ctx = context();
    Fixture f = bakeTilted(ctx);
    ASSERT_FALSE(f.baked.result.loopBudgetExceeded);
    GpuScene gpuScene(ctx, f.scene);
    ScenePass pass(ctx);
    pass.setProbe(f.probe);
    pass.setTransfer({&f.baked.pass->shownTransfer(), 5, false, f.baked.pass->shownStrideBytes()});
    ToneMapPass toneMap(ctx);
    // The probe is what the test needs: every band 1-4 carries a good share of band 0's energy.
    auto bandEnergy = [&](int l) {
        float e = 0.0f;
        for (int i = l * l; i < (l + 1) * (l + 1); ++i) e += glm::dot(f.lighting[size_t(i)], f.lighting[size_t(i)]);
        return e;
    };
    for (int l = 1; l < 5; ++l) EXPECT_GT(bandEnergy(l), 0.01f * bandEnergy(0)) << "band " << l;
    for (float ambient : {0.0f, 0.5f}) {
        SCOPED_TRACE("ambient " + std::to_string(ambient));
        pass.setAmbient(ambient);
        RenderedFrame frame = renderOffscreen(ctx, gpuScene, pass, toneMap, f.view, 0.0f, TONEMAP_CLAMP);
        test::ReferenceImage ref =
            test::rasterize(f.scene, f.world, test::vertexRadiance(f.scene, f.world, f.lighting, ambient),
                            f.view.camera, f.view.width, f.view.height);
        Comparison c = compare(frame, ref, 2, f.scene.objects.size());
        EXPECT_EQ(c.over, 0u) << describe(c, ref);
        EXPECT_EQ(c.coverageMismatch, 0u) << "pixels well inside an object or the background differ in coverage";
        EXPECT_GT(double(c.compared), 0.85 * double(c.covered)) << describe(c, ref);
        for (size_t o = 0; o < f.scene.objects.size(); ++o)
            EXPECT_GT(c.comparedPerObject[o], 100u) << f.scene.objects[o].name << " is compared over enough pixels";
    }
}
