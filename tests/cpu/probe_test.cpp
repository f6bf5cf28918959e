// tests/cpu/probe_test.cpp: light-probe loading (EXR variants, Radiance HDR, malformed files), layout choice,
// texel clean-up, the sampling convention of shaders/shared/probe_mapping.h and texel solid angles.
#include <gtest/gtest.h>

#include "temp_dir_test.h"

#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <limits>
#include <string>
#include <vector>

#include <Imath/half.h>
#include <OpenEXR/ImfChannelList.h>
#include <OpenEXR/ImfFrameBuffer.h>
#include <OpenEXR/ImfHeader.h>
#include <OpenEXR/ImfOutputFile.h>
#include <OpenEXR/ImfRgbaFile.h>
#include <OpenEXR/ImfTiledOutputFile.h>

#include "core/file_io.h"
#include "image/image_io.h"
#include "math/sh.h"
#include "math/sh_projection.h"
#include "scene/probe_projection.h"
#include "scene/probe.h"
#include "shared/probe_mapping.h"

namespace vkprt {
namespace {

namespace fs = std::filesystem;
constexpr double kPi = 3.14159265358979323846;

using ProbeTest = test::TempDirTest;

// An EXR written directly with OpenEXR, for the variants writeExr never produces.
struct ExrSpec {
    int width = 0, height = 0;
    int originX = 0, originY = 0; // data window origin
    std::vector<std::string> channels;
    Imf::PixelType type = Imf::FLOAT;
    bool tiled = false;
};

// `values` holds width*height*channels floats, channels interleaved in the order of spec.channels.
void writeTestExr(const std::string& file, const ExrSpec& spec, const std::vector<float>& values) {
    const size_t n = spec.channels.size();
    ASSERT_EQ(values.size(), size_t(spec.width) * spec.height * n);
    Imath::Box2i data(Imath::V2i(spec.originX, spec.originY),
                      Imath::V2i(spec.originX + spec.width - 1, spec.originY + spec.height - 1));
    Imath::Box2i display(Imath::V2i(0, 0), Imath::V2i(spec.width - 1, spec.height - 1));
    Imf::Header header(display, data);
    std::vector<Imath::half> halves(values.begin(), values.end());
    const bool half = spec.type == Imf::HALF;
    const size_t valueBytes = half ? sizeof(Imath::half) : sizeof(float);
    const char* base =
        half ? reinterpret_cast<const char*>(halves.data()) : reinterpret_cast<const char*>(values.data());
    Imf::FrameBuffer frameBuffer;
    for (size_t c = 0; c < n; ++c) {
        header.channels().insert(spec.channels[c], Imf::Channel(spec.type));
        frameBuffer.insert(spec.channels[c], Imf::Slice::Make(spec.type, base + c * valueBytes, data, n * valueBytes,
                                                              n * valueBytes * spec.width));
    }
    if (spec.tiled) {
        header.setTileDescription(Imf::TileDescription(16, 16, Imf::ONE_LEVEL));
        Imf::TiledOutputFile out(file.c_str(), header);
        out.setFrameBuffer(frameBuffer);
        out.writeTiles(0, out.numXTiles() - 1, 0, out.numYTiles() - 1);
    } else {
        Imf::OutputFile out(file.c_str(), header);
        out.setFrameBuffer(frameBuffer);
        out.writePixels(spec.height);
    }
}

// Distinct, non-negative values with a fractional part that half floats cannot hold exactly.
std::vector<float> pattern(size_t count, float scale = 1.0f) {
    std::vector<float> values(count);
    for (size_t i = 0; i < count; ++i) values[i] = scale * (0.001f + 0.37f * float(i) + 0.0123f * float(i % 7));
    return values;
}

float halfRounded(float v) { return float(Imath::half(v)); }

void writeBytes(const std::string& file, const std::vector<uint8_t>& bytes) {
    std::ofstream out(file, std::ios::binary);
    out.write(reinterpret_cast<const char*>(bytes.data()), std::streamsize(bytes.size()));
}

void expectOneLineErrorNaming(const Result<Probe>& probe, const std::string& file) {
    ASSERT_FALSE(probe.ok()) << file << " loaded";
    const std::string& message = probe.error().message;
    EXPECT_NE(message.find(file), std::string::npos) << message;
    EXPECT_EQ(message.find('\n'), std::string::npos) << message;
    EXPECT_EQ(message.find('\r'), std::string::npos) << message;
}

// ---- EXR variants -------------------------------------------------------------------------------------------

TEST_F(ProbeTest, ExrRgbaHalfRoundTrip) {
    ImageRgba32f image{16, 8, pattern(16 * 8 * 4, 0.01f)};
    ASSERT_TRUE(writeExr(path("half.exr"), image, true).ok());
    Result<Probe> probe = loadProbe(path("half.exr"));
    ASSERT_TRUE(probe.ok()) << probe.error().message;
    EXPECT_EQ(probe->path, path("half.exr"));
    EXPECT_EQ(probe->width, 16u);
    EXPECT_EQ(probe->height, 8u);
    EXPECT_EQ(probe->layout, ProbeLayout::LatLong);
    ASSERT_EQ(probe->rgb.size(), 16u * 8u * 3u);
    for (size_t i = 0; i < 16 * 8; ++i)
        for (size_t c = 0; c < 3; ++c) ASSERT_EQ(probe->rgb[3 * i + c], halfRounded(image.rgba[4 * i + c])) << i;
}

TEST_F(ProbeTest, ExrRgbaFloatRoundTripIsExact) {
    ImageRgba32f image{16, 8, pattern(16 * 8 * 4, 0.01f)};
    ASSERT_TRUE(writeExr(path("float.exr"), image, false).ok());
    Result<Probe> probe = loadProbe(path("float.exr"));
    ASSERT_TRUE(probe.ok()) << probe.error().message;
    for (size_t i = 0; i < 16 * 8; ++i)
        for (size_t c = 0; c < 3; ++c) ASSERT_EQ(probe->rgb[3 * i + c], image.rgba[4 * i + c]) << i;
}

TEST_F(ProbeTest, ExrRgbOnlyFloat) {
    std::vector<float> values = pattern(12 * 6 * 3);
    writeTestExr(path("rgb.exr"), {.width = 12, .height = 6, .channels = {"R", "G", "B"}}, values);
    Result<Probe> probe = loadProbe(path("rgb.exr"));
    ASSERT_TRUE(probe.ok()) << probe.error().message;
    EXPECT_EQ(probe->rgb, values);
}

TEST_F(ProbeTest, ExrBgrOrderIsReadByName) {
    std::vector<float> bgr = pattern(8 * 4 * 3);
    writeTestExr(path("bgr.exr"), {.width = 8, .height = 4, .channels = {"B", "G", "R"}}, bgr);
    Result<Probe> probe = loadProbe(path("bgr.exr"));
    ASSERT_TRUE(probe.ok()) << probe.error().message;
    for (size_t i = 0; i < 8 * 4; ++i) {
        EXPECT_EQ(probe->rgb[3 * i + 0], bgr[3 * i + 2]);
        EXPECT_EQ(probe->rgb[3 * i + 2], bgr[3 * i + 0]);
    }
}

TEST_F(ProbeTest, ExrTiledHalf) {
    std::vector<float> values = pattern(40 * 20 * 4, 0.1f); // 16x16 tiles, partial at the edges
    ExrSpec spec{.width = 40, .height = 20, .channels = {"R", "G", "B", "A"}, .type = Imf::HALF, .tiled = true};
    writeTestExr(path("tiled.exr"), spec, values);
    Result<Probe> probe = loadProbe(path("tiled.exr"));
    ASSERT_TRUE(probe.ok()) << probe.error().message;
    ASSERT_EQ(probe->width, 40u);
    for (size_t i = 0; i < 40 * 20; ++i)
        for (size_t c = 0; c < 3; ++c) ASSERT_EQ(probe->rgb[3 * i + c], halfRounded(values[4 * i + c])) << i;
}

TEST_F(ProbeTest, ExrLuminanceOnlyIsGrey) {
    std::vector<float> y = pattern(10 * 5);
    writeTestExr(path("y.exr"), {.width = 10, .height = 5, .channels = {"Y"}}, y);
    Result<Probe> probe = loadProbe(path("y.exr"), ProbeLayoutRequest::LatLong);
    ASSERT_TRUE(probe.ok()) << probe.error().message;
    for (size_t i = 0; i < y.size(); ++i)
        for (size_t c = 0; c < 3; ++c) ASSERT_EQ(probe->rgb[3 * i + c], y[i]) << i;
}

TEST_F(ProbeTest, ExrLuminanceChromaIsConvertedToRgb) {
    // A constant colour survives chroma sub-sampling; YC storage rounds it to a few per cent.
    const Imf::Rgba colour(0.5f, 0.25f, 0.125f, 1.0f);
    std::vector<Imf::Rgba> pixels(16 * 8, colour);
    {
        Imf::RgbaOutputFile out(path("yc.exr").c_str(), 16, 8, Imf::WRITE_YC);
        out.setFrameBuffer(pixels.data(), 1, 16);
        out.writePixels(8);
    }
    Result<Probe> probe = loadProbe(path("yc.exr"));
    ASSERT_TRUE(probe.ok()) << probe.error().message;
    glm::vec3 t = probe->texel(5, 3);
    EXPECT_NEAR(t.r, 0.5f, 0.02f);
    EXPECT_NEAR(t.g, 0.25f, 0.01f);
    EXPECT_NEAR(t.b, 0.125f, 0.01f);
}

TEST_F(ProbeTest, ExrDataWindowNotAtOrigin) {
    std::vector<float> values = pattern(8 * 4 * 3);
    ExrSpec spec{.width = 8, .height = 4, .originX = 5, .originY = -3, .channels = {"R", "G", "B"}};
    writeTestExr(path("window.exr"), spec, values);
    Result<Probe> probe = loadProbe(path("window.exr"));
    ASSERT_TRUE(probe.ok()) << probe.error().message;
    EXPECT_EQ(probe->width, 8u);
    EXPECT_EQ(probe->height, 4u);
    EXPECT_EQ(probe->rgb, values); // the data window's top-left pixel is texel (0, 0)
}

TEST_F(ProbeTest, ExrWithoutColourChannelsNamesWhatItHas) {
    writeTestExr(path("depth.exr"), {.width = 4, .height = 2, .channels = {"Z", "N.x"}}, pattern(4 * 2 * 2));
    Result<Probe> probe = loadProbe(path("depth.exr"));
    expectOneLineErrorNaming(probe, path("depth.exr"));
    EXPECT_NE(probe.error().message.find("Z"), std::string::npos) << probe.error().message;
    EXPECT_NE(probe.error().message.find("N.x"), std::string::npos) << probe.error().message;
}

// ---- Radiance HDR -------------------------------------------------------------------------------------------

TEST_F(ProbeTest, HdrRoundTripWithinRgbePrecision) {
    // RGBE shares one exponent per texel, so precision is relative to the texel's largest component.
    std::vector<float> rgb(32 * 16 * 3);
    for (size_t i = 0; i < 32 * 16; ++i) {
        float scale = std::pow(10.0f, float(i % 9) - 3.0f); // 1e-3 .. 1e5
        rgb[3 * i + 0] = scale * 1.0f;
        rgb[3 * i + 1] = scale * (0.5f + 0.001f * float(i % 13));
        rgb[3 * i + 2] = scale * 0.7f;
    }
    for (const char* name : {"probe.hdr", "probe.pic", "PROBE.HDR"}) {
        ASSERT_TRUE(writeHdr(path(name), 32, 16, rgb.data()).ok());
        Result<Probe> probe = loadProbe(path(name));
        ASSERT_TRUE(probe.ok()) << probe.error().message;
        ASSERT_EQ(probe->width, 32u);
        ASSERT_EQ(probe->height, 16u);
        EXPECT_EQ(probe->layout, ProbeLayout::LatLong);
        for (size_t i = 0; i < 32 * 16; ++i) {
            float largest = std::max({rgb[3 * i], rgb[3 * i + 1], rgb[3 * i + 2]});
            for (size_t c = 0; c < 3; ++c)
                ASSERT_NEAR(probe->rgb[3 * i + c], rgb[3 * i + c], 0.01f * largest) << name << " texel " << i;
        }
    }
}

// ---- layout ---------------------------------------------------------------------------------------------------

TEST_F(ProbeTest, LayoutIsDetectedFromTheAspectRatio) {
    std::vector<float> rgb(24 * 24 * 3, 1.0f);
    ASSERT_TRUE(writeHdr(path("square.hdr"), 24, 24, rgb.data()).ok());
    ASSERT_TRUE(writeHdr(path("wide.hdr"), 24, 12, rgb.data()).ok());
    ASSERT_TRUE(writeHdr(path("three_two.hdr"), 24, 16, rgb.data()).ok());
    EXPECT_EQ(loadProbe(path("square.hdr")).value().layout, ProbeLayout::Angular);
    EXPECT_EQ(loadProbe(path("wide.hdr")).value().layout, ProbeLayout::LatLong);

    Result<Probe> odd = loadProbe(path("three_two.hdr"));
    expectOneLineErrorNaming(odd, path("three_two.hdr"));
    EXPECT_NE(odd.error().message.find("24 x 16"), std::string::npos) << odd.error().message;
    EXPECT_NE(odd.error().message.find("--probe-layout"), std::string::npos) << odd.error().message;
}

TEST_F(ProbeTest, ExplicitLayoutOverridesDetection) {
    std::vector<float> rgb(24 * 24 * 3, 1.0f);
    ASSERT_TRUE(writeHdr(path("square.hdr"), 24, 24, rgb.data()).ok());
    ASSERT_TRUE(writeHdr(path("three_two.hdr"), 24, 16, rgb.data()).ok());
    EXPECT_EQ(loadProbe(path("square.hdr"), ProbeLayoutRequest::LatLong).value().layout, ProbeLayout::LatLong);
    EXPECT_EQ(loadProbe(path("three_two.hdr"), ProbeLayoutRequest::LatLong).value().layout, ProbeLayout::LatLong);
    EXPECT_EQ(loadProbe(path("square.hdr"), ProbeLayoutRequest::Angular).value().layout, ProbeLayout::Angular);
    Result<Probe> notSquare = loadProbe(path("three_two.hdr"), ProbeLayoutRequest::Angular);
    expectOneLineErrorNaming(notSquare, path("three_two.hdr"));
    EXPECT_NE(notSquare.error().message.find("square"), std::string::npos) << notSquare.error().message;
}

TEST(ProbeLayoutName, ParsesLatLongAndAngular) {
    EXPECT_EQ(parseProbeLayout("latlong").value(), ProbeLayout::LatLong);
    EXPECT_EQ(parseProbeLayout("Angular").value(), ProbeLayout::Angular);
    Result<ProbeLayout> cube = parseProbeLayout("cube");
    ASSERT_FALSE(cube.ok());
    EXPECT_NE(cube.error().message.find("--probe-layout"), std::string::npos);
    EXPECT_NE(cube.error().message.find("'cube'"), std::string::npos);
    EXPECT_FALSE(parseProbeLayout("auto").ok()); // the CLI resolves "auto" before calling this
    EXPECT_FALSE(parseProbeLayout("").ok());
}

// ---- malformed input ------------------------------------------------------------------------------------------

TEST_F(ProbeTest, MalformedFilesGiveOneLineErrors) {
    ImageRgba32f image{64, 32, pattern(64 * 32 * 4, 0.01f)};
    ASSERT_TRUE(writeExr(path("valid.exr"), image).ok());
    std::vector<uint8_t> valid = readFileBytes(path("valid.exr")).value();
    ASSERT_GT(valid.size(), 200u);
    writeBytes(path("empty.exr"), {});
    writeBytes(path("empty.hdr"), {});
    writeBytes(path("head.exr"), std::vector<uint8_t>(valid.begin(), valid.begin() + 100));
    writeBytes(path("half.exr"), std::vector<uint8_t>(valid.begin(), valid.begin() + valid.size() / 2));
    std::vector<uint8_t> garbage(4096);
    for (size_t i = 0; i < garbage.size(); ++i) garbage[i] = uint8_t((i * 2654435761u) >> 13);
    writeBytes(path("garbage.exr"), garbage);
    std::vector<uint8_t> fakeMagic = garbage;
    const uint8_t exrMagicAndVersion[8] = {0x76, 0x2f, 0x31, 0x01, 2, 0, 0, 0}; // then junk
    std::copy_n(exrMagicAndVersion, 8, fakeMagic.begin());
    writeBytes(path("fake_magic.exr"), fakeMagic);
    writeBytes(path("text.hdr"), std::vector<uint8_t>{'h', 'e', 'l', 'l', 'o', '\n'});
    std::vector<uint8_t> rgba8(8 * 4 * 4, 200);
    ASSERT_TRUE(writePng(path("image.png"), 8, 4, rgba8.data()).ok());
    fs::copy_file(path("image.png"), path("png_renamed.hdr"));
    writeBytes(path("probe.xyz"), garbage);
    writeBytes(path("noextension"), garbage);
    fs::create_directory(path("folder.exr"));
    fs::create_directory(path("folder.hdr"));

    for (const char* name : {"missing.exr", "missing.hdr", "empty.exr", "empty.hdr", "head.exr", "half.exr",
                             "garbage.exr", "fake_magic.exr", "text.hdr", "png_renamed.hdr", "probe.xyz", "noextension",
                             "folder.exr", "folder.hdr"}) {
        SCOPED_TRACE(name);
        expectOneLineErrorNaming(loadProbe(path(name)), path(name));
    }
    EXPECT_NE(loadProbe(path("png_renamed.hdr")).error().message.find("not a Radiance HDR file"), std::string::npos);
    EXPECT_NE(loadProbe(path("probe.xyz")).error().message.find("unsupported probe format '.xyz' (use .exr or .hdr)"),
              std::string::npos);
    EXPECT_NE(loadProbe(path("missing.exr")).error().message.find("not found"), std::string::npos);
    EXPECT_NE(loadProbe(path("folder.exr")).error().message.find("folder"), std::string::npos);
}

std::vector<uint8_t> radianceFile(const std::string& resolution, std::vector<uint8_t> pixelBytes) {
    std::string header = "#?RADIANCE\nFORMAT=32-bit_rle_rgbe\n\n" + resolution + "\n";
    pixelBytes.insert(pixelBytes.begin(), header.begin(), header.end());
    return pixelBytes;
}

// stb_image 2.27 hangs on some of these and reads uninitialised memory on others; the loader must refuse them.
TEST_F(ProbeTest, CorruptHdrPixelDataIsAnError) {
    std::vector<float> rgb = pattern(64 * 32 * 3);
    ASSERT_TRUE(writeHdr(path("full.hdr"), 64, 32, rgb.data()).ok()); // width >= 8: run-length encoded rows
    std::vector<uint8_t> bytes = readFileBytes(path("full.hdr")).value();
    writeBytes(path("cut.hdr"), std::vector<uint8_t>(bytes.begin(), bytes.begin() + bytes.size() / 2));
    writeBytes(path("zero_run.hdr"), radianceFile("-Y 2 +X 16", {2, 2, 0, 16, 0, 0, 0, 0}));
    writeBytes(path("long_run.hdr"), radianceFile("-Y 2 +X 16", {2, 2, 0, 16, 128 + 17, 1}));
    writeBytes(path("cut_flat.hdr"), radianceFile("-Y 2 +X 4", std::vector<uint8_t>(20, 1))); // needs 32 bytes
    writeBytes(path("huge.hdr"), radianceFile("-Y 16000000 +X 16000000", std::vector<uint8_t>(64, 1)));
    writeBytes(path("no_format.hdr"), {'#', '?', 'R', 'G', 'B', 'E', '\n', '\n', '-', 'Y', ' ', '1', ' ', '+', 'X', ' ',
                                       '1', '\n', 1, 1, 1, 1});
    for (const char* name : {"cut.hdr", "zero_run.hdr", "long_run.hdr", "cut_flat.hdr", "huge.hdr", "no_format.hdr"}) {
        SCOPED_TRACE(name);
        expectOneLineErrorNaming(loadProbe(path(name)), path(name));
    }
    EXPECT_NE(loadProbe(path("cut.hdr")).error().message.find("truncated"), std::string::npos);
    EXPECT_NE(loadProbe(path("huge.hdr")).error().message.find("too large"), std::string::npos);
    // A complete flat (width < 8) file with the same header does load.
    writeBytes(path("flat.hdr"), radianceFile("-Y 2 +X 4", std::vector<uint8_t>(32, 128)));
    Result<Probe> flat = loadProbe(path("flat.hdr"), ProbeLayoutRequest::LatLong);
    ASSERT_TRUE(flat.ok()) << flat.error().message;
    EXPECT_EQ(flat->texel(3, 1), glm::vec3(0.5f)); // RGBE (128, 128, 128, 128) = 128 * 2^(128 - 136)
}

TEST_F(ProbeTest, NonFiniteAndNegativeTexelsBecomeZeroWithOneWarningEach) {
    std::vector<float> values = pattern(8 * 4 * 3);
    const float nan = std::numeric_limits<float>::quiet_NaN(), inf = std::numeric_limits<float>::infinity();
    values[0] = nan, values[4] = inf, values[8] = -inf, values[20] = nan, values[30] = -2.5f, values[31] = -1e-3f;
    writeTestExr(path("bad.exr"), {.width = 8, .height = 4, .channels = {"R", "G", "B"}}, values);

    ::testing::internal::CaptureStderr();
    Result<Probe> probe = loadProbe(path("bad.exr"));
    const std::string log = ::testing::internal::GetCapturedStderr();
    ASSERT_TRUE(probe.ok()) << probe.error().message;
    for (size_t i = 0; i < values.size(); ++i) {
        bool bad = !std::isfinite(values[i]) || values[i] < 0.0f;
        ASSERT_EQ(probe->rgb[i], bad ? 0.0f : values[i]) << i;
    }
    auto count = [&](const std::string& what) {
        size_t n = 0;
        for (size_t at = log.find(what); at != std::string::npos; at = log.find(what, at + 1)) ++n;
        return n;
    };
    EXPECT_EQ(count("4 NaN or infinite values"), 1u) << log;
    EXPECT_EQ(count("2 negative values"), 1u) << log;
}

// ---- sampling convention --------------------------------------------------------------------------------------

// A probe whose texels hold the direction through their own centre.
Probe directionProbe(ProbeLayout layout, uint32_t width, uint32_t height) {
    Probe probe;
    probe.layout = layout;
    probe.width = width;
    probe.height = height;
    probe.rgb.resize(size_t(width) * height * 3);
    for (uint32_t y = 0; y < height; ++y) {
        for (uint32_t x = 0; x < width; ++x) {
            glm::vec2 uv((x + 0.5f) / width, (y + 0.5f) / height);
            glm::vec3 d = layout == ProbeLayout::LatLong ? gpu::directionFromLatLongUv(uv)
                                                         : gpu::directionFromAngularUv(uv);
            std::copy_n(&d.x, 3, &probe.rgb[(size_t(y) * width + x) * 3]);
        }
    }
    return probe;
}

TEST(ProbeSampling, LatLongAxesLandOnExpectedTexels) {
    const uint32_t w = 64, h = 32;
    Probe probe = directionProbe(ProbeLayout::LatLong, w, h);
    auto expectTexel = [&](glm::vec3 d, uint32_t x, uint32_t y) {
        EXPECT_EQ(probe.sampleNearest(d), probe.texel(x, y)) << d.x << " " << d.y << " " << d.z;
    };
    expectTexel({0, 0, -1}, w / 2, h / 2);     // image centre looks along -z
    expectTexel({1, 0, 0}, 3 * w / 4, h / 2);  // u grows toward +x
    expectTexel({-1, 0, 0}, w / 4, h / 2);
    expectTexel({0, 0, 1}, 0, h / 2);          // u = 1 wraps to column 0, next to the seam behind the viewer
    EXPECT_GT(probe.sampleNearest({0, 1, 0}).y, 0.99f);  // row 0 is straight up
    EXPECT_LT(probe.sampleNearest({0, -1, 0}).y, -0.99f);
    EXPECT_EQ(probe.sampleNearest({0.3f, 1, 0.2f}), probe.sampleNearest({0.6f, 2, 0.4f})); // length does not matter
}

TEST(ProbeSampling, AngularAxesLandOnExpectedTexels) {
    const uint32_t n = 64;
    Probe probe = directionProbe(ProbeLayout::Angular, n, n);
    auto expectTexel = [&](glm::vec3 d, uint32_t x, uint32_t y) {
        EXPECT_EQ(probe.sampleNearest(d), probe.texel(x, y)) << d.x << " " << d.y << " " << d.z;
    };
    expectTexel({0, 0, -1}, n / 2, n / 2);     // disc centre looks along -z
    expectTexel({1, 0, 0}, 3 * n / 4, n / 2);  // right is +x
    expectTexel({-1, 0, 0}, n / 4, n / 2);
    expectTexel({0, 1, 0}, n / 2, n / 4);      // up is +y
    expectTexel({0, -1, 0}, n / 2, 3 * n / 4);
    expectTexel({1e-3f, 0, 1}, n - 1, n / 2);  // just off +z: the right-hand rim
}

TEST(ProbeSampling, SampledTexelLooksAlongTheQueryDirection) {
    for (ProbeLayout layout : {ProbeLayout::LatLong, ProbeLayout::Angular}) {
        const uint32_t w = 128, h = layout == ProbeLayout::LatLong ? 64 : 128;
        Probe probe = directionProbe(layout, w, h);
        for (int i = 0; i < 2000; ++i) {
            // A deterministic spread over the sphere (Fibonacci spiral), skipping the poles of each mapping.
            float z = 1.0f - 2.0f * (i + 0.5f) / 2000.0f, phi = 2.39996323f * float(i);
            glm::vec3 d(std::sqrt(1 - z * z) * std::cos(phi), std::sqrt(1 - z * z) * std::sin(phi), z);
            if (layout == ProbeLayout::Angular && d.z > 0.95f) continue; // rim texels are coarse
            glm::vec3 texelDirection = probe.sampleNearest(d);
            EXPECT_GT(glm::dot(texelDirection, d), std::cos(0.08f)) << i;
        }
    }
}

TEST(ConstantProbe, IsLatLongAndUniform) {
    Probe probe = makeConstantProbe({1.0f, 0.5f, 0.25f});
    EXPECT_EQ(probe.layout, ProbeLayout::LatLong);
    EXPECT_EQ(probe.width, 64u);
    EXPECT_EQ(probe.height, 32u);
    EXPECT_EQ(probe.rgb.size(), 64u * 32u * 3u);
    EXPECT_EQ(probe.texel(63, 31), glm::vec3(1.0f, 0.5f, 0.25f));
    EXPECT_EQ(probe.sampleNearest({0.2f, -0.7f, 0.1f}), glm::vec3(1.0f, 0.5f, 0.25f));
    EXPECT_FALSE(probe.path.empty());
}

// ---- solid angles ---------------------------------------------------------------------------------------------

double solidAngleSum(const Probe& probe) {
    double sum = 0.0;
    for (uint32_t y = 0; y < probe.height; ++y)
        for (uint32_t x = 0; x < probe.width; ++x) sum += probeTexelSolidAngle(probe, x, y);
    return sum;
}

TEST(ProbeSolidAngle, LatLongMatchesClosedFormAndSumsToFourPi) {
    for (auto [w, h] : {std::pair{256u, 128u}, {100u, 50u}, {64u, 32u}, {33u, 17u}, {7u, 3u}}) {
        Probe probe = makeConstantProbe(glm::vec3(1.0f), w, h);
        EXPECT_NEAR(solidAngleSum(probe), 4.0 * kPi, 1e-9) << w << "x" << h;
        for (uint32_t y : {0u, h / 3, h - 1}) {
            double closed = (2.0 * kPi / w) * (std::cos(kPi * y / h) - std::cos(kPi * (y + 1) / h));
            EXPECT_NEAR(probeTexelSolidAngle(probe, w / 2, y), closed, 1e-15) << y;
            EXPECT_EQ(probeTexelSolidAngle(probe, 0, y), probeTexelSolidAngle(probe, w - 1, y));
        }
    }
}

TEST(ProbeSolidAngle, AngularSumsToFourPi) {
    for (uint32_t n : {256u, 255u, 100u, 64u, 33u, 16u}) {
        Probe probe;
        probe.layout = ProbeLayout::Angular;
        probe.width = probe.height = n;
        double tolerance = n >= 256 ? 1e-4 : 1e-3;
        EXPECT_NEAR(solidAngleSum(probe) / (4.0 * kPi), 1.0, tolerance) << n;
        EXPECT_EQ(probeTexelSolidAngle(probe, 0, 0), 0.0); // corner: outside the disc
    }
}

// Brute-force midpoint integral of the angular map's Jacobian over one texel, for comparison.
double referenceAngularTexel(uint32_t n, uint32_t x, uint32_t y) {
    const int m = 400;
    double sum = 0.0;
    for (int i = 0; i < m; ++i) {
        for (int j = 0; j < m; ++j) {
            double u = (x + (i + 0.5) / m) / n, v = (y + (j + 0.5) / m) / n;
            double a = 2 * u - 1, b = 1 - 2 * v, r = std::sqrt(a * a + b * b);
            if (r <= 1.0) sum += r > 1e-12 ? kPi * std::sin(kPi * r) / r : kPi * kPi;
        }
    }
    return sum * (4.0 / (double(n) * n)) / (double(m) * m);
}

bool texelInsideDisc(uint32_t n, uint32_t x, uint32_t y) {
    double farA = std::max(std::abs(2.0 * x / n - 1.0), std::abs(2.0 * (x + 1) / n - 1.0));
    double farB = std::max(std::abs(1.0 - 2.0 * y / n), std::abs(1.0 - 2.0 * (y + 1) / n));
    return farA * farA + farB * farB <= 1.0;
}

TEST(ProbeSolidAngle, AngularInteriorTexelsAreAccurate) {
    for (uint32_t n : {33u, 64u, 256u}) {
        Probe probe;
        probe.layout = ProbeLayout::Angular;
        probe.width = probe.height = n;
        // The centre, halfway out, and the outermost texel of the middle row that lies wholly inside the disc.
        uint32_t lastInside = n / 2;
        while (texelInsideDisc(n, lastInside + 1, n / 2)) ++lastInside;
        for (uint32_t x : {n / 2, 3 * n / 4, lastInside}) {
            double reference = referenceAngularTexel(n, x, n / 2);
            EXPECT_NEAR(probeTexelSolidAngle(probe, x, n / 2) / reference, 1.0, 1e-4) << n << " x=" << x;
        }
    }
}

TEST(ProbeSolidAngle, AngularRimTexelsGetOnlyTheirCoveredPart) {
    const uint32_t n = 64;
    Probe probe;
    probe.layout = ProbeLayout::Angular;
    probe.width = probe.height = n;
    // Texel (63, 32) straddles the rim at +x: its centre (a = 0.984) is inside.
    double covered = probeTexelSolidAngle(probe, n - 1, n / 2);
    EXPECT_GT(covered, 0.0);
    EXPECT_NEAR(covered / referenceAngularTexel(n, n - 1, n / 2), 1.0, 2e-2);
}

// ---- the bundled probes (scenes/probes) and those in ../shared/data ----------------------------------------------

// A 1024x512 lat-long probe of finite, non-negative radiance whose channel means are plausible for a sky.
void expectPlausibleProbe(const fs::path& path) {
    SCOPED_TRACE(path.string());
    Result<Probe> probe = loadProbe(path.string());
    ASSERT_TRUE(probe.ok()) << probe.error().message;
    EXPECT_EQ(probe->width, 1024u);
    EXPECT_EQ(probe->height, 512u);
    EXPECT_EQ(probe->layout, ProbeLayout::LatLong);
    double mean[3] = {0, 0, 0};
    for (size_t i = 0; i < probe->rgb.size(); ++i) {
        ASSERT_TRUE(std::isfinite(probe->rgb[i]) && probe->rgb[i] >= 0.0f) << i;
        mean[i % 3] += probe->rgb[i];
    }
    for (double& m : mean) {
        m /= double(probe->width) * probe->height;
        EXPECT_GT(m, 1e-3);
        EXPECT_LT(m, 1e2);
    }
}

// The probes that ship with the repository: always there, so this never skips.
TEST(BundledProbes, LoadWithPlausibleValues) {
    const fs::path probes = fs::path(PRT_SOURCE_DIR) / "scenes" / "probes";
    std::vector<fs::path> hdrs;
    for (const auto& e : fs::directory_iterator(probes))
        if (e.path().extension() == ".hdr") hdrs.push_back(e.path());
    std::sort(hdrs.begin(), hdrs.end());
    ASSERT_GE(hdrs.size(), 5u) << probes.string();
    EXPECT_TRUE(std::find(hdrs.begin(), hdrs.end(), probes / "potsdamer_platz_1k.hdr") != hdrs.end());
    for (const fs::path& p : hdrs) expectPlausibleProbe(p);
}

// An EXR probe from ../shared/data, outside the repository: skipped (saying so) where that folder is absent.
TEST(SharedProbes, LoadWithPlausibleValues) {
    const fs::path exr = fs::path(PRT_SHARED_DATA_DIR) / "probes" / "grace_latlong_pbrt.exr";
    if (!fs::exists(exr)) GTEST_SKIP() << exr.string() << " does not exist (shared data outside the repository)";
    expectPlausibleProbe(exr);
}

} // namespace
} // namespace vkprt

namespace vkprt {

// The sun-and-sky probe: the disc's texels carry irradiance / (pi sin^2 a) over the sky, the others the sky,
// and its SH projection matches the exact sh::projectSunSky to the texels' resolution; a disc smaller than a
// texel still carries its flux in one texel.
TEST(SunSkyProbe, MatchesTheAnalyticLight) {
    const glm::vec3 dir = glm::normalize(glm::vec3(0.3f, 0.8f, 0.5f));
    const float radius = glm::radians(8.0f);
    Probe p = makeSunSkyProbe(dir, radius, glm::vec3(3.0f), glm::vec3(0.2f), 512, 256);
    const float inside = 3.0f / float(3.14159265358979 * std::sin(radius) * std::sin(radius)) + 0.2f;
    glm::vec2 uv = gpu::latLongUvFromDirection(dir);
    const uint32_t x = uint32_t(uv.x * 512), y = uint32_t(uv.y * 256);
    EXPECT_NEAR(p.rgb[3 * (size_t(y) * 512 + x)], inside, 1e-3f * inside);
    EXPECT_FLOAT_EQ(p.rgb[3 * (size_t(255 - y) * 512 + (x + 256) % 512)], 0.2f) << "the opposite side: sky only";
    sh::DirectionalLight light;
    light.direction = dir;
    light.irradiance = glm::vec3(3.0f);
    light.angularRadius = radius;
    sh::ShRgb exact = sh::projectSunSky(light, glm::vec3(0.2f), 3);
    sh::ShRgb projected = sh::projectProbe(p, 3);
    for (int i = 0; i < 9; ++i) EXPECT_NEAR(projected.c[i].g, exact.c[i].g, 0.03 * std::abs(exact.c[0].g)) << i;
    // A tiny sun: one texel, the same flux.
    Probe tiny = makeSunSkyProbe(dir, glm::radians(0.05f), glm::vec3(3.0f), glm::vec3(0.0f), 256, 128);
    double flux = 0.0;
    for (uint32_t ty = 0; ty < tiny.height; ++ty)
        for (uint32_t tx = 0; tx < tiny.width; ++tx)
            flux += tiny.rgb[3 * (size_t(ty) * tiny.width + tx)] * probeTexelSolidAngle(tiny, tx, ty);
    EXPECT_NEAR(flux, 3.0, 1e-3);
}

} // namespace vkprt
