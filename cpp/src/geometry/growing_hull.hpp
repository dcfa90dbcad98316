// The boundary of a 3-D convex hull grown point by point (private): the
// fingertip sets' support hull (stages/fingertip_force_set.cpp) inserts each
// support point as it is found, and the cone cut (stages/object_force_set.cpp)
// hulls its candidates with it, where hull3's triple test would be cubic in
// their number. Templated on the number type: exact runs decide every side
// exactly, float ones with side()'s tolerance, and refuse (insert() returns
// false) where that tolerance would fold the boundary.
#pragma once

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <optional>
#include <vector>

#include "geometry/hull3.hpp"
#include "geometry/number.hpp"

namespace tgq::detail {

// The triangulated boundary of conv(S), grown point by point (beneath-
// beyond): a point beyond a triangle replaces the connected region of
// triangles it sees by a fan from the region's horizon. Visibility is
// strict (exact: a point on a triangle's plane does not see it), so the
// region is a union of whole faces of conv(S), a disk, and its horizon one
// loop. On doubles the tolerance can break that; insert() then reports
// failure before changing anything and the caller falls back to re-hulling.
template <class NT>
class GrowingHull {
public:
    struct Tri {
        std::array<int, 3> v;   // counter-clockwise seen from outside
        std::array<int, 3> nb;  // nb[i]: the triangle across edge v[i] -> v[i+1]
        Halfspace3<NT> h;       // outward: h.a . x <= h.b
        bool alive = true;
    };

    GrowingHull(const std::vector<V3<NT>>& pts, double scale) : p_(pts), scale_(scale) {}

    /// The tetrahedron a, b, c, d (affinely independent).
    void start(int a, int b, int c, int d) {
        tris.reserve(std::max<std::size_t>(64, 6 * p_.size()));  // a hull of n points has 2n - 4 triangles
        if constexpr (!Num<NT>::exact)
            for (int k = 0; k < 3; ++k) centre_[k] = (p_[a][k] + p_[b][k] + p_[c][k] + p_[d][k]) / 4;
        const Halfspace3<NT> h = plane(a, b, c);
        if (dot(h.a, p_[d]) > h.b) std::swap(b, c);  // d must lie beneath abc (no tolerance: d is the farthest point)
        const std::array<std::array<int, 3>, 4> faces{{{a, b, c}, {a, d, b}, {b, d, c}, {c, d, a}}};
        for (const auto& f : faces) add(f[0], f[1], f[2]);
        for (std::size_t t = 0; t < tris.size(); ++t)
            for (int i = 0; i < 3; ++i)
                for (std::size_t u = 0; u < tris.size(); ++u)
                    for (int j = 0; j < 3; ++j)
                        if (tris[u].v[j] == tris[t].v[(i + 1) % 3] && tris[u].v[(j + 1) % 3] == tris[t].v[i])
                            tris[t].nb[i] = static_cast<int>(u);
    }

    int side(int t, const V3<NT>& q) const { return side_of(tris[t].h, q); }

    /// Inserts point q, which lies beyond triangle t0; the new triangles'
    /// indices are appended to `fresh`. False (nothing changed) when the
    /// visible region is not a disk, or (float) when a new triangle would
    /// not have the hull's interior beneath it.
    bool insert(int q, int t0, std::vector<int>& fresh) {
        const V3<NT>& p = p_[q];
        int farthest = t0;
        if constexpr (!Num<NT>::exact) {
            // Float: the region must hold the triangle q is farthest beyond.
            // Under the tolerance a point can be just beyond a triangle at
            // one end of a large near-flat face (its plane tilted by 1e-10
            // over the face's width) and clearly beyond one at the other,
            // with the face's own triangles "on" in between: the strictly
            // visible set is then not connected, and a region grown from the
            // marginal triangle alone makes a fan that folds across the face
            // (a 2N finger 2.5e-8 from its baseline lost a vertex and turned
            // a face inside out that way). Grown from the farthest one, the
            // region is the clearly visible disk; a marginal triangle left
            // out keeps q within its tolerance, as any float hull does.
            // The scan costs the whole boundary, so it runs only where t0
            // itself is marginal (q within kMarginal tolerances of its
            // plane): run on every insertion it made the 40-tendon set take
            // 2.7x as long. Elsewhere a fold is still caught by the centre
            // test below.
            const auto& h0 = tris[t0].h;
            const double n0 = std::sqrt(dot(h0.a, h0.a));
            if (dot(h0.a, p) - h0.b <= kMarginal * Num<double>::eps * n0 * scale_) {
                double best = -std::numeric_limits<double>::infinity();
                for (std::size_t t = 0; t < tris.size(); ++t) {
                    if (!tris[t].alive) continue;
                    const auto& h = tris[t].h;
                    const double v = (dot(h.a, p) - h.b) / std::sqrt(dot(h.a, h.a));
                    if (v > best) { best = v; farthest = static_cast<int>(t); }
                }
            }
        }
        std::vector<int>& region = region_;  // scratch kept across calls, as horizon and next
        region.clear();
        visible_.resize(tris.size(), 0);
        auto grow_from = [&](int t) {
            for (int u : region) visible_[u] = 0;
            region.assign(1, t);
            visible_[t] = 1;
            for (std::size_t k = 0; k < region.size(); ++k)
                for (int n : tris[region[k]].nb)
                    if (!visible_[n] && side(n, p) > 0) { visible_[n] = 1; region.push_back(n); }
        };
        grow_from(t0);
        // (From t0 first: where the two regions agree, as they do on all
        // but such faces, the triangles come in the order that growing from
        // t0 alone gives.)
        if (!visible_[farthest]) grow_from(farthest);
        std::vector<Edge>& horizon = horizon_;
        horizon.clear();
        for (int t : region)
            for (int i = 0; i < 3; ++i)
                if (!visible_[tris[t].nb[i]]) horizon.push_back({tris[t].v[i], tris[t].v[(i + 1) % 3], tris[t].nb[i]});
        // One simple loop: every horizon vertex starts exactly one edge, and
        // walking from the first edge visits them all.
        // start_at_[v]: the horizon edge leaving v (-1: none), reset below.
        start_at_.resize(p_.size(), -1);
        bool ok = !horizon.empty();
        for (std::size_t e = 0; e < horizon.size(); ++e) {
            if (start_at_[horizon[e].a] >= 0) ok = false;
            else start_at_[horizon[e].a] = static_cast<int>(e);
        }
        if (ok) {
            std::size_t steps = 0;
            int e = 0;
            do {
                e = start_at_[horizon[e].b];
                if (e < 0) { ok = false; break; }
            } while (++steps <= horizon.size() && e != 0);
            ok = ok && steps == horizon.size();
        }
        std::vector<int>& next = next_;
        next.assign(horizon.size(), 0);
        for (std::size_t e = 0; e < horizon.size() && ok; ++e) next[e] = start_at_[horizon[e].b];
        for (const Edge& e : horizon) start_at_[e.a] = -1;
        if constexpr (!Num<NT>::exact) {
            // Float: every new triangle must have the first tetrahedron's
            // centre (inside every hull grown from it) strictly beneath; a
            // fan that folds fails this, and the caller re-hulls instead.
            for (std::size_t e = 0; e < horizon.size() && ok; ++e)
                ok = side_of(plane(horizon[e].a, horizon[e].b, q), centre_) < 0;
        }
        if (!ok) {
            for (int t : region) visible_[t] = 0;
            return false;
        }
        const int first = static_cast<int>(tris.size());
        for (const Edge& e : horizon) {
            const int t = add(e.a, e.b, q);
            tris[t].nb[0] = e.outside;
            for (int j = 0; j < 3; ++j)
                if (tris[e.outside].v[j] == e.b && tris[e.outside].v[(j + 1) % 3] == e.a) tris[e.outside].nb[j] = t;
            fresh.push_back(t);
        }
        for (std::size_t e = 0; e < horizon.size(); ++e) {
            const int t = first + static_cast<int>(e);
            const int after = first + next[e];  // shares edge b -> q
            tris[t].nb[1] = after;
            tris[after].nb[2] = t;
        }
        for (int t : region) { tris[t].alive = false; visible_[t] = 0; }
        return true;
    }

    /// The hull in hull3's form: coplanar neighbouring triangles merged into
    /// faces (exact: on one plane; float: every vertex within the tolerance
    /// of the first triangle's plane), each face's boundary loop, vertices
    /// the points on three or more faces, in sorted order as hull3 gives them.
    Hull3<NT> merged() const {
        // Flat storage throughout (groups and loops as runs of one vector
        // each, scratch vectors reused): with a vector per group and per
        // loop, allocation was most of this function's cost.
        const int nt = static_cast<int>(tris.size());
        std::vector<int> group(nt, -1);
        std::vector<int> members;  // group g: members[first[g] .. first[g + 1])
        std::vector<int> first;
        members.reserve(tris.size());
        for (int t0 = 0; t0 < nt; ++t0) {
            if (!tris[t0].alive || group[t0] >= 0) continue;
            const int g = static_cast<int>(first.size());
            first.push_back(static_cast<int>(members.size()));
            members.push_back(t0);
            group[t0] = g;
            const Halfspace3<NT>& h = tris[t0].h;
            for (std::size_t k = static_cast<std::size_t>(first[g]); k < members.size(); ++k)
                for (int n : tris[members[k]].nb) {
                    if (group[n] >= 0) continue;
                    bool flat = true;
                    for (int v : tris[n].v) flat = flat && side_of(h, p_[v]) == 0;
                    if (flat) { group[n] = g; members.push_back(n); }
                }
        }
        const int ng = static_cast<int>(first.size());
        first.push_back(static_cast<int>(members.size()));
        std::vector<int> loops;       // point indices, counter-clockwise from outside: loop f is
        std::vector<int> loop_first;  // loops[loop_first[f] .. loop_first[f + 1])
        std::vector<int> loop_group;
        loops.reserve(3 * members.size());
        const int np = static_cast<int>(p_.size());
        std::vector<int> next(np, -1);  // boundary successor, reset per group
        std::vector<int> starts, loop;
        for (int g = 0; g < ng; ++g) {
            starts.clear();
            for (int m = first[g]; m < first[g + 1]; ++m) {
                const int t = members[m];
                for (int i = 0; i < 3; ++i)
                    if (group[tris[t].nb[i]] != g) {
                        next[tris[t].v[i]] = tris[t].v[(i + 1) % 3];
                        starts.push_back(tris[t].v[i]);
                    }
            }
            loop.clear();
            int v = *std::min_element(starts.begin(), starts.end());
            do {
                loop.push_back(v);
                v = next[v];
            } while (v >= 0 && v != loop.front() && loop.size() <= starts.size());
            for (int u : starts) next[u] = -1;
            if constexpr (!Num<NT>::exact) {
                // A boundary point within side()'s tolerance (eps times the
                // size) of the line through its neighbours is no corner: its
                // height |d1 x d2| / max(|d1|, |d2|), the cut hull3's triple
                // test makes too. The float cross product is off by at most
                // 8 u |d1| |d2| <= 8 u 2 sqrt(3) scale max(|d1|, |d2|), under
                // 3e-5 of the cut, so the decision needs no exact step.
                for (bool changed = true; changed && loop.size() >= 3;) {
                    changed = false;
                    for (std::size_t k = 0; k < loop.size() && loop.size() >= 3; ++k) {
                        const auto& a = p_[loop[(k + loop.size() - 1) % loop.size()]];
                        const auto& b = p_[loop[k]];
                        const auto& c = p_[loop[(k + 1) % loop.size()]];
                        const V3<NT> d1 = sub(b, a), d2 = sub(c, b);
                        const V3<NT> x = cross(d1, d2);
                        if (dot(x, x) <= Num<double>::eps * Num<double>::eps * scale_ * scale_ * std::max(dot(d1, d1), dot(d2, d2))) {
                            loop.erase(loop.begin() + static_cast<std::ptrdiff_t>(k));
                            changed = true;
                        }
                    }
                }
            }
            if (loop.size() < 3) continue;
            loop_first.push_back(static_cast<int>(loops.size()));
            loops.insert(loops.end(), loop.begin(), loop.end());
            loop_group.push_back(g);
        }
        const int nl = static_cast<int>(loop_group.size());
        loop_first.push_back(static_cast<int>(loops.size()));
        std::vector<int> faces_at(np, 0);
        for (int v : loops) ++faces_at[v];
        std::vector<int> corners;
        for (int v = 0; v < np; ++v)
            if (faces_at[v] >= 3) corners.push_back(v);
        std::sort(corners.begin(), corners.end(), [&](int a, int b) { return p_[a] < p_[b]; });
        std::vector<int> index(np, -1);
        Hull3<NT> h;
        h.dimension = 3;
        h.vertices.reserve(corners.size());
        for (int v : corners) {
            index[v] = static_cast<int>(h.vertices.size());
            h.vertices.push_back(p_[v]);
        }
        std::vector<std::pair<int, int>> edges;
        edges.reserve(loops.size());
        h.faces.reserve(static_cast<std::size_t>(nl));
        h.facets.reserve(static_cast<std::size_t>(nl));
        for (int f = 0; f < nl; ++f) {
            std::vector<int> face;
            face.reserve(static_cast<std::size_t>(loop_first[f + 1] - loop_first[f]));
            for (int k = loop_first[f]; k < loop_first[f + 1]; ++k)
                if (index[loops[k]] >= 0) face.push_back(index[loops[k]]);
            if (face.size() < 3) continue;
            for (std::size_t k = 0; k < face.size(); ++k) {
                const int a = face[k], b = face[(k + 1) % face.size()];
                edges.emplace_back(std::min(a, b), std::max(a, b));
            }
            h.faces.push_back(std::move(face));
            // Float: the plane of the face's largest triangle, the best
            // conditioned (as hull3 takes it); exact: they are all the same.
            const int g = loop_group[f];
            int best = members[first[g]];
            double best_area = -1;
            for (int m = first[g]; m < first[g + 1]; ++m) {
                const int t = members[m];
                const auto a = to_double(tris[t].h.a);
                const double area = a[0] * a[0] + a[1] * a[1] + a[2] * a[2];
                if (area > best_area) { best_area = area; best = t; }
            }
            h.facets.push_back(tris[best].h);
        }
        std::sort(edges.begin(), edges.end());
        edges.erase(std::unique(edges.begin(), edges.end()), edges.end());
        h.halfspaces = h.facets;
        h.edges = std::move(edges);
        return h;
    }

    /// True when no point of the set lies beyond any facet of `h` (side()'s
    /// tolerance): the one property a float hull owes, checked whole.
    bool beneath_all(const Hull3<NT>& h) const {
        for (const auto& f : h.facets)
            for (const auto& q : p_)
                if (side_of(f, q) > 0) return false;
        return true;
    }

    std::vector<Tri> tris;

private:
    Halfspace3<NT> plane(int a, int b, int c) const {
        const V3<NT> n = cross(sub(p_[b], p_[a]), sub(p_[c], p_[a]));
        return {n, dot(n, p_[a])};
    }
    int side_of(const Halfspace3<NT>& h, const V3<NT>& q) const {
        const auto ad = to_double(h.a);
        return sign_affine(h.a, q, h.b, Num<double>::eps * std::sqrt(ad[0] * ad[0] + ad[1] * ad[1] + ad[2] * ad[2]) * scale_);
    }
    int add(int a, int b, int c) {
        Tri t;
        t.v = {a, b, c};
        t.nb = {-1, -1, -1};
        t.h = plane(a, b, c);
        tris.push_back(std::move(t));
        visible_.push_back(0);
        return static_cast<int>(tris.size()) - 1;
    }

    const std::vector<V3<NT>>& p_;
    double scale_;
    /// Float: a point within this many side() tolerances beyond the
    /// triangle it was found through is marginal there (insert()).
    static constexpr double kMarginal = 1e3;
    std::vector<char> visible_;
    std::vector<int> start_at_;
    struct Edge { int a, b, outside; };
    std::vector<int> region_, next_;  // insert()'s scratch
    std::vector<Edge> horizon_;
    V3<double> centre_{};  // float: the first tetrahedron's centroid
};

/// Four affinely independent points of pts as indices: the first point,
/// the one farthest from it, the one farthest from their line, the one
/// farthest from their plane (measured in doubles, confirmed exactly).
/// nullopt when pts do not span 3-D, or (cut > 0) when one of those three
/// distances is not above `cut`.
template <class NT>
std::optional<std::array<int, 4>> tetrahedron(const std::vector<V3<NT>>& pts, double cut) {
    const int n = static_cast<int>(pts.size());
    if (n < 4) return std::nullopt;
    auto nonzero = [](const V3<NT>& v) { return !(v[0] == NT(0) && v[1] == NT(0) && v[2] == NT(0)); };
    auto dd = [&](int i) { return to_double(pts[i]); };
    int b = 1;
    for (int i = 1; i < n; ++i) {
        const auto d = sub(dd(i), dd(0)), e = sub(dd(b), dd(0));
        if (dot(d, d) > dot(e, e)) b = i;
    }
    const V3<double> eb = sub(dd(b), dd(0));
    const double nb = std::sqrt(dot(eb, eb));
    if (cut > 0 && !(nb > cut)) return std::nullopt;
    int c = -1;
    double best = -1;
    for (int i = 1; i < n; ++i) {
        const auto x = cross(eb, sub(dd(i), dd(0)));
        if (i != b && dot(x, x) > best && nonzero(cross(sub(pts[b], pts[0]), sub(pts[i], pts[0])))) { best = dot(x, x); c = i; }
    }
    if (c < 0 || (cut > 0 && !(std::sqrt(best) > cut * nb))) return std::nullopt;
    int d = -1;
    best = -1;
    const V3<NT> nrm = cross(sub(pts[b], pts[0]), sub(pts[c], pts[0]));
    const V3<double> nd = to_double(nrm);
    for (int i = 1; i < n; ++i) {
        const double v = std::fabs(dot(nd, sub(dd(i), dd(0))));
        if (i != b && i != c && v > best && dot(nrm, sub(pts[i], pts[0])) != NT(0)) { best = v; d = i; }
    }
    if (d < 0 || (cut > 0 && !(best > cut * std::sqrt(dot(nd, nd))))) return std::nullopt;
    return std::array<int, 4>{0, b, c, d};
}

/// The boundary of the hull of `pts` (distinct points, as unique_points
/// leaves them) grown from a tetrahedron, when they clearly span 3-D:
/// nullopt when some four of them are not more than 1e3 eps * scale from
/// flat (hull3's own tests decide those) or when a float insertion refuses.
/// Points on the boundary grown so far are not inserted; a vertex of the
/// hull is never on it (exact), and float leaves out only points within
/// side()'s tolerance of it. Costs about n times the boundary's size where
/// hull3's triple test tries up to n^3 / 6 triples. The result refers to
/// `pts`, which must outlive it.
template <class NT>
std::optional<GrowingHull<NT>> grown(const std::vector<V3<NT>>& pts, double scale) {
    // Each of the tetrahedron's heights well above the float tolerance (so
    // an exact zero, whose double image is within 1e-15 of the size, is
    // never taken for one).
    const auto tet = tetrahedron(pts, 1e3 * Num<double>::eps * scale);
    if (!tet) return std::nullopt;
    const int n = static_cast<int>(pts.size());
    std::optional<GrowingHull<NT>> grow(std::in_place, pts, scale);
    grow->start((*tet)[0], (*tet)[1], (*tet)[2], (*tet)[3]);
    std::vector<char> in(pts.size(), 0);
    for (int v : *tet) in[v] = 1;
    std::vector<int> fresh;
    for (int i = 0; i < n; ++i) {
        if (in[i]) continue;
        for (std::size_t t = 0; t < grow->tris.size(); ++t)
            if (grow->tris[t].alive && grow->side(static_cast<int>(t), pts[i]) > 0) {
                if (!grow->insert(i, static_cast<int>(t), fresh)) return std::nullopt;
                fresh.clear();
                break;
            }
    }
    return grow;
}

/// grown(pts, scale)'s boundary in hull3's form (faces merged), or nullopt
/// as there, or when (float) some point ends up beyond a face of it.
template <class NT>
std::optional<Hull3<NT>> grown_hull(const std::vector<V3<NT>>& pts, double scale) {
    const auto grow = grown(pts, scale);
    if (!grow) return std::nullopt;
    Hull3<NT> h = grow->merged();
    // Float: on near-degenerate sets (points within 1e-12..1e-8 of a few big
    // planes) the planes of thin triangles are noisy, and a fan grown under
    // them can leave a point beyond a merged face by far more than the
    // tolerance: up to 5e-7 of the size in 0.7 % of 50 000 random such sets,
    // where hull3 stays within its 1e-10. The faces are checked against every
    // point (n times the faces' count: 0.5-2 % more float instructions per
    // Monte Carlo design), and a failed check is re-hulled by hull3
    // (test_growing_hull, "near-degenerate sets"). Exact sides are exact:
    // nothing to check.
    if constexpr (!Num<NT>::exact)
        if (!grow->beneath_all(h)) return std::nullopt;
    return h;
}

/// hull3(points), grown where that is cheaper: float points that clearly
/// span 3-D take grown_hull (a third to a half of hull3's triple test on the
/// cone cut's 9-19 candidates and the 40-odd forces of an enumerated
/// fingertip set), the rest hull3. Exact points keep hull3: its triple test
/// decides sides on integers over each point's own denominator, and grown
/// on rational planes the exact baselines took 1.4-1.8x the instructions.
template <class NT>
Hull3<NT> hull3_grown(const std::vector<V3<NT>>& points) {
    if constexpr (!Num<NT>::exact) {
        const std::vector<V3<NT>> pts = unique_points(points);
        double size = 0;
        for (const auto& p : pts) size = std::max(size, magnitude(p));
        if (auto h = grown_hull(pts, size > 0 ? size : 1.0)) return std::move(*h);
    }
    return hull3(points);
}

}  // namespace tgq::detail
