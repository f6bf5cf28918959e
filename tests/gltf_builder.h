// tests/gltf_builder.h: writes small glTF documents for the tests (buffers embedded as base64 data URIs), so
// that each test states the file it loads in a few lines.
#pragma once

#include <unistd.h>

#include <cstdint>
#include <filesystem>
#include <string>
#include <system_error>
#include <vector>

#include <glm/glm.hpp>

namespace vkprt::test {

// The test process's own scratch folder for the files it writes (the system's temporary folder, `prefix` and the
// process id), made on first use and removed with everything in it when the process exits: ctest runs each test
// in a process of its own, and each used to leave its folder behind.
inline const std::filesystem::path& scratchDir(const std::string& prefix) {
    struct Scratch {
        std::filesystem::path dir;
        explicit Scratch(std::filesystem::path d) : dir(std::move(d)) {
            std::filesystem::remove_all(dir);
            std::filesystem::create_directories(dir);
        }
        ~Scratch() {
            std::error_code ignored;
            std::filesystem::remove_all(dir, ignored);
        }
    };
    static Scratch scratch(std::filesystem::temp_directory_path() / (prefix + std::to_string(::getpid())));
    return scratch.dir;
}

inline std::string base64(const std::vector<uint8_t>& in) {
    static const char* t = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
    std::string out;
    for (size_t i = 0; i < in.size(); i += 3) {
        uint32_t v = uint32_t(in[i]) << 16 | (i + 1 < in.size() ? uint32_t(in[i + 1]) << 8 : 0) |
                     (i + 2 < in.size() ? in[i + 2] : 0);
        out += t[(v >> 18) & 63];
        out += t[(v >> 12) & 63];
        out += i + 1 < in.size() ? t[(v >> 6) & 63] : '=';
        out += i + 2 < in.size() ? t[v & 63] : '=';
    }
    return out;
}

// A glTF buffer under construction: each add() appends a bufferView + accessor and returns the accessor;
// view() appends a bufferView alone (for sparse accessors) and accessor() an accessor given as JSON.
struct GltfBuilder {
    std::vector<uint8_t> bin;
    std::string views, accessors;
    int viewCount = 0, accessorCount = 0;

    int view(const void* data, size_t bytes, const std::string& extra = "") {
        while (bin.size() % 4) bin.push_back(0);
        size_t offset = bin.size();
        bin.insert(bin.end(), static_cast<const uint8_t*>(data), static_cast<const uint8_t*>(data) + bytes);
        return viewJson("{\"buffer\":0,\"byteOffset\":" + std::to_string(offset) + ",\"byteLength\":" +
                        std::to_string(bytes) + extra + "}");
    }
    int viewJson(const std::string& json) { // a bufferView given as JSON (a meshopt one, into another buffer)
        views += std::string(viewCount ? "," : "") + json;
        return viewCount++;
    }
    int accessor(const std::string& json) {
        accessors += std::string(accessorCount ? "," : "") + json;
        return accessorCount++;
    }
    int add(const void* data, size_t bytes, size_t elements, const char* type, int componentType,
            const std::string& extra = "") {
        const int v = view(data, bytes);
        return accessor("{\"bufferView\":" + std::to_string(v) + ",\"componentType\":" + std::to_string(componentType) +
                        ",\"count\":" + std::to_string(elements) + ",\"type\":\"" + type + "\"" + extra + "}");
    }
    int positions(const std::vector<glm::vec3>& p) {
        glm::vec3 lo(1e30f), hi(-1e30f);
        for (auto& v : p) { lo = glm::min(lo, v); hi = glm::max(hi, v); }
        std::string mm = ",\"min\":[" + std::to_string(lo.x) + "," + std::to_string(lo.y) + "," + std::to_string(lo.z) +
                         "],\"max\":[" + std::to_string(hi.x) + "," + std::to_string(hi.y) + "," + std::to_string(hi.z) + "]";
        return add(p.data(), p.size() * 12, p.size(), "VEC3", 5126, mm);
    }
    int uvs(const std::vector<glm::vec2>& t) { return add(t.data(), t.size() * 8, t.size(), "VEC2", 5126); }
    int indices(const std::vector<uint16_t>& i) { return add(i.data(), i.size() * 2, i.size(), "SCALAR", 5123); }
    int colors(const std::vector<glm::vec4>& c) { return add(c.data(), c.size() * 16, c.size(), "VEC4", 5126); }

    // The document with `meshes`, `nodes`, `scenes` JSON given; buffer embedded as a data URI or at `binUri`.
    // `moreBuffers`: JSON of buffers 1, 2, ... (with a leading comma).
    std::string json(const std::string& body, const std::string& binUri = "", const std::string& moreBuffers = "") const {
        std::string uri = binUri.empty() ? "data:application/octet-stream;base64," + base64(bin) : binUri;
        return "{\"asset\":{\"version\":\"2.0\"},\"buffers\":[{\"byteLength\":" + std::to_string(bin.size()) +
               ",\"uri\":\"" + uri + "\"}" + moreBuffers + "],\"bufferViews\":[" + views + "],\"accessors\":[" + accessors + "]," + body + "}";
    }
    // The same document as a binary glTF: buffer 0 is the BIN chunk (and has no uri).
    std::vector<uint8_t> glb(const std::string& body, const std::string& moreBuffers = "") const {
        std::string text = json(body, "x", moreBuffers);
        text.replace(text.find(",\"uri\":\"x\""), 10, "");
        while (text.size() % 4) text += ' ';
        std::vector<uint8_t> data = bin;
        while (data.size() % 4) data.push_back(0);
        std::vector<uint8_t> out;
        auto put32 = [&](uint32_t v) { for (int i = 0; i < 4; ++i) out.push_back(uint8_t(v >> (8 * i))); };
        put32(0x46546C67); put32(2); put32(uint32_t(12 + 8 + text.size() + 8 + data.size()));
        put32(uint32_t(text.size())); put32(0x4E4F534A);
        out.insert(out.end(), text.begin(), text.end());
        put32(uint32_t(data.size())); put32(0x004E4942);
        out.insert(out.end(), data.begin(), data.end());
        return out;
    }
};

} // namespace vkprt::test
