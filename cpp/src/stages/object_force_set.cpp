#include "tgq/object_force_set.hpp"

#include <CGAL/FPU.h>
#include <CGAL/Interval_nt.h>

#include <algorithm>
#include <array>
#include <cmath>

#include "geometry/filtered.hpp"
#include "geometry/growing_hull.hpp"
#include "stages/stages.hpp"
#include "stages/unit_scale.hpp"
#include "tgq/errors.hpp"

namespace tgq::detail {
namespace {

// Exact: where a friction-cone edge meets a fingertip face plane, the hit is
// a vertex of the cut only if it lies in the fingertip set, and most hits
// lie clearly outside. Deciding that in interval arithmetic first skips the
// rational construction of those points (it was most of the exact cut).
// surely_misses and crossing_surely_out are one-sided prunes (undecided:
// the exact construction runs and decides), not filtered signs; contains
// and the vertex sides are filtered signs (filtered.hpp).
template <class NT>
class RayFilter {  // float: nothing to save
public:
    explicit RayFilter(const Hull3<NT>&) {}
    bool surely_misses(const V3<double>&, std::size_t) const { return false; }
    void set_planes(const std::vector<V3<NT>>&) {}
    int vertex_sign(std::size_t, int) const { return kUndecided; }
    bool crossing_surely_out(std::size_t, std::size_t, int) const { return false; }
    int contains(const V3<NT>&) const { return -1; }
};

template <>
class RayFilter<Exact> {
public:
    explicit RayFilter(const Hull3<Exact>& set) : set_(&set) {
        for (const auto& v : set.vertices) v_.push_back(to_iv(v));
        for (const auto& h : set.halfspaces) {
            a_.push_back(to_iv(h.a));
            b_.push_back(to_iv(h.b));
        }
    }
    /// True when the ray t e (t >= 0) surely meets the plane of halfspace h
    /// behind the origin or outside the set.
    bool surely_misses(const V3<double>& e, std::size_t h) const {
        CGAL::Protect_FPU_rounding<true> guard;
        const Iv ae = a_[h][0] * e[0] + a_[h][1] * e[1] + a_[h][2] * e[2];
        if (ae.inf() <= 0 && ae.sup() >= 0) return false;
        const Iv t = b_[h] / ae;
        if (t.sup() < 0) return true;
        const std::array<Iv, 3> p{t * e[0], t * e[1], t * e[2]};
        for (std::size_t k = 0; k < a_.size(); ++k) {
            const Iv v = a_[k][0] * p[0] + a_[k][1] * p[1] + a_[k][2] * p[2] - b_[k];
            if (v.inf() > 0) return true;
        }
        return false;
    }

    /// The cone's planes; caches the sign of each against every vertex
    /// where intervals decide it (kUndecided where they do not). (One
    /// rounding-mode switch for the whole table: the undecided entries are
    /// filled in by sign_affine, the same predicate filtered.)
    void set_planes(const std::vector<V3<Exact>>& planes) {
        k_ = static_cast<int>(planes.size());
        for (const auto& q : planes) c_.push_back(to_iv(q));
        CGAL::Protect_FPU_rounding<true> guard;
        for (const auto& v : v_)
            for (const auto& c : c_) vsign_.push_back(proven_sign(dot(c, v)));
    }
    int vertex_sign(std::size_t v, int j) const { return vsign_[v * k_ + j]; }
    /// True when the point where edge (a, b) crosses cone plane j surely
    /// lies strictly outside another cone plane, so in_cone() rejects it.
    bool crossing_surely_out(std::size_t a, std::size_t b, int j) const {
        CGAL::Protect_FPU_rounding<true> guard;
        const auto& c = c_[j];
        const Iv da = c[0] * v_[a][0] + c[1] * v_[a][1] + c[2] * v_[a][2];
        const Iv db = c[0] * v_[b][0] + c[1] * v_[b][1] + c[2] * v_[b][2];
        const Iv den = da - db;
        if (den.inf() <= 0 && den.sup() >= 0) return false;
        const Iv t = da / den;
        std::array<Iv, 3> p;
        for (int i = 0; i < 3; ++i) p[i] = v_[a][i] + (v_[b][i] - v_[a][i]) * t;
        for (int l = 0; l < k_; ++l)
            if (l != j && (c_[l][0] * p[0] + c_[l][1] * p[1] + c_[l][2] * p[2]).sup() < 0) return true;
        return false;
    }
    /// contains(set, p) with the halfspaces' intervals computed once and
    /// p's once: 1 or 0 (exact only where the intervals do not decide).
    int contains(const V3<Exact>& p) const {
        const std::array<Iv, 3> pi = to_iv(p);
        for (std::size_t h = 0; h < a_.size(); ++h) {
            const auto& hs = (*set_).halfspaces[h];
            if (filtered_sign([&] { return AffineValue{}(a_[h], pi, b_[h]); },
                              [&] { return CGAL::sign(AffineValue{}(hs.a, p, hs.b)); }) > 0)
                return 0;
        }
        return 1;
    }

private:
    const Hull3<Exact>* set_;
    std::vector<std::array<Iv, 3>> a_;
    std::vector<Iv> b_;
    std::vector<std::array<Iv, 3>> v_, c_;  // the set's vertices, the cone's planes
    std::vector<int> vsign_;
    int k_ = 0;
};

// Float: the ray t e's exit (a . e > 0) or entry through merged face hi of
// `set`, from the supporting planes through three of the face's points
// (object_set says why); t, the hit on the face's own plane, when none is
// found.
double hit_on_face_points(const Hull3<double>& set, std::size_t hi, const V3<double>& a, const V3<double>& e,
                          double t, double vscale) {
    const auto& f = set.faces[hi];
    const bool exit = dot(a, e) > 0;
    bool found = false;
    double best = t;
    for (std::size_t x = 0; x < f.size(); ++x)
        for (std::size_t y = x + 1; y < f.size(); ++y)
            for (std::size_t z = y + 1; z < f.size(); ++z) {
                const V3<double>& p = set.vertices[f[x]];
                const V3<double> d1 = sub(set.vertices[f[y]], p), d2 = sub(set.vertices[f[z]], p);
                V3<double> n = cross(d1, d2);
                const double nn = std::sqrt(dot(n, n));
                if (!(nn > 1e-8 * std::sqrt(dot(d1, d1) * dot(d2, d2)))) continue;  // a thin triple
                if (dot(n, a) < 0) n = {-n[0], -n[1], -n[2]};
                const double b = dot(n, p);
                const double ne = dot(n, e);
                if (exit ? ne <= 0 : ne >= 0) continue;
                if (!std::all_of(set.vertices.begin(), set.vertices.end(),
                                 [&](const V3<double>& v) { return dot(n, v) - b <= 1e-12 * nn * vscale; }))
                    continue;  // not a supporting plane
                const double tt = b / ne;
                if (!found || (exit ? tt < best : tt > best)) best = tt;
                found = true;
            }
    return best;
}

}  // namespace

template <class NT>
Hull3<NT> object_set(const Hull3<NT>& fingertip, const Cone& cone) {
    // Every vertex of the intersection of two 3-D polytopes is a vertex of
    // one inside the other, or where an edge of one crosses a face plane of
    // the other; the cone's only vertex is the origin, its edges are rays.
    // This is output-sensitive and needs no interior point, so flat and
    // empty cuts are ordinary cases.
    if (fingertip.dimension < 0) return {};
    // Edges are rays: each is scaled by a power of two (exact, the same
    // ray) to its largest entry in [1, 2), so the planes through two of
    // them stay in double range for a friction of 1e300 (entries ~mu, their
    // cross products ~mu^2) as for 1e-300.
    const int k = static_cast<int>(cone.edges.size());
    std::vector<V3<double>> rays(k);
    std::vector<V3<NT>> edges(k);
    for (int j = 0; j < k; ++j) {
        const Eigen::Vector3d r = binary_normalised({cone.edges[j][0], cone.edges[j][1], cone.edges[j][2]});
        for (int i = 0; i < 3; ++i) {
            rays[j][i] = r(i);
            edges[j][i] = Num<NT>::from(r(i));
        }
    }
    std::vector<V3<NT>> planes(k);  // inside: planes[j] . x >= 0
    std::vector<double> plane_norm(k);
    for (int j = 0; j < k; ++j) {
        planes[j] = cross(edges[j], edges[(j + 1) % k]);
        const auto d = to_double(planes[j]);
        plane_norm[j] = std::sqrt(d[0] * d[0] + d[1] * d[1] + d[2] * d[2]);
    }
    double scale = 0;
    for (const auto& v : fingertip.vertices) scale = std::max(scale, magnitude(v));
    if (scale == 0) scale = 1;
    auto in_cone = [&](const V3<NT>& p) {
        for (int j = 0; j < k; ++j)
            if (sign_affine(planes[j], p, NT(0), Num<double>::eps * plane_norm[j] * scale) < 0) return false;
        return true;
    };

    // Exact: intervals decide most signs below (each point converted once).
    RayFilter<NT> filter(fingertip);
    filter.set_planes(planes);
    // Side of every fingertip vertex against every cone plane, once.
    const std::size_t nv = fingertip.vertices.size();
    std::vector<int> vside(nv * k);
    for (std::size_t v = 0; v < nv; ++v)
        for (int j = 0; j < k; ++j) {
            const int s = filter.vertex_sign(v, j);
            vside[v * k + j] = s != kUndecided ? s : sign_affine(planes[j], fingertip.vertices[v], NT(0), Num<double>::eps * plane_norm[j] * scale);
        }
    std::vector<V3<NT>> cand;
    for (std::size_t v = 0; v < nv; ++v)  // in_cone() of the vertex, from its sides
        if (std::all_of(vside.begin() + v * k, vside.begin() + (v + 1) * k, [](int s) { return s >= 0; }))
            cand.push_back(fingertip.vertices[v]);
    const V3<NT> zero{NT(0), NT(0), NT(0)};
    if (contains(fingertip, zero)) cand.push_back(zero);
    for (const auto& [ia, ib] : fingertip.edges) {
        const V3<NT>& a = fingertip.vertices[ia];
        const V3<NT>& b = fingertip.vertices[ib];
        for (int j = 0; j < k; ++j) {
            if (vside[ia * k + j] * vside[ib * k + j] >= 0) continue;  // no strict crossing (touching ends are vertices)
            if (filter.crossing_surely_out(ia, ib, j)) continue;
            const NT da = dot(planes[j], a), db = dot(planes[j], b);
            const NT t = da / (da - db);
            const V3<NT> p = add(a, scale_v(sub(b, a), t));
            if (in_cone(p)) cand.push_back(p);
        }
    }
    // Of one ray's plane hits only the two ends of the ray's segment inside
    // the set can be in it. The planes where the ray leaves and enters the
    // set, found in doubles, reject the other hits with contains()'s own
    // test (same tolerance, same scale) before contains() scans every
    // halfspace, so the candidates are unchanged while a ray costs O(H), not
    // O(H^2): most of the cut for the large sets of many tendons.
    const std::size_t nh = fingertip.halfspaces.size();
    double vscale = 0;
    for (const auto& v : fingertip.vertices) vscale = std::max(vscale, magnitude(v));
    std::vector<V3<double>> ha(nh);
    std::vector<double> hb(nh), hnorm(nh);
    for (std::size_t hi = 0; hi < nh; ++hi) {
        ha[hi] = to_double(fingertip.halfspaces[hi].a);
        hb[hi] = Num<NT>::to_double(fingertip.halfspaces[hi].b);
        hnorm[hi] = std::sqrt(ha[hi][0] * ha[hi][0] + ha[hi][1] * ha[hi][1] + ha[hi][2] * ha[hi][2]);
    }
    // Float: a fingertip face merged from points coplanar only to side()'s
    // tolerance (1e-10 of the set's size) has a plane that its own points
    // miss by up to that much, and a cone edge's hit on that plane inherits
    // the error: against a small cut it is large (a 0.07 N cut of a 23 N
    // fingertip set came out 3.5e-8 of its size inside the exact cut). On
    // such a face the hit is taken on the supporting planes through three of
    // its points instead: every supporting plane bounds the ray's exit (or
    // entry), and the facet the ray crosses is one of them.
    std::vector<double> dev(nh, 0.0);  // largest distance of a face's points from its plane
    if constexpr (!Num<NT>::exact) {
        if (fingertip.dimension == 3 && fingertip.faces.size() == nh)
            for (std::size_t hi = 0; hi < nh; ++hi)
                for (int v : fingertip.faces[hi])
                    dev[hi] = std::max(dev[hi], std::fabs(dot(ha[hi], fingertip.vertices[v]) - hb[hi]) / hnorm[hi]);
    }
    auto outside = [&](int hi, const V3<NT>& p) {  // as contains() decides halfspace hi
        double s = std::max(magnitude(p), vscale);
        if (s == 0) s = 1;
        const auto& h = fingertip.halfspaces[hi];
        return sign_affine(h.a, p, h.b, Num<double>::eps * hnorm[hi] * s) > 0;
    };
    for (int j = 0; j < k; ++j) {
        const V3<NT>& e = edges[j];
        int leave = -1, enter = -1;
        double t_leave = 0, t_enter = 0;
        for (std::size_t hi = 0; hi < nh; ++hi) {
            const double ae = dot(ha[hi], rays[j]);
            if (ae == 0) continue;
            const double t = hb[hi] / ae;
            if (ae > 0 && (leave < 0 || t < t_leave)) { leave = static_cast<int>(hi); t_leave = t; }
            if (ae < 0 && (enter < 0 || t > t_enter)) { enter = static_cast<int>(hi); t_enter = t; }
        }
        for (std::size_t hi = 0; hi < nh; ++hi) {
            if (filter.surely_misses(rays[j], hi)) continue;
            const auto& h = fingertip.halfspaces[hi];
            const NT ae = dot(h.a, e);
            if (ae == NT(0)) continue;
            NT t = h.b / ae;
            if constexpr (!Num<NT>::exact)
                if (dev[hi] > 1e-13 * vscale) t = hit_on_face_points(fingertip, hi, ha[hi], e, t, vscale);
            if (t < NT(0)) continue;
            const V3<NT> p = scale_v(e, t);
            if ((leave >= 0 && static_cast<int>(hi) != leave && outside(leave, p)) ||
                (enter >= 0 && static_cast<int>(hi) != enter && outside(enter, p)))
                continue;
            const int in = filter.contains(p);
            if (in > 0 || (in < 0 && contains(fingertip, p))) cand.push_back(p);
        }
    }
    // Float: a candidate within rounding of the cone's apex is the apex.
    // Fingertip faces through the origin give hits of size ~1e-16 there, and
    // hull3's tolerances, relative to the candidates' own size, would keep
    // a set made only of them as a 3-D polytope of noise.
    if constexpr (!Num<NT>::exact)
        for (auto& p : cand)
            if (magnitude(p) <= Num<double>::eps * scale) p = zero;
    // Few candidates (9-19 on the paper's designs), nearly all vertices.
    return hull3_grown(cand);
}

template Hull3<double> object_set(const Hull3<double>&, const Cone&);
template Hull3<Exact> object_set(const Hull3<Exact>&, const Cone&);

}  // namespace tgq::detail

namespace tgq {

Polytope3 object_force_set(const Grasp& grasp, int contact, Arithmetic arithmetic) {
    if (contact < 0 || contact >= static_cast<int>(grasp.contacts.size()))
        throw InvalidInput("contact", "an index in [0, " + std::to_string(grasp.contacts.size()) + ")", std::to_string(contact));
    if (arithmetic == Arithmetic::Exact) return detail::to_public(detail::contact_sets<detail::Exact>(grasp, {}, contact)[contact].object);
    return detail::to_public(detail::contact_sets<double>(grasp, {}, contact)[contact].object);
}

}  // namespace tgq
