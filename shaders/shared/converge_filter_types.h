// shaders/shared/converge_filter_types.h: compute/converge_filter.comp's push constants, shared with
// src/render/converge_filter.cpp (tests/gpu/layout_test checks the GLSL side).
#ifndef PRT_CONVERGE_FILTER_TYPES_H
#define PRT_CONVERGE_FILTER_TYPES_H
#include "shared/prelude.h"

PRT_NAMESPACE_BEGIN

struct FilterPush {
    uint samples;   // the full count N
    uint rangeBase; // the dispatch's ranges are ranges[rangeBase + workgroup]
};

PRT_NAMESPACE_END

#ifdef __cplusplus
static_assert(sizeof(vkprt::gpu::FilterPush) == 8);
#endif
#endif
