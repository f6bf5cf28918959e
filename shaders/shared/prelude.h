// shaders/shared/prelude.h: lets the headers in shaders/shared/ be read by both GLSL and C++.
// In C++ they live in namespace vkprt::gpu, with GLSL's vector types and functions taken from GLM;
// functions are marked PRT_FN (inline in C++, nothing in GLSL). Use only syntax both languages accept:
// no vec3 struct members (std430 and glm disagree on their alignment), no out parameters, no swizzles.
#ifndef PRT_SHARED_PRELUDE_H
#define PRT_SHARED_PRELUDE_H

#ifdef __cplusplus
#include <cstdint>
#include <glm/glm.hpp>
#define PRT_FN inline
#define PRT_UNROLL
#define PRT_CONST inline constexpr
#define PRT_NAMESPACE_BEGIN \
    namespace vkprt::gpu {  \
    using uint = std::uint32_t; \
    using glm::vec2; using glm::vec3; using glm::vec4; using glm::mat3; using glm::mat4; \
    using glm::uvec4; using glm::ivec2; using glm::uvec2; \
    using glm::abs; using glm::acos; using glm::atan; using glm::clamp; using glm::cos; using glm::dot; \
    using glm::max; using glm::min; using glm::pow; using glm::normalize; using glm::sin; using glm::sqrt; using glm::length;
#define PRT_NAMESPACE_END }
// A constant float table: PRT_FLOATS(NAME, N) v0, v1, ... PRT_END_FLOATS;
#define PRT_FLOATS(name, n) inline constexpr float name[n] = {
#define PRT_END_FLOATS }
#else
// Loops over compile-time counts (band counts are specialization constants) are unrolled: lavapipe allows
// every shader invocation only 65535 loop iterations in all (see transfer_batch.comp), and unrolled loops
// do not count against that.
#extension GL_EXT_control_flow_attributes : enable
#define PRT_UNROLL [[unroll]]
#define PRT_FN
#define PRT_CONST const
#define PRT_NAMESPACE_BEGIN
#define PRT_NAMESPACE_END
#define PRT_FLOATS(name, n) const float name[n] = float[n](
#define PRT_END_FLOATS )
#endif

#endif
