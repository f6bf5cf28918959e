// src/scene/gltf_decompress.cpp: KHR_draco_mesh_compression (libdraco) and EXT_meshopt_compression
// (meshoptimizer) decoded into the tinygltf Model, so that gltf_load.cpp reads compressed files as plain ones.
// Every size and index from the file is checked before a decoder sees it; the decoders check their streams.
#include "scene/gltf_decompress.h"

#include <cstring>
#include <limits>
#include <string>

#include <draco/compression/decode.h>
#include <meshoptimizer.h>
#include <nlohmann/json.hpp>
#include <tiny_gltf.h>

namespace vkprt {
namespace {

using tinygltf::Model;

constexpr size_t kMaxDecodedBytes = size_t(1) << 31; // one view or attribute; a larger one is a corrupt count

// Appends `bytes` as a new buffer with one bufferView over it and an accessor of `type` and `componentType`
// reading it; returns the accessor's index.
int addAccessor(Model& m, std::vector<uint8_t> bytes, int componentType, int type, size_t count, bool normalized) {
    tinygltf::Buffer buffer;
    buffer.data = std::move(bytes);
    tinygltf::BufferView view;
    view.buffer = int(m.buffers.size());
    view.byteLength = buffer.data.size();
    m.buffers.push_back(std::move(buffer));
    tinygltf::Accessor accessor;
    accessor.bufferView = int(m.bufferViews.size());
    m.bufferViews.push_back(view);
    accessor.componentType = componentType;
    accessor.type = type;
    accessor.count = count;
    accessor.normalized = normalized;
    m.accessors.push_back(accessor);
    return int(m.accessors.size() - 1);
}

// The bytes [offset, offset + length) of buffer `index`, or null when they are not all there.
const uint8_t* bufferBytes(const Model& m, int index, size_t offset, size_t length) {
    if (index < 0 || size_t(index) >= m.buffers.size()) return nullptr;
    const std::vector<unsigned char>& data = m.buffers[size_t(index)].data;
    if (offset > data.size() || length > data.size() - offset) return nullptr;
    return data.data() + offset;
}

int intMember(const tinygltf::Value& o, const char* key, int fallback) {
    return o.Has(key) && o.Get(key).IsNumber() ? o.Get(key).GetNumberAsInt() : fallback;
}

// One attribute of a decoded Draco mesh, per point, in the component type of the accessor it replaces.
template <typename T>
bool convertPoints(const draco::PointAttribute& a, size_t points, int components, std::vector<uint8_t>& out) {
    out.resize(points * size_t(components) * sizeof(T));
    T* dst = reinterpret_cast<T*>(out.data());
    for (size_t i = 0; i < points; ++i)
        if (!a.ConvertValue<T>(a.mapped_index(draco::PointIndex(uint32_t(i))), int8_t(components),
                               dst + i * size_t(components)))
            return false;
    return true;
}

Status decodeDraco(Model& m, tinygltf::Primitive& prim, const std::string& where) {
    const tinygltf::Value& ext = prim.extensions.at("KHR_draco_mesh_compression");
    const int viewIndex = intMember(ext, "bufferView", -1);
    if (viewIndex < 0 || size_t(viewIndex) >= m.bufferViews.size())
        return Error{where + ": bufferView " + std::to_string(viewIndex) + " does not exist"};
    const tinygltf::BufferView& view = m.bufferViews[size_t(viewIndex)];
    const uint8_t* bytes = bufferBytes(m, view.buffer, view.byteOffset, view.byteLength);
    if (!bytes) return Error{where + ": bufferView " + std::to_string(viewIndex) + " reaches past the end of its data"};
    draco::DecoderBuffer buffer;
    buffer.Init(reinterpret_cast<const char*>(bytes), view.byteLength);
    draco::Decoder decoder;
    draco::StatusOr<std::unique_ptr<draco::Mesh>> decoded = decoder.DecodeMeshFromBuffer(&buffer);
    if (!decoded.ok()) return Error{where + ": the Draco stream does not decode: " + decoded.status().error_msg_string()};
    const std::unique_ptr<draco::Mesh> mesh = std::move(decoded).value();
    const size_t points = mesh->num_points();

    std::vector<uint8_t> indices(size_t(mesh->num_faces()) * 12);
    for (uint32_t f = 0; f < mesh->num_faces(); ++f) {
        const draco::Mesh::Face& face = mesh->face(draco::FaceIndex(f));
        for (int k = 0; k < 3; ++k) {
            const uint32_t v = face[k].value();
            std::memcpy(indices.data() + (size_t(f) * 3 + size_t(k)) * 4, &v, 4);
        }
    }
    prim.indices = addAccessor(m, std::move(indices), TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT, TINYGLTF_TYPE_SCALAR,
                               size_t(mesh->num_faces()) * 3, false);

    if (!ext.Has("attributes") || !ext.Get("attributes").IsObject()) return Error{where + ": no attributes"};
    const tinygltf::Value& attributes = ext.Get("attributes");
    for (const std::string& name : attributes.Keys()) {
        auto target = prim.attributes.find(name);
        const int id = attributes.Get(name).IsNumber() ? attributes.Get(name).GetNumberAsInt() : -1;
        const draco::PointAttribute* a = id >= 0 ? mesh->GetAttributeByUniqueId(uint32_t(id)) : nullptr;
        if (target == prim.attributes.end() || target->second < 0 || size_t(target->second) >= m.accessors.size())
            return Error{where + ": attribute " + name + " has no accessor in the primitive"};
        if (!a) return Error{where + ": attribute " + name + " (id " + std::to_string(id) + ") is not in the Draco stream"};
        const tinygltf::Accessor like = m.accessors[size_t(target->second)];
        const int components = tinygltf::GetNumComponentsInType(uint32_t(like.type));
        if (components <= 0 || components > 4 || points * size_t(components) * 4 > kMaxDecodedBytes)
            return Error{where + ": attribute " + name + " has an accessor of the wrong type"};
        std::vector<uint8_t> out;
        bool ok = false;
        switch (like.componentType) {
        case TINYGLTF_COMPONENT_TYPE_FLOAT: ok = convertPoints<float>(*a, points, components, out); break;
        case TINYGLTF_COMPONENT_TYPE_BYTE: ok = convertPoints<int8_t>(*a, points, components, out); break;
        case TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE: ok = convertPoints<uint8_t>(*a, points, components, out); break;
        case TINYGLTF_COMPONENT_TYPE_SHORT: ok = convertPoints<int16_t>(*a, points, components, out); break;
        case TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT: ok = convertPoints<uint16_t>(*a, points, components, out); break;
        case TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT: ok = convertPoints<uint32_t>(*a, points, components, out); break;
        default: break;
        }
        if (!ok) return Error{where + ": attribute " + name + " cannot be converted to its accessor's type"};
        target->second = addAccessor(m, std::move(out), like.componentType, like.type, points, like.normalized);
    }
    prim.extensions.erase("KHR_draco_mesh_compression");
    return {};
}

Status decodeMeshopt(Model& m, size_t viewIndex) {
    const std::string where = "bufferView " + std::to_string(viewIndex) + " (EXT_meshopt_compression)";
    const tinygltf::Value& ext = m.bufferViews[viewIndex].extensions.at("EXT_meshopt_compression");
    const int buffer = intMember(ext, "buffer", -1), offset = intMember(ext, "byteOffset", 0),
              length = intMember(ext, "byteLength", -1), stride = intMember(ext, "byteStride", -1),
              count = intMember(ext, "count", -1);
    const std::string mode = ext.Has("mode") && ext.Get("mode").IsString() ? ext.Get("mode").Get<std::string>() : "";
    const std::string filter =
        ext.Has("filter") && ext.Get("filter").IsString() ? ext.Get("filter").Get<std::string>() : "NONE";
    if (offset < 0 || length < 0 || stride <= 0 || count < 0)
        return Error{where + ": byteLength, byteStride and count must be given and not negative"};
    const uint8_t* src = bufferBytes(m, buffer, size_t(offset), size_t(length));
    if (!src) return Error{where + ": its compressed bytes reach past the end of buffer " + std::to_string(buffer)};
    if (size_t(count) * size_t(stride) > kMaxDecodedBytes) return Error{where + ": count x byteStride is too large"};
    std::vector<uint8_t> out(size_t(count) * size_t(stride));
    int rc = 0;
    if (mode == "ATTRIBUTES") {
        if (stride % 4 != 0 || stride > 256) return Error{where + ": ATTRIBUTES need a byteStride of 4 to 256, by 4"};
        rc = meshopt_decodeVertexBuffer(out.data(), size_t(count), size_t(stride), src, size_t(length));
    } else if (mode == "TRIANGLES" || mode == "INDICES") {
        if (stride != 2 && stride != 4) return Error{where + ": " + mode + " need a byteStride of 2 or 4"};
        if (mode == "TRIANGLES" && count % 3 != 0) return Error{where + ": TRIANGLES need a count divisible by 3"};
        rc = mode == "TRIANGLES" ? meshopt_decodeIndexBuffer(out.data(), size_t(count), size_t(stride), src, size_t(length))
                                 : meshopt_decodeIndexSequence(out.data(), size_t(count), size_t(stride), src, size_t(length));
    } else {
        return Error{where + ": unknown mode '" + mode + "' (ATTRIBUTES, TRIANGLES or INDICES)"};
    }
    if (rc != 0)
        return Error{where + ": the compressed data does not decode to " + std::to_string(count) + " elements of " +
                     std::to_string(stride) + " bytes (meshopt error " + std::to_string(rc) + ")"};
    if (filter == "OCTAHEDRAL" && mode == "ATTRIBUTES" && (stride == 4 || stride == 8))
        meshopt_decodeFilterOct(out.data(), size_t(count), size_t(stride));
    else if (filter == "QUATERNION" && mode == "ATTRIBUTES" && stride == 8)
        meshopt_decodeFilterQuat(out.data(), size_t(count), size_t(stride));
    else if (filter == "EXPONENTIAL" && mode == "ATTRIBUTES")
        meshopt_decodeFilterExp(out.data(), size_t(count), size_t(stride));
    else if (filter != "NONE")
        return Error{where + ": filter " + filter + " does not apply to mode " + mode + " with byteStride " +
                     std::to_string(stride)};
    tinygltf::Buffer decoded;
    decoded.data = std::move(out);
    tinygltf::BufferView& view = m.bufferViews[viewIndex];
    view.buffer = int(m.buffers.size());
    view.byteOffset = 0;
    view.byteLength = decoded.data.size();
    view.extensions.erase("EXT_meshopt_compression");
    m.buffers.push_back(std::move(decoded));
    return {};
}

} // namespace

std::vector<uint8_t> prepareForTinygltf(std::vector<uint8_t> bytes, bool binary) {
    // The JSON: the whole file, or a GLB's first chunk (12-byte header, then length and type 'JSON').
    size_t jsonOffset = 0, jsonLength = bytes.size();
    if (binary) {
        if (bytes.size() < 20) return bytes;
        uint32_t length = 0, type = 0;
        std::memcpy(&length, bytes.data() + 12, 4);
        std::memcpy(&type, bytes.data() + 16, 4);
        if (type != 0x4E4F534Au || length > bytes.size() - 20) return bytes;
        jsonOffset = 20;
        jsonLength = length;
    }
    const std::string_view text(reinterpret_cast<const char*>(bytes.data()) + jsonOffset, jsonLength);
    if (text.find("EXT_meshopt_compression") == std::string_view::npos &&
        text.find("KHR_draco_mesh_compression") == std::string_view::npos)
        return bytes;
    nlohmann::json doc = nlohmann::json::parse(text, nullptr, false);
    if (doc.is_discarded() || !doc.is_object()) return bytes;
    bool changed = false;
    nlohmann::json none = nlohmann::json::array();
    nlohmann::json& buffers = doc.contains("buffers") && doc["buffers"].is_array() ? doc["buffers"] : none;
    for (nlohmann::json& b : buffers) {
        if (!b.is_object() || b.contains("uri") || !b.contains("extensions") || !b["extensions"].is_object() ||
            !b["extensions"].contains("EXT_meshopt_compression"))
            continue;
        b["uri"] = "data:application/octet-stream;base64,AA==";
        b["byteLength"] = 1;
        changed = true;
    }
    // A Draco primitive's index accessor has no bufferView (the data is in the extension's), which tinygltf
    // refuses: it gets the extension's, which decodeDraco then replaces with the decoded indices.
    nlohmann::json& accessors = doc.contains("accessors") ? doc["accessors"] : none;
    if (doc.contains("meshes") && doc["meshes"].is_array() && accessors.is_array())
        for (nlohmann::json& mesh : doc["meshes"])
            for (nlohmann::json& prim : mesh.is_object() && mesh.contains("primitives") && mesh["primitives"].is_array()
                                            ? mesh["primitives"]
                                            : nlohmann::json::array()) {
                if (!prim.is_object() || !prim.contains("extensions") || !prim["extensions"].is_object() ||
                    !prim["extensions"].contains("KHR_draco_mesh_compression") || !prim.contains("indices"))
                    continue;
                const nlohmann::json& ext = prim["extensions"]["KHR_draco_mesh_compression"];
                const nlohmann::json& index = prim["indices"];
                if (!index.is_number_unsigned() || index.get<size_t>() >= accessors.size() || !ext.is_object() ||
                    !ext.contains("bufferView"))
                    continue;
                nlohmann::json& accessor = accessors[index.get<size_t>()];
                if (accessor.is_object() && !accessor.contains("bufferView")) {
                    accessor["bufferView"] = ext["bufferView"];
                    changed = true;
                }
            }
    if (!changed) return bytes;
    std::string json = doc.dump();
    if (!binary) return std::vector<uint8_t>(json.begin(), json.end());
    while (json.size() % 4) json += ' ';
    std::vector<uint8_t> out(bytes.begin(), bytes.begin() + 12);
    const uint32_t chunkLength = uint32_t(json.size()), chunkType = 0x4E4F534Au;
    out.resize(20);
    std::memcpy(out.data() + 12, &chunkLength, 4);
    std::memcpy(out.data() + 16, &chunkType, 4);
    out.insert(out.end(), json.begin(), json.end());
    const size_t rest = 20 + ((size_t(jsonLength) + 3) / 4) * 4; // chunks are 4-byte aligned
    if (rest < bytes.size()) out.insert(out.end(), bytes.begin() + std::ptrdiff_t(rest), bytes.end());
    const uint32_t total = uint32_t(out.size());
    std::memcpy(out.data() + 8, &total, 4);
    return out;
}

Status decompressModel(Model& m) {
    for (size_t v = 0; v < m.bufferViews.size(); ++v)
        if (m.bufferViews[v].extensions.count("EXT_meshopt_compression"))
            if (Status s = decodeMeshopt(m, v); !s) return s;
    for (size_t i = 0; i < m.meshes.size(); ++i)
        for (size_t p = 0; p < m.meshes[i].primitives.size(); ++p) {
            tinygltf::Primitive& prim = m.meshes[i].primitives[p];
            if (!prim.extensions.count("KHR_draco_mesh_compression")) continue;
            const std::string where = "mesh '" + m.meshes[i].name + "' primitive " + std::to_string(p) +
                                      " (KHR_draco_mesh_compression)";
            if (prim.mode != TINYGLTF_MODE_TRIANGLES) continue; // points: the loader skips them
            if (Status s = decodeDraco(m, prim, where); !s) return s;
        }
    return {};
}

} // namespace vkprt
