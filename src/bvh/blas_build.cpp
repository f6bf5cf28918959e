// src/bvh/blas_build.cpp: the binned-SAH builder both levels use (buildNodes), the bottom levels over meshes
// (buildBlas) and the whole build (buildBvh, boxPadding). The top level's instances are in tlas_build.cpp.
// Binned SAH: Wald, "On fast Construction of SAH-based Bounding Volume Hierarchies", IEEE RT 2007.
#include <algorithm>
#include <bit>
#include <chrono>
#include <cmath>
#if defined(__SSE2__) && !defined(PRT_NO_SIMD) // PRT_NO_SIMD builds the portable path on x86 too
#define PRT_BVH_SSE 1
#include <emmintrin.h>
#endif

#include "bvh/bvh.h"
#include "core/check.h"

namespace vkprt::bvh {
namespace {

constexpr float kMaxFloat = std::numeric_limits<float>::max();

// Four float lanes (w unused) for boxes: with SSE (part of x86-64) a box grows by one minps and one maxps, which
// GCC does not make of glm's per-lane min; elsewhere glm. Growing boxes is most of the build time.
#ifdef PRT_BVH_SSE
using V4 = __m128;
V4 splat(float f) { return _mm_set1_ps(f); }
V4 load4(const glm::vec4& v) { return _mm_loadu_ps(&v.x); }
V4 point4(glm::vec3 p) { return _mm_setr_ps(p.x, p.y, p.z, 0.0f); }
V4 centroid4(const BuildPrimitive& q) { return _mm_loadu_ps(&q.centroid.x); } // w: the index's bits, unused
V4 min4(V4 a, V4 b) { return _mm_min_ps(a, b); }
V4 max4(V4 a, V4 b) { return _mm_max_ps(a, b); }
glm::vec4 vec4Of(V4 v) {
    glm::vec4 r;
    _mm_storeu_ps(&r.x, v);
    return r;
}
#else
using V4 = glm::vec4;
V4 splat(float f) { return V4(f); }
V4 load4(const glm::vec4& v) { return v; }
[[maybe_unused]] V4 point4(glm::vec3 p) { return V4(p, 0.0f); }
V4 centroid4(const BuildPrimitive& q) { return V4(q.centroid, 0.0f); }
V4 min4(V4 a, V4 b) { return glm::min(a, b); }
V4 max4(V4 a, V4 b) { return glm::max(a, b); }
glm::vec4 vec4Of(V4 v) { return v; }
#endif

struct Box {
    V4 lo = splat(kMaxFloat), hi = splat(-kMaxFloat);
    void extend(V4 l, V4 h) {
        lo = min4(lo, l);
        hi = max4(hi, h);
    }
    void extend(const Box& b) { extend(b.lo, b.hi); }
    glm::vec3 min() const { return glm::vec3(vec4Of(lo)); }
    glm::vec3 max() const { return glm::vec3(vec4Of(hi)); }
};

// Half the surface area, (dx dy + dy dz) + dz dx: SAH needs only ratios.
float halfArea(const Box& b) {
#ifdef PRT_BVH_SSE
    V4 d = _mm_sub_ps(b.hi, b.lo);
    V4 p = _mm_mul_ps(d, _mm_shuffle_ps(d, d, _MM_SHUFFLE(3, 0, 2, 1))); // dx dy, dy dz, dz dx, -
    return _mm_cvtss_f32(_mm_add_ss(_mm_add_ss(p, _mm_shuffle_ps(p, p, 1)), _mm_movehl_ps(p, p)));
#else
    glm::vec4 d = b.hi - b.lo;
    return d.x * d.y + d.y * d.z + d.z * d.x;
#endif
}

int largestAxis(glm::vec3 extent) {
    return extent.x >= extent.y && extent.x >= extent.z ? 0 : (extent.y >= extent.z ? 1 : 2);
}

bool isFinite(glm::vec3 v) { return std::isfinite(v.x) && std::isfinite(v.y) && std::isfinite(v.z); }

uint32_t ceilLog2(uint32_t n) { return n <= 1 ? 0 : 32 - std::countl_zero(n - 1); }

// Left uninitialised on purpose: findSplit resets only the bins it uses.
struct Bin {
    V4 lo, hi;
    uint32_t count;
};

// Ranges this small get the exact SAH sweep (every split of the centroid order) instead of bins: it is cheaper
// than sweeping mostly empty bins, and never worse.
constexpr uint32_t kExactSahMax = 16;

struct Split {
    int axis = -1;          // -1: no plane separates the centroids
    bool exact = false;     // exact sweep: left child = the first leftCount of `order`
    uint32_t plane = 0;     // left child = bins [0, plane)
    float cost = kMaxFloat; // not divided by the node's area: traversal A + primitive (A_L n_L + A_R n_R)
    uint32_t leftCount = 0;
    float binLo = 0.0f, binScale = 0.0f; // bin(c) = min(bins - 1, (c - binLo) * binScale)
    uint8_t order[kExactSahMax];         // exact: the range's primitives (offsets) in centroid order along axis
    Box left, right;
};

// A range of primitives with its bounds and its centroids' bounds.
struct Range {
    uint32_t begin, end;
    Box box, cbox;
    uint32_t size() const { return end - begin; }
};

struct Slot {
    uint32_t ref = 0, count = 0;
};

void setChild(glm::vec4& mn, glm::vec4& mx, const Box& box, Slot slot, float padding) {
    mn = glm::vec4(box.min() - padding, std::bit_cast<float>(slot.ref));
    mx = glm::vec4(box.max() + padding, std::bit_cast<float>(slot.count));
}

void setAbsent(glm::vec4& mn, glm::vec4& mx) {
    mn = glm::vec4(kAbsentMin, std::bit_cast<float>(0u));
    mx = glm::vec4(kAbsentMax, std::bit_cast<float>(1u));
}

// One level's build. The invariant that keeps depth bounded: a node at depth d over n primitives satisfies
// d - 1 + need(n) <= maxDepth, where need(n) is the depth of a median-split subtree over n; SAH splits that would
// break it for a child are replaced by median splits, which always keep it.
class Builder {
public:
    Builder(std::span<BuildPrimitive> prims, const SahParams& params, float padding, uint32_t firstRef,
            std::vector<gpu::BvhNode>& nodes)
        : prims_(prims), p_(params), padding_(padding), firstRef_(firstRef), nodes_(nodes) {}

    TreeInfo build();

private:
    uint32_t need(uint32_t n) const { return n <= p_.maxLeaf ? 0 : ceilLog2((n + p_.maxLeaf - 1) / p_.maxLeaf); }
    bool fits(uint32_t depth, uint32_t childCount) const {
        return childCount <= p_.maxLeaf || depth + need(childCount) <= p_.maxDepth;
    }
    // min((c - lo) scale, bins - 1), truncated: the SSE binning loop computes the same per lane.
    uint32_t binOf(float c, float lo, float scale) const {
        float k = (c - lo) * scale, top = static_cast<float>(p_.bins - 1);
        return static_cast<uint32_t>(k < top ? k : top);
    }
    Range rangeOf(uint32_t begin, uint32_t end) const;
    Split findSplit(const Range& r) const;
    Split findSplitExact(const Range& r) const;
    Split splitPair(const Range& r, int axis, float nodeArea) const;
    bool before(int axis, const BuildPrimitive& a, const BuildPrimitive& b) const {
        return a.centroid[axis] < b.centroid[axis] || (a.centroid[axis] == b.centroid[axis] && a.index < b.index);
    }
    void sweep(const Bin* bins, int axis, float nodeArea, Split& best) const;
    void partitionAt(const Range& r, const Split& split, Range& left, Range& right);
    void applyOrder(const Range& r, const Split& split, Range& left, Range& right);
    void splitSorted(const Range& r, int axis, uint32_t leftCount, Range& left, Range& right);
    void medianSplit(const Range& r, Range& left, Range& right);
    Slot leaf(const Range& r);
    Slot makeChild(const Range& r, uint32_t depth);
    uint32_t makeNode(const Range& r, const Split& split, uint32_t depth);

    std::span<BuildPrimitive> prims_;
    const SahParams& p_;
    float padding_;
    uint32_t firstRef_;
    std::vector<gpu::BvhNode>& nodes_;
    TreeInfo info_;
    double sah_ = 0.0; // sum of cost * area over nodes and leaves
};

Range Builder::rangeOf(uint32_t begin, uint32_t end) const {
    Range r{begin, end};
    for (uint32_t i = begin; i < end; ++i) {
        V4 c = centroid4(prims_[i]);
        r.box.extend(load4(prims_[i].lo), load4(prims_[i].hi));
        r.cbox.extend(c, c);
    }
    return r;
}

// Bins the centroids on each axis with a centroid extent (or only the largest) in one pass over the primitives,
// then sweeps every axis's planes.
Split Builder::findSplit(const Range& r) const {
    if (r.size() <= kExactSahMax) return findSplitExact(r);
    glm::vec3 cmin = r.cbox.min(), extent = r.cbox.max() - cmin, scale(0.0f);
    int largest = largestAxis(extent);
    bool use[3];
    for (int a = 0; a < 3; ++a) {
        scale[a] = static_cast<float>(p_.bins) / extent[a];
        use[a] = (p_.allAxes || a == largest) && extent[a] > 0.0f && std::isfinite(scale[a]);
    }
    if (!use[0] && !use[1] && !use[2]) return {};
    Bin bins[3][kMaxBins];
    for (int a = 0; a < 3; ++a)
        for (uint32_t b = 0; use[a] && b < p_.bins; ++b) bins[a][b] = {splat(kMaxFloat), splat(-kMaxFloat), 0};
#ifdef PRT_BVH_SSE
    V4 cmin4 = point4(cmin), scale4 = point4(scale), top = splat(static_cast<float>(p_.bins - 1));
#endif
    for (uint32_t i = r.begin; i < r.end; ++i) {
        const BuildPrimitive& q = prims_[i];
        V4 lo = load4(q.lo), hi = load4(q.hi);
        alignas(16) int32_t bin[4];
#ifdef PRT_BVH_SSE
        V4 k = _mm_min_ps(_mm_mul_ps(_mm_sub_ps(centroid4(q), cmin4), scale4), top);
        _mm_store_si128(reinterpret_cast<__m128i*>(bin), _mm_cvttps_epi32(k));
#else
        for (int a = 0; a < 3; ++a) bin[a] = use[a] ? int32_t(binOf(q.centroid[a], cmin[a], scale[a])) : 0;
#endif
        for (int a = 0; a < 3; ++a) {
            if (!use[a]) continue;
            Bin& b = bins[a][bin[a]];
            b.lo = min4(b.lo, lo);
            b.hi = max4(b.hi, hi);
            ++b.count;
        }
    }
    Split best;
    float nodeArea = halfArea(r.box);
    for (int a = 0; a < 3; ++a) {
        if (!use[a]) continue;
        int before = best.axis;
        sweep(bins[a], a, nodeArea, best);
        if (best.axis == a && before != a) best.binLo = cmin[a], best.binScale = scale[a];
    }
    if (best.axis >= 0) { // the two children's boxes, from the winning axis's bins
        best.left = best.right = Box{};
        for (uint32_t b = 0; b < p_.bins; ++b)
            (b < best.plane ? best.left : best.right).extend(bins[best.axis][b].lo, bins[best.axis][b].hi);
    }
    return best;
}

// Sorts the range's centroids on each axis with an extent (or only the largest) and tries every split of that
// order; ties between equal costs keep the lower axis and the smaller left child. Two primitives have one split.
Split Builder::findSplitExact(const Range& r) const {
    uint32_t n = r.size(), order[kExactSahMax];
    glm::vec3 extent = r.cbox.max() - r.cbox.min();
    int largest = largestAxis(extent);
    float nodeArea = halfArea(r.box), key[kExactSahMax];
    if (n == 2) return splitPair(r, extent[largest] > 0.0f ? largest : -1, nodeArea);
    uint32_t tie[kExactSahMax];
    Box rightBox[kExactSahMax];
    Split best;
    for (int a = 0; a < 3; ++a) {
        if (!(p_.allAxes || a == largest) || !(extent[a] > 0.0f)) continue;
        for (uint32_t k = 0; k < n; ++k) { // insertion sort by (centroid, index), the order splitSorted uses
            float c = prims_[r.begin + k].centroid[a];
            uint32_t index = prims_[r.begin + k].index, j = k;
            for (; j > 0 && (c < key[j - 1] || (c == key[j - 1] && index < tie[j - 1])); --j)
                key[j] = key[j - 1], tie[j] = tie[j - 1], order[j] = order[j - 1];
            key[j] = c;
            tie[j] = index;
            order[j] = k;
        }
        Box acc;
        for (uint32_t k = n - 1; k > 0; --k) {
            acc.extend(load4(prims_[r.begin + order[k]].lo), load4(prims_[r.begin + order[k]].hi));
            rightBox[k] = acc;
        }
        acc = Box{};
        for (uint32_t k = 1; k < n; ++k) {
            acc.extend(load4(prims_[r.begin + order[k - 1]].lo), load4(prims_[r.begin + order[k - 1]].hi));
            float cost =
                p_.traversalCost * nodeArea + p_.primitiveCost * (halfArea(acc) * k + halfArea(rightBox[k]) * (n - k));
            if (cost < best.cost) {
                best.axis = a;
                best.cost = cost;
                best.leftCount = k;
                best.left = acc;
                best.right = rightBox[k];
            }
        }
        for (uint32_t m = 0; best.axis == a && m < n; ++m) best.order[m] = static_cast<uint8_t>(order[m]);
    }
    best.exact = best.axis >= 0;
    return best;
}

// Two primitives have one split whatever the axis; they stay in place.
Split Builder::splitPair(const Range& r, int axis, float nodeArea) const {
    Split s;
    if (axis < 0) return s;
    s.axis = axis;
    s.exact = true;
    s.leftCount = 1;
    s.order[0] = 0;
    s.order[1] = 1;
    s.left.extend(load4(prims_[r.begin].lo), load4(prims_[r.begin].hi));
    s.right.extend(load4(prims_[r.begin + 1].lo), load4(prims_[r.begin + 1].hi));
    s.cost = p_.traversalCost * nodeArea + p_.primitiveCost * (halfArea(s.left) + halfArea(s.right));
    return s;
}

// Tries the planes between adjacent bins; keeps the first cheapest (ties: lower axis, lower plane).
void Builder::sweep(const Bin* bins, int axis, float nodeArea, Split& best) const {
    float rightArea[kMaxBins];
    uint32_t rightCount[kMaxBins];
    Box acc;
    uint32_t count = 0;
    for (uint32_t i = p_.bins - 1; i > 0; --i) {
        acc.extend(bins[i].lo, bins[i].hi);
        count += bins[i].count;
        rightArea[i] = count ? halfArea(acc) : 0.0f;
        rightCount[i] = count;
    }
    acc = Box{};
    count = 0;
    for (uint32_t i = 1; i < p_.bins; ++i) {
        acc.extend(bins[i - 1].lo, bins[i - 1].hi);
        count += bins[i - 1].count;
        if (count == 0 || rightCount[i] == 0) continue;
        float cost = p_.traversalCost * nodeArea +
                     p_.primitiveCost * (halfArea(acc) * count + rightArea[i] * rightCount[i]);
        if (cost < best.cost) {
            best.axis = axis;
            best.plane = i;
            best.cost = cost;
            best.leftCount = count;
        }
    }
}

// Hoare partition by the split's bins, gathering each side's centroid bounds on the way.
void Builder::partitionAt(const Range& r, const Split& split, Range& left, Range& right) {
    auto isLeft = [&](const BuildPrimitive& q) {
        return binOf(q.centroid[split.axis], split.binLo, split.binScale) < split.plane;
    };
    uint32_t i = r.begin, j = r.end;
    for (;;) {
        for (; i < j && isLeft(prims_[i]); ++i) left.cbox.extend(centroid4(prims_[i]), centroid4(prims_[i]));
        for (; i < j && !isLeft(prims_[j - 1]); --j)
            right.cbox.extend(centroid4(prims_[j - 1]), centroid4(prims_[j - 1]));
        if (i >= j) break;
        std::swap(prims_[i], prims_[j - 1]);
    }
    PRT_ASSERT(i == r.begin + split.leftCount, "partition disagrees with the bin counts");
    left.begin = r.begin;
    left.end = right.begin = i;
    right.end = r.end;
    left.box = split.left;
    right.box = split.right;
}

// Puts an exact split's range into its centroid order; the first leftCount go left.
void Builder::applyOrder(const Range& r, const Split& split, Range& left, Range& right) {
    BuildPrimitive sorted[kExactSahMax];
    uint32_t n = r.size();
    bool moved = false;
    for (uint32_t k = 0; k < n; ++k) moved |= split.order[k] != k;
    if (moved) {
        for (uint32_t k = 0; k < n; ++k) sorted[k] = prims_[r.begin + split.order[k]];
        std::copy(sorted, sorted + n, prims_.begin() + r.begin);
    }
    for (uint32_t k = 0; k < n; ++k) {
        V4 c = centroid4(prims_[r.begin + k]);
        (k < split.leftCount ? left : right).cbox.extend(c, c);
    }
    left.begin = r.begin;
    left.end = right.begin = r.begin + split.leftCount;
    right.end = r.end;
    left.box = split.left;
    right.box = split.right;
}

// The first `leftCount` primitives in (centroid, index) order along `axis` go left. The order is total, so the
// result does not depend on the std::nth_element implementation.
void Builder::splitSorted(const Range& r, int axis, uint32_t leftCount, Range& left, Range& right) {
    auto first = prims_.begin();
    std::nth_element(first + r.begin, first + r.begin + leftCount, first + r.end,
                     [&](const BuildPrimitive& a, const BuildPrimitive& b) { return before(axis, a, b); });
    left = rangeOf(r.begin, r.begin + leftCount);
    right = rangeOf(r.begin + leftCount, r.end);
}

// Splits by count at the median of the largest centroid axis; identical centroids split by index.
void Builder::medianSplit(const Range& r, Range& left, Range& right) {
    splitSorted(r, largestAxis(r.cbox.max() - r.cbox.min()), r.size() / 2, left, right);
}

Slot Builder::leaf(const Range& r) {
    ++info_.leafCount;
    sah_ += double(p_.primitiveCost) * r.size() * halfArea(r.box);
    return {firstRef_ + r.begin, r.size()};
}

// A child over the range whose node, if it becomes one, sits at `depth`.
Slot Builder::makeChild(const Range& r, uint32_t depth) {
    uint32_t n = r.size();
    if (n == 1 || (n <= p_.maxLeaf && depth > p_.maxDepth)) return leaf(r);
    Split split = findSplit(r);
    if (n <= p_.maxLeaf && (split.axis < 0 || p_.primitiveCost * n * halfArea(r.box) <= split.cost)) return leaf(r);
    return {makeNode(r, split, depth), 0};
}

uint32_t Builder::makeNode(const Range& r, const Split& split, uint32_t depth) {
    uint32_t node = static_cast<uint32_t>(nodes_.size());
    nodes_.emplace_back();
    ++info_.nodeCount;
    info_.depth = std::max(info_.depth, depth);
    sah_ += double(p_.traversalCost) * halfArea(r.box);
    Range left, right;
    if (split.axis >= 0 && fits(depth, split.leftCount) && fits(depth, r.size() - split.leftCount)) {
        if (split.exact) applyOrder(r, split, left, right);
        else partitionAt(r, split, left, right);
    } else {
        if (split.axis >= 0) ++info_.forcedMedianSplits;
        medianSplit(r, left, right);
    }
    Slot a = makeChild(left, depth + 1);
    Slot b = makeChild(right, depth + 1);
    setChild(nodes_[node].aMin, nodes_[node].aMax, left.box, a, padding_);
    setChild(nodes_[node].bMin, nodes_[node].bMax, right.box, b, padding_);
    return node;
}

TreeInfo Builder::build() {
    uint32_t n = static_cast<uint32_t>(prims_.size());
    Range all = rangeOf(0, n);
    const Box& box = all.box;
    info_.root = static_cast<uint32_t>(nodes_.size());
    if (n < 2) { // a root with one leaf child (or none) and an absent child
        gpu::BvhNode& root = nodes_.emplace_back();
        if (n == 1) setChild(root.aMin, root.aMax, box, leaf(all), padding_);
        else setAbsent(root.aMin, root.aMax);
        setAbsent(root.bMin, root.bMax);
        info_.nodeCount = info_.depth = 1;
        sah_ += double(p_.traversalCost) * halfArea(box);
    } else {
        PRT_ASSERT(need(n) <= p_.maxDepth, "maxDepth cannot hold a median-split tree over these primitives");
        makeNode(all, findSplit(all), 1);
    }
    PRT_ASSERT(info_.depth <= p_.maxDepth && info_.depth <= BVH_MAX_STACK, "BVH deeper than the traversal stack");
    float area = n ? halfArea(box) : 0.0f;
    info_.sahCost = area > 0.0f ? static_cast<float>(sah_ / area) : 0.0f;
    if (n) info_.bounds = Bounds{box.min(), box.max()};
    return info_;
}

float maxAbsCoordinate(const Bounds& b) {
    if (b.empty()) return 0.0f;
    glm::vec3 m = glm::max(glm::abs(b.min), glm::abs(b.max));
    return std::max(m.x, std::max(m.y, m.z));
}

// Each mesh's object-space padding: the world padding through the most shrinking instance's objectFromWorld
// (its Frobenius norm bounds how much it stretches lengths), and at least the relative padding of the mesh's
// own coordinates.
std::vector<float> blasPaddings(const Scene& scene, float worldPadding) {
    std::vector<float> stretch(scene.meshes.size(), 0.0f);
    for (const Object& object : scene.objects) {
        std::array<glm::vec4, 3> rows = objectFromWorldRows(object.worldFromObject);
        float norm = std::sqrt(glm::dot(glm::vec3(rows[0]), glm::vec3(rows[0])) +
                               glm::dot(glm::vec3(rows[1]), glm::vec3(rows[1])) +
                               glm::dot(glm::vec3(rows[2]), glm::vec3(rows[2])));
        stretch[object.mesh] = std::max(stretch[object.mesh], norm);
    }
    std::vector<float> paddings(scene.meshes.size());
    for (size_t i = 0; i < scene.meshes.size(); ++i) {
        Bounds own;
        for (glm::vec3 p : scene.meshes[i].positions) own.extend(p);
        paddings[i] = std::max(worldPadding * stretch[i], kBoxPaddingRelative * maxAbsCoordinate(own));
    }
    return paddings;
}

} // namespace

TreeInfo buildNodes(std::span<BuildPrimitive> prims, const SahParams& params, float padding, uint32_t firstRef,
                    std::vector<gpu::BvhNode>& nodes) {
    PRT_ASSERT(params.bins >= 2 && params.bins <= kMaxBins, "SAH bins must be in [2, kMaxBins]");
    PRT_ASSERT(params.maxLeaf >= 1, "leaves must hold at least one primitive");
    PRT_ASSERT(params.maxDepth >= 1 && params.maxDepth <= BVH_MAX_STACK, "maxDepth must be in [1, BVH_MAX_STACK]");
    PRT_ASSERT(padding >= 0.0f && std::isfinite(padding), "box padding must be finite and non-negative");
    return Builder(prims, params, padding, firstRef, nodes).build();
}

BlasInfo buildBlas(const Mesh& mesh, const BuildOptions& options, float paddingObject,
                   std::vector<gpu::BvhNode>& nodes, std::vector<gpu::BvhTriangle>& triangles) {
    uint32_t n = mesh.triangleCount();
    std::vector<BuildPrimitive> prims(n);
    for (uint32_t t = 0; t < n; ++t) {
        const uint32_t* idx = &mesh.indices[3 * size_t(t)];
        PRT_ASSERT(idx[0] < mesh.positions.size() && idx[1] < mesh.positions.size() && idx[2] < mesh.positions.size(),
                   "triangle index out of range in mesh " + mesh.name);
        glm::vec3 a = mesh.positions[idx[0]], b = mesh.positions[idx[1]], c = mesh.positions[idx[2]];
        PRT_ASSERT(isFinite(a) && isFinite(b) && isFinite(c), "non-finite vertex position in mesh " + mesh.name);
        prims[t] = {glm::vec4(glm::min(a, glm::min(b, c)), 0.0f), glm::vec4(glm::max(a, glm::max(b, c)), 0.0f),
                    (a + b + c) / 3.0f, t};
    }
    BlasInfo info;
    info.firstTriangle = static_cast<uint32_t>(triangles.size());
    info.triangleCount = n;
    info.padding = paddingObject;
    SahParams params{options.bins, options.maxLeafTriangles, options.maxDepth, options.binAllAxes,
                     options.traversalCost, options.intersectionCost};
    TreeInfo tree = buildNodes(prims, params, paddingObject, info.firstTriangle, nodes);
    triangles.reserve(triangles.size() + n);
    for (const BuildPrimitive& q : prims) {
        const uint32_t* idx = &mesh.indices[3 * size_t(q.index)];
        glm::vec3 v0 = mesh.positions[idx[0]], e1 = mesh.positions[idx[1]] - v0, e2 = mesh.positions[idx[2]] - v0;
        if (isDegenerateTriangle(e1, e2)) {
            e1 = e2 = glm::vec3(0.0f);
            ++info.degenerateTriangles;
        }
        triangles.push_back({glm::vec4(v0, std::bit_cast<float>(q.index)), glm::vec4(e1, 0.0f), glm::vec4(e2, 0.0f)});
    }
    info.rootNode = tree.root;
    info.nodeCount = tree.nodeCount;
    info.depth = tree.depth;
    info.leafCount = tree.leafCount;
    info.forcedMedianSplits = tree.forcedMedianSplits;
    info.bounds = tree.bounds;
    info.sahCost = tree.sahCost;
    info.convex = cannotShadowItself(mesh);
    return info;
}

float boxPadding(const Scene& scene) {
    Bounds world = scene.worldBounds();
    if (world.empty()) return 0.0f;
    return kBoxPaddingRelative * std::max(glm::length(world.extent()), maxAbsCoordinate(world));
}

BvhScene buildBvh(const Scene& scene, const BuildOptions& options) {
    using Clock = std::chrono::steady_clock;
    auto start = Clock::now();
    BvhScene bvh;
    bvh.options = options;
    std::vector<float> paddings = blasPaddings(scene, boxPadding(scene));
    double weightedSah = 0.0;
    uint64_t triangleCount = 0;
    for (size_t i = 0; i < scene.meshes.size(); ++i) {
        BlasInfo info = buildBlas(scene.meshes[i], options, paddings[i], bvh.blasNodes, bvh.triangles);
        bvh.maxBlasDepth = std::max(bvh.maxBlasDepth, info.depth);
        bvh.stats.blasLeafCount += info.leafCount;
        bvh.stats.forcedMedianSplits += info.forcedMedianSplits;
        bvh.stats.degenerateTriangles += info.degenerateTriangles;
        weightedSah += double(info.sahCost) * info.triangleCount;
        triangleCount += info.triangleCount;
        bvh.blases.push_back(info);
    }
    bvh.stats.blasSeconds = std::chrono::duration<double>(Clock::now() - start).count();
    bvh.stats.blasNodeCount = static_cast<uint32_t>(bvh.blasNodes.size());
    bvh.stats.blasSahCost = triangleCount ? static_cast<float>(weightedSah / triangleCount) : 0.0f;
    bvh.stats.trianglesPerSecond = bvh.stats.blasSeconds > 0.0 ? triangleCount / bvh.stats.blasSeconds : 0.0;
    buildAlphaMasks(scene, bvh);
    rebuildTopLevel(bvh, scene);
    return bvh;
}

} // namespace vkprt::bvh
