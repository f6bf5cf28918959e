// src/transfer/direction_set.cpp: the direction set b_j (transfer::baseDirections): the spherical Fibonacci set
// in its greedy-energy order. The per-vertex rotations that make it an unbiased estimator are in transfer.cpp.
#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>

#include "transfer/transfer.h"

namespace vkprt::transfer {

namespace {
constexpr double kPi = std::numbers::pi;
constexpr double kInverseGolden = 0.61803398874989484820; // 1 / phi = phi - 1
constexpr double kReach = 6.0; // a chosen point repels out to kReach times its prefix's spacing

// Point i of the n-point spherical Fibonacci set (Swinbank and Purser 2006; Keinert et al., "Spherical Fibonacci
// Mapping", 2015): z = 1 - (2i + 1) / n, phi = 2 pi frac(i / golden ratio).
glm::dvec3 fibonacciPoint(uint32_t i, uint32_t n, double* v) {
    const double z = 1.0 - (2.0 * i + 1.0) / n, r = std::sqrt(std::max(0.0, 1.0 - z * z));
    *v = std::fmod(i * kInverseGolden, 1.0);
    return glm::dvec3(r * std::cos(2.0 * kPi * *v), r * std::sin(2.0 * kPi * *v), z);
}

// The Fibonacci points bucketed into equal-area cells (rows of equal height in z, columns of equal width in phi,
// about two points a cell), a row's cells consecutive, for "every point within a chord distance" queries.
class FibonacciGrid {
public:
    explicit FibonacciGrid(uint32_t n) {
        rows_ = std::max(1u, uint32_t(std::ceil(std::sqrt(n / (2.0 * kPi)))));
        cols_ = std::max(1u, (n + 2 * rows_ - 1) / (2 * rows_));
        std::vector<uint32_t> cell(n);
        cellStart_.assign(size_t(rows_) * cols_ + 1, 0);
        points_.resize(n);
        for (uint32_t i = 0; i < n; ++i) {
            double v = 0.0;
            points_[i] = fibonacciPoint(i, n, &v);
            cell[i] = rowOf(points_[i].z) * cols_ + std::min(cols_ - 1, uint32_t(v * cols_));
            ++cellStart_[cell[i] + 1];
        }
        for (size_t c = 0; c + 1 < cellStart_.size(); ++c) cellStart_[c + 1] += cellStart_[c];
        std::vector<uint32_t> fill(cellStart_.begin(), cellStart_.end() - 1);
        items_.resize(n);
        slot_.resize(n);
        for (uint32_t i = 0; i < n; ++i) {
            slot_[i] = fill[cell[i]]++;
            items_[slot_[i]] = {points_[i], i};
        }
    }

    const glm::dvec3& point(uint32_t i) const { return points_[i]; }
    void remove(uint32_t i) { items_[slot_[i]].p = glm::dvec3(1e30); } // out of every later query

    // Calls f(i, squared distance) for every point i (not removed) closer than `radius` to the unit vector t.
    template <class F> void forEachWithin(const glm::dvec3& t, double radius, F&& f) const {
        const double radius2 = radius * radius, rt = std::sqrt(std::max(0.0, 1.0 - t.z * t.z));
        double phi = std::atan2(t.y, t.x);
        if (phi < 0.0) phi += 2.0 * kPi;
        const int cols = int(cols_);
        // A point within the radius differs from t by at most the radius in z, and, at distances r and rt from the
        // axis, by at most 2 asin(radius / (2 sqrt(r rt))) in phi (|p - t|^2 >= 4 r rt sin^2(dphi / 2)).
        for (uint32_t row = rowOf(t.z + radius), last = rowOf(t.z - radius); row <= last; ++row) {
            double zFar = std::max(std::abs(1.0 - 2.0 * row / rows_), std::abs(1.0 - 2.0 * (row + 1) / rows_));
            double rMin = std::sqrt(std::max(0.0, 1.0 - zFar * zFar));
            double s = rMin * rt > 0.0 ? radius / (2.0 * std::sqrt(rMin * rt)) : 2.0;
            int c0 = 0, c1 = cols - 1;
            if (s < 1.0) {
                double half = 2.0 * std::asin(s) + 1e-9; // the margin covers rounding in phi
                c0 = int(std::floor((phi - half) / (2.0 * kPi) * cols));
                c1 = int(std::floor((phi + half) / (2.0 * kPi) * cols));
                if (c1 - c0 + 1 >= cols) c0 = 0, c1 = cols - 1;
            }
            const uint32_t* rowStart = &cellStart_[size_t(row) * cols_];
            auto span = [&](int first, int lastColumn) {
                for (uint32_t k = rowStart[first], end = rowStart[lastColumn + 1]; k < end; ++k) {
                    const glm::dvec3 d = items_[k].p - t;
                    const double d2 = d.x * d.x + d.y * d.y + d.z * d.z;
                    if (d2 < radius2) f(items_[k].index, d2);
                }
            };
            if (c0 < 0) span(c0 + cols, cols - 1), span(0, c1);
            else if (c1 >= cols) span(c0, cols - 1), span(0, c1 - cols);
            else span(c0, c1);
        }
    }

private:
    struct Item {
        glm::dvec3 p;
        uint32_t index;
    };
    uint32_t rowOf(double z) const { return std::min(rows_ - 1, uint32_t(std::max(0.0, (1.0 - z) * 0.5 * rows_))); }

    uint32_t rows_ = 1, cols_ = 1;
    std::vector<glm::dvec3> points_;
    std::vector<uint32_t> cellStart_; // [row * cols + column]: the cell's first item; one past the end last
    std::vector<uint32_t> slot_;      // [point]: where it sits in items_
    std::vector<Item> items_;
};

// Values that only go up, and the index of the least (ties: the lower index): a tournament tree.
class RisingMin {
public:
    explicit RisingMin(uint32_t n) : values_(n, 0.0) {
        while (leaves_ < n) leaves_ *= 2;
        winner_.assign(2 * leaves_, kNone);
        for (uint32_t i = 0; i < n; ++i) winner_[leaves_ + i] = i;
        for (size_t x = leaves_ - 1; x >= 1; --x) winner_[x] = better(winner_[2 * x], winner_[2 * x + 1]);
    }
    uint32_t least() const { return winner_[1]; }
    void raise(uint32_t i, double by) {
        values_[i] += by;
        // Only the matches i won can change.
        for (size_t x = (leaves_ + i) / 2; x >= 1 && winner_[x] == i; x /= 2)
            winner_[x] = better(winner_[2 * x], winner_[2 * x + 1]);
    }

private:
    static constexpr uint32_t kNone = 0xFFFFFFFFu;
    uint32_t better(uint32_t a, uint32_t b) const {
        if (a == kNone || b == kNone) return a == kNone ? b : a;
        return values_[b] < values_[a] || (values_[b] == values_[a] && b < a) ? b : a;
    }
    std::vector<double> values_;
    std::vector<uint32_t> winner_;
    size_t leaves_ = 1;
};
} // namespace

// Each step adds the new point's potential to the points within its reach, about kReach^2 pi count / k of them
// at step k: O(count log count) in all (transfer.h says how long that takes).
std::vector<glm::vec4> baseDirections(uint32_t count) {
    std::vector<glm::vec4> out;
    out.reserve(count);
    if (count == 0) return out;
    FibonacciGrid grid(count);
    RisingMin energy(count);
    for (uint32_t next = 0;; next = energy.least()) {
        out.push_back(glm::vec4(glm::vec3(grid.point(next)), 0.0f));
        const uint32_t chosen = uint32_t(out.size());
        if (chosen == count) break;
        grid.remove(next);
        energy.raise(next, std::numeric_limits<double>::infinity());
        const double reach = std::min(2.0, kReach * std::sqrt(4.0 * kPi / chosen)), reach2 = reach * reach;
        grid.forEachWithin(grid.point(next), reach,
                           [&](uint32_t i, double d2) { energy.raise(i, -0.5 * std::log(d2 / reach2)); });
    }
    return out;
}

} // namespace vkprt::transfer
