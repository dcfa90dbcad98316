// Convex hull of 6-D points through CGAL's dD triangulation (Epick_d<6>), for
// benchmarks/quality.py's "CGAL dD" column. Compiled by that script on first use:
//
//     g++ -O2 -std=c++17 -DNDEBUG -DCGAL_NDEBUG -I/usr/include/eigen3 cgal_dd_hull.cpp -o cgal_dd_hull -lgmpxx -lgmp
//
// Input on stdin, either binary ("TGQB" magic, uint64 n, then n*6 little-endian doubles) or
// text (n, then n rows of 6 numbers). The hull facets are the finite facets of the
// triangulation's infinite full cells (each the simplicial piece of a true facet; a degenerate
// true facet is split into many of them). The quality is the minimum over those hyperplanes of
// the signed distance from the origin (outward normals), 0 when the origin is not strictly
// inside. Prints one line of key=value pairs: points, dimension, hull_facets, exact_facets,
// quality, seconds (triangulation and facet scan, input parsing excluded), triangulation_seconds
// (the insertion alone) and vmhwm_kb (peak RSS of this process).
// Thin simplicial facets (volume < THIN times the product of the edge lengths) get their
// hyperplane in exact rationals from the double coordinates (exact_facets counts them): the
// triangulation's exact predicates make every hull facet supporting, but a float normal of a
// sliver need not be.
#include <CGAL/Epick_d.h>
#include <CGAL/Triangulation.h>
#include <Eigen/Dense>
#include <gmpxx.h>

#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <iostream>
#include <iterator>
#include <limits>
#include <sstream>
#include <string>
#include <vector>

using K = CGAL::Epick_d<CGAL::Dimension_tag<6>>;
using Triangulation = CGAL::Triangulation<K>;
using Point = K::Point_d;

// Simplices thinner than this (volume / Hadamard bound) get their hyperplane exactly.
constexpr double THIN = 1e-9;

static long vmhwm_kb() {
    std::ifstream status("/proc/self/status");
    std::string line;
    while (std::getline(status, line))
        if (line.rfind("VmHWM:", 0) == 0) return std::stol(line.substr(6));
    return -1;
}

static bool read_points(std::vector<std::array<double, 6>>& pts) {
    std::string data((std::istreambuf_iterator<char>(std::cin)), std::istreambuf_iterator<char>());
    if (data.size() >= 12 && std::memcmp(data.data(), "TGQB", 4) == 0) {
        std::uint64_t n = 0;
        std::memcpy(&n, data.data() + 4, sizeof n);
        if (data.size() != 12 + n * 6 * sizeof(double)) return false;
        pts.resize(n);
        std::memcpy(pts.data(), data.data() + 12, n * 6 * sizeof(double));
        return true;
    }
    std::istringstream in(data);
    std::size_t n = 0;
    if (!(in >> n)) return false;
    pts.resize(n);
    for (auto& p : pts)
        for (double& x : p)
            if (!(in >> x)) return false;
    return true;
}

// Distance from the origin to the hyperplane through six points, oriented away from `inside`,
// in exact rational arithmetic on the doubles (the result is rounded once at the end). Used
// for thin simplices, whose floating-point normal may be pure rounding noise.
static double exact_offset(const Eigen::Matrix<double, 6, 6>& P, const Eigen::Matrix<double, 6, 1>& inside) {
    mpq_class A[5][6];
    for (int i = 0; i < 5; ++i)
        for (int j = 0; j < 6; ++j) A[i][j] = mpq_class(P(i + 1, j)) - mpq_class(P(0, j));
    int pivot_col[5];
    int row = 0;
    for (int col = 0; col < 6 && row < 5; ++col) {
        int p = row;
        while (p < 5 && sgn(A[p][col]) == 0) ++p;
        if (p == 5) continue;
        if (p != row)
            for (int j = 0; j < 6; ++j) std::swap(A[p][j], A[row][j]);
        for (int i = 0; i < 5; ++i) {
            if (i == row || sgn(A[i][col]) == 0) continue;
            mpq_class f = A[i][col] / A[row][col];
            for (int j = col; j < 6; ++j) A[i][j] -= f * A[row][j];
        }
        pivot_col[row++] = col;
    }
    if (row < 5) return std::numeric_limits<double>::quiet_NaN();  // degenerate simplex
    int free_col = 0;
    for (int r = 0, c = 0; c < 6; ++c) {
        if (r < 5 && pivot_col[r] == c) { ++r; continue; }
        free_col = c;
    }
    mpq_class n[6];
    n[free_col] = 1;
    for (int r = 0; r < 5; ++r) n[pivot_col[r]] = -A[r][free_col] / A[r][pivot_col[r]];
    mpq_class offset = 0, side = 0, norm2 = 0;
    for (int j = 0; j < 6; ++j) {
        offset += n[j] * mpq_class(P(0, j));
        side += n[j] * mpq_class(inside[j]);
        norm2 += n[j] * n[j];
    }
    if (side > offset) offset = -offset;
    return offset.get_d() / std::sqrt(norm2.get_d());
}

int main() {
    std::vector<std::array<double, 6>> raw;
    if (!read_points(raw)) {
        std::fprintf(stderr, "cgal_dd_hull: could not read the points\n");
        return 2;
    }
    auto t0 = std::chrono::steady_clock::now();
    std::vector<Point> pts;
    pts.reserve(raw.size());
    Eigen::Matrix<double, 6, 1> centroid = Eigen::Matrix<double, 6, 1>::Zero();
    for (const auto& p : raw) {
        pts.emplace_back(p.begin(), p.end());
        for (int j = 0; j < 6; ++j) centroid[j] += p[j];
    }
    if (!raw.empty()) centroid /= double(raw.size());

    Triangulation t(6);
    t.insert(pts.begin(), pts.end());  // spatially sorted insertion
    const double triangulation_seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();

    long facets = 0, exact_facets = 0;
    double quality = std::numeric_limits<double>::infinity();
    if (t.current_dimension() < 6) {
        quality = 0.0;  // not full-dimensional: no ball fits
    } else {
        const auto inf = t.infinite_vertex();
        for (auto c = t.full_cells_begin(); c != t.full_cells_end(); ++c) {
            if (!t.is_infinite(c)) continue;
            ++facets;
            const int skip = c->index(inf);
            Eigen::Matrix<double, 6, 6> P;  // rows: the facet's six finite vertices
            int r = 0;
            for (int i = 0; i <= 6; ++i) {
                if (i == skip) continue;
                const Point& p = c->vertex(i)->point();
                for (int j = 0; j < 6; ++j) P(r, j) = p[j];
                ++r;
            }
            Eigen::Matrix<double, 5, 6> A;
            for (int i = 0; i < 5; ++i) A.row(i) = P.row(i + 1) - P.row(0);
            // |det| of the edge vectors, against the product of their lengths (Hadamard's bound,
            // equal for a right simplex): how thin the simplex is.
            double hadamard = 1.0;
            for (int i = 0; i < 5; ++i) hadamard *= A.row(i).norm();
            Eigen::HouseholderQR<Eigen::Matrix<double, 6, 5>> qr(A.transpose());
            const Eigen::Matrix<double, 6, 6> Q = qr.householderQ();
            Eigen::Matrix<double, 6, 1> n = Q.col(5);  // unit, orthogonal to the edges
            const double volume = std::abs(qr.matrixQR().diagonal().prod());
            double offset;
            if (volume > THIN * hadamard) {
                offset = n.dot(P.row(0).transpose());
                if (n.dot(centroid) > offset) offset = -offset;  // orient outward
            } else {
                ++exact_facets;
                offset = exact_offset(P, centroid);
                if (std::isnan(offset)) continue;
            }
            quality = std::min(quality, offset);
        }
        if (!(quality > 0)) quality = 0.0;
    }
    const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    std::printf("points=%zu dimension=%d hull_facets=%ld exact_facets=%ld quality=%.17g seconds=%.6f triangulation_seconds=%.6f vmhwm_kb=%ld\n",
                raw.size(),
                t.current_dimension(), facets, exact_facets, quality, seconds, triangulation_seconds, vmhwm_kb());
    return 0;
}
