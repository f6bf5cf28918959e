// src/scene/gltf_load.cpp: glTF 2.0 -> Scene with tinygltf. Reads the default scene's node tree (matrix or
// TRS transforms), every triangle primitive (lists, strips and fans; indexed or not), positions, normals
// (computed when absent), vertex colours (COLOR_0), baseColorFactor and the base-colour texture with its texture
// coordinates (PNG or JPEG through stb_image, decoded once per texture the objects use; KHR_texture_transform
// applied to them), alphaMode MASK with its alphaCutoff. Accessors are read with bounds checks, any component
// type, byteStride and sparse substitution, so a malformed file gives an Error, never a crash. Draco and meshopt
// compressed geometry is decoded first (gltf_decompress.cpp).
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <limits>
#include <map>
#include <set>

#include <glm/gtc/matrix_transform.hpp>
#include <glm/gtc/quaternion.hpp>
#include <glm/gtc/type_ptr.hpp>
#include <tiny_gltf.h>

#include "core/file_io.h"
#include "core/log.h"
#include "image/image_io.h"
#include "scene/gltf_decompress.h"
#include "scene/scene.h"
#include "shared/tonemap_types.h"

namespace vkprt {
namespace {

using tinygltf::Accessor;
using tinygltf::Model;

// Reads one component of any glTF component type as float (normalized integers map to [0,1] or [-1,1]).
float readComponent(const uint8_t* p, int componentType, bool normalized) {
    switch (componentType) {
    case TINYGLTF_COMPONENT_TYPE_FLOAT: { float f; std::memcpy(&f, p, 4); return f; }
    case TINYGLTF_COMPONENT_TYPE_BYTE: { int8_t v; std::memcpy(&v, p, 1); return normalized ? std::max(v / 127.0f, -1.0f) : v; }
    case TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE: return normalized ? p[0] / 255.0f : p[0];
    case TINYGLTF_COMPONENT_TYPE_SHORT: { int16_t v; std::memcpy(&v, p, 2); return normalized ? std::max(v / 32767.0f, -1.0f) : v; }
    case TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT: { uint16_t v; std::memcpy(&v, p, 2); return normalized ? v / 65535.0f : v; }
    case TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT: { uint32_t v; std::memcpy(&v, p, 4); return static_cast<float>(v); }
    default: return 0.0f;
    }
}

uint32_t readIndex(const uint8_t* p, int componentType) {
    switch (componentType) {
    case TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE: return p[0];
    case TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT: { uint16_t v; std::memcpy(&v, p, 2); return v; }
    case TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT: { uint32_t v; std::memcpy(&v, p, 4); return v; }
    default: return 0;
    }
}

// The bytes of `count` elements of `elementBytes` each, `stride` apart, starting at `offset` in bufferView
// `viewIndex`; null (with `why` set) when the view or its buffer is too short or missing.
const uint8_t* viewBytes(const Model& m, int viewIndex, size_t offset, size_t count, size_t elementBytes,
                         size_t stride, std::string& why) {
    if (viewIndex < 0 || static_cast<size_t>(viewIndex) >= m.bufferViews.size()) {
        why = "bufferView " + std::to_string(viewIndex) + " does not exist";
        return nullptr;
    }
    const tinygltf::BufferView& view = m.bufferViews[viewIndex];
    if (view.buffer < 0 || static_cast<size_t>(view.buffer) >= m.buffers.size()) {
        why = "bufferView " + std::to_string(viewIndex) + " names a missing buffer";
        return nullptr;
    }
    const std::vector<unsigned char>& data = m.buffers[view.buffer].data;
    size_t needed = count == 0 ? 0 : offset + stride * (count - 1) + elementBytes;
    if (view.byteOffset > data.size() || view.byteLength > data.size() - view.byteOffset || needed > view.byteLength) {
        why = "bufferView " + std::to_string(viewIndex) + " reaches past the end of its data";
        return nullptr;
    }
    return data.data() + view.byteOffset + offset;
}

Result<std::vector<float>> readAccessor(const Model& m, int index, int components, const std::string& what) {
    if (index < 0 || static_cast<size_t>(index) >= m.accessors.size())
        return Error{what + ": accessor " + std::to_string(index) + " does not exist"};
    const Accessor& a = m.accessors[index];
    int have = tinygltf::GetNumComponentsInType(static_cast<uint32_t>(a.type));
    int size = tinygltf::GetComponentSizeInBytes(static_cast<uint32_t>(a.componentType));
    if (have != components || size <= 0 || a.componentType == TINYGLTF_COMPONENT_TYPE_INT)
        return Error{what + ": accessor " + std::to_string(index) + " has the wrong type for this attribute"};
    std::vector<float> out(a.count * components, 0.0f); // no bufferView: zeros (sparse may fill them)
    std::string why;
    if (a.bufferView >= 0) {
        if (static_cast<size_t>(a.bufferView) >= m.bufferViews.size())
            return Error{what + ": bufferView " + std::to_string(a.bufferView) + " does not exist"};
        int stride = a.ByteStride(m.bufferViews[a.bufferView]);
        if (stride <= 0) return Error{what + ": accessor " + std::to_string(index) + " has an invalid byteStride"};
        const uint8_t* p = viewBytes(m, a.bufferView, a.byteOffset, a.count, size_t(size) * components, stride, why);
        if (!p) return Error{what + ": " + why};
        for (size_t i = 0; i < a.count; ++i)
            for (int c = 0; c < components; ++c)
                out[i * components + c] = readComponent(p + i * stride + c * size, a.componentType, a.normalized);
    }
    if (a.sparse.isSparse) {
        size_t n = static_cast<size_t>(std::max(a.sparse.count, 0));
        int indexSize = tinygltf::GetComponentSizeInBytes(static_cast<uint32_t>(a.sparse.indices.componentType));
        if (indexSize <= 0) return Error{what + ": sparse accessor has invalid index type"};
        const uint8_t* idx = viewBytes(m, a.sparse.indices.bufferView, a.sparse.indices.byteOffset, n, indexSize,
                                       indexSize, why);
        const uint8_t* val = idx ? viewBytes(m, a.sparse.values.bufferView, a.sparse.values.byteOffset, n,
                                             size_t(size) * components, size_t(size) * components, why)
                                 : nullptr;
        if (!idx || !val) return Error{what + ": sparse accessor: " + why};
        for (size_t i = 0; i < n; ++i) {
            uint32_t target = readIndex(idx + i * indexSize, a.sparse.indices.componentType);
            if (target >= a.count) return Error{what + ": sparse index " + std::to_string(target) + " out of range"};
            for (int c = 0; c < components; ++c)
                out[target * components + c] =
                    readComponent(val + (i * components + c) * size, a.componentType, a.normalized);
        }
    }
    return out;
}

Result<std::vector<uint32_t>> readIndices(const Model& m, int index, size_t vertexCount, const std::string& what) {
    std::vector<uint32_t> out;
    if (index < 0) { // not indexed
        out.resize(vertexCount);
        for (size_t i = 0; i < vertexCount; ++i) out[i] = static_cast<uint32_t>(i);
        return out;
    }
    if (static_cast<size_t>(index) >= m.accessors.size())
        return Error{what + ": index accessor " + std::to_string(index) + " does not exist"};
    const Accessor& a = m.accessors[index];
    int size = tinygltf::GetComponentSizeInBytes(static_cast<uint32_t>(a.componentType));
    bool integer = a.componentType == TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE ||
                   a.componentType == TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT ||
                   a.componentType == TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT;
    if (a.type != TINYGLTF_TYPE_SCALAR || !integer)
        return Error{what + ": indices must be an unsigned-integer SCALAR accessor"};
    std::string why;
    out.assign(a.count, 0u); // no bufferView: zeros, which a sparse substitution may replace (glTF 3.6.2.3)
    if (a.bufferView >= 0) {
        if (static_cast<size_t>(a.bufferView) >= m.bufferViews.size())
            return Error{what + ": indices: bufferView " + std::to_string(a.bufferView) + " does not exist"};
        int stride = a.ByteStride(m.bufferViews[a.bufferView]);
        const uint8_t* p = stride > 0 ? viewBytes(m, a.bufferView, a.byteOffset, a.count, size, stride, why) : nullptr;
        if (!p) return Error{what + ": indices: " + (why.empty() ? "invalid byteStride" : why)};
        for (size_t i = 0; i < a.count; ++i) out[i] = readIndex(p + i * stride, a.componentType);
    } else if (!a.sparse.isSparse) {
        return Error{what + ": indices: the accessor has neither a bufferView nor sparse values"};
    }
    if (a.sparse.isSparse) { // indices into the accessor, and the values that replace those elements
        size_t n = static_cast<size_t>(std::max(a.sparse.count, 0));
        int indexSize = tinygltf::GetComponentSizeInBytes(static_cast<uint32_t>(a.sparse.indices.componentType));
        if (indexSize <= 0) return Error{what + ": indices: sparse accessor has invalid index type"};
        const uint8_t* idx = viewBytes(m, a.sparse.indices.bufferView, a.sparse.indices.byteOffset, n, indexSize,
                                       indexSize, why);
        const uint8_t* val = idx ? viewBytes(m, a.sparse.values.bufferView, a.sparse.values.byteOffset, n, size, size, why)
                                 : nullptr;
        if (!idx || !val) return Error{what + ": indices: sparse accessor: " + why};
        for (size_t i = 0; i < n; ++i) {
            uint32_t target = readIndex(idx + i * indexSize, a.sparse.indices.componentType);
            if (target >= a.count)
                return Error{what + ": indices: sparse index " + std::to_string(target) + " out of range"};
            out[target] = readIndex(val + i * size, a.componentType);
        }
    }
    for (size_t i = 0; i < a.count; ++i)
        if (out[i] >= vertexCount)
            return Error{what + ": index " + std::to_string(out[i]) + " is past the last vertex (" +
                         std::to_string(vertexCount) + " vertices)"};
    return out;
}

glm::mat4 localTransform(const tinygltf::Node& n) {
    if (n.matrix.size() == 16) {
        glm::dmat4 m = glm::make_mat4(n.matrix.data()); // glTF matrices are column-major, like glm
        return glm::mat4(m);
    }
    glm::dvec3 t = n.translation.size() == 3 ? glm::make_vec3(n.translation.data()) : glm::dvec3(0.0);
    glm::dvec3 s = n.scale.size() == 3 ? glm::make_vec3(n.scale.data()) : glm::dvec3(1.0);
    glm::dquat r(1.0, 0.0, 0.0, 0.0);
    if (n.rotation.size() == 4) r = glm::normalize(glm::dquat(n.rotation[3], n.rotation[0], n.rotation[1], n.rotation[2]));
    glm::dmat4 m = glm::translate(glm::dmat4(1.0), t) * glm::mat4_cast(r) * glm::scale(glm::dmat4(1.0), s);
    return glm::mat4(m);
}

const char* modeName(int mode) {
    switch (mode) {
    case TINYGLTF_MODE_POINTS: return "POINTS";
    case TINYGLTF_MODE_LINE: return "LINES";
    case TINYGLTF_MODE_LINE_LOOP: return "LINE_LOOP";
    case 3: return "LINE_STRIP";
    default: return "unknown";
    }
}

// Turns strips and fans into lists; every triangle keeps the winding glTF defines for it.
std::vector<uint32_t> toTriangleList(const std::vector<uint32_t>& idx, int mode) {
    std::vector<uint32_t> out;
    if (mode == TINYGLTF_MODE_TRIANGLES) {
        out.assign(idx.begin(), idx.begin() + (idx.size() / 3) * 3);
    } else if (mode == TINYGLTF_MODE_TRIANGLE_STRIP) {
        for (size_t i = 2; i < idx.size(); ++i) {
            bool odd = (i % 2) == 1;
            out.insert(out.end(), {idx[i - 2 + odd], idx[i - 1 - odd], idx[i]});
        }
    } else if (mode == TINYGLTF_MODE_TRIANGLE_FAN) {
        for (size_t i = 2; i < idx.size(); ++i) out.insert(out.end(), {idx[0], idx[i - 1], idx[i]});
    }
    return out;
}

// KHR_texture_transform on a textureInfo: uv' = offset + R(rotation) (scale * uv), R turning counter-clockwise
// in uv space as the extension's GLSL has it (columns (cos, sin) and (-sin, cos)); its texCoord, when given,
// replaces the textureInfo's.
struct UvTransform {
    glm::vec2 offset{0.0f}, scale{1.0f};
    float rotation = 0.0f;
    int texCoord = 0;
    glm::vec2 apply(glm::vec2 uv) const {
        const glm::vec2 s = scale * uv;
        const float c = std::cos(rotation), n = std::sin(rotation);
        return offset + glm::vec2(c * s.x - n * s.y, n * s.x + c * s.y);
    }
};

UvTransform uvTransform(const tinygltf::TextureInfo& info) {
    UvTransform t;
    t.texCoord = info.texCoord;
    auto it = info.extensions.find("KHR_texture_transform");
    if (it == info.extensions.end() || !it->second.IsObject()) return t;
    const tinygltf::Value& v = it->second;
    auto pair = [&](const char* key, glm::vec2& out) {
        if (!v.Has(key)) return;
        const tinygltf::Value& a = v.Get(key);
        if (a.IsArray() && a.ArrayLen() == 2 && a.Get(0).IsNumber() && a.Get(1).IsNumber())
            out = glm::vec2(float(a.Get(0).GetNumberAsDouble()), float(a.Get(1).GetNumberAsDouble()));
    };
    pair("offset", t.offset);
    pair("scale", t.scale);
    if (v.Has("rotation") && v.Get("rotation").IsNumber()) t.rotation = float(v.Get("rotation").GetNumberAsDouble());
    if (v.Has("texCoord") && v.Get("texCoord").IsNumber()) t.texCoord = v.Get("texCoord").GetNumberAsInt();
    return t;
}

Texture::Wrap wrapMode(int glWrap) {
    switch (glWrap) {
    case TINYGLTF_TEXTURE_WRAP_CLAMP_TO_EDGE: return Texture::Wrap::ClampToEdge;
    case TINYGLTF_TEXTURE_WRAP_MIRRORED_REPEAT: return Texture::Wrap::MirroredRepeat;
    default: return Texture::Wrap::Repeat;
    }
}


class Loader {
public:
    Loader(const Model& model, Scene& scene, const LoadOptions& options) : m_(model), scene_(scene), options_(options) {}
    Status run();

private:
    Status visit(int node, const glm::mat4& parentWorld, size_t depth);
    Result<uint32_t> meshFor(int mesh, int primitive, const std::string& where);
    int textureFor(int texture, const std::string& where);
    Status readColors(int accessor, const std::string& where, Mesh& mesh);
    void warn(const std::string& w) {
        if (warned_.insert(w).second) scene_.warnings.push_back(w);
    }
    std::string uniqueName(std::string name, int node);
    void noteUnsupported();

    void addCamera(const tinygltf::Node& n, const std::string& nodeName, const glm::mat4& world);

    const Model& m_;
    Scene& scene_;
    LoadOptions options_;
    std::map<std::pair<int, int>, uint32_t> meshes_; // (glTF mesh, primitive) -> Scene::meshes index
    std::map<int, int> textures_;                    // glTF texture -> Scene::textures index, or -1
    std::set<std::string> warned_;
    std::set<std::string> names_;
};

std::string Loader::uniqueName(std::string name, int node) {
    if (!names_.insert(name).second) {
        name += "#" + std::to_string(node);
        names_.insert(name);
    }
    return name;
}

Result<uint32_t> Loader::meshFor(int meshIndex, int primIndex, const std::string& where) {
    if (auto it = meshes_.find({meshIndex, primIndex}); it != meshes_.end()) return it->second;
    const tinygltf::Mesh& gm = m_.meshes[meshIndex];
    const tinygltf::Primitive& prim = gm.primitives[primIndex];
    auto pos = prim.attributes.find("POSITION");
    if (pos == prim.attributes.end()) return Error{where + ": primitive has no POSITION attribute"};
    Result<std::vector<float>> p = readAccessor(m_, pos->second, 3, where + " POSITION");
    if (!p) return p.error();
    Mesh mesh;
    mesh.name = gm.name.empty() ? "mesh" + std::to_string(meshIndex) : gm.name;
    if (gm.primitives.size() > 1) mesh.name += "/" + std::to_string(primIndex);
    mesh.positions.resize(p->size() / 3);
    std::memcpy(mesh.positions.data(), p->data(), p->size() * sizeof(float));
    for (const glm::vec3& v : mesh.positions)
        if (!std::isfinite(v.x) || !std::isfinite(v.y) || !std::isfinite(v.z))
            return Error{where + ": POSITION holds a NaN or infinite value"};
    Result<std::vector<uint32_t>> idx = readIndices(m_, prim.indices, mesh.positions.size(), where);
    if (!idx) return idx.error();
    mesh.indices = toTriangleList(*idx, prim.mode);
    if (prim.mode == TINYGLTF_MODE_TRIANGLES && idx->size() % 3 != 0)
        warn(where + ": index count is not a multiple of 3; the last " + std::to_string(idx->size() % 3) +
             " indices are ignored");
    if (auto nrm = prim.attributes.find("NORMAL"); nrm != prim.attributes.end()) {
        Result<std::vector<float>> n = readAccessor(m_, nrm->second, 3, where + " NORMAL");
        if (!n) return n.error();
        if (n->size() != p->size()) return Error{where + ": NORMAL and POSITION counts differ"};
        mesh.normals.resize(mesh.positions.size());
        bool bad = false;
        for (size_t i = 0; i < mesh.normals.size(); ++i) {
            glm::vec3 v((*n)[3 * i], (*n)[3 * i + 1], (*n)[3 * i + 2]);
            float len = glm::length(v);
            bad = bad || !(len > 1e-12f) || !std::isfinite(len);
            mesh.normals[i] = len > 1e-12f && std::isfinite(len) ? v / len : glm::vec3(0.0f);
        }
        if (bad) {
            warn(where + ": NORMAL has zero or invalid vectors; normals recomputed from the triangles");
            computeNormals(mesh);
        }
    } else {
        computeNormals(mesh);
    }
    if (auto color = prim.attributes.find("COLOR_0"); color != prim.attributes.end())
        if (Status s = readColors(color->second, where, mesh); !s) return s.error();
    // The texture coordinates the primitive's base-colour texture reads (TEXCOORD_0 unless it names another set),
    // with its KHR_texture_transform applied.
    if (prim.material >= 0 && static_cast<size_t>(prim.material) < m_.materials.size()) {
        const tinygltf::TextureInfo& info = m_.materials[prim.material].pbrMetallicRoughness.baseColorTexture;
        const UvTransform transform = uvTransform(info);
        std::string set = "TEXCOORD_" + std::to_string(std::max(transform.texCoord, 0));
        auto uv = prim.attributes.find(set);
        if (info.index >= 0 && uv != prim.attributes.end()) {
            Result<std::vector<float>> t = readAccessor(m_, uv->second, 2, where + " " + set);
            if (!t) return t.error();
            if (t->size() / 2 != mesh.positions.size()) return Error{where + ": " + set + " and POSITION counts differ"};
            mesh.uvs.resize(mesh.positions.size());
            for (size_t i = 0; i < mesh.uvs.size(); ++i) {
                mesh.uvs[i] = transform.apply(glm::vec2((*t)[2 * i], (*t)[2 * i + 1]));
                if (!std::isfinite(mesh.uvs[i].x) || !std::isfinite(mesh.uvs[i].y))
                    return Error{where + ": " + set + " holds a NaN or infinite value"};
            }
        } else if (info.index >= 0) {
            warn(where + ": its material has a base colour texture but the primitive has no " + set +
                 "; drawn with the baseColorFactor alone");
        }
    }
    if (prim.material >= 0 && static_cast<size_t>(prim.material) < m_.materials.size())
        mesh.doubleSided = m_.materials[prim.material].doubleSided;
    if (!prim.targets.empty()) warn(where + ": morph targets are not supported; the base shape is used");
    computeBounds(mesh);
    uint32_t id = static_cast<uint32_t>(scene_.meshes.size());
    scene_.meshes.push_back(std::move(mesh));
    meshes_[{meshIndex, primIndex}] = id;
    return id;
}

// COLOR_0 (glTF 3.7.2.1): VEC3 or VEC4 of float or normalized unsigned byte or short, linear; it multiplies the
// base colour. Values are clamped to [0, 1].
Status Loader::readColors(int accessor, const std::string& where, Mesh& mesh) {
    if (accessor < 0 || static_cast<size_t>(accessor) >= m_.accessors.size())
        return Error{where + " COLOR_0: accessor " + std::to_string(accessor) + " does not exist"};
    const Accessor& a = m_.accessors[accessor];
    const bool typeOk = a.componentType == TINYGLTF_COMPONENT_TYPE_FLOAT ||
                        (a.normalized && (a.componentType == TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE ||
                                          a.componentType == TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT));
    if ((a.type != TINYGLTF_TYPE_VEC3 && a.type != TINYGLTF_TYPE_VEC4) || !typeOk)
        return Error{where + " COLOR_0: must be VEC3 or VEC4 of float or normalized unsigned byte or short"};
    const int components = a.type == TINYGLTF_TYPE_VEC4 ? 4 : 3;
    Result<std::vector<float>> c = readAccessor(m_, accessor, components, where + " COLOR_0");
    if (!c) return c.error();
    if (c->size() / components != mesh.positions.size()) return Error{where + ": COLOR_0 and POSITION counts differ"};
    mesh.colors.assign(mesh.positions.size(), glm::vec4(1.0f));
    for (size_t i = 0; i < mesh.colors.size(); ++i)
        for (int k = 0; k < components; ++k) {
            const float v = (*c)[i * components + k];
            if (!std::isfinite(v)) return Error{where + ": COLOR_0 holds a NaN or infinite value"};
            mesh.colors[i][k] = std::clamp(v, 0.0f, 1.0f);
        }
    return {};
}

// Decodes glTF texture `index` once; -1 (with a warning) when it cannot be used.
int Loader::textureFor(int index, const std::string& where) {
    if (auto it = textures_.find(index); it != textures_.end()) return it->second;
    int& slot = textures_[index];
    slot = -1;
    if (index < 0 || static_cast<size_t>(index) >= m_.textures.size()) {
        warn(where + ": base colour texture " + std::to_string(index) + " does not exist; untextured");
        return -1;
    }
    const tinygltf::Texture& t = m_.textures[index];
    if (t.source < 0 || static_cast<size_t>(t.source) >= m_.images.size()) {
        warn(where + ": texture " + std::to_string(index) + " has no image vkprt can read (PNG or JPEG); untextured");
        return -1;
    }
    const tinygltf::Image& image = m_.images[t.source];
    std::string name = !image.uri.empty() && image.uri.rfind("data:", 0) != 0 ? image.uri
                       : !image.name.empty()                                 ? image.name
                                                                            : "image " + std::to_string(t.source);
    if (image.image.empty()) {
        warn(where + ": image '" + name + "' could not be read (missing file?); untextured");
        return -1;
    }
    Texture texture;
    texture.name = name;
    Result<std::vector<uint8_t>> rgba = decodePngOrJpeg(image.image.data(), image.image.size(), "image '" + name + "'",
                                                        texture.width, texture.height);
    if (!rgba) {
        warn(where + ": " + rgba.error().message + "; untextured");
        return -1;
    }
    texture.rgba = std::move(*rgba);
    if (t.sampler >= 0 && static_cast<size_t>(t.sampler) < m_.samplers.size()) {
        texture.wrapS = wrapMode(m_.samplers[t.sampler].wrapS);
        texture.wrapT = wrapMode(m_.samplers[t.sampler].wrapT);
    }
    float lut[256];
    for (int i = 0; i < 256; ++i) lut[i] = gpu::srgbToLinearChannel(i / 255.0f);
    glm::dvec3 sum(0.0);
    for (size_t i = 0; i < texture.rgba.size(); i += 4)
        sum += glm::dvec3(lut[texture.rgba[i]], lut[texture.rgba[i + 1]], lut[texture.rgba[i + 2]]);
    texture.meanLinear = glm::vec3(sum / double(texture.rgba.size() / 4));
    slot = static_cast<int>(scene_.textures.size());
    scene_.textures.push_back(std::move(texture));
    return slot;
}

Status Loader::visit(int nodeIndex, const glm::mat4& parentWorld, size_t depth) {
    if (nodeIndex < 0 || static_cast<size_t>(nodeIndex) >= m_.nodes.size())
        return Error{"node " + std::to_string(nodeIndex) + " does not exist"};
    if (depth > m_.nodes.size()) return Error{"the node hierarchy has a cycle"};
    const tinygltf::Node& n = m_.nodes[nodeIndex];
    glm::mat4 world = parentWorld * localTransform(n);
    std::string nodeName = n.name.empty() ? "node" + std::to_string(nodeIndex) : n.name;
    if (n.skin >= 0) warn("node '" + nodeName + "': skinning is not supported; the mesh is shown in its bind pose");
    if (n.camera >= 0) addCamera(n, nodeName, world);
    if (n.mesh >= 0) {
        if (static_cast<size_t>(n.mesh) >= m_.meshes.size())
            return Error{"node '" + nodeName + "' uses mesh " + std::to_string(n.mesh) + ", which does not exist"};
        const tinygltf::Mesh& gm = m_.meshes[n.mesh];
        std::string base = uniqueName(nodeName, nodeIndex);
        for (size_t p = 0; p < gm.primitives.size(); ++p) {
            const tinygltf::Primitive& prim = gm.primitives[p];
            std::string where = "node '" + nodeName + "' mesh '" + gm.name + "' primitive " + std::to_string(p);
            if (prim.mode != TINYGLTF_MODE_TRIANGLES && prim.mode != TINYGLTF_MODE_TRIANGLE_STRIP &&
                prim.mode != TINYGLTF_MODE_TRIANGLE_FAN) {
                warn(where + ": mode " + modeName(prim.mode) + " is not triangles; skipped");
                continue;
            }
            Result<uint32_t> mesh = meshFor(n.mesh, static_cast<int>(p), where);
            if (!mesh) return mesh.error();
            if (scene_.meshes[*mesh].indices.empty()) {
                warn(where + ": has no triangles; skipped");
                continue;
            }
            Object o;
            o.name = gm.primitives.size() > 1 ? base + "/" + std::to_string(p) : base;
            o.nodeName = nodeName;
            o.node = static_cast<uint32_t>(nodeIndex);
            o.mesh = *mesh;
            o.worldFromObject = world;
            if (prim.material >= 0 && static_cast<size_t>(prim.material) < m_.materials.size()) {
                const tinygltf::Material& mat = m_.materials[prim.material];
                const std::vector<double>& f = mat.pbrMetallicRoughness.baseColorFactor;
                if (f.size() == 4) o.baseColor = glm::vec4(f[0], f[1], f[2], f[3]);
                o.material = mat.name;
                o.alphaMask = mat.alphaMode == "MASK";
                o.alphaCutoff = float(mat.alphaCutoff);
                if (mat.pbrMetallicRoughness.baseColorTexture.index >= 0 && !scene_.meshes[*mesh].uvs.empty())
                    o.baseColorTexture = textureFor(mat.pbrMetallicRoughness.baseColorTexture.index,
                                                    "material '" + mat.name + "'");
            }
            scene_.objects.push_back(std::move(o));
        }
    }
    for (int child : n.children)
        if (Status s = visit(child, world, depth + 1); !s) return s;
    return {};
}

void Loader::addCamera(const tinygltf::Node& n, const std::string& nodeName, const glm::mat4& world) {
    if (static_cast<size_t>(n.camera) >= m_.cameras.size()) {
        warn("node '" + nodeName + "': camera " + std::to_string(n.camera) + " does not exist; ignored");
        return;
    }
    const tinygltf::Camera& c = m_.cameras[n.camera];
    SceneCamera camera;
    camera.name = nodeName;
    camera.worldFromCamera = world;
    camera.perspective = c.type != "orthographic";
    if (camera.perspective) {
        if (c.perspective.yfov > 0.0 && c.perspective.yfov < 3.1) camera.yfovRadians = float(c.perspective.yfov);
        if (c.perspective.znear > 0.0) camera.znear = float(c.perspective.znear);
        camera.zfar = c.perspective.zfar > camera.znear ? float(c.perspective.zfar) : 0.0f;
    }
    if (!camera.perspective)
        warn("camera node '" + nodeName + "' is orthographic; vkprt's views are perspective, so it is not used");
    scene_.cameras.push_back(camera);
}

void Loader::noteUnsupported() {
    static const std::set<std::string> kHandled = {"KHR_materials_emissive_strength", "KHR_mesh_quantization",
                                                   "KHR_texture_transform", // the base colour's
                                                   "KHR_draco_mesh_compression", "EXT_meshopt_compression"};
    for (const std::string& e : m_.extensionsUsed)
        if (!kHandled.count(e)) warn("extension " + e + " is not supported; ignored");
    if (!m_.animations.empty()) warn(std::to_string(m_.animations.size()) + " animation(s) are not supported; ignored");
    // Textures other than the base colour: one line for the file, by kind and how many materials have one.
    std::map<std::string, int> unusedTextures;
    for (const tinygltf::Material& mat : m_.materials) {
        if (mat.normalTexture.index >= 0) ++unusedTextures["normal"];
        if (mat.occlusionTexture.index >= 0) ++unusedTextures["occlusion"];
        if (mat.emissiveTexture.index >= 0) ++unusedTextures["emissive"];
        if (mat.pbrMetallicRoughness.metallicRoughnessTexture.index >= 0) ++unusedTextures["metallic-roughness"];
    }
    if (!unusedTextures.empty()) {
        std::string list;
        for (const auto& [kind, count] : unusedTextures)
            list += (list.empty() ? "" : ", ") + kind + " (" + std::to_string(count) + " material" +
                    (count == 1 ? "" : "s") + ")";
        warn("textures not used (vkprt shades diffuse with the base colour): " + list);
    }
    for (const tinygltf::Material& mat : m_.materials) {
        std::string name = "material '" + mat.name + "'";
        if (mat.alphaMode != "OPAQUE" && mat.alphaMode != "MASK" && !mat.alphaMode.empty())
            warn(name + ": alphaMode " + mat.alphaMode + " is treated as OPAQUE (MASK cut-outs are supported)");
    }
}

Status Loader::run() {
    static const std::set<std::string> kRequiredOk = {"KHR_mesh_quantization", "KHR_materials_emissive_strength",
                                                      "KHR_texture_transform", "KHR_materials_unlit",
                                                      "KHR_draco_mesh_compression", "EXT_meshopt_compression"};
    for (const std::string& e : m_.extensionsRequired)
        if (!kRequiredOk.count(e)) return Error{"requires extension " + e + ", which vkprt does not support"};
    noteUnsupported();
    std::vector<int> roots;
    if (options_.scene >= 0 && static_cast<size_t>(options_.scene) >= std::max<size_t>(m_.scenes.size(), 1))
        return Error{"--scene " + std::to_string(options_.scene) + ": the file has " + std::to_string(m_.scenes.size()) +
                     " scene(s), numbered from 0"};
    if (!m_.scenes.empty()) {
        int s = m_.defaultScene >= 0 && static_cast<size_t>(m_.defaultScene) < m_.scenes.size() ? m_.defaultScene : 0;
        if (options_.scene >= 0) s = options_.scene;
        roots = m_.scenes[s].nodes;
    } else { // no scene: every node that is nobody's child
        std::vector<bool> isChild(m_.nodes.size(), false);
        for (const tinygltf::Node& n : m_.nodes)
            for (int c : n.children)
                if (c >= 0 && static_cast<size_t>(c) < isChild.size()) isChild[c] = true;
        for (size_t i = 0; i < m_.nodes.size(); ++i)
            if (!isChild[i]) roots.push_back(static_cast<int>(i));
    }
    for (int root : roots)
        if (Status s = visit(root, glm::mat4(1.0f), 0); !s) return s;
    if (scene_.objects.empty()) return Error{"the scene has no triangle meshes"};
    return {};
}

// tinygltf hands over each image's encoded bytes; they are kept as they are and decoded later, only for the
// textures the objects use, so that a broken or unused image never stops loading.
bool keepEncodedImage(tinygltf::Image* image, const int, std::string*, std::string*, int, int,
                      const unsigned char* bytes, int size, void*) {
    image->image.assign(bytes, bytes + std::max(size, 0));
    image->as_is = true;
    return true;
}


// tinygltf finds and reads a buffer's or an image's external file through these: regular files only, so that a
// URI naming a FIFO, a device or a folder (/dev/stdin, /dev/zero, a named pipe) is a missing file, not a read
// that blocks or never ends (tinygltf's own FileExists opens the file, which blocks on a FIFO).
bool regularFileExists(const std::string& path, void*) {
    std::error_code ec;
    return std::filesystem::is_regular_file(path, ec);
}

bool readRegularFile(std::vector<unsigned char>* out, std::string* err, const std::string& path, void*) {
    std::error_code ec;
    if (!std::filesystem::is_regular_file(path, ec)) {
        if (err) *err += "not a regular file: " + path + "\n";
        return false;
    }
    Result<std::vector<uint8_t>> bytes = readFileBytes(path);
    if (!bytes) {
        if (err) *err += bytes.error().message + "\n";
        return false;
    }
    *out = std::move(*bytes);
    return true;
}

// --max-edge: each mesh refined to maxEdge times the scene's diagonal, in its own units (the smallest scale any
// object that uses it gives it: a mesh placed twice is refined for the larger of its two instances' needs).
void refineScene(Scene& scene, float maxEdge) {
    const float limit = maxEdge * std::max(glm::length(scene.worldBounds().extent()), 1e-6f);
    for (size_t m = 0; m < scene.meshes.size(); ++m) {
        float scale = 0.0f; // the largest world length one object unit becomes, over the objects of this mesh
        for (const Object& o : scene.objects)
            if (o.mesh == m)
                for (int c = 0; c < 3; ++c) scale = std::max(scale, glm::length(glm::vec3(o.worldFromObject[c])));
        if (scale > 0.0f && refineMesh(scene.meshes[m], limit / scale) > 0) {
            orderVerticesLocally(scene.meshes[m]);
            computeBounds(scene.meshes[m]);
        }
    }
}

// --double-sided-sheets: each open double-sided mesh split, its back sheet kBackSheetOffset times the scene's
// diagonal behind in the smallest scale any of its objects gives it (so at least that far in every one).
void splitDoubleSidedMeshes(Scene& scene) {
    const float offset = kBackSheetOffset * std::max(glm::length(scene.worldBounds().extent()), 1e-6f);
    for (size_t m = 0; m < scene.meshes.size(); ++m) {
        Mesh& mesh = scene.meshes[m];
        if (!mesh.doubleSided || isOutwardClosedSurface(mesh)) continue;
        float scale = std::numeric_limits<float>::max();
        for (const Object& o : scene.objects)
            if (o.mesh == m)
                for (int c = 0; c < 3; ++c) scale = std::min(scale, glm::length(glm::vec3(o.worldFromObject[c])));
        if (!(scale > 0.0f) || scale == std::numeric_limits<float>::max()) continue;
        splitDoubleSided(mesh, offset / scale);
        computeBounds(mesh);
    }
}

} // namespace

std::string loadVariant(const LoadOptions& o) {
    char buffer[96] = "";
    std::string out;
    if (o.scene >= 0) out += ".scene" + std::to_string(o.scene);
    if (o.weldDegrees >= 0.0f) {
        std::snprintf(buffer, sizeof buffer, ".weld%g", double(o.weldDegrees));
        out += buffer;
    }
    if (o.maxEdge > 0.0f) {
        std::snprintf(buffer, sizeof buffer, ".edge%g", double(o.maxEdge));
        out += buffer;
    }
    if (o.doubleSidedSheets) out += ".sheets";
    return out;
}

Result<Scene> loadScene(const std::string& path, const LoadOptions& options) {
    std::string ext = fileExtension(path);
    if (ext != ".gltf" && ext != ".glb") return fileError(path, "not a glTF file (expected .gltf or .glb)");
    Result<std::vector<uint8_t>> bytes = readFileBytes(path);
    if (!bytes) return bytes.error();
    if (bytes->empty()) return fileError(path, "file is empty");

    tinygltf::TinyGLTF gltf;
    gltf.SetImageLoader(keepEncodedImage, nullptr);
    gltf.SetFsCallbacks(tinygltf::FsCallbacks{regularFileExists, tinygltf::ExpandFilePath, readRegularFile,
                                              tinygltf::WriteWholeFile, nullptr});
    Model model;
    std::string err, warn;
    bool isBinary = bytes->size() >= 4 && std::memcmp(bytes->data(), "glTF", 4) == 0;
    *bytes = prepareForTinygltf(std::move(*bytes), isBinary);
    std::string base = std::filesystem::path(path).parent_path().string();
    bool ok;
    try {
        ok = isBinary ? gltf.LoadBinaryFromMemory(&model, &err, &warn, bytes->data(),
                                                  static_cast<unsigned int>(bytes->size()), base)
                      : gltf.LoadASCIIFromString(&model, &err, &warn, reinterpret_cast<const char*>(bytes->data()),
                                                 static_cast<unsigned int>(bytes->size()), base);
    } catch (const std::exception& e) { // nlohmann::json throws on some malformed input
        return fileError(path, std::string("malformed glTF: ") + log::oneLine(e.what()));
    }
    if (!ok) return fileError(path, "malformed glTF: " + log::oneLine(err.empty() ? warn : err));
    if (Status s = decompressModel(model); !s) return fileError(path, s.error().message);

    Scene scene;
    scene.path = path;
    Loader loader(model, scene, options);
    if (Status s = loader.run(); !s) return fileError(path, s.error().message);
    if (!warn.empty()) scene.warnings.push_back("tinygltf: " + log::oneLine(warn));
    if (options.weldDegrees >= 0.0f)
        for (Mesh& mesh : scene.meshes) {
            weldVertices(mesh, options.weldDegrees);
            computeBounds(mesh);
        }
    if (options.maxEdge > 0.0f) refineScene(scene, options.maxEdge);
    if (options.doubleSidedSheets) splitDoubleSidedMeshes(scene);
    return scene;
}

} // namespace vkprt
