// src/image/image_io.cpp: PNG and Radiance HDR through stb_image(_write), EXR through OpenEXR's general
// InputFile/OutputFile. This is the one file that compiles the stb implementations.
#include "image/image_io.h"

#include <algorithm>
#include <cerrno>
#include <climits>
#include <cmath>
#include <cstring>
#include <exception>
#include <filesystem>
#include <memory>
#include <string_view>

#include <Imath/half.h>
#include <OpenEXR/ImfChannelList.h>
#include <OpenEXR/ImfFrameBuffer.h>
#include <OpenEXR/ImfHeader.h>
#include <OpenEXR/ImfInputFile.h>
#include <OpenEXR/ImfOutputFile.h>
#include <OpenEXR/ImfRgbaFile.h>
#include <OpenEXR/ImfStdIO.h>
#include <OpenEXR/openexr.h>

#include "core/check.h"
#include "core/file_io.h"
#include "core/log.h"

// The project's one stb implementation, so every decoder stays compiled in (tinygltf may use it for JPEG
// textures); the readers below check each file's magic bytes themselves, so stb never guesses the format of a
// probe or a PNG. They decode from memory so that file errors come from readFileBytes.
#define STB_IMAGE_IMPLEMENTATION
#define STBI_FAILURE_USERMSG
#define STB_IMAGE_WRITE_IMPLEMENTATION
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wmissing-field-initializers"
#pragma GCC diagnostic ignored "-Wunused-function"
#pragma GCC diagnostic ignored "-Wunused-parameter"
#pragma GCC diagnostic ignored "-Wsign-compare"
#include <stb/stb_image.h>
#include <stb/stb_image_write.h>
#pragma GCC diagnostic pop

namespace vkprt {
namespace {

// 2^27 pixels (2 GiB as RGBA floats) is far above any probe or frame we make; the limit keeps a corrupt
// header from asking for terabytes.
constexpr int64_t kMaxPixels = int64_t(1) << 27;
constexpr const char* kRgbaNames[4] = {"R", "G", "B", "A"};

// Library messages may span lines; ours are printed on one.
std::string oneLine(std::string_view text) {
    std::string out = log::oneLine(text);
    return out.empty() ? std::string("unknown error") : out;
}

// Writers see only the temporary name; the user knows the real one.
std::string writerMessage(std::string text, const std::string& tmpPath, const std::string& path) {
    for (size_t at = text.find(tmpPath); at != std::string::npos; at = text.find(tmpPath, at + path.size()))
        text.replace(at, tmpPath.size(), path);
    return oneLine(text);
}

std::string errnoSuffix() {
    return errno != 0 ? std::string(": ") + std::strerror(errno) : std::string();
}

std::string sizeText(int64_t width, int64_t height) {
    return std::to_string(width) + " x " + std::to_string(height);
}

Status checkPixelCount(const std::string& path, int64_t width, int64_t height) {
    if (width <= 0 || height <= 0) return fileError(path, "image has no pixels (" + sizeText(width, height) + ")");
    if (width > kMaxPixels / height)
        return fileError(path, "image is too large (" + sizeText(width, height) + ", at most " +
                                   std::to_string(kMaxPixels) + " pixels)");
    return {};
}

// stb takes sizes as int, including the row stride in bytes.
Status checkWritable(const std::string& path, uint32_t width, uint32_t height, size_t bytesPerPixel) {
    if (Status s = checkPixelCount(path, width, height); !s) return s;
    if (width * bytesPerPixel > size_t(INT_MAX)) return fileError(path, "image rows are too long to write");
    return {};
}

Status checkInputFile(const std::string& path) {
    namespace fs = std::filesystem;
    std::error_code ec;
    fs::file_status status = fs::status(path, ec);
    if (!fs::exists(status)) return fileError(path, "file not found");
    if (fs::is_directory(status)) return fileError(path, "is a folder, not a file");
    if (!fs::is_regular_file(status)) return fileError(path, "is not a regular file");
    uintmax_t sizeBytes = fs::file_size(path, ec);
    if (ec) return fileError(path, "cannot read: " + ec.message());
    if (sizeBytes == 0) return fileError(path, "file is empty");
    return {};
}

// The whole file, for the stb decoders (which take an int size).
Result<std::vector<uint8_t>> readInputBytes(const std::string& path) {
    if (Status s = checkInputFile(path); !s) return s.error();
    Result<std::vector<uint8_t>> bytes = readFileBytes(path);
    if (bytes.ok() && bytes.value().size() > size_t(INT_MAX)) return fileError(path, "file is too large");
    return bytes;
}

bool startsWith(const std::vector<uint8_t>& bytes, std::string_view prefix) {
    return bytes.size() >= prefix.size() && std::memcmp(bytes.data(), prefix.data(), prefix.size()) == 0;
}

std::string stbReason() {
    const char* reason = stbi_failure_reason();
    return reason ? oneLine(reason) : std::string("unknown error");
}

// ---- Radiance HDR -----------------------------------------------------------------------------------------

// Offset of the first pixel byte: the header ends with an empty line, followed by one resolution line.
size_t radiancePixelOffset(const std::vector<uint8_t>& bytes) {
    static constexpr uint8_t kEmptyLine[2] = {'\n', '\n'};
    auto headerEnd = std::search(bytes.begin(), bytes.end(), kEmptyLine, kEmptyLine + 2);
    if (headerEnd == bytes.end()) return bytes.size();
    auto resolutionEnd = std::find(headerEnd + 2, bytes.end(), uint8_t('\n'));
    return resolutionEnd == bytes.end() ? bytes.size() : size_t(resolutionEnd - bytes.begin()) + 1;
}

// stb_image 2.27 loops forever on a run of length 0 and reads uninitialised bytes past the end of truncated
// data, so the pixel stream is walked here first, exactly as stbi__hdr_load will walk it. Returns what is
// wrong, or "" when stb can decode it safely.
std::string radianceDataProblem(const std::vector<uint8_t>& bytes, size_t at, int width, int height) {
    const size_t size = bytes.size(), flatBytes = 4 * size_t(width) * size_t(height);
    const char* truncated = "the pixel data is truncated";
    if (width < 8 || width >= 32768) return size - at >= flatBytes ? "" : truncated; // stb reads these flat
    for (int row = 0; row < height; ++row) {
        if (size - at < 4) return truncated;
        // A row that does not start with 2, 2 makes stb read the rest of the file as flat pixels, from pixel 0.
        if (bytes[at] != 2 || bytes[at + 1] != 2 || (bytes[at + 2] & 0x80))
            return size - at >= flatBytes ? "" : truncated;
        if (((bytes[at + 2] << 8) | bytes[at + 3]) != width) return "corrupt scanline length";
        at += 4;
        for (int component = 0; component < 4; ++component) {
            for (int x = 0; x < width;) {
                if (at >= size) return truncated;
                int count = bytes[at++];
                const bool run = count > 128;
                if (run) count -= 128;
                if (count == 0 || count > width - x) return "corrupt run-length data";
                const size_t dataBytes = run ? 1 : size_t(count);
                if (size - at < dataBytes) return truncated;
                at += dataBytes;
                x += count;
            }
        }
    }
    return "";
}

// ---- EXR ------------------------------------------------------------------------------------------------

std::string channelNames(const Imf::ChannelList& channels) {
    std::string names;
    for (Imf::ChannelList::ConstIterator it = channels.begin(); it != channels.end(); ++it)
        names += (names.empty() ? "" : ", ") + std::string(it.name());
    return names.empty() ? std::string("none") : names;
}

// Generic path: every channel as FLOAT, whatever the file stores. Missing colour channels read as 0 and a
// missing alpha as 1 (OpenEXR fills slices the file lacks). Grey files land in R and are copied to G, B.
void readFloatChannels(Imf::InputFile& file, const Imath::Box2i& window, bool greyOnly, ImageRgba32f& image) {
    float* base = image.rgba.data();
    const size_t xStride = 4 * sizeof(float), yStride = xStride * image.width;
    Imf::FrameBuffer frameBuffer;
    for (int c = 0; c < 3; ++c) {
        if (greyOnly && c > 0) break;
        frameBuffer.insert(greyOnly ? "Y" : kRgbaNames[c],
                           Imf::Slice::Make(Imf::FLOAT, base + c, window, xStride, yStride, 1, 1, 0.0));
    }
    frameBuffer.insert("A", Imf::Slice::Make(Imf::FLOAT, base + 3, window, xStride, yStride, 1, 1, 1.0));
    file.setFrameBuffer(frameBuffer);
    file.readPixels(window.min.y, window.max.y);
    if (!greyOnly) return;
    for (size_t i = 0; i < image.rgba.size(); i += 4) image.rgba[i + 1] = image.rgba[i + 2] = image.rgba[i];
}

// Luminance/chroma files (Y, RY, BY, often with sub-sampled chroma) need OpenEXR's own reconstruction, which
// only RgbaInputFile offers; it yields half floats, which is what such files store anyway.
void readLuminanceChroma(const std::string& path, ImageRgba32f& image) {
    Imf::RgbaInputFile file(path.c_str());
    Imath::Box2i window = file.dataWindow();
    std::vector<Imf::Rgba> pixels(size_t(image.width) * image.height);
    // OpenEXR addresses the buffer by absolute pixel coordinates, so the base is moved back by the origin.
    ptrdiff_t origin = ptrdiff_t(window.min.y) * image.width + window.min.x;
    file.setFrameBuffer(pixels.data() - origin, 1, image.width);
    file.readPixels(window.min.y, window.max.y);
    for (size_t i = 0; i < pixels.size(); ++i) {
        const Imf::Rgba& p = pixels[i];
        float* out = &image.rgba[4 * i];
        out[0] = p.r, out[1] = p.g, out[2] = p.b, out[3] = p.a;
    }
}

// Before OpenEXR's C++ reader opens the file (its constructor sizes line and tile buffers from the header) and
// before the image is allocated (16 bytes a pixel, up to kMaxPixels), the header is read twice, as OpenEXR's C
// core sees it and as the C++ reader will (Header::readFrom), neither allocating anything for pixels, and each
// view is checked (fuzzing found four files of 192 to 559 bytes that asked for 1.8-2.4 GB):
//  - the pixels must fit the file: without compression it holds every channel's samples as they are;
//    compressed, no method packs more than 65,536 bytes of samples into one byte of file (zlib, under ZIP and
//    PXR24, stops at 1,032; RLE at 64; DWA's zlib over run-lengths can beat zlib alone on a constant image,
//    hence the margin). A 328-byte file claiming 117,505,800 x 1 pixels made vkprt fill 1.8 GB;
//  - a tile may be larger than the image, but not larger than both it and 256 x 256 pixels. A 558-byte 8 x 4
//    file with tiles of 262,144 x 1,024 pixels made OpenEXR's constructor ask for 2.4 GB;
//  - the core must parse the header (refused with its first complaint otherwise): OpenEXR 3.1's C++ reader
//    takes some headers it does not (one skipped an attribute of 2 GB's claimed size, then met huge tiles), and
//    from OpenEXR 3.2 on the C++ reader is this core;
//  - the two views must agree on the data window (readExrFile compares): an attribute of the wrong size made the
//    core read an 8 x 8 window where the C++ reader read 117 million pixels.

// What a header claims, as one of OpenEXR's readers sees it, against the file (the rules above).
struct ExrClaims {
    int64_t width = 0, height = 0;
    double sampleBytes = 0.0; // the channels' samples, decoded
    bool compressed = false;
    bool tiled = false;
    uint64_t tileX = 0, tileY = 0;
};

Status checkExrClaims(const std::string& path, const ExrClaims& c) {
    if (Status s = checkPixelCount(path, c.width, c.height); !s) return s;
    std::error_code ec;
    const uintmax_t fileBytes = std::filesystem::file_size(path, ec);
    if (ec) return fileError(path, "cannot read: " + ec.message());
    if (c.sampleBytes > double(fileBytes) * (c.compressed ? 65536.0 : 1.0))
        return fileError(path, "the header claims " + sizeText(c.width, c.height) + " pixels (" +
                                   std::to_string(uint64_t(c.sampleBytes)) + " bytes of samples), more than its " +
                                   std::to_string(fileBytes) + " bytes can hold");
    if (c.tiled && double(c.tileX) * double(c.tileY) > std::max(double(c.width) * double(c.height), 65536.0))
        return fileError(path, "its tiles of " + sizeText(int64_t(c.tileX), int64_t(c.tileY)) +
                                   " pixels are larger than the image (" + sizeText(c.width, c.height) +
                                   ") and than 256 x 256");
    return {};
}

double sampleBytes(double pixels, bool half, int xSampling, int ySampling) {
    return (half ? 2.0 : 4.0) * pixels / (double(std::max(xSampling, 1)) * double(std::max(ySampling, 1)));
}

// The header as OpenEXR's C++ reader will see it, read alone (Header::readFrom allocates nothing for pixels),
// checked before the reader itself is opened.
Status checkExrHeaderAsTheReaderSeesIt(const std::string& path) {
    Imf::StdIFStream in(path.c_str());
    char head[8];
    in.read(head, 8); // the magic number and the version field
    const int version = int(uint32_t(uint8_t(head[4])) | uint32_t(uint8_t(head[5])) << 8 |
                            uint32_t(uint8_t(head[6])) << 16 | uint32_t(uint8_t(head[7])) << 24);
    Imf::Header header;
    header.readFrom(in, const_cast<int&>(version));
    const Imath::Box2i w = header.dataWindow();
    ExrClaims c;
    c.width = int64_t(w.max.x) - w.min.x + 1;
    c.height = int64_t(w.max.y) - w.min.y + 1;
    for (Imf::ChannelList::ConstIterator it = header.channels().begin(); it != header.channels().end(); ++it)
        c.sampleBytes += sampleBytes(double(c.width) * double(c.height), it.channel().type == Imf::HALF,
                                     it.channel().xSampling, it.channel().ySampling);
    c.compressed = header.compression() != Imf::NO_COMPRESSION;
    c.tiled = header.hasTileDescription();
    if (c.tiled) {
        c.tileX = header.tileDescription().xSize;
        c.tileY = header.tileDescription().ySize;
    }
    return checkExrClaims(path, c);
}

thread_local std::string exrCoreProblem; // the core's first message about the file being checked

Status checkExrHeader(const std::string& path, exr_attr_box2i_t& window) {
    exr_context_initializer_t init = EXR_DEFAULT_CONTEXT_INITIALIZER;
    init.flags = EXR_CONTEXT_FLAG_SILENT_HEADER_PARSE;
    init.error_handler_fn = [](exr_const_context_t, exr_result_t code, const char* message) {
        if (exrCoreProblem.empty())
            exrCoreProblem = message && *message ? message : exr_get_default_error_message(code);
    };
    exrCoreProblem.clear();
    exr_context_t ctx = nullptr;
    struct Finish {
        exr_context_t& ctx;
        ~Finish() { exr_finish(&ctx); }
    } finish{ctx};
    exr_storage_t storage = EXR_STORAGE_SCANLINE;
    exr_compression_t compression = EXR_COMPRESSION_NONE;
    const exr_attr_chlist_t* channels = nullptr;
    if (const exr_result_t r = exr_start_read(&ctx, path.c_str(), &init); r != EXR_ERR_SUCCESS) {
        const std::string problem = exrCoreProblem.empty() ? exr_get_default_error_message(r) : exrCoreProblem;
        // The core names the file itself; the message names it once.
        std::string what = log::oneLine(problem);
        if (what.compare(0, path.size(), path) == 0) what = what.substr(path.size());
        while (!what.empty() && (what[0] == ':' || what[0] == ' ')) what.erase(0, 1);
        return fileError(path, "not a readable EXR header: " + (what.empty() ? std::string("unknown error") : what));
    }
    if (exr_get_data_window(ctx, 0, &window) || exr_get_storage(ctx, 0, &storage) ||
        exr_get_compression(ctx, 0, &compression) || exr_get_channels(ctx, 0, &channels) || !channels)
        return fileError(path, "not a readable EXR header: no data window, storage, compression or channel list");
    ExrClaims c;
    c.width = int64_t(window.max.x) - window.min.x + 1;
    c.height = int64_t(window.max.y) - window.min.y + 1;
    for (int i = 0; i < channels->num_channels; ++i) {
        const exr_attr_chlist_entry_t& e = channels->entries[i];
        c.sampleBytes += sampleBytes(double(c.width) * double(c.height), e.pixel_type == EXR_PIXEL_HALF, e.x_sampling,
                                     e.y_sampling);
    }
    c.compressed = compression != EXR_COMPRESSION_NONE;
    c.tiled = storage == EXR_STORAGE_TILED || storage == EXR_STORAGE_DEEP_TILED;
    if (c.tiled) {
        uint32_t tileX = 0, tileY = 0;
        exr_tile_level_mode_t level{};
        exr_tile_round_mode_t round{};
        if (exr_get_tile_descriptor(ctx, 0, &tileX, &tileY, &level, &round) == EXR_ERR_SUCCESS) {
            c.tileX = tileX;
            c.tileY = tileY;
        }
    }
    return checkExrClaims(path, c);
}

// May throw anything OpenEXR throws; readExr turns it into an Error.
Result<ImageRgba32f> readExrFile(const std::string& path) {
    exr_attr_box2i_t checked{};
    if (Status s = checkExrHeader(path, checked); !s) return s.error();
    if (Status s = checkExrHeaderAsTheReaderSeesIt(path); !s) return s.error();
    Imf::InputFile file(path.c_str());
    const Imf::Header& header = file.header();
    Imath::Box2i window = header.dataWindow();
    if (window.min.x != checked.min.x || window.min.y != checked.min.y || window.max.x != checked.max.x ||
        window.max.y != checked.max.y)
        return fileError(path, "malformed EXR header: OpenEXR's readers disagree on its data window");
    int64_t width = int64_t(window.max.x) - window.min.x + 1;
    int64_t height = int64_t(window.max.y) - window.min.y + 1;
    if (Status s = checkPixelCount(path, width, height); !s) return s.error();

    const Imf::ChannelList& channels = header.channels();
    auto has = [&](const char* name) { return channels.findChannel(name) != nullptr; };
    bool hasRgb = has("R") || has("G") || has("B");
    bool hasChroma = has("RY") || has("BY");
    if (!hasRgb && !has("Y"))
        return fileError(path, "no R, G, B or Y channel to read (the file has: " + channelNames(channels) + ")");
    if (!file.isComplete()) return fileError(path, "the file is incomplete (truncated?)");

    ImageRgba32f image;
    image.width = uint32_t(width);
    image.height = uint32_t(height);
    image.rgba.assign(size_t(width) * size_t(height) * 4, 0.0f);
    if (!hasRgb && hasChroma)
        readLuminanceChroma(path, image);
    else
        readFloatChannels(file, window, !hasRgb, image);
    return image;
}

void writeExrFile(const std::string& tmpPath, const ImageRgba32f& image, bool halfFloat) {
    Imf::Header header(int(image.width), int(image.height));
    header.compression() = Imf::ZIP_COMPRESSION;
    const Imf::PixelType type = halfFloat ? Imf::HALF : Imf::FLOAT;
    std::vector<Imath::half> halves;
    if (halfFloat) halves.assign(image.rgba.begin(), image.rgba.end());
    // OpenEXR's Slice takes a mutable pointer even for writing; it never writes through it.
    char* base = halfFloat ? reinterpret_cast<char*>(halves.data())
                           : reinterpret_cast<char*>(const_cast<float*>(image.rgba.data()));
    const size_t valueBytes = halfFloat ? sizeof(Imath::half) : sizeof(float);
    const size_t xStride = 4 * valueBytes, yStride = xStride * image.width;

    Imf::FrameBuffer frameBuffer;
    for (int c = 0; c < 4; ++c) {
        header.channels().insert(kRgbaNames[c], Imf::Channel(type));
        frameBuffer.insert(kRgbaNames[c], Imf::Slice(type, base + c * valueBytes, xStride, yStride));
    }
    Imf::OutputFile file(tmpPath.c_str(), header);
    file.setFrameBuffer(frameBuffer);
    file.writePixels(int(image.height));
}

} // namespace

Result<ImageRgba32f> readExr(const std::string& path) {
    if (Status s = checkInputFile(path); !s) return s.error();
    try {
        return readExrFile(path);
    } catch (const std::exception& e) {
        return fileError(path, "cannot read EXR: " + oneLine(e.what()));
    }
}

Status writeExr(const std::string& path, const ImageRgba32f& image, bool halfFloat) {
    PRT_ASSERT(image.rgba.size() == size_t(image.width) * image.height * 4, "writeExr: rgba size != width*height*4");
    if (Status s = checkWritable(path, image.width, image.height, 16); !s) return s;
    return writeFileAtomically(path, [&](const std::string& tmpPath) -> Status {
        try {
            writeExrFile(tmpPath, image, halfFloat);
        } catch (const std::exception& e) {
            return fileError(path, "cannot write EXR: " + writerMessage(e.what(), tmpPath, path));
        }
        return {};
    });
}

Status writePng(const std::string& path, uint32_t width, uint32_t height, const uint8_t* rgba8) {
    PRT_ASSERT(rgba8 != nullptr, "writePng: no pixels");
    if (Status s = checkWritable(path, width, height, 4); !s) return s;
    return writeFileAtomically(path, [&](const std::string& tmpPath) -> Status {
        errno = 0;
        if (!stbi_write_png(tmpPath.c_str(), int(width), int(height), 4, rgba8, int(width * 4)))
            return fileError(path, "cannot write PNG" + errnoSuffix());
        return {};
    });
}

Status writeHdr(const std::string& path, uint32_t width, uint32_t height, const float* rgb) {
    PRT_ASSERT(rgb != nullptr, "writeHdr: no pixels");
    if (Status s = checkWritable(path, width, height, 12); !s) return s;
    // RGBE has no sign and no NaN; stb would derive a garbage exponent from them.
    std::vector<float> storable(rgb, rgb + size_t(width) * height * 3);
    for (float& v : storable) v = std::isfinite(v) && v > 0.0f ? v : 0.0f;
    return writeFileAtomically(path, [&](const std::string& tmpPath) -> Status {
        errno = 0;
        if (!stbi_write_hdr(tmpPath.c_str(), int(width), int(height), 3, storable.data()))
            return fileError(path, "cannot write Radiance HDR" + errnoSuffix());
        return {};
    });
}

Result<ImageRgba32f> readHdr(const std::string& path) {
    Result<std::vector<uint8_t>> bytes = readInputBytes(path);
    if (!bytes) return bytes.error();
    const std::vector<uint8_t>& data = bytes.value();
    if (!startsWith(data, "#?RADIANCE") && !startsWith(data, "#?RGBE"))
        return fileError(path, "not a Radiance HDR file (it does not start with #?RADIANCE or #?RGBE)");
    int width = 0, height = 0, channels = 0;
    if (!stbi_info_from_memory(data.data(), int(data.size()), &width, &height, &channels))
        return fileError(path, "cannot read the Radiance HDR header: " + stbReason());
    if (Status s = checkPixelCount(path, width, height); !s) return s.error();
    if (std::string problem = radianceDataProblem(data, radiancePixelOffset(data), width, height); !problem.empty())
        return fileError(path, "cannot decode Radiance HDR: " + problem);
    float* decoded = stbi_loadf_from_memory(data.data(), int(data.size()), &width, &height, &channels, 3);
    if (!decoded) return fileError(path, "cannot decode Radiance HDR: " + stbReason());
    std::unique_ptr<float, void (*)(void*)> owner(decoded, stbi_image_free);

    ImageRgba32f image;
    image.width = uint32_t(width);
    image.height = uint32_t(height);
    image.rgba.resize(size_t(width) * size_t(height) * 4);
    for (size_t i = 0, n = size_t(width) * size_t(height); i < n; ++i) {
        std::copy_n(decoded + 3 * i, 3, &image.rgba[4 * i]);
        image.rgba[4 * i + 3] = 1.0f;
    }
    return image;
}

Result<std::vector<uint8_t>> decodePngOrJpeg(const uint8_t* data, size_t size, const std::string& what,
                                              uint32_t& width, uint32_t& height) {
    const std::vector<uint8_t> head(data, data + std::min<size_t>(size, 8));
    const bool png = startsWith(head, "\x89PNG\r\n\x1a\n"), jpeg = startsWith(head, "\xff\xd8\xff");
    if (!png && !jpeg) return fileError(what, "not a PNG or JPEG image");
    if (size > size_t(INT_MAX)) return fileError(what, "image is too large");
    const char* kind = png ? "PNG" : "JPEG";
    int w = 0, h = 0, channels = 0;
    if (!stbi_info_from_memory(data, int(size), &w, &h, &channels))
        return fileError(what, std::string("cannot read the ") + kind + " header: " + stbReason());
    if (Status s = checkPixelCount(what, w, h); !s) return s.error();
    uint8_t* decoded = stbi_load_from_memory(data, int(size), &w, &h, &channels, 4);
    if (!decoded) return fileError(what, std::string("cannot decode ") + kind + ": " + stbReason());
    std::unique_ptr<uint8_t, void (*)(void*)> owner(decoded, stbi_image_free);
    width = uint32_t(w);
    height = uint32_t(h);
    return std::vector<uint8_t>(decoded, decoded + size_t(w) * size_t(h) * 4);
}

Result<std::vector<uint8_t>> readPng(const std::string& path, uint32_t& width, uint32_t& height) {
    Result<std::vector<uint8_t>> bytes = readInputBytes(path);
    if (!bytes) return bytes.error();
    const std::vector<uint8_t>& data = bytes.value();
    if (!startsWith(data, "\x89PNG\r\n\x1a\n")) return fileError(path, "not a PNG file");
    int w = 0, h = 0, channels = 0;
    if (!stbi_info_from_memory(data.data(), int(data.size()), &w, &h, &channels))
        return fileError(path, "cannot read the PNG header: " + stbReason());
    if (Status s = checkPixelCount(path, w, h); !s) return s.error();
    uint8_t* decoded = stbi_load_from_memory(data.data(), int(data.size()), &w, &h, &channels, 4);
    if (!decoded) return fileError(path, "cannot decode PNG: " + stbReason());
    std::unique_ptr<uint8_t, void (*)(void*)> owner(decoded, stbi_image_free);
    width = uint32_t(w);
    height = uint32_t(h);
    return std::vector<uint8_t>(decoded, decoded + size_t(w) * size_t(h) * 4);
}

} // namespace vkprt
