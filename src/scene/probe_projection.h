// src/scene/probe_projection.h: a light probe's exact SH projection on the CPU (conventions in
// src/math/sh_projection.h, whose tables it shares with the GPU projection). Here, above math, so that math does
// not depend on the scene's probe type.
#pragma once

#include "math/sh.h"
#include "scene/probe.h"

namespace vkprt::sh {

// The CPU projection (either layout); what the tests hold the GPU projection to.
ShRgb projectProbe(const Probe& probe, int bands);

} // namespace vkprt::sh
