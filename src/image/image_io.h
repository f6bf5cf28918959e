// src/image/image_io.h: reading and writing image files (PNG and Radiance HDR through stb, EXR through
// OpenEXR). Every writer goes through writeFileAtomically, so a failed write never leaves a partial file.
// Images are stored top row first; pixel values are passed through unchanged (no gamma, no clamping).
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "core/error.h"

namespace vkprt {

struct ImageRgba32f {
    uint32_t width = 0, height = 0;
    std::vector<float> rgba; // width*height*4 floats, row 0 = top
};

// 8-bit RGBA, width*height*4 bytes, row 0 = top.
Status writePng(const std::string& path, uint32_t width, uint32_t height, const uint8_t* rgba8);

// RGBA, ZIP compression, data window = display window = [0, width) x [0, height). With halfFloat, values are
// rounded to half precision and magnitudes above 65504 become infinity.
Status writeExr(const std::string& path, const ImageRgba32f& image, bool halfFloat = true);

// The file's data window as RGBA floats. Channels R, G, B and A are read by name (a missing colour channel is
// 0, a missing A is 1); a file with only Y is grey (Y copied to R, G, B) and a luminance/chroma file (Y, RY,
// BY) is converted to RGB. Any other set of channels is an Error that lists the channels found.
Result<ImageRgba32f> readExr(const std::string& path);

// Radiance RGBE, width*height*3 linear floats, row 0 = top. RGBE has no sign or NaN: such values are written
// as 0, and components far below the texel's largest one lose precision (8-bit mantissas, one exponent).
Status writeHdr(const std::string& path, uint32_t width, uint32_t height, const float* rgb);

// Radiance RGBE (.hdr/.pic) as RGBA floats with A = 1. A file that does not start with "#?RADIANCE" or
// "#?RGBE" is rejected, so a renamed PNG or JPEG is never decoded with a gamma curve applied.
Result<ImageRgba32f> readHdr(const std::string& path);

// 8-bit RGBA of a PNG file, row 0 = top; sets width and height on success.
Result<std::vector<uint8_t>> readPng(const std::string& path, uint32_t& width, uint32_t& height);

// 8-bit RGBA of a PNG or JPEG held in memory (a glTF texture), row 0 = top; `what` names it in errors. Other
// formats are rejected by their first bytes.
Result<std::vector<uint8_t>> decodePngOrJpeg(const uint8_t* bytes, size_t size, const std::string& what,
                                              uint32_t& width, uint32_t& height);

} // namespace vkprt
