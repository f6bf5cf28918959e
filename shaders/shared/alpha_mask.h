// shaders/shared/alpha_mask.h: cut-outs (glTF alphaMode MASK) for rays: the words the alpha test reads and the
// texel rule, shared by compute/transfer_batch.comp and the CPU traversal (src/bvh/traverse_cpu.cpp, built by
// src/bvh/alpha_mask.cpp). The rule, written once (the README's conventions say it too):
//  - a ray that hits a triangle of a MASK object goes on through when the base colour's alpha there is below
//    the material's alphaCutoff: alpha = the base-colour texture's alpha (8 bits / 255, linear) x
//    baseColorFactor's alpha (the factor's alone without a texture) x the vertex colours' alpha (COLOR_0,
//    interpolated by the hit's barycentrics; 1 without one);
//  - the texel is the nearest one of mip 0 (Vulkan's NEAREST filter: texel floor(u w), floor(v h) of the
//    texture coordinates after KHR_texture_transform, as Mesh::uvs hold them and the display samples them, v
//    downwards from the image's top row), wrapped by the sampler's wrapS and wrapT (REPEAT, MIRRORED_REPEAT,
//    CLAMP_TO_EDGE);
//  - the hit's texture coordinates interpolate the triangle's three by the intersection's own barycentrics
//    (rayTriangleBarycentrics), and the texel is chosen with multiplications and comparisons only (alphaTexel),
//    so the CPU and every device pick the same texel bit for bit, as they agree on hits.
// The host thresholds each (texture, factor alpha, cutoff) once into one bit per texel (1: opaque), so the
// device compares nothing but bits. The word array (a storage buffer of uints) holds three kinds of block, in the
// order bvh::buildAlphaMasks meets them, each found by the word offset that names it:
//  - a record per masked object (ALPHA_RECORD_WORDS): width, height, wrap (wrapS | wrapT << 8), the word where
//    its bits start, the word where its mesh's per-triangle texture coordinates start, the word where its mesh's
//    per-triangle vertex alphas start (ALPHA_NONE when every vertex alpha is 1, or the mesh has no COLOR_0),
//    the word where its texels' alphas start and the cutoff (float bits), both ALPHA_NONE without vertex alphas
//    (so that a cutoff no texel's bit depends on leaves the words, and the bake cache's key, as they are);
//  - per triangle of a masked mesh, in mesh order (BvhTriangle::v0.w), ALPHA_TRIANGLE_WORDS floats (as bits):
//    uv0, uv1 - uv0, uv2 - uv0;
//  - per triangle of a masked mesh with vertex alphas, ALPHA_VERTEX_WORDS floats: a0, a1 - a0, a2 - a0;
//  - per mask, width x height bits, row by row from the image's top row, bit i % 32 of word i / 32: 1 where the
//    texel's alpha x the factor's reaches the cutoff;
//  - per mask with vertex alphas, width x height floats in the same order: the texel's alpha (8 bits / 255) x
//    the factor's, as the host rounds it, so that the test below reads the same value on every device.
// With vertex alphas, a hit is opaque where its texel's bit is set and alphaVertexOpaque holds: with scaled
// barycentrics (u', v', |det|), m (a0 |det| + (a1 - a0) u' + (a2 - a0) v') >= cutoff |det|, every product and
// sum rounded as IEEE rounds it (no division), so the CPU and the devices agree there too.
// An instance with a record has BVH_INSTANCE_ALPHA_MASK in BvhInstance::info.w and the record's first word in
// info.z; the others never take the alpha path (the device pipeline leaves it out when no object has a mask).
#ifndef PRT_ALPHA_MASK_H
#define PRT_ALPHA_MASK_H
#include "shared/prelude.h"
#include "shared/ray_intersect.h"

#define ALPHA_RECORD_WORDS 8
#define ALPHA_TRIANGLE_WORDS 6
#define ALPHA_VERTEX_WORDS 3
#define ALPHA_NONE 0u // a record's vertex-alpha words without vertex alphas (never where a block starts: the
                      // record's mask bits are written before its vertex alphas)
#define ALPHA_WRAP_REPEAT 0u          // Texture::Wrap's order
#define ALPHA_WRAP_MIRRORED_REPEAT 1u
#define ALPHA_WRAP_CLAMP_TO_EDGE 2u
#define ALPHA_MAX_TEXELS 16000000.0f  // texel coordinates are clamped to +-this (below 2^24: exact in float)

PRT_NAMESPACE_BEGIN

// The hit's scaled barycentrics (u', v') and |det| of rayHitsTriangle, recomputed with the same precise
// arithmetic (the weights of v0 + e1 and v0 + e2 are u' / |det| and v' / |det|), for a ray that hit.
PRT_FN vec3 rayTriangleBarycentrics(vec3 o, vec3 d, vec3 v0, vec3 e1, vec3 e2) {
    PRT_PRECISE vec3 p = vec3(d.y * e2.z - d.z * e2.y, d.z * e2.x - d.x * e2.z, d.x * e2.y - d.y * e2.x);
    PRT_PRECISE float det = e1.x * p.x + e1.y * p.y + e1.z * p.z;
    PRT_PRECISE float sign = det < 0.0f ? -1.0f : 1.0f;
    PRT_PRECISE float absDet = det * sign;
    PRT_PRECISE vec3 s = o - v0;
    PRT_PRECISE float u = (s.x * p.x + s.y * p.y + s.z * p.z) * sign;
    PRT_PRECISE vec3 q = vec3(s.y * e1.z - s.z * e1.y, s.z * e1.x - s.x * e1.z, s.x * e1.y - s.y * e1.x);
    PRT_PRECISE float v = (d.x * q.x + d.y * q.y + d.z * q.z) * sign;
    return vec3(u, v, absDet);
}

// floor(x / det) for det > 0, x = the texture coordinate times det times the texture's size: the estimate by
// division (not correctly rounded on every device) moved to the one integer i with i det <= x < (i + 1) det,
// the products rounded as IEEE rounds them, which every device computes alike.
PRT_FN int alphaTexelFloor(float x, float det) {
    float q = clamp(x / det, -ALPHA_MAX_TEXELS, ALPHA_MAX_TEXELS);
    int i = int(q);
    i = q < float(i) ? i - 1 : i; // floor of the estimate: within one of the answer
    PRT_PRECISE float below = float(i) * det;
    PRT_PRECISE float above = float(i + 1) * det;
    return below > x ? i - 1 : (above <= x ? i + 1 : i);
}

// A texel coordinate wrapped into [0, size) (Vulkan's wrap rules on integer texel coordinates).
PRT_FN uint alphaWrap(int i, uint size, uint mode) {
    int n = int(size), period = 2 * n;
    int shifted = i + period * (16777216 / period + 1); // > 0, and the same modulo period (GLSL's % of negatives
                                                        // is undefined)
    int repeated = shifted % n, mirrored = shifted % period;
    mirrored = mirrored < n ? mirrored : period - 1 - mirrored;
    int clamped = clamp(i, 0, n - 1);
    return uint(mode == ALPHA_WRAP_REPEAT ? repeated : mode == ALPHA_WRAP_MIRRORED_REPEAT ? mirrored : clamped);
}

// The texel (its index y width + x in the mask's bits) that a hit with scaled barycentrics b = (u', v', |det|)
// falls in, on a triangle with texture coordinates uv0, uv0 + du1, uv0 + du2.
PRT_FN uint alphaTexel(vec2 uv0, vec2 du1, vec2 du2, vec3 b, uint width, uint height, uint wrap) {
    PRT_PRECISE float su = (b.z * uv0.x + b.x * du1.x + b.y * du2.x) * float(width);
    PRT_PRECISE float sv = (b.z * uv0.y + b.x * du1.y + b.y * du2.y) * float(height);
    uint x = alphaWrap(alphaTexelFloor(su, b.z), width, wrap & 0xFFu);
    uint y = alphaWrap(alphaTexelFloor(sv, b.z), height, wrap >> 8);
    return y * width + x;
}

// The vertex alphas' part of the test (see above): m the texel's alpha x the factor's, b the hit's scaled
// barycentrics, (a0, da1, da2) the triangle's vertex alphas as stored.
PRT_FN bool alphaVertexOpaque(float m, vec3 b, float a0, float da1, float da2, float cutoff) {
    PRT_PRECISE float scaled = b.z * a0 + b.x * da1 + b.y * da2;
    PRT_PRECISE float alpha = m * scaled;
    PRT_PRECISE float bound = cutoff * b.z;
    return alpha >= bound;
}

PRT_NAMESPACE_END
#endif
