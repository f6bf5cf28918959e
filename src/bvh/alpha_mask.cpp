// src/bvh/alpha_mask.cpp: the cut-out words (shaders/shared/alpha_mask.h) of a Scene's MASK objects, and the
// alpha test the CPU traversal applies to their hits (the device's is in compute/transfer_batch.comp).
#include <bit>
#include <map>
#include <tuple>

#include "bvh/bvh.h"
#include "core/check.h"
#include "shared/alpha_mask.h"

namespace vkprt::bvh {
namespace {

uint32_t wrapCode(Texture::Wrap w) {
    switch (w) {
    case Texture::Wrap::MirroredRepeat: return ALPHA_WRAP_MIRRORED_REPEAT;
    case Texture::Wrap::ClampToEdge: return ALPHA_WRAP_CLAMP_TO_EDGE;
    default: return ALPHA_WRAP_REPEAT;
    }
}

// Each texel's alpha x the factor's: the value m of shared/alpha_mask.h.
float texelAlpha(const Texture* texture, float factor, uint32_t i) {
    return (texture ? float(texture->rgba[size_t(i) * 4 + 3]) / 255.0f : 1.0f) * factor;
}

// One bit per texel, 1 where alpha x factor >= cutoff (glTF: "rendered fully opaque"); *allOpaque: every texel is
// (then an object without vertex alphas needs no alpha test at all).
std::vector<uint32_t> thresholdBits(const Texture* texture, float factor, float cutoff, bool* allOpaque) {
    const uint32_t texels = texture ? texture->width * texture->height : 1;
    std::vector<uint32_t> bits((texels + 31) / 32, 0u);
    *allOpaque = true;
    for (uint32_t i = 0; i < texels; ++i) {
        const bool opaque = texelAlpha(texture, factor, i) >= cutoff;
        *allOpaque = *allOpaque && opaque;
        if (opaque) bits[i / 32] |= 1u << (i % 32);
    }
    return bits;
}

// Whether a mesh's vertex colours make the alpha vary (COLOR_0 with some alpha below 1).
bool hasVertexAlpha(const Mesh& mesh) {
    for (const glm::vec4& c : mesh.colors)
        if (c.a < 1.0f) return true;
    return false;
}

uint32_t wordsOf(const std::vector<uint32_t>& words) {
    PRT_ASSERT(words.size() < (1ull << 31), "the cut-out words outgrew 32-bit offsets");
    return uint32_t(words.size());
}

} // namespace

void buildAlphaMasks(const Scene& scene, BvhScene& bvh) {
    bvh.alphaWords.clear();
    bvh.alphaRecords.assign(scene.objects.size(), kNoAlphaMask);
    using MaskKey = std::tuple<int, uint32_t, uint32_t>; // texture, factor alpha and cutoff bits
    struct Mask {
        std::vector<uint32_t> thresholded;
        uint32_t bits = kNoAlphaMask; // where its bits start, once a record uses them
        bool allOpaque = false;
        uint32_t alphas = ALPHA_NONE; // where its texels' alphas start (once a mesh with vertex alphas uses it)
    };
    std::map<MaskKey, Mask> masks;
    std::map<uint32_t, uint32_t> uvWords;     // per mesh, where its triangles' coordinates start
    std::map<uint32_t, uint32_t> vertexWords; // per mesh with vertex alphas, where its triangles' alphas start
    std::map<std::pair<MaskKey, uint32_t>, uint32_t> records;
    for (size_t o = 0; o < scene.objects.size(); ++o) {
        const Object& object = scene.objects[o];
        if (!object.alphaMask) continue;
        const Texture* texture = object.baseColorTexture >= 0 ? &scene.textures[object.baseColorTexture] : nullptr;
        const MaskKey key{texture ? object.baseColorTexture : -1, std::bit_cast<uint32_t>(object.baseColor.a),
                          std::bit_cast<uint32_t>(object.alphaCutoff)};
        if (auto r = records.find({key, object.mesh}); r != records.end()) {
            bvh.alphaRecords[o] = r->second;
            continue;
        }
        const Mesh& mesh = scene.meshes[object.mesh];
        const bool vertexAlpha = hasVertexAlpha(mesh);
        auto maskAt = masks.find(key);
        if (maskAt == masks.end()) {
            Mask m;
            m.thresholded = thresholdBits(texture, object.baseColor.a, object.alphaCutoff, &m.allOpaque);
            maskAt = masks.emplace(key, std::move(m)).first;
        }
        if (maskAt->second.allOpaque && !vertexAlpha) { // opaque everywhere: no test
            records[{key, object.mesh}] = kNoAlphaMask;
            continue;
        }
        if (maskAt->second.bits == kNoAlphaMask) {
            maskAt->second.bits = wordsOf(bvh.alphaWords);
            bvh.alphaWords.insert(bvh.alphaWords.end(), maskAt->second.thresholded.begin(),
                                  maskAt->second.thresholded.end());
        }
        if (vertexAlpha && maskAt->second.alphas == ALPHA_NONE) {
            maskAt->second.alphas = wordsOf(bvh.alphaWords);
            const uint32_t texels = texture ? texture->width * texture->height : 1;
            for (uint32_t i = 0; i < texels; ++i)
                bvh.alphaWords.push_back(std::bit_cast<uint32_t>(texelAlpha(texture, object.baseColor.a, i)));
        }
        uint32_t vertexAt = ALPHA_NONE;
        if (vertexAlpha) {
            auto at = vertexWords.find(object.mesh);
            if (at == vertexWords.end()) {
                at = vertexWords.emplace(object.mesh, wordsOf(bvh.alphaWords)).first;
                for (size_t t = 0; t + 2 < mesh.indices.size(); t += 3) {
                    const float a[3] = {mesh.colors[mesh.indices[t]].a, mesh.colors[mesh.indices[t + 1]].a,
                                        mesh.colors[mesh.indices[t + 2]].a};
                    for (float w : {a[0], a[1] - a[0], a[2] - a[0]}) bvh.alphaWords.push_back(std::bit_cast<uint32_t>(w));
                }
            }
            vertexAt = at->second;
            PRT_ASSERT(vertexAt != ALPHA_NONE && maskAt->second.alphas != ALPHA_NONE, "a block at word 0");
        }
        auto uvAt = uvWords.find(object.mesh);
        if (uvAt == uvWords.end()) {
            uvAt = uvWords.emplace(object.mesh, wordsOf(bvh.alphaWords)).first;
            for (size_t t = 0; t + 2 < mesh.indices.size(); t += 3) {
                glm::vec2 uv[3] = {};
                if (!mesh.uvs.empty())
                    for (int k = 0; k < 3; ++k) uv[k] = mesh.uvs[mesh.indices[t + k]];
                const glm::vec2 words[3] = {uv[0], uv[1] - uv[0], uv[2] - uv[0]};
                for (const glm::vec2& w : words) {
                    bvh.alphaWords.push_back(std::bit_cast<uint32_t>(w.x));
                    bvh.alphaWords.push_back(std::bit_cast<uint32_t>(w.y));
                }
            }
        }
        const uint32_t record = wordsOf(bvh.alphaWords);
        const uint32_t width = texture ? texture->width : 1, height = texture ? texture->height : 1;
        const uint32_t wrap = texture ? wrapCode(texture->wrapS) | wrapCode(texture->wrapT) << 8 : 0u;
        const uint32_t words[ALPHA_RECORD_WORDS] = {width,         height,
                                                    wrap,          maskAt->second.bits,
                                                    uvAt->second,  vertexAt,
                                                    vertexAlpha ? maskAt->second.alphas : ALPHA_NONE,
                                                    vertexAlpha ? std::bit_cast<uint32_t>(object.alphaCutoff) : ALPHA_NONE};
        bvh.alphaWords.insert(bvh.alphaWords.end(), std::begin(words), std::end(words));
        records[{key, object.mesh}] = record;
        bvh.alphaRecords[o] = record;
    }
}

bool alphaOpaque(const BvhScene& bvh, uint32_t record, const gpu::BvhTriangle& triangle, glm::vec3 o, glm::vec3 d) {
    const uint32_t* r = &bvh.alphaWords[record];
    const uint32_t index = std::bit_cast<uint32_t>(triangle.v0.w);
    const uint32_t* t = &bvh.alphaWords[r[4] + size_t(index) * ALPHA_TRIANGLE_WORDS];
    auto uv = [&](int k) { return glm::vec2(std::bit_cast<float>(t[2 * k]), std::bit_cast<float>(t[2 * k + 1])); };
    const glm::vec3 b =
        gpu::rayTriangleBarycentrics(o, d, glm::vec3(triangle.v0), glm::vec3(triangle.e1), glm::vec3(triangle.e2));
    const uint32_t texel = gpu::alphaTexel(uv(0), uv(1), uv(2), b, r[0], r[1], r[2]);
    if ((bvh.alphaWords[r[3] + texel / 32] >> (texel % 32) & 1u) == 0) return false;
    if (r[5] == ALPHA_NONE) return true;
    const uint32_t* a = &bvh.alphaWords[r[5] + size_t(index) * ALPHA_VERTEX_WORDS];
    return gpu::alphaVertexOpaque(std::bit_cast<float>(bvh.alphaWords[r[6] + texel]), b, std::bit_cast<float>(a[0]),
                                  std::bit_cast<float>(a[1]), std::bit_cast<float>(a[2]), std::bit_cast<float>(r[7]));
}

} // namespace vkprt::bvh
