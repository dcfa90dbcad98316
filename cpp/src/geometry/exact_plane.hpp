// The exact hyperplane of both certificates (private): certificate.hpp's
// binding and lower-bound planes, enumeration_certificate.hpp's facet
// planes.
//
// A plane through six exact support points has an integer normal of
// thousands of bits, beyond double range; its interval copies are of
// u / 2^s and b / 2^s, which have the signs of u.x - b. Side tests are
// filtered (filtered.hpp) and cached per point, since both certificates ask
// each plane about the same points many times.
#pragma once

#include <array>
#include <cstddef>
#include <vector>

#include "geometry/filtered.hpp"
#include "geometry/number.hpp"

namespace tgq::detail {

class ExactPlane {
public:
    V6<Exact> u;
    Exact b;
    Box6 ui;  ///< u / 2^s as intervals
    Iv bi;    ///< b / 2^s as an interval
    std::array<double, 6> dir{};  ///< u / |u| in doubles, to match float facets to planes

    /// The plane u.x = b, with a side cache for point ids [0, points).
    ExactPlane(V6<Exact> u, Exact b, std::size_t points);

    /// The same plane with the other orientation (-u, -b).
    void flip();

    /// Sign of u.p - b for the point with id v, interval box pb and exact
    /// value exact_point() (called only when the box cannot decide, which
    /// counts one in exact_tests); cached per id.
    template <class P>
    int side(int v, const Box6& pb, const P& exact_point, int& exact_tests) {
        signed char& s = sides_[v];
        if (s == kUndecided)
            s = static_cast<signed char>(filtered_sign([&] { return AffineValue{}(ui, pb, bi); },
                                                       [&] {
                                                           ++exact_tests;
                                                           return CGAL::compare(dot(u, exact_point()), b);
                                                       }));
        return s;
    }

private:
    std::vector<signed char> sides_;  ///< per point id, kUndecided until tested
};

/// The exact contact sets as interval boxes, contact by contact.
std::vector<std::vector<Box6>> boxes_of(const std::vector<std::vector<V6<Exact>>>& sets);

/// Per point id v with a non-empty idx[v] (its exact wrench in each contact):
/// the box of the point, the sum of those wrenches' boxes `wi`.
std::vector<Box6> point_boxes(const std::vector<std::vector<int>>& idx, const std::vector<std::vector<Box6>>& wi);

/// True when P supports K = sum of the contacts' sets: in every contact c,
/// the wrench first[c] maximises u over sets[c] (boxes wi). Ties left by the
/// intervals are decided exactly and counted in exact_tests.
bool supports_k(const ExactPlane& P, const std::vector<int>& first, const std::vector<std::vector<V6<Exact>>>& sets,
                const std::vector<std::vector<Box6>>& wi, int& exact_tests);

}  // namespace tgq::detail
