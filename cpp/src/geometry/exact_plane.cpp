#include "geometry/exact_plane.hpp"

#include <algorithm>
#include <cmath>
#include <utility>

namespace tgq::detail {

ExactPlane::ExactPlane(V6<Exact> u_, Exact b_, std::size_t points)
    : u(std::move(u_)), b(std::move(b_)), sides_(points, kUndecided) {
    // 2^-s brings the largest |u_j| to at most 2^64: far inside double
    // range, with room for the products and sums of a side test.
    long bits = 0;
    for (const auto& x : u) bits = std::max<long>(bits, static_cast<long>(x.numerator().bit_size()));
    const long shift = std::max<long>(bits - 64, 0);
    double norm = 0;
    for (int j = 0; j < 6; ++j) {
        ui[j] = scaled_interval(u[j], shift);
        dir[j] = ui[j].inf() / 2 + ui[j].sup() / 2;
        norm += dir[j] * dir[j];
    }
    norm = std::sqrt(norm);
    for (double& x : dir) x /= norm;
    bi = scaled_interval(b, shift);
}

void ExactPlane::flip() {
    for (auto& x : u) x = -x;
    b = -b;
    for (auto& x : ui) x = -x;
    bi = -bi;
    for (auto& x : dir) x = -x;
    for (auto& s : sides_)
        if (s != kUndecided) s = static_cast<signed char>(-s);
}

std::vector<std::vector<Box6>> boxes_of(const std::vector<std::vector<V6<Exact>>>& sets) {
    std::vector<std::vector<Box6>> wi(sets.size());
    for (std::size_t c = 0; c < sets.size(); ++c)
        for (const auto& w : sets[c]) wi[c].push_back(to_iv(w));
    return wi;
}

std::vector<Box6> point_boxes(const std::vector<std::vector<int>>& idx, const std::vector<std::vector<Box6>>& wi) {
    std::vector<Box6> pi(idx.size());
    CGAL::Protect_FPU_rounding<true> guard;  // Iv sums (filtered.hpp)
    for (std::size_t v = 0; v < idx.size(); ++v) {
        if (idx[v].empty()) continue;
        pi[v] = wi[0][idx[v][0]];
        for (std::size_t c = 1; c < wi.size(); ++c)
            for (int j = 0; j < 6; ++j) pi[v][j] += wi[c][idx[v][c]][j];
    }
    return pi;
}

bool supports_k(const ExactPlane& P, const std::vector<int>& first, const std::vector<std::vector<V6<Exact>>>& sets,
                const std::vector<std::vector<Box6>>& wi, int& exact_tests) {
    // u . (w_k - w_first) > 0 for some k of some contact: w_first is not the
    // maximum there, and K reaches beyond the plane.
    for (std::size_t c = 0; c < sets.size(); ++c) {
        const int j0 = first[c];
        for (int k = 0; k < static_cast<int>(sets[c].size()); ++k) {
            if (k == j0) continue;
            const int s = filtered_sign(
                [&] {
                    Iv d(0);
                    for (int j = 0; j < 6; ++j) d += P.ui[j] * (wi[c][k][j] - wi[c][j0][j]);
                    return d;
                },
                [&] {
                    ++exact_tests;
                    return CGAL::sign(dot(P.u, sub(sets[c][k], sets[c][j0])));
                });
            if (s > 0) return false;
        }
    }
    return true;
}

}  // namespace tgq::detail
