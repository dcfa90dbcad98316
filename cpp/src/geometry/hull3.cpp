#include "geometry/hull3.hpp"

#include "geometry/filtered.hpp"
#include "geometry/growing_hull.hpp"
#include "tgq/errors.hpp"

#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>
#include <CGAL/FPU.h>
#include <CGAL/Interval_nt.h>
#include <CGAL/Lazy_kernel.h>
#include <CGAL/Simple_cartesian.h>
#include <CGAL/Surface_mesh.h>
#include <CGAL/convex_hull_3.h>

#include <algorithm>
#include <bitset>
#include <limits>
#include <map>
#include <numeric>
#include <optional>
#include <set>
#include <tuple>

namespace tgq::detail {

int sign_affine(const V3<double>& a, const V3<double>& p, double b, double tol) {
    return Num<double>::sign_within(dot(a, p) - b, tol);
}

int sign_affine(const V3<Exact>& a, const V3<Exact>& p, const Exact& b, double /*tol*/) {
    // Most tests here are far from zero; a rational dot product of these
    // multi-hundred-digit coordinates costs ~50x the interval one.
    return filtered_sign_of(AffineValue{}, a, p, b);
}

namespace {

template <class NT>
struct KernelOf;
template <>
struct KernelOf<double> {
    using type = CGAL::Epick;  // exact predicates on the double points
};
template <>
struct KernelOf<Exact> {
    // Lazy: CGAL's hull decides its predicates in interval arithmetic and
    // evaluates the rationals only when an interval cannot (coplanar points);
    // a plain rational kernel was 40 % of the exact stages.
    using type = CGAL::Lazy_kernel<CGAL::Simple_cartesian<Exact>>;
};

double to_nt(double x, double) { return x; }
template <class FT>
Exact to_nt(const FT& x, const Exact&) { return CGAL::exact(x); }

template <class NT>
double scale_of(const std::vector<V3<NT>>& pts) {
    double s = 0;
    for (const auto& p : pts) s = std::max(s, magnitude(p));
    return s > 0 ? s : 1.0;
}

template <class NT>
double norm_d(const V3<NT>& v) {
    const auto d = to_double(v);
    return std::sqrt(d[0] * d[0] + d[1] * d[1] + d[2] * d[2]);
}

// Sign of a.p - b with a tolerance relative to |a| and the set's size
// (exact: interval-filtered, see sign_affine).
template <class NT>
int side(const Halfspace3<NT>& h, const V3<NT>& p, double scale) {
    return sign_affine(h.a, p, h.b, Num<double>::eps * norm_d(h.a) * scale);
}

template <class NT>
Halfspace3<NT> through(const V3<NT>& a, const V3<NT>& p) {
    return {a, dot(a, p)};
}

template <class NT>
V3<NT> neg(const V3<NT>& v) {
    return {-v[0], -v[1], -v[2]};
}

// 2-D orientation of (o, a, b) after dropping coordinate `drop`.
template <class NT>
int orient2(const V3<NT>& o, const V3<NT>& a, const V3<NT>& b, int drop, double scale) {
    const int i = drop == 0 ? 1 : 0, j = drop == 2 ? 1 : 2;
    const NT v = (a[i] - o[i]) * (b[j] - o[j]) - (a[j] - o[j]) * (b[i] - o[i]);
    return Num<NT>::sign(v, scale * scale);
}

template <class NT>
void flat_hull(Hull3<NT>& h, std::vector<V3<NT>> pts, const V3<NT>& nrm, double scale) {
    // Project along the dominant normal component; the 2-D hull is then the
    // hull of the planar set, and its orientation maps back consistently.
    const auto nd = to_double(nrm);
    int drop = 0;
    for (int k = 1; k < 3; ++k) if (std::fabs(nd[k]) > std::fabs(nd[drop])) drop = k;
    const int i = drop == 0 ? 1 : 0, j = drop == 2 ? 1 : 2;
    std::sort(pts.begin(), pts.end(), [&](const V3<NT>& a, const V3<NT>& b) {
        return a[i] < b[i] || (a[i] == b[i] && a[j] < b[j]);
    });
    std::vector<V3<NT>> chain;
    for (int pass = 0; pass < 2; ++pass) {
        const std::size_t start = chain.size();
        for (const auto& p : pts) {
            while (chain.size() >= start + 2 &&
                   orient2(chain[chain.size() - 2], chain.back(), p, drop, scale) <= 0)
                chain.pop_back();
            chain.push_back(p);
        }
        chain.pop_back();
        std::reverse(pts.begin(), pts.end());
    }
    h.vertices = chain;
    const int m = static_cast<int>(chain.size());
    // Make the loop counter-clockwise about +nrm.
    if (m >= 3) {
        const V3<NT> c = cross(sub(chain[1], chain[0]), sub(chain[2], chain[0]));
        if (dot(c, nrm) < NT(0)) std::reverse(h.vertices.begin(), h.vertices.end());
    }
    std::vector<int> loop(m);
    std::iota(loop.begin(), loop.end(), 0);
    h.faces.push_back(loop);
    h.facets.push_back(through(nrm, h.vertices[0]));
    h.halfspaces.push_back(through(nrm, h.vertices[0]));
    h.halfspaces.push_back(through(neg(nrm), h.vertices[0]));
    for (int k = 0; k < m; ++k) {
        const V3<NT>& a = h.vertices[k];
        const V3<NT>& b = h.vertices[(k + 1) % m];
        // Outward side plane of edge a->b of a CCW loop about nrm.
        h.halfspaces.push_back(through(cross(sub(b, a), nrm), a));
        h.edges.emplace_back(k, (k + 1) % m);
    }
}

// Candidate face planes from CGAL's hull: one per group of adjacent
// coplanar triangles, the largest triangle giving the plane. Used above
// kMaxTriplePoints points (float: on CGAL's extreme points).
template <class NT>
std::vector<Halfspace3<NT>> planes_from_cgal(const std::vector<V3<NT>>& pts, double scale) {
    using K = typename KernelOf<NT>::type;
    using P = typename K::Point_3;
    using Mesh = CGAL::Surface_mesh<P>;
    std::vector<P> cp;
    cp.reserve(pts.size());
    using FT = typename K::FT;
    for (const auto& p : pts) cp.emplace_back(FT(p[0]), FT(p[1]), FT(p[2]));
    Mesh mesh;
    CGAL::convex_hull_3(cp.begin(), cp.end(), mesh);
    mesh.collect_garbage();  // indices are used as array positions below
    auto pt = [&](typename Mesh::Vertex_index v) {
        const P& p = mesh.point(v);
        return V3<NT>{to_nt(p.x(), NT()), to_nt(p.y(), NT()), to_nt(p.z(), NT())};
    };
    const int nf = static_cast<int>(mesh.number_of_faces());
    std::vector<Halfspace3<NT>> tri_plane(nf);
    std::vector<double> tri_area(nf);
    for (auto f : mesh.faces()) {
        auto he = mesh.halfedge(f);
        const V3<NT> a = pt(mesh.source(he)), b = pt(mesh.target(he)), c = pt(mesh.target(mesh.next(he)));
        const V3<NT> n = cross(sub(b, a), sub(c, a));
        tri_plane[f.idx()] = through(n, a);
        tri_area[f.idx()] = norm_d(n);
    }
    std::vector<int> parent(nf);
    std::iota(parent.begin(), parent.end(), 0);
    auto find = [&](int x) {
        while (parent[x] != x) x = parent[x] = parent[parent[x]];
        return x;
    };
    for (auto e : mesh.edges()) {
        auto he = mesh.halfedge(e);
        const int f1 = mesh.face(he).idx(), f2 = mesh.face(mesh.opposite(he)).idx();
        const V3<NT> apex = pt(mesh.target(mesh.next(mesh.opposite(he))));
        if (side(tri_plane[f1], apex, scale) == 0) parent[find(f1)] = find(f2);
    }
    std::map<int, int> best;
    for (int f = 0; f < nf; ++f) {
        auto it = best.find(find(f));
        if (it == best.end()) best.emplace(find(f), f);
        else if (tri_area[f] > tri_area[it->second]) it->second = f;
    }
    std::vector<Halfspace3<NT>> planes;
    for (auto& [root, f] : best) planes.push_back(tri_plane[f]);
    return planes;
}

// Above this many points the triple test's n^3 loses to CGAL's hull
// (measured for float). Exact, with every point a vertex (150 rational
// points on a sphere), it took 93 ms against CGAL's 232 ms.
constexpr std::size_t kMaxTriplePoints = 150;

// True when the faces found so far (faces_of[i]: the found faces holding
// point i, in `nfaces` faces) are all the faces of the hull. Counting as
// vertices the points on three or more found faces, a found face with
// fewer than three of them, or with a vertex pair that is an edge of no
// other found face (of a convex polygon's pairs, exactly its k edges are
// shared with a neighbour), borders a face not yet found: a closed set of
// faces of a convex polytope is the whole boundary. Euler's relation
// (sum of face sizes = 2 E = 2 (V + F - 2)) is the O(n) precheck.
template <std::size_t B>
bool faces_complete(const std::vector<std::bitset<B>>& faces_of, std::size_t nfaces) {
    if (nfaces < 4) return false;
    std::vector<int> vert;
    std::size_t incidences = 0;
    for (std::size_t i = 0; i < faces_of.size(); ++i) {
        const std::size_t d = faces_of[i].count();
        if (d < 3) continue;
        vert.push_back(static_cast<int>(i));
        incidences += d;
    }
    if (incidences != 2 * (vert.size() + nfaces - 2)) return false;
    for (std::size_t f = 0; f < nfaces; ++f) {
        std::vector<int> on_f;
        for (int v : vert) if (faces_of[v].test(f)) on_f.push_back(v);
        std::size_t shared = 0;
        for (std::size_t x = 0; x < on_f.size(); ++x)
            for (std::size_t y = x + 1; y < on_f.size(); ++y)
                shared += (faces_of[on_f[x]] & faces_of[on_f[y]]).count() >= 2;
        if (on_f.size() < 3 || shared != on_f.size()) return false;
    }
    return true;
}

// The plane decisions of the triple test, one policy per number type with
// one interface: pair(i, k) then triple(j) set a candidate plane through
// points i, j, k; quick_side(q) is a cheap side (kUndecided when it cannot
// tell); confirm() makes the plane final (false: the triple is collinear);
// side(q) is then the decided side; halfspace(flip) the plane as a.x <= b.

template <class NT>
class TripleTest;

// Float: one tolerance per plane, relative to its normal and the set's size.
template <>
class TripleTest<double> {
public:
    TripleTest(const std::vector<V3<double>>& pts, double scale) : p_(pts), scale_(scale) {}
    void pair(std::size_t i, std::size_t k) {
        i_ = i;
        k_ = k;
        d2_ = sub(p_[k], p_[i]);
        n2_ = dot(d2_, d2_);
    }
    // The plane through points i, j, k, unless j is within side()'s
    // tolerance (eps times the size) of the line through i and k: that
    // height, |c| / max(|d1|, |d2|) with c = d1 x d2, is the distance side()
    // would measure, so such a j is on that line's edge, not the apex of a
    // face. The float cross product carries an error of at most kCrossErr
    // |d1| |d2| (below); where that could flip the cut, or would exceed a
    // 16th of side()'s tolerance for points up to 2 sqrt(3) scale away (a
    // thin triangle: |c| below kExactBelow |d1| |d2|), c is computed
    // exactly from the coordinates and rounded, so a real thin face keeps
    // an accurate plane. An exactly collinear j gives |c| <= kCrossErr
    // |d1| |d2|, which is decided in float without the exact step.
    bool triple(std::size_t j) {
        const V3<double> d1 = sub(p_[j], p_[i_]);
        V3<double> c = cross(d1, d2_);
        const double n1 = dot(d1, d1), lengths = std::sqrt(n1 * n2_);
        const double cut = Num<double>::eps * scale_ * std::sqrt(std::max(n2_, n1));
        const double err = kCrossErr * lengths;
        const double cn = std::sqrt(dot(c, c));
        if (cn + err <= cut) return false;
        if (cn - err <= cut || cn < kExactBelow * lengths) {
            c = exact_cross(j);
            if (std::sqrt(dot(c, c)) <= cut) return false;
        }
        h_ = through(c, p_[i_]);
        tol_ = Num<double>::eps * std::sqrt(dot(c, c)) * scale_;  // side()'s, computed once per plane
        return true;
    }
    int quick_side(std::size_t q) const { return side(q); }
    bool confirm() const { return true; }
    int side(std::size_t q) const { return Num<double>::sign_within(dot(h_.a, p_[q]) - h_.b, tol_); }
    Halfspace3<double> halfspace(bool flip) const { return flip ? Halfspace3<double>{neg(h_.a), -h_.b} : h_; }

    /// Bound on |fl(d1 x d2) - D1 x D2| / (|d1| |d2|), D the exact
    /// differences of the points: each rounded difference and product adds
    /// a relative u, so each component is off by gamma_4 (|a_y b_z| + |a_z b_y|)
    /// (Higham, ch. 3), whose 2-norm over the components is at most
    /// sqrt(2) gamma_4 |d1| |d2| (Cauchy-Schwarz); 8 u covers that and the
    /// difference between |d| and |D|.
    static constexpr double kCrossErr = 8 * (std::numeric_limits<double>::epsilon() / 2);
    /// Below this |c| / (|d1| |d2|) the float normal's error, times the
    /// largest point distance 2 sqrt(3) scale, could exceed a 16th of side()'s
    /// tolerance eps |c| scale: 2 sqrt(3) * 16 * kCrossErr / eps, about 4.9e-4.
    static constexpr double kExactBelow = 2 * 1.7320508075688772 * 16 * kCrossErr / Num<double>::eps;

private:
    // d1 x d2 in rationals from the double coordinates, rounded to double
    // (relative error below 2u per component).
    V3<double> exact_cross(std::size_t j) const {
        auto exact = [this](std::size_t q) { return V3<Exact>{Exact(p_[q][0]), Exact(p_[q][1]), Exact(p_[q][2])}; };
        const V3<Exact> pi = exact(i_);
        return to_double(cross(sub(exact(j), pi), sub(exact(k_), pi)));
    }

    const std::vector<V3<double>>& p_;
    double scale_;
    std::size_t i_ = 0, k_ = 0;
    V3<double> d2_{};
    double n2_ = 0;
    Halfspace3<double> h_{};
    double tol_ = 0;
};

// Exact: decided in interval arithmetic, and on integers only where an
// interval cannot tell (points on or next to the plane). Each point is kept
// as integers over its own denominator, x_q / d_q, so the rare exact steps
// are integer products with no gcd; Gmpq arithmetic here made CGAL's Lazy
// hull take 5-10 ms for 11-43 points. (One common denominator for all the
// points, the lcm, was simpler but grew with their number: the cone cut's
// candidates, each with its own 270-320-bit denominator, had a 2200-3200-bit
// lcm on the 2N baseline, and every exact side test multiplied numbers
// that long.)
template <>
class TripleTest<Exact> {
    using I = Iv;  // callers hold Protect_FPU_rounding
    using I3 = std::array<I, 3>;

public:
    TripleTest(const std::vector<V3<Exact>>& pts, double /*scale*/) : n_(pts.size()), x_(n_), d_(n_), box_(n_) {
        for (std::size_t q = 0; q < n_; ++q) {
            to_integers(pts[q], d_[q], x_[q]);
            box_[q] = to_iv(pts[q]);
        }
    }
    void pair(std::size_t i, std::size_t k) {
        i_ = i;
        k_ = k;
        CGAL::Protect_FPU_rounding<true> guard;
        d2_ = diff(k, i);
    }
    bool triple(std::size_t j) {
        j_ = j;
        CGAL::Protect_FPU_rounding<true> guard;
        const I3 d1 = diff(j, i_);
        c_ = {d1[1] * d2_[2] - d1[2] * d2_[1], d1[2] * d2_[0] - d1[0] * d2_[2], d1[0] * d2_[1] - d1[1] * d2_[0]};
        return true;  // collinearity is decided exactly, in confirm()
    }
    int quick_side(std::size_t q) const {
        return interval_sign_of([&] { return dot(c_, diff(q, i_)); });
    }
    // The normal n = e1 x e2 of e1 = x_j d_i - x_i d_j and e2 = x_k d_i -
    // x_i d_k, positive multiples of p_j - p_i and p_k - p_i; the plane is
    // n . p = off / d_i with off = n . x_i.
    bool confirm() {
        for (int c = 0; c < 3; ++c) {
            mpz_mul(e1_[c].get(), x_[j_][c].get(), d_[i_].get());
            mpz_submul(e1_[c].get(), x_[i_][c].get(), d_[j_].get());
            mpz_mul(e2_[c].get(), x_[k_][c].get(), d_[i_].get());
            mpz_submul(e2_[c].get(), x_[i_][c].get(), d_[k_].get());
        }
        for (int c = 0; c < 3; ++c) {
            const int a = (c + 1) % 3, b = (c + 2) % 3;
            mpz_mul(nrm_[c].get(), e1_[a].get(), e2_[b].get());
            mpz_submul(nrm_[c].get(), e1_[b].get(), e2_[a].get());
        }
        if (mpz_sgn(nrm_[0].get()) == 0 && mpz_sgn(nrm_[1].get()) == 0 && mpz_sgn(nrm_[2].get()) == 0) return false;
        mpz_mul(off_.get(), nrm_[0].get(), x_[i_][0].get());
        mpz_addmul(off_.get(), nrm_[1].get(), x_[i_][1].get());
        mpz_addmul(off_.get(), nrm_[2].get(), x_[i_][2].get());
        // The exact normal, scaled by a power of two into double range, as
        // intervals: it decides most points even where the interval
        // cross product of near-coincident points could not.
        long top = 0;
        for (int c = 0; c < 3; ++c) top = std::max(top, static_cast<long>(mpz_sizeinbase(nrm_[c].get(), 2)));
        for (int c = 0; c < 3; ++c) c_[c] = scaled_interval(nrm_[c].get(), top);
        return true;
    }
    // The sign of n . (p_q - p_i): on the scaled normal's intervals, else on
    // the integers, d_i (n . x_q) against d_q off (both denominators > 0).
    int side(std::size_t q) {
        return filtered_sign([&] { return dot(c_, diff(q, i_)); },
                             [&] {
                                 mpz_mul(t_.get(), nrm_[0].get(), x_[q][0].get());
                                 mpz_addmul(t_.get(), nrm_[1].get(), x_[q][1].get());
                                 mpz_addmul(t_.get(), nrm_[2].get(), x_[q][2].get());
                                 mpz_mul(t_.get(), t_.get(), d_[i_].get());
                                 mpz_mul(u_.get(), off_.get(), d_[q].get());
                                 const int c = mpz_cmp(t_.get(), u_.get());
                                 return c > 0 ? 1 : (c < 0 ? -1 : 0);
                             });
    }
    // nrm . p <= off / d_i, with the normal's content removed and a
    // power-of-two scale that keeps it within double range for the
    // interval filters downstream.
    Halfspace3<Exact> halfspace(bool flip) const {
        Z g;
        mpz_gcd(g.get(), nrm_[0].get(), nrm_[1].get());
        mpz_gcd(g.get(), g.get(), nrm_[2].get());
        Halfspace3<Exact> h;
        std::array<Z, 3> a;
        long top = 0;
        for (int c = 0; c < 3; ++c) {
            mpz_divexact(a[c].get(), nrm_[c].get(), g.get());
            if (flip) mpz_neg(a[c].get(), a[c].get());
            top = std::max(top, static_cast<long>(mpz_sizeinbase(a[c].get(), 2)));
        }
        const unsigned long shift = static_cast<unsigned long>(top > 1 ? top - 1 : 0);
        for (int c = 0; c < 3; ++c) {
            mpq_ptr v = h.a[c].mpq();
            mpq_set_z(v, a[c].get());
            mpq_div_2exp(v, v, shift);
        }
        mpq_ptr b = h.b.mpq();
        Z num, den;
        mpz_divexact(num.get(), off_.get(), g.get());
        if (flip) mpz_neg(num.get(), num.get());
        mpz_mul_2exp(den.get(), d_[i_].get(), shift);
        mpq_set_num(b, num.get());
        mpq_set_den(b, den.get());
        mpq_canonicalize(b);
        return h;
    }

private:
    I3 diff(std::size_t a, std::size_t b) const {
        return {box_[a][0] - box_[b][0], box_[a][1] - box_[b][1], box_[a][2] - box_[b][2]};
    }

    std::size_t n_;
    std::vector<std::array<Z, 3>> x_;                            // point q times d_[q]
    std::vector<Z> d_;                                           // point q's denominator
    std::vector<I3> box_;                                        // points as intervals
    std::size_t i_ = 0, j_ = 0, k_ = 0;
    I3 d2_{}, c_{};
    std::array<Z, 3> e1_, e2_, nrm_;
    Z off_, t_, u_;
};

// Faces found by the triple test: each plane with the points on it.
template <class NT>
struct TripleFaces {
    std::vector<Halfspace3<NT>> planes;
    std::vector<std::vector<int>> on;  ///< indices into the input, increasing
};

// Faces by trying triples of points. For float points it is immune to what
// defeats an exact-predicate triangulation: rounding lifts points that lie
// on edges and faces off them, and the triangulation then builds slivers
// whose planes are noise, where deciding "on the plane" with one tolerance
// for every triple is not. For exact points it decides most sides in
// intervals. The sets here are small (tens of points), so n^3 is
// affordable, but most triples need not be tried: points are taken
// farthest from the centroid first (hull vertices, mostly), all triples
// among the first m before the (m+1)-th, and the search stops once the
// faces found close up.
//
// `hints` (indices into `all`) are tried first, each as one triple: the
// exact hull passes the triangles of the float hull of its rounded points
// (float_face_hints), and when those give every face the search ends
// there. A hint is only an order: a triple that is not a face is dismissed
// as any other, and the faces found and the stopping test are the exact
// ones either way.
template <class NT>
TripleFaces<NT> planes_from_triples(const std::vector<V3<NT>>& all, double scale,
                                    const std::vector<std::array<std::size_t, 3>>& hints = {}) {
    TripleFaces<NT> out;
    const std::size_t n = all.size();
    std::vector<V3<NT>> pts(n);
    std::vector<std::size_t> input(n);  // input[i]: the index in `all` of pts[i]
    {
        V3<double> c{0, 0, 0};
        for (const auto& p : all) c = add(c, to_double(p));
        c = scale_v(c, 1.0 / static_cast<double>(n));
        std::vector<std::pair<double, std::size_t>> far(n);  // (-squared distance, index): farthest first
        for (std::size_t i = 0; i < n; ++i) {
            const V3<double> d = sub(to_double(all[i]), c);
            far[i] = {-dot(d, d), i};
        }
        std::sort(far.begin(), far.end());
        for (std::size_t i = 0; i < n; ++i) {
            input[i] = far[i].second;
            pts[i] = all[input[i]];
        }
    }
    TripleTest<NT> test(pts, scale);
    std::vector<std::vector<bool>> seen;  // on-sets already covered
    std::vector<bool> on(n);
    // faces_of[i]: the faces found so far that hold point i. A convex set of
    // n <= kMaxTriplePoints points has at most 2n - 4 faces.
    std::vector<std::bitset<2 * kMaxTriplePoints>> faces_of(n);
    // Points that refuted a plane are likely to refute the next one: they
    // move towards the front of the test order, so most non-supporting
    // triples are dismissed after two or three side tests.
    std::vector<std::size_t> order(n);
    std::iota(order.begin(), order.end(), 0);
    // The plane through i, j and the k of the last test.pair(i, k): true
    // when it is a face not found before (then recorded).
    auto try_triple = [&](std::size_t j) {
        if (!test.triple(j)) return false;
        int above = 0, below = 0;
        std::size_t t = 0;
        for (; t < n && !(above && below); ++t) {
            const int sd = test.quick_side(order[t]);
            above += sd == 1;
            below += sd == -1;
        }
        if (above && below) {
            if (t - 1 > 0) std::swap(order[t - 1], order[(t - 1) / 2]);
            return false;
        }
        if (!test.confirm()) return false;
        above = below = 0;
        for (std::size_t q = 0; q < n; ++q) {
            const int sd = test.side(q);
            on[q] = sd == 0;
            above += sd == 1;
            below += sd == -1;
        }
        if (above && below) return false;
        if (std::find(seen.begin(), seen.end(), on) != seen.end()) return false;
        // (Float tolerances could in principle find more on-sets than
        // faces; those go unmarked and only cost time.)
        if (seen.size() < faces_of[0].size())
            for (std::size_t q = 0; q < n; ++q)
                if (on[q]) faces_of[q].set(seen.size());
        seen.push_back(on);
        out.planes.push_back(test.halfspace(above > 0));
        std::vector<int> here;
        for (std::size_t q = 0; q < n; ++q)
            if (on[q]) here.push_back(static_cast<int>(input[q]));
        std::sort(here.begin(), here.end());
        out.on.push_back(std::move(here));
        return true;
    };
    auto complete = [&] { return seen.size() <= faces_of[0].size() && faces_complete(faces_of, seen.size()); };
    if (!hints.empty()) {
        std::vector<std::size_t> position(n);  // position[input[i]] = i
        for (std::size_t i = 0; i < n; ++i) position[input[i]] = i;
        for (const auto& h : hints) {
            const std::size_t i = position[h[0]], j = position[h[1]], k = position[h[2]];
            if ((faces_of[i] & faces_of[j] & faces_of[k]).any()) continue;
            test.pair(i, k);
            try_triple(j);
        }
        if (!seen.empty() && complete()) return out;
    }
    for (std::size_t k = 2; k < n; ++k) {
        const std::size_t found = seen.size();
        for (std::size_t i = 0; i < k; ++i) {
            test.pair(i, k);
            auto fik = faces_of[i] & faces_of[k];
            for (std::size_t j = i + 1; j < k; ++j) {
                // Three points of a face already found span that same face.
                if ((fik & faces_of[j]).any()) continue;
                if (try_triple(j)) fik = faces_of[i] & faces_of[k];
            }
        }
        if (seen.size() > found && complete()) break;
    }
    return out;
}

// The points CGAL keeps as hull vertices: every true vertex, plus (on float
// input) points that rounding lifted just outside a face.
template <class NT>
std::vector<V3<NT>> extreme_points(const std::vector<V3<NT>>& pts) {
    using K = typename KernelOf<NT>::type;
    using P = typename K::Point_3;
    std::vector<P> cp, out;
    using FT = typename K::FT;
    for (const auto& p : pts) cp.emplace_back(FT(p[0]), FT(p[1]), FT(p[2]));
    CGAL::extreme_points_3(cp, std::back_inserter(out));
    std::vector<V3<NT>> r;
    for (const auto& p : out) r.push_back({to_nt(p.x(), NT()), to_nt(p.y(), NT()), to_nt(p.z(), NT())});
    return r;
}

// The orientation of (o, a, b) about n, for o, a, b on a plane with normal n:
// (a - o) x (b - o) is then parallel to n, so n . ((a - o) x (b - o)) has
// the sign of that cross product's component k times n_k's, for any k with
// n_k != 0. Component k alone is a 2-D orientation: 2 products instead of 9.
struct PlanarOrientation {
    int k;
    template <class T>
    T operator()(const V3<T>& o, const V3<T>& a, const V3<T>& b) const {
        const int i = (k + 1) % 3, j = (k + 2) % 3;
        return (a[i] - o[i]) * (b[j] - o[j]) - (a[j] - o[j]) * (b[i] - o[i]);
    }
};

// Orders the vertices of a convex face loop counter-clockwise about n, in
// exact arithmetic. Seen from its first vertex, the others of a strictly
// convex polygon lie within a half-turn, so the orientation of (v0, a, b)
// is a total order; it is decided in interval arithmetic and in rationals
// only when the interval straddles zero. (Sorting about the centroid with
// rationals was 40 % of the exact stages: the centroid's denominator is the
// product of all the vertices'.) The loop's vertices lie on the face's plane exactly, so the
// orientation is taken in the coordinate plane across n's largest component
// (PlanarOrientation): the rational fallback was 8 % of an exact N+1 quality.
void order_loop_exact(std::vector<int>& loop, const std::vector<V3<Exact>>& vertices, const V3<Exact>& n) {
    if (loop.size() < 3) return;
    // Any k with n_k != 0 exactly will do; the largest (in doubles) is the
    // best conditioned, and a nonzero n_k has a nonzero double unless it
    // underflows, when the first exactly nonzero one is taken.
    const auto nd = to_double(n);
    int k = 0;
    for (int m = 1; m < 3; ++m)
        if (std::fabs(nd[m]) > std::fabs(nd[k])) k = m;
    if (nd[k] == 0) k = CGAL::sign(n[0]) != 0 ? 0 : CGAL::sign(n[1]) != 0 ? 1 : 2;
    const int nk = CGAL::sign(n[k]);
    if (nk == 0) throw NumericalFailure("3-D hull: a face with a zero normal (internal error)");
    const PlanarOrientation orientation{k};
    const V3<Exact>& r0 = vertices[loop[0]];
    const std::array<Iv, 3> ri = to_iv(r0);
    std::vector<std::array<Iv, 3>> box(vertices.size());
    for (int v : loop) box[v] = to_iv(vertices[v]);
    // The rational fallback in integers: with each vertex over its common
    // denominator d > 0 (to_integers), the orientation's sign is that of
    // det [[d_o, X_o, Y_o], [d_a, X_a, Y_a], [d_b, X_b, Y_b]] in the two
    // planar coordinates (each row scaled by its d), which needs no gcd; the
    // Gmpq form's were 5 % of an exact N+1/3 quality, on vertices clustered
    // within the intervals' resolution.
    const int i = (k + 1) % 3, j = (k + 2) % 3;
    struct IntPoint {
        Z d;
        std::array<Z, 3> x;
    };
    std::vector<std::optional<IntPoint>> integral(vertices.size());
    auto planar = [&](int v) {
        auto& p = integral[v];
        if (!p) to_integers(vertices[v], p.emplace().d, p->x);
        return std::tie(p->d, p->x[i], p->x[j]);
    };
    Z t, u, det;
    auto exact_orient = [&](int a, int b) {
        const auto [dO, xO, yO] = planar(loop[0]);
        const auto [dA, xA, yA] = planar(a);
        const auto [dB, xB, yB] = planar(b);
        mpz_mul(t.get(), xA.get(), yB.get());
        mpz_submul(t.get(), yA.get(), xB.get());
        mpz_mul(det.get(), dO.get(), t.get());
        mpz_mul(t.get(), dA.get(), yB.get());
        mpz_submul(t.get(), yA.get(), dB.get());
        mpz_submul(det.get(), xO.get(), t.get());
        mpz_mul(u.get(), dA.get(), xB.get());
        mpz_submul(u.get(), xA.get(), dB.get());
        mpz_addmul(det.get(), yO.get(), u.get());
        return mpz_sgn(det.get());
    };
    auto orient = [&](int a, int b) {
        return nk * filtered_sign([&] { return orientation(ri, box[a], box[b]); }, [&] { return exact_orient(a, b); });
    };
    std::sort(loop.begin() + 1, loop.end(), [&](int a, int b) { return a != b && orient(a, b) > 0; });
}

// The triangles of the float hull of the points rounded, grown point by
// point (growing_hull.hpp, much cheaper than the float triple test), as
// indices into `pts`: the order in which the exact triple test tries planes
// first. The rounding moves the points by about 1e-16 of their size, so the
// float faces are the exact ones except where exact points split what float
// merges; the triple test finds those itself. Where float has no solid hull
// (or refuses one) there are no hints.
std::vector<std::array<std::size_t, 3>> float_face_hints(const std::vector<V3<Exact>>& pts) {
    std::vector<std::array<std::size_t, 3>> hints;
    std::vector<V3<double>> rounded(pts.size());
    std::map<V3<double>, std::size_t> index;
    for (std::size_t i = 0; i < pts.size(); ++i) {
        rounded[i] = to_double(pts[i]);
        index.emplace(rounded[i], i);
    }
    const std::vector<V3<double>> u = unique_points(rounded);
    double size = 0;
    for (const auto& p : u) size = std::max(size, magnitude(p));
    const auto grow = grown(u, size > 0 ? size : 1.0);
    if (!grow) return hints;
    for (const auto& t : grow->tris) {
        if (!t.alive) continue;
        std::array<std::size_t, 3> h{};
        for (int c = 0; c < 3; ++c) h[c] = index.find(u[t.v[c]])->second;  // u holds points of `rounded`
        hints.push_back(h);
    }
    return hints;
}

template <class NT>
void solid_hull(Hull3<NT>& h, const std::vector<V3<NT>>& all, double scale) {
    // Float: small sets go to the triple test whole; CGAL's extreme points
    // cost more there than they save (its predicates fall back to rationals
    // on the coplanar points these sets are full of).
    const bool reduce = !Num<NT>::exact && all.size() > kMaxTriplePoints;
    const std::vector<V3<NT>> pts = reduce ? extreme_points(all) : all;
    // Faces are the distinct supporting planes whose points span a 2-D
    // region; vertices are the points on three or more faces. Deciding both
    // from the planes makes exact and float share the construction. The
    // triple test's faces are such planes by construction.
    std::vector<Halfspace3<NT>> planes;
    std::vector<std::vector<int>> on;
    if (pts.size() <= kMaxTriplePoints) {
        std::vector<std::array<std::size_t, 3>> hints;
        if constexpr (Num<NT>::exact) hints = float_face_hints(pts);
        TripleFaces<NT> faces = planes_from_triples(pts, scale, hints);
        planes = std::move(faces.planes);
        on = std::move(faces.on);
    } else {
        for (const auto& pl : planes_from_cgal(pts, scale)) {
            std::vector<int> here;
            bool supporting = true;
            // side() with the plane's tolerance computed once, not per point
            const double tol = Num<double>::eps * norm_d(pl.a) * scale;
            for (std::size_t i = 0; i < pts.size() && supporting; ++i) {
                const int sd = sign_affine(pl.a, pts[i], pl.b, tol);
                if (sd > 0) supporting = false;
                if (sd == 0) here.push_back(static_cast<int>(i));
            }
            if (!supporting || here.size() < 3) continue;
            const V3<NT>& a = pts[here[0]];
            int far = here[1];
            for (int i : here) if (norm_d(sub(pts[i], a)) > norm_d(sub(pts[far], a))) far = i;
            const V3<NT> d = sub(pts[far], a);
            bool spans = false;
            for (int i : here) {
                const V3<NT> c = cross(d, sub(pts[i], a));
                spans = spans || (Num<NT>::exact ? !(c[0] == NT(0) && c[1] == NT(0) && c[2] == NT(0))
                                                 : norm_d(c) > 1e-8 * scale * norm_d(d));
            }
            if (!spans) continue;
            if (std::find(on.begin(), on.end(), here) != on.end()) continue;
            planes.push_back(pl);
            on.push_back(here);
        }
    }
    std::vector<int> count(pts.size(), 0);
    for (const auto& o : on) for (int i : o) ++count[i];
    std::vector<int> index(pts.size(), -1);
    for (std::size_t i = 0; i < pts.size(); ++i) {
        if (count[i] < 3) continue;
        index[i] = static_cast<int>(h.vertices.size());
        h.vertices.push_back(pts[i]);
    }
    std::set<std::pair<int, int>> edge_set;
    for (std::size_t f = 0; f < planes.size(); ++f) {
        std::vector<int> loop;
        for (int i : on[f]) if (index[i] >= 0) loop.push_back(index[i]);
        if (loop.size() < 3) continue;
        if constexpr (Num<NT>::exact) {
            order_loop_exact(loop, h.vertices, planes[f].a);
        } else {
            // Angular order about the outward normal about the centroid:
            // half-plane of the reference direction first, then orientation
            // (robust to the float loop's near-collinear vertices).
            V3<NT> c{NT(0), NT(0), NT(0)};
            for (int v : loop) c = add(c, h.vertices[v]);
            c = scale_v(c, NT(1) / NT(static_cast<int>(loop.size())));
            const V3<NT>& n = planes[f].a;
            const V3<NT> r = sub(h.vertices[loop[0]], c);
            auto half = [&](const V3<NT>& dv) {
                const NT s = dot(n, cross(r, dv));
                if (s > NT(0)) return 0;
                if (s < NT(0)) return 1;
                return dot(r, dv) > NT(0) ? 0 : 1;
            };
            std::sort(loop.begin(), loop.end(), [&](int a, int b) {
                const V3<NT> da = sub(h.vertices[a], c), db = sub(h.vertices[b], c);
                const int ha = half(da), hb = half(db);
                if (ha != hb) return ha < hb;
                return dot(n, cross(da, db)) > NT(0);
            });
        }
        for (std::size_t k = 0; k < loop.size(); ++k) {
            const int a = loop[k], b = loop[(k + 1) % loop.size()];
            edge_set.emplace(std::min(a, b), std::max(a, b));
        }
        h.faces.push_back(loop);
        h.facets.push_back(planes[f]);
    }
    h.halfspaces = h.facets;
    h.edges.assign(edge_set.begin(), edge_set.end());
}

}  // namespace

template <class NT>
std::vector<V3<NT>> unique_points(const std::vector<V3<NT>>& points) {
    std::vector<V3<NT>> pts = points;
    std::sort(pts.begin(), pts.end());
    pts.erase(std::unique(pts.begin(), pts.end()), pts.end());
    if (Num<NT>::exact || pts.size() < 2) return pts;
    const double tol = Num<double>::eps * scale_of(pts);
    std::vector<V3<NT>> kept;
    for (const auto& p : pts) {
        // pts is sorted, so kept is sorted by x: only its tail within tol in
        // x can hold a duplicate of p.
        bool dup = false;
        for (auto q = kept.rbegin(); q != kept.rend() && (*q)[0] >= p[0] - tol && !dup; ++q)
            dup = Num<NT>::magnitude(p[0] - (*q)[0]) <= tol && Num<NT>::magnitude(p[1] - (*q)[1]) <= tol &&
                  Num<NT>::magnitude(p[2] - (*q)[2]) <= tol;
        if (!dup) kept.push_back(p);
    }
    return kept;
}

template <class NT>
Hull3<NT> hull3(const std::vector<V3<NT>>& points) {
    Hull3<NT> h;
    const std::vector<V3<NT>> pts = unique_points(points);
    if (pts.empty()) return h;  // e.g. a finger that cannot hold its posture
    const double scale = scale_of(pts);
    const V3<NT>& p0 = pts[0];
    if (pts.size() == 1) {
        h.dimension = 0;
        h.vertices = pts;
        for (int k = 0; k < 3; ++k) {
            V3<NT> e{NT(0), NT(0), NT(0)};
            e[k] = NT(1);
            h.halfspaces.push_back(through(e, p0));
            h.halfspaces.push_back(through(neg(e), p0));
        }
        return h;
    }
    // Affine basis chosen by largest magnitude, in doubles (a choice, not a
    // decision: exact cross products of every point were 1 ms of a 43-point
    // exact hull), then decided in NT.
    std::vector<V3<double>> pd(pts.size());
    for (std::size_t i = 0; i < pts.size(); ++i) pd[i] = to_double(pts[i]);
    auto norm = [](const V3<double>& v) { return std::sqrt(dot(v, v)); };
    std::size_t i1 = 1;
    double best = 0;
    for (std::size_t i = 1; i < pts.size(); ++i) {
        const double m = norm(sub(pd[i], pd[0]));
        if (m > best) { best = m; i1 = i; }
    }
    const V3<NT> d1 = sub(pts[i1], p0);
    const V3<double> d1d = sub(pd[i1], pd[0]);
    std::size_t i2 = 0;
    best = 0;
    for (std::size_t i = 1; i < pts.size(); ++i) {
        const double m = norm(cross(d1d, sub(pd[i], pd[0])));
        if (m > best) { best = m; i2 = i; }
    }
    bool planar_ok = false;
    if constexpr (Num<NT>::exact) {
        // Rounding can hide (or fake) a point off the line: decide exactly,
        // scanning every point only when the double choice fails.
        auto off_line = [&](std::size_t i) {
            const V3<NT> c = cross(d1, sub(pts[i], p0));
            return !(c[0] == NT(0) && c[1] == NT(0) && c[2] == NT(0));
        };
        planar_ok = i2 != 0 && off_line(i2);
        for (std::size_t i = 1; i < pts.size() && !planar_ok; ++i)
            if (off_line(i)) { planar_ok = true; i2 = i; }
    } else {
        planar_ok = i2 != 0 && best > Num<double>::eps * scale * norm_d(d1);
    }
    if (!planar_ok) {
        h.dimension = 1;
        NT lo = dot(d1, p0), hi = lo;
        std::size_t ilo = 0, ihi = 0;
        for (std::size_t i = 0; i < pts.size(); ++i) {
            const NT t = dot(d1, pts[i]);
            if (t < lo) { lo = t; ilo = i; }
            if (t > hi) { hi = t; ihi = i; }
        }
        h.vertices = {pts[ilo], pts[ihi]};
        h.edges = {{0, 1}};
        const auto dd = to_double(d1);
        int k = 0;
        for (int j = 1; j < 3; ++j) if (std::fabs(dd[j]) < std::fabs(dd[k])) k = j;
        V3<NT> e{NT(0), NT(0), NT(0)};
        e[k] = NT(1);
        const V3<NT> u1 = cross(d1, e), u2 = cross(d1, u1);
        for (const V3<NT>& u : {u1, u2}) {
            h.halfspaces.push_back(through(u, p0));
            h.halfspaces.push_back(through(neg(u), p0));
        }
        h.halfspaces.push_back({d1, hi});
        h.halfspaces.push_back({neg(d1), -lo});
        return h;
    }
    const V3<NT> nrm = cross(d1, sub(pts[i2], p0));
    bool solid = false;
    const double nn = norm_d(nrm);
    for (std::size_t i = 1; i < pts.size() && !solid; ++i) {
        const NT v = dot(nrm, sub(pts[i], p0));
        solid = Num<NT>::sign(v, nn * scale) != 0;
    }
    if (!solid) {
        h.dimension = 2;
        flat_hull(h, pts, nrm, scale);
        return h;
    }
    h.dimension = 3;
    solid_hull(h, pts, scale);
    return h;
}

template <class NT>
bool contains(const Hull3<NT>& h, const V3<NT>& p) {
    if (h.dimension < 0) return false;
    double scale = magnitude(p);
    for (const auto& v : h.vertices) scale = std::max(scale, magnitude(v));
    if (scale == 0) scale = 1;
    for (const auto& hs : h.halfspaces)
        if (side(hs, p, scale) > 0) return false;
    return true;
}

template Hull3<double> hull3(const std::vector<V3<double>>&);
template Hull3<Exact> hull3(const std::vector<V3<Exact>>&);
template bool contains(const Hull3<double>&, const V3<double>&);
template bool contains(const Hull3<Exact>&, const V3<Exact>&);
template std::vector<V3<double>> unique_points(const std::vector<V3<double>>&);
template std::vector<V3<Exact>> unique_points(const std::vector<V3<Exact>>&);

}  // namespace tgq::detail
