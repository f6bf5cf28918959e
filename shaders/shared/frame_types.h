// shaders/shared/frame_types.h: per-frame and per-object records the graphics shaders read (std140 uniform
// block and std430 storage buffer). C++ sizes are checked below; tests/gpu/layout_test checks the GLSL side.
#ifndef PRT_FRAME_TYPES_H
#define PRT_FRAME_TYPES_H
#include "shared/prelude.h"

#define SHADE_LIGHT_COEFFS 9 // the unshadowed irradiance uses 3 bands (Ramamoorthi-Hanrahan)

// Set 0 belongs to the pass (frame uniforms, probe texture); set 1 to the GpuScene (its object table); set 2
// to the drawn object's material (its base-colour texture, the textured display mode only).
#define SHADE_SET_FRAME 0
#define SHADE_BINDING_FRAME 0
#define SHADE_BINDING_PROBE 1
#define SHADE_SET_SCENE 1
#define SHADE_SET_MATERIAL 2
#define MATERIAL_BINDING_BASE_COLOR 0

// What the fragment shaders write (specialization constant 1): linear HDR radiance, or display values:
// exposure and tone curve applied, then sRGB-encoded by the attachment's format (an _SRGB format) or by the
// shader (a _UNORM one).
#define SHADE_OUTPUT_HDR 0
#define SHADE_OUTPUT_DISPLAY_SRGB_FORMAT 1
#define SHADE_OUTPUT_DISPLAY_ENCODE 2
#define SCENE_BINDING_OBJECTS 0
// Highlights of compute/prt_radiance.comp, per vertex group (ScenePass::setGroupFlags).
#define DISPLAY_FLAG_QUEUED 1u   // the group's transfer is being recomputed: tinted red
#define DISPLAY_FLAG_AFFECTED 2u // its object is part of the running update: tinted amber
#define SCENE_BINDING_VERTEX_OBJECTS 1 // per global (transfer) vertex, its object: compute/prt_radiance.comp
#define SCENE_BINDING_NORMALS 2        // per mesh vertex, its object-space normal (3 floats): the ambient term
#define SCENE_BINDING_COLORS 3         // vertex colours (COLOR_0) packed by packVertexColor: [0] white, then each
                                       // coloured mesh's vertices (ObjectData::colorFirstVertex)

// What the objects show (ScenePass::DisplayMode, whose values these are; compute/prt_radiance.comp's MODE).
#define DISPLAY_MODE_DIFFUSE 0u    // albedo x sum L_i T_i
#define DISPLAY_MODE_TRANSFER 1u   // sum L_i T_i alone (grey)
#define DISPLAY_MODE_UNSHADOWED 2u // albedo x the 3-band irradiance, no transfer
#define DISPLAY_MODE_TEXTURED 3u   // sum L_i T_i x baseColorFactor x the base-colour texture
#define DISPLAY_MODE_COUNT 4u

PRT_NAMESPACE_BEGIN

struct FrameUniforms {
    mat4 clipFromWorld;
    mat4 worldFromClip;                      // inverse of clipFromWorld: background view rays
    mat4 probeFromWorld;                     // the lighting's rotation (rotation part only): the background looks
                                             // the probe up along probeFromWorld * (world view ray)
    vec4 irradiance[SHADE_LIGHT_COEFFS];     // rgb: E_lm / pi, so that sum(c_i Y_i(n)) * albedo is radiance
    uint probeLayout;                        // PROBE_LAYOUT_LATLONG or PROBE_LAYOUT_ANGULAR
    float backgroundScale;                   // multiplies the probe seen as background (0 hides it)
    float exposureScale;                     // display output (SHADE_OUTPUT_DISPLAY*): radiance x 2^EV ...
    uint toneCurve;                          // ... then this TONEMAP_* curve (shared/tonemap_types.h), which
                                             // the fragment shaders take as specialization constant 2
};

struct ObjectData {
    mat4 worldFromObject;
    mat4 normalWorldFromObject;              // normalWorldFromObject(worldFromObject) (src/scene/scene.h) in
                                             // its upper 3x3 (mat4 keeps std430 simple)
    vec4 baseColor;                          // linear RGBA, the object's one diffuse colour: glTF's
                                             // baseColorFactor x its texture's mean (Texture::meanLinear)
    vec4 baseColorFactor;                    // linear RGBA, glTF's baseColorFactor: the textured display mode
                                             // multiplies it by the texture per fragment
    uint meshFirstVertex;                    // where its mesh's vertices start in GpuScene::normals()
    uint objectFirstVertex;                  // where its vertices start in the transfer's global numbering
    uint colorFirstVertex;                   // where its mesh's vertex colours start (SCENE_BINDING_COLORS) ...
    uint colorStride;                        // ... and 1, or 0 when it has none: mesh vertex i's colour is
                                             // colors[colorFirstVertex + colorStride * i], the white at 0 without;
                                             // 2 where some alpha is below 1: then the next word holds the
                                             // alpha (float bits), which cut-outs use (prt_radiance.comp)
};

// A vertex colour (linear RGB in [0, 1]) as one uint: 10 bits a channel, red in the lowest bits (its alpha, where
// below 1, is the word after it: ObjectData::colorStride). Exact for 8-bit colours' 255ths to within 1/2046, a tenth of an 8-bit step.
PRT_FN uint packVertexColor(vec4 c) {
    vec3 q = clamp(vec3(c.x, c.y, c.z), vec3(0.0f), vec3(1.0f)) * 1023.0f + vec3(0.5f);
    return uint(q.x) | (uint(q.y) << 10u) | (uint(q.z) << 20u);
}
PRT_FN vec3 unpackVertexColor(uint c) {
    return vec3(float(c & 1023u), float((c >> 10u) & 1023u), float((c >> 20u) & 1023u)) * (1.0f / 1023.0f);
}

// The graphics pipelines' push constants (vertex and fragment stages), set per draw: the drawn object's transform
// and cut-out, read once a draw instead of from the object table once a vertex (a gathered storage-buffer load on
// lavapipe, whose vertex stage runs on one thread).
struct DrawPush {
    mat4 worldFromObject;
    vec4 alphaMask; // x: the alpha cutoff of a cut-out (alphaMode MASK; 0 for the others), y: baseColorFactor's
                    // alpha: prt_textured.frag discards fragments whose alpha (texture x factor) is below the cutoff
};

// compute/prt_radiance.comp's push constants.
struct RadiancePush {
    uint firstVertex; // ranged 0: the dispatch shades vertices [firstVertex, firstVertex + vertexCount)
    uint vertexCount;
    uint visualize; // DISPLAY_FLAG_* to show (its VISUALIZE pipelines)
    float ambient;  // weight of the unshadowed term (its AMBIENT pipelines)
    uint ranged;    // 1: workgroup i shades the range ranges[i] (binding 9: first vertex, count <= 64) instead,
                    // so that a frame's scattered chunks cost one dispatch (~0.1 ms each on lavapipe)
    uint pad0, pad1, pad2;
};

PRT_NAMESPACE_END

#ifdef __cplusplus
#include <cstddef>
static_assert(sizeof(vkprt::gpu::FrameUniforms) == 192 + 16 * SHADE_LIGHT_COEFFS + 16);
static_assert(offsetof(vkprt::gpu::FrameUniforms, probeLayout) == 192 + 16 * SHADE_LIGHT_COEFFS);
static_assert(sizeof(vkprt::gpu::ObjectData) == 176);
static_assert(sizeof(vkprt::gpu::DrawPush) == 80);
static_assert(sizeof(vkprt::gpu::RadiancePush) == 32);
#endif
#endif
