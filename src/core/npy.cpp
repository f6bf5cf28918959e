// src/core/npy.cpp: the .npy writer and a strict reader for the one dtype vkprt writes (C-order '<f4').
// Reference: numpy.lib.format (NEP 1); the header is parsed as the small subset of Python literals it uses.
#include "core/npy.h"

#include <bit>
#include <cerrno>
#include <cstdio>
#include <cstring>

#include "core/file_io.h"

namespace vkprt {

// Values are copied to and from the file as they lie in memory, which is the .npy byte order only here.
static_assert(std::endian::native == std::endian::little, "the .npy code assumes a little-endian host");

namespace {

constexpr char kMagic[6] = {'\x93', 'N', 'U', 'M', 'P', 'Y'};
constexpr size_t kAlign = 64; // numpy's ARRAY_ALIGN: the data starts at a multiple of this

std::string shapeText(const std::vector<uint64_t>& shape) {
    std::string s = "(";
    for (size_t i = 0; i < shape.size(); ++i) s += (i ? ", " : "") + std::to_string(shape[i]);
    return s + (shape.size() == 1 ? ",)" : ")");
}

// prod(shape), or false when it or its size in bytes overflows.
bool elementCount(const std::vector<uint64_t>& shape, uint64_t& count) {
    count = 1;
    for (uint64_t n : shape) {
        if (n != 0 && count > UINT64_MAX / n) return false;
        count *= n;
    }
    return count <= SIZE_MAX / sizeof(float);
}

// Header text as it appears in a message: printable ASCII only, cut short.
std::string printable(std::string_view text) {
    std::string s;
    for (char c : text.substr(0, 40)) s += (c >= 0x20 && c < 0x7f) ? c : '?';
    return text.size() > 40 ? s + "..." : s;
}

// A parser for the header dict: {'descr': <str>, 'fortran_order': <bool>, 'shape': <tuple of ints>} in any
// order, with or without a trailing comma, followed by padding.
struct HeaderParser {
    std::string_view text;
    size_t at = 0;
    std::string problem;

    bool fail(std::string why) {
        if (problem.empty()) problem = std::move(why);
        return false;
    }
    void skipSpace() {
        while (at < text.size() && (text[at] == ' ' || text[at] == '\t' || text[at] == '\n' || text[at] == '\r')) ++at;
    }
    bool accept(char c) {
        skipSpace();
        if (at < text.size() && text[at] == c) { ++at; return true; }
        return false;
    }
    bool expect(char c) { return accept(c) || fail(std::string("expected '") + c + "' at byte " + std::to_string(at)); }
    bool string(std::string& out) {
        skipSpace();
        if (at >= text.size() || (text[at] != '\'' && text[at] != '"')) return fail("expected a quoted string");
        char quote = text[at++];
        size_t end = text.find(quote, at);
        if (end == std::string_view::npos) return fail("unterminated string");
        out = std::string(text.substr(at, end - at));
        at = end + 1;
        return true;
    }
    bool boolean(bool& out) {
        skipSpace();
        for (auto [word, value] : {std::pair{std::string_view("True"), true}, {std::string_view("False"), false}}) {
            if (text.substr(at, word.size()) == word) { at += word.size(); out = value; return true; }
        }
        return fail("expected True or False");
    }
    bool integer(uint64_t& out) {
        skipSpace();
        size_t start = at;
        out = 0;
        while (at < text.size() && text[at] >= '0' && text[at] <= '9') {
            uint64_t digit = uint64_t(text[at++] - '0');
            if (out > (UINT64_MAX - digit) / 10) return fail("shape value too large");
            out = out * 10 + digit;
        }
        return at > start || fail("expected a non-negative integer in the shape");
    }
    bool tuple(std::vector<uint64_t>& out) {
        if (!expect('(')) return false;
        out.clear();
        while (!accept(')')) {
            if (out.size() >= 64) return fail("more than 64 dimensions");
            uint64_t n = 0;
            if (!integer(n)) return false;
            out.push_back(n);
            if (!accept(',')) return expect(')');
        }
        return true;
    }

    bool parse(std::string& descr, bool& fortran, std::vector<uint64_t>& shape) {
        bool haveDescr = false, haveFortran = false, haveShape = false;
        if (!expect('{')) return false;
        while (!accept('}')) {
            std::string key;
            if (!string(key) || !expect(':')) return false;
            bool ok = false;
            if (key == "descr" && !haveDescr) ok = haveDescr = string(descr);
            else if (key == "fortran_order" && !haveFortran) ok = haveFortran = boolean(fortran);
            else if (key == "shape" && !haveShape) ok = haveShape = tuple(shape);
            else return fail("unexpected or repeated key '" + printable(key) + "'");
            if (!ok) return false;
            if (!accept(',')) {
                if (!expect('}')) return false;
                break;
            }
        }
        if (!haveDescr || !haveFortran || !haveShape) return fail("the header lacks 'descr', 'fortran_order' or 'shape'");
        skipSpace();
        return at == text.size() || fail("unexpected text after the header dict");
    }
};

} // namespace

Status writeNpyFloat32(const std::string& path, const float* data, std::vector<uint64_t> shape) {
    uint64_t count = 0;
    if (!elementCount(shape, count)) return fileError(path, "array shape " + shapeText(shape) + " is too large");
    if (count > 0 && !data) return fileError(path, "no data for a non-empty array");
    std::string header = "{'descr': '<f4', 'fortran_order': False, 'shape': " + shapeText(shape) + ", }";
    size_t unpadded = sizeof kMagic + 4 + header.size() + 1;
    header.append((kAlign - unpadded % kAlign) % kAlign, ' ');
    header += '\n';
    if (header.size() > 0xffff) return fileError(path, "array has too many dimensions for a .npy 1.0 header");

    std::string prefix(kMagic, sizeof kMagic);
    prefix += {'\x01', '\x00', char(header.size() & 0xff), char(header.size() >> 8)};
    prefix += header;
    return writeFileAtomically(path, [&](const std::string& tmp) -> Status {
        std::FILE* f = std::fopen(tmp.c_str(), "wb");
        if (!f) return fileError(path, std::string("cannot write: ") + std::strerror(errno));
        bool ok = std::fwrite(prefix.data(), 1, prefix.size(), f) == prefix.size();
        ok = ok && (count == 0 || std::fwrite(data, sizeof(float), size_t(count), f) == size_t(count));
        ok = std::fflush(f) == 0 && ok;
        ok = std::fclose(f) == 0 && ok;
        if (!ok) return fileError(path, std::string("write failed: ") + std::strerror(errno));
        return {};
    });
}

Result<NpyArray> readNpyFloat32(const std::string& path) {
    Result<std::vector<uint8_t>> read = readFileBytes(path);
    if (!read) return read.error();
    const std::vector<uint8_t>& bytes = read.value();
    if (bytes.size() < 10 || std::memcmp(bytes.data(), kMagic, sizeof kMagic) != 0)
        return fileError(path, "not a .npy file (no \\x93NUMPY magic)");
    const uint8_t major = bytes[6], minor = bytes[7];
    size_t headerStart = 0, headerBytes = 0;
    if (major == 1 && minor == 0) {
        headerStart = 10;
        headerBytes = size_t(bytes[8]) | size_t(bytes[9]) << 8;
    } else if (major == 2 && minor == 0 && bytes.size() >= 12) {
        headerStart = 12;
        headerBytes = size_t(bytes[8]) | size_t(bytes[9]) << 8 | size_t(bytes[10]) << 16 | size_t(bytes[11]) << 24;
    } else {
        return fileError(path, "unsupported .npy version " + std::to_string(major) + "." + std::to_string(minor) +
                                   " (this reader takes 1.0 and 2.0)");
    }
    if (headerBytes > bytes.size() - headerStart)
        return fileError(path, "truncated .npy file (the header says " + std::to_string(headerBytes) +
                                   " bytes, the file holds " + std::to_string(bytes.size() - headerStart) + ")");

    HeaderParser parser{std::string_view(reinterpret_cast<const char*>(bytes.data()) + headerStart, headerBytes)};
    NpyArray array;
    std::string descr;
    bool fortran = true;
    if (!parser.parse(descr, fortran, array.shape)) return fileError(path, "bad .npy header: " + parser.problem);
    if (descr != "<f4") return fileError(path, "holds dtype '" + printable(descr) + "', not float32 ('<f4')");
    if (fortran) return fileError(path, "holds a Fortran-order array; only C order is read");
    uint64_t count = 0;
    if (!elementCount(array.shape, count)) return fileError(path, "shape " + shapeText(array.shape) + " is too large");

    const size_t dataStart = headerStart + headerBytes, dataBytes = bytes.size() - dataStart;
    if (dataBytes != count * sizeof(float))
        return fileError(path, "holds " + std::to_string(dataBytes) + " data bytes; shape " + shapeText(array.shape) +
                                   " needs " + std::to_string(count * sizeof(float)));
    array.data.resize(size_t(count));
    if (count) std::memcpy(array.data.data(), bytes.data() + dataStart, dataBytes);
    return array;
}

} // namespace vkprt
