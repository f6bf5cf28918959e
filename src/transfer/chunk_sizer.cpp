// src/transfer/chunk_sizer.cpp: the chunk-size rule of chunk_sizer.h.
#include "transfer/chunk_sizer.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include "core/check.h"

namespace vkprt::transfer {

ChunkSizer::ChunkSizer(double targetSeconds, double firstCost) : targetSeconds_(targetSeconds), budget_(firstCost) {
    PRT_ASSERT(targetSeconds > 0.0, "chunks need a positive target time");
    PRT_ASSERT(firstCost > 0.0, "the first chunk needs work");
    if (std::isinf(targetSeconds)) budget_ = std::numeric_limits<double>::infinity();
}

void ChunkSizer::measured(double cost, double seconds) {
    PRT_ASSERT(cost > 0.0 && seconds >= 0.0, "a measured chunk did some work in some time");
    if (std::isinf(targetSeconds_)) return;
    const double grown = kMaxGrowth * cost;
    budget_ = seconds > 0.0 ? std::min(grown, cost / seconds * targetSeconds_) : grown;
}

} // namespace vkprt::transfer
