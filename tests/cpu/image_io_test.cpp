// tests/cpu/image_io_test.cpp: PNG, EXR and Radiance HDR writers and readers: round trips, atomic writes
// (nothing left behind on failure) and one-line errors naming the real file.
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
#include <OpenEXR/ImfInputFile.h>
#include <OpenEXR/ImfOutputFile.h>
#include <OpenEXR/ImfTiledOutputFile.h>

#include "image/image_io.h"

namespace vkprt {
namespace {

namespace fs = std::filesystem;

class ImageIoTest : public test::TempDirTest {
protected:
    // Every file name under the test folder, to show that failed writes leave nothing behind.
    std::vector<std::string> filesInFolder() const {
        std::vector<std::string> names;
        for (const fs::directory_entry& e : fs::recursive_directory_iterator(dir_))
            names.push_back(fs::relative(e.path(), dir_).string());
        std::sort(names.begin(), names.end());
        return names;
    }

};

std::vector<uint8_t> bytePattern(uint32_t width, uint32_t height) {
    std::vector<uint8_t> rgba(size_t(width) * height * 4);
    for (size_t i = 0; i < rgba.size(); ++i) rgba[i] = uint8_t((i * 37 + i / 4 * 11) & 0xff);
    return rgba;
}

ImageRgba32f floatPattern(uint32_t width, uint32_t height) {
    ImageRgba32f image{width, height, std::vector<float>(size_t(width) * height * 4)};
    for (size_t i = 0; i < image.rgba.size(); ++i)
        image.rgba[i] = (i % 5 == 0 ? -1.0f : 1.0f) * (0.0007f + 0.731f * float(i)) + (i % 4 == 3 ? 0.25f : 0.0f);
    return image;
}

void expectOneLineErrorNaming(const Status& status, const std::string& file) {
    ASSERT_FALSE(status.ok());
    EXPECT_NE(status.error().message.find(file), std::string::npos) << status.error().message;
    EXPECT_EQ(status.error().message.find('\n'), std::string::npos) << status.error().message;
}

TEST_F(ImageIoTest, PngRoundTripIsExact) {
    const uint32_t w = 13, h = 7; // odd sizes catch stride mistakes
    std::vector<uint8_t> rgba = bytePattern(w, h);
    ASSERT_TRUE(writePng(path("image.png"), w, h, rgba.data()).ok());
    uint32_t readWidth = 0, readHeight = 0;
    Result<std::vector<uint8_t>> read = readPng(path("image.png"), readWidth, readHeight);
    ASSERT_TRUE(read.ok()) << read.error().message;
    EXPECT_EQ(readWidth, w);
    EXPECT_EQ(readHeight, h);
    EXPECT_EQ(read.value(), rgba);
    EXPECT_EQ(filesInFolder(), std::vector<std::string>{"image.png"}); // no temporary file left
}

TEST_F(ImageIoTest, WritesReplaceExistingFiles) {
    std::vector<uint8_t> first = bytePattern(4, 4), second(4 * 4 * 4, 9);
    ASSERT_TRUE(writePng(path("image.png"), 4, 4, first.data()).ok());
    ASSERT_TRUE(writePng(path("image.png"), 4, 4, second.data()).ok());
    uint32_t w = 0, h = 0;
    EXPECT_EQ(readPng(path("image.png"), w, h).value(), second);
}

TEST_F(ImageIoTest, WritesCreateMissingFolders) {
    std::vector<uint8_t> rgba = bytePattern(2, 2);
    ASSERT_TRUE(writePng(path("a/b/image.png"), 2, 2, rgba.data()).ok());
    EXPECT_TRUE(fs::is_regular_file(path("a/b/image.png")));
}

TEST_F(ImageIoTest, WritingUnderARegularFileFailsCleanly) {
    std::ofstream(path("blocker")) << "not a folder";
    std::vector<uint8_t> rgba = bytePattern(4, 4);
    ImageRgba32f image = floatPattern(4, 4);
    std::vector<float> rgb(4 * 4 * 3, 1.0f);
    expectOneLineErrorNaming(writePng(path("blocker/out.png"), 4, 4, rgba.data()), path("blocker/out.png"));
    expectOneLineErrorNaming(writeExr(path("blocker/out.exr"), image), path("blocker/out.exr"));
    expectOneLineErrorNaming(writeHdr(path("blocker/out.hdr"), 4, 4, rgb.data()), path("blocker/out.hdr"));
    EXPECT_EQ(filesInFolder(), std::vector<std::string>{"blocker"});
}

TEST_F(ImageIoTest, EmptyImagesAreNotWritten) {
    ImageRgba32f empty;
    expectOneLineErrorNaming(writeExr(path("empty.exr"), empty), path("empty.exr"));
    uint8_t pixel[4] = {};
    expectOneLineErrorNaming(writePng(path("empty.png"), 0, 3, pixel), path("empty.png"));
    EXPECT_TRUE(filesInFolder().empty());
}

TEST_F(ImageIoTest, ExrFloatRoundTripIsExact) {
    ImageRgba32f image = floatPattern(9, 5);
    ASSERT_TRUE(writeExr(path("float.exr"), image, false).ok());
    Result<ImageRgba32f> read = readExr(path("float.exr"));
    ASSERT_TRUE(read.ok()) << read.error().message;
    EXPECT_EQ(read->width, 9u);
    EXPECT_EQ(read->height, 5u);
    EXPECT_EQ(read->rgba, image.rgba); // negative values and alpha pass through unchanged
    EXPECT_EQ(filesInFolder(), std::vector<std::string>{"float.exr"});
}

TEST_F(ImageIoTest, ExrHalfRoundTripRoundsToHalf) {
    ImageRgba32f image = floatPattern(9, 5);
    ASSERT_TRUE(writeExr(path("half.exr"), image).ok());
    Result<ImageRgba32f> read = readExr(path("half.exr"));
    ASSERT_TRUE(read.ok()) << read.error().message;
    ASSERT_EQ(read->rgba.size(), image.rgba.size());
    for (size_t i = 0; i < image.rgba.size(); ++i) ASSERT_EQ(read->rgba[i], float(Imath::half(image.rgba[i]))) << i;
}

TEST_F(ImageIoTest, ExrIsWrittenAsZipRgba) {
    ASSERT_TRUE(writeExr(path("out.exr"), floatPattern(3, 2)).ok());
    Imf::InputFile file(path("out.exr").c_str());
    EXPECT_EQ(file.header().compression(), Imf::ZIP_COMPRESSION);
    for (const char* name : {"R", "G", "B", "A"}) {
        const Imf::Channel* channel = file.header().channels().findChannel(name);
        ASSERT_NE(channel, nullptr) << name;
        EXPECT_EQ(channel->type, Imf::HALF);
    }
}

// A header that claims more pixels than the file can hold is refused before the image is allocated. The fuzzer's
// case (tests/fuzz/regressions/exr/): an uncompressed one-row file whose data window was widened to 117,505,800
// pixels, which made vkprt fill 1.8 GB before OpenEXR found the row's data missing.
TEST_F(ImageIoTest, ExrHeaderClaimingMorePixelsThanTheFileHoldsIsRefused) {
    std::vector<float> y(4, 0.5f);
    {
        Imf::Header header(4, 1);
        header.compression() = Imf::NO_COMPRESSION;
        header.channels().insert("Y", Imf::Channel(Imf::FLOAT));
        Imf::FrameBuffer frameBuffer;
        frameBuffer.insert("Y", Imf::Slice(Imf::FLOAT, reinterpret_cast<char*>(y.data()), 4, 16));
        Imf::OutputFile out(path("wide.exr").c_str(), header);
        out.setFrameBuffer(frameBuffer);
        out.writePixels(1);
    }
    ASSERT_TRUE(readExr(path("wide.exr")).ok());
    // dataWindow: name, "box2i", size 16, then xMin, yMin, xMax, yMax as int32.
    std::fstream f(path("wide.exr"), std::ios::in | std::ios::out | std::ios::binary);
    std::string bytes((std::istreambuf_iterator<char>(f)), std::istreambuf_iterator<char>());
    const size_t at = bytes.find(std::string("dataWindow\0box2i\0", 17));
    ASSERT_NE(at, std::string::npos);
    const int32_t xMax = 117505799;
    f.seekp(std::streamoff(at + 17 + 4 + 8));
    f.write(reinterpret_cast<const char*>(&xMax), 4);
    f.close();
    Result<ImageRgba32f> read = readExr(path("wide.exr"));
    expectOneLineErrorNaming(read.ok() ? Status{} : Status{read.error()}, "wide.exr");
    EXPECT_NE(read.error().message.find("claims 117505800 x 1 pixels"), std::string::npos) << read.error().message;
    EXPECT_NE(read.error().message.find("bytes can hold"), std::string::npos) << read.error().message;
}

// A tiled file whose tiles are far larger than its image is refused before OpenEXR's reader is opened (its
// constructor sizes buffers from the tile description: the fuzzer's 8 x 4 file with 262,144 x 1,024 tiles asked
// for 2.4 GB there).
TEST_F(ImageIoTest, ExrTilesFarLargerThanTheImageAreRefused) {
    std::vector<half> px(8 * 4, half(1.0f));
    {
        Imf::Header header(8, 4);
        header.setTileDescription(Imf::TileDescription(4, 4, Imf::ONE_LEVEL));
        header.channels().insert("Y", Imf::Channel(Imf::HALF));
        Imf::FrameBuffer frameBuffer;
        frameBuffer.insert("Y", Imf::Slice(Imf::HALF, reinterpret_cast<char*>(px.data()), 2, 16));
        Imf::TiledOutputFile out(path("tiled.exr").c_str(), header);
        out.setFrameBuffer(frameBuffer);
        out.writeTiles(0, out.numXTiles() - 1, 0, out.numYTiles() - 1);
    }
    ASSERT_TRUE(readExr(path("tiled.exr")).ok());
    // tiles: name, "tiledesc", size 9, then xSize, ySize as uint32 and the mode byte.
    std::fstream f(path("tiled.exr"), std::ios::in | std::ios::out | std::ios::binary);
    std::string bytes((std::istreambuf_iterator<char>(f)), std::istreambuf_iterator<char>());
    const size_t at = bytes.find(std::string("tiles\0tiledesc\0", 15));
    ASSERT_NE(at, std::string::npos);
    const uint32_t tile[2] = {262144, 1024};
    f.seekp(std::streamoff(at + 15 + 4));
    f.write(reinterpret_cast<const char*>(tile), 8);
    f.close();
    Result<ImageRgba32f> read = readExr(path("tiled.exr"));
    expectOneLineErrorNaming(read.ok() ? Status{} : Status{read.error()}, "tiled.exr");
    EXPECT_NE(read.error().message.find("its tiles of 262144 x 1024 pixels are larger than the image (8 x 4)"),
              std::string::npos)
        << read.error().message;
}

TEST_F(ImageIoTest, ExrWithoutAlphaReadsAlphaAsOne) {
    const int w = 5, h = 3;
    std::vector<float> rgb(w * h * 3);
    for (size_t i = 0; i < rgb.size(); ++i) rgb[i] = 0.5f * float(i);
    {
        Imf::Header header(w, h);
        Imf::FrameBuffer frameBuffer;
        for (int c = 0; c < 3; ++c) {
            const char* name = c == 0 ? "R" : c == 1 ? "G" : "B";
            header.channels().insert(name, Imf::Channel(Imf::FLOAT));
            frameBuffer.insert(name, Imf::Slice(Imf::FLOAT, reinterpret_cast<char*>(rgb.data() + c), 12, 12 * w));
        }
        Imf::OutputFile out(path("rgb.exr").c_str(), header);
        out.setFrameBuffer(frameBuffer);
        out.writePixels(h);
    }
    Result<ImageRgba32f> read = readExr(path("rgb.exr"));
    ASSERT_TRUE(read.ok()) << read.error().message;
    for (size_t i = 0; i < size_t(w * h); ++i) {
        for (int c = 0; c < 3; ++c) ASSERT_EQ(read->rgba[4 * i + c], rgb[3 * i + c]);
        ASSERT_EQ(read->rgba[4 * i + 3], 1.0f);
    }
}

TEST_F(ImageIoTest, HdrRoundTripWithinRgbePrecision) {
    const uint32_t w = 20, h = 10;
    std::vector<float> rgb(w * h * 3);
    for (size_t i = 0; i < rgb.size(); ++i) rgb[i] = 0.05f + 0.9f * float(i % 17) + float(i / 3 % 5);
    ASSERT_TRUE(writeHdr(path("image.hdr"), w, h, rgb.data()).ok());
    Result<ImageRgba32f> read = readHdr(path("image.hdr"));
    ASSERT_TRUE(read.ok()) << read.error().message;
    ASSERT_EQ(read->width, w);
    ASSERT_EQ(read->height, h);
    for (size_t i = 0; i < size_t(w) * h; ++i) {
        float largest = std::max({rgb[3 * i], rgb[3 * i + 1], rgb[3 * i + 2]});
        for (int c = 0; c < 3; ++c) ASSERT_NEAR(read->rgba[4 * i + c], rgb[3 * i + c], 0.01f * largest) << i;
        ASSERT_EQ(read->rgba[4 * i + 3], 1.0f);
    }
}

TEST_F(ImageIoTest, HdrWritesUnstorableValuesAsZero) {
    const float nan = std::numeric_limits<float>::quiet_NaN(), inf = std::numeric_limits<float>::infinity();
    std::vector<float> rgb = {-1.0f, 2.0f, 0.5f, nan, inf, 1.0f};
    ASSERT_TRUE(writeHdr(path("bad.hdr"), 2, 1, rgb.data()).ok());
    Result<ImageRgba32f> read = readHdr(path("bad.hdr"));
    ASSERT_TRUE(read.ok()) << read.error().message;
    const std::vector<float> expected = {0.0f, 2.0f, 0.5f, 1.0f, 0.0f, 0.0f, 1.0f, 1.0f};
    for (size_t i = 0; i < expected.size(); ++i) EXPECT_NEAR(read->rgba[i], expected[i], 0.01f) << i;
}

TEST_F(ImageIoTest, ReadersRejectOtherFormatsWithOneLineErrors) {
    std::vector<uint8_t> rgba = bytePattern(4, 4);
    ASSERT_TRUE(writePng(path("image.png"), 4, 4, rgba.data()).ok());
    std::vector<float> rgb(4 * 4 * 3, 1.0f);
    ASSERT_TRUE(writeHdr(path("image.hdr"), 4, 4, rgb.data()).ok());
    uint32_t w = 0, h = 0;

    Result<std::vector<uint8_t>> hdrAsPng = readPng(path("image.hdr"), w, h);
    ASSERT_FALSE(hdrAsPng.ok());
    EXPECT_NE(hdrAsPng.error().message.find("not a PNG file"), std::string::npos) << hdrAsPng.error().message;
    Result<ImageRgba32f> pngAsHdr = readHdr(path("image.png"));
    ASSERT_FALSE(pngAsHdr.ok());
    EXPECT_NE(pngAsHdr.error().message.find("not a Radiance HDR file"), std::string::npos);
    Result<ImageRgba32f> pngAsExr = readExr(path("image.png"));
    ASSERT_FALSE(pngAsExr.ok());
    EXPECT_NE(pngAsExr.error().message.find(path("image.png")), std::string::npos);
    EXPECT_EQ(pngAsExr.error().message.find('\n'), std::string::npos) << pngAsExr.error().message;

    Result<std::vector<uint8_t>> missing = readPng(path("missing.png"), w, h);
    ASSERT_FALSE(missing.ok());
    EXPECT_NE(missing.error().message.find("not found"), std::string::npos);
    EXPECT_FALSE(readExr(dir_.string()).ok());
}

} // namespace
} // namespace vkprt
