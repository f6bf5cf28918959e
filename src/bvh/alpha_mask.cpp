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

// One bit per texel, 1 where alpha x factor >= cutoff (glTF: "rendered fully opaque"); empty when every texel
// is opaque (then the object needs no alpha test at all).
std::vector<uint32_t> thresholdBits(const Texture* texture, float factor, float cutoff) {
    const uint32_t texels = texture ? texture->width * texture->height : 1;
    std::vector<uint32_t> bits((texels + 31) / 32, 0u);
    bool allOpaque = true;
    for (uint32_t i = 0; i < texels; ++i) {
        const float alpha = texture ? float(texture->rgba[size_t(i) * 4 + 3]) / 255.0f : 1.0f;
        const bool opaque = alpha * factor >= cutoff;
        allOpaque = allOpaque && opaque;
        if (opaque) bits[i / 32] |= 1u << (i % 32);
    }
    if (allOpaque) bits.clear();
    return bits;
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
    std::map<MaskKey, uint32_t> maskWords;               // where each thresholded mask's bits start
    std::map<uint32_t, uint32_t> uvWords;                // per mesh, where its triangles' coordinates start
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
        auto bitsAt = maskWords.find(key);
        if (bitsAt == maskWords.end()) {
            std::vector<uint32_t> bits = thresholdBits(texture, object.baseColor.a, object.alphaCutoff);
            const uint32_t at = bits.empty() ? kNoAlphaMask : wordsOf(bvh.alphaWords);
            bvh.alphaWords.insert(bvh.alphaWords.end(), bits.begin(), bits.end());
            bitsAt = maskWords.emplace(key, at).first;
        }
        if (bitsAt->second == kNoAlphaMask) { // opaque everywhere: no test
            records[{key, object.mesh}] = kNoAlphaMask;
            continue;
        }
        const Mesh& mesh = scene.meshes[object.mesh];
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
        const uint32_t words[ALPHA_RECORD_WORDS] = {width, height, wrap, bitsAt->second, uvAt->second, 0, 0, 0};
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
    return (bvh.alphaWords[r[3] + texel / 32] >> (texel % 32) & 1u) != 0;
}

} // namespace vkprt::bvh
