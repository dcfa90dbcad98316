#include "tgq/simplify.hpp"

#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>
#include <CGAL/Surface_mesh.h>
#include <CGAL/Surface_mesh_simplification/Policies/Edge_collapse/GarlandHeckbert_plane_policies.h>
#include <CGAL/Surface_mesh_simplification/edge_collapse.h>

#include <algorithm>
#include <cmath>
#include <limits>

#include "stages/stages.hpp"
#include "tgq/errors.hpp"

namespace tgq::detail {
namespace {

using K = CGAL::Epick;
using Mesh = CGAL::Surface_mesh<K::Point_3>;
namespace SMS = CGAL::Surface_mesh_simplification;

// CGAL's own count predicates count edges; counting vertices directly states
// the request without assuming the mesh is a closed genus-0 surface.
struct VertexCountStop {
    const Mesh* mesh;
    std::size_t max_vertices;
    template <class F, class Profile>
    bool operator()(const F&, const Profile&, std::size_t, std::size_t) const {
        return mesh->number_of_vertices() <= max_vertices;
    }
};

// The boundary of a solid hull as a closed triangle mesh: the merged faces
// are convex loops, so fans triangulate them without new vertices.
bool mesh_of(const Hull3<double>& h, Mesh& mesh) {
    std::vector<Mesh::Vertex_index> vi;
    for (const auto& p : h.vertices) vi.push_back(mesh.add_vertex(K::Point_3(p[0], p[1], p[2])));
    for (const auto& f : h.faces)
        for (std::size_t i = 1; i + 1 < f.size(); ++i)
            if (mesh.add_face(vi[f[0]], vi[f[i]], vi[f[i + 1]]) == Mesh::null_face()) return false;
    return CGAL::is_closed(mesh);
}

// One Garland-Heckbert pass; returns the surviving points.
std::vector<V3<double>> collapse(const Hull3<double>& h, std::size_t k) {
    Mesh mesh;
    if (!mesh_of(h, mesh)) throw NumericalFailure("simplify: the force set's faces do not form a closed surface");
    SMS::GarlandHeckbert_plane_policies<Mesh, K> gh(mesh);
    SMS::edge_collapse(mesh, VertexCountStop{&mesh, k},
                       CGAL::parameters::get_cost(gh.get_cost()).get_placement(gh.get_placement()));
    std::vector<V3<double>> out;
    for (auto v : mesh.vertices()) {
        const auto& p = mesh.point(v);
        out.push_back({p.x(), p.y(), p.z()});
    }
    return out;
}

// How far p lies outside h (negative inside), in the units of the points.
double outside(const Hull3<double>& h, const V3<double>& p) {
    double d = -std::numeric_limits<double>::infinity();
    for (const auto& hs : h.halfspaces) {
        const double n = std::sqrt(dot(hs.a, hs.a));
        if (n > 0) d = std::max(d, (dot(hs.a, p) - hs.b) / n);
    }
    return d;
}

// At most k points whose hull approximates hull3(points), chosen on doubles.
std::vector<V3<double>> reduce(Hull3<double> h, std::size_t k) {
    while (h.vertices.size() > k) {
        const std::size_t before = h.vertices.size();
        if (h.dimension == 3) h = hull3(collapse(h, k));
        if (h.vertices.size() < before) continue;
        // The link condition can block every remaining collapse (it never
        // should on a sphere with more than 4 vertices, but a flat or
        // rounded-away configuration is possible); drop the vertex whose
        // removal loses the least instead.
        std::size_t best = 0;
        double best_cost = std::numeric_limits<double>::infinity();
        for (std::size_t i = 0; i < h.vertices.size(); ++i) {
            std::vector<V3<double>> rest = h.vertices;
            rest.erase(rest.begin() + static_cast<std::ptrdiff_t>(i));
            const double c = outside(hull3(rest), h.vertices[i]);
            if (c < best_cost) { best_cost = c; best = i; }
        }
        std::vector<V3<double>> rest = h.vertices;
        rest.erase(rest.begin() + static_cast<std::ptrdiff_t>(best));
        h = hull3(rest);
    }
    return h.vertices;
}

}  // namespace

template <class NT>
Hull3<NT> simplify_set(const Hull3<NT>& set, int k, bool conservative) {
    if (k < 4)
        throw InvalidInput("simplify", "at least 4 vertices (0: no simplification)", std::to_string(k));
    const std::size_t kk = static_cast<std::size_t>(k);
    if (set.dimension < 3 || set.vertices.size() <= kk) return set;

    Hull3<double> hd;
    if constexpr (Num<NT>::exact) {
        // Rounding may lift points off shared planes; rebuilding the hull on
        // the doubles gives a consistent face structure for the mesh.
        std::vector<V3<double>> pd;
        for (const auto& v : set.vertices) pd.push_back(to_double(v));
        hd = hull3(pd);
    } else {
        hd = set;
    }
    const std::vector<V3<double>> chosen = reduce(hd, kk);

    std::vector<V3<NT>> pts;
    for (const auto& p : chosen) pts.push_back({Num<NT>::from(p[0]), Num<NT>::from(p[1]), Num<NT>::from(p[2])});
    if (conservative) {
        // The centroid of the vertices is interior to a solid set, so the
        // ray from it leaves the set through exactly one boundary point;
        // every step is a rational operation, exact for NT = Exact.
        V3<NT> c{NT(0), NT(0), NT(0)};
        for (const auto& v : set.vertices) c = add(c, v);
        c = scale_v(c, NT(1) / NT(static_cast<int>(set.vertices.size())));
        for (auto& p : pts) {
            if (contains(set, p)) continue;
            const V3<NT> d = sub(p, c);
            bool found = false;
            NT t(1);
            for (const auto& h : set.halfspaces) {
                const NT ad = dot(h.a, d);
                if (!(ad > NT(0))) continue;
                const NT s = (h.b - dot(h.a, c)) / ad;
                if (!found || s < t) { t = s; found = true; }
            }
            if (!found || !(t < NT(1))) continue;
            // The boundary point itself has huge exact coordinates (its
            // digits add those of the facet and the centroid), which makes
            // every later exact stage slow; a point a hair inside it, rounded
            // to doubles and accepted only if still inside, costs a relative
            // 1e-12 of the set instead.
            bool snapped = false;
            for (double shrink : {1e-12, 1e-9, 1e-6}) {
                const V3<double> q = to_double(add(c, scale_v(d, t * Num<NT>::from(1 - shrink))));
                const V3<NT> qn{Num<NT>::from(q[0]), Num<NT>::from(q[1]), Num<NT>::from(q[2])};
                if (contains(set, qn)) {
                    p = qn;
                    snapped = true;
                    break;
                }
            }
            if (!snapped) p = add(c, scale_v(d, t));
        }
    }
    return hull3(pts);
}

template Hull3<double> simplify_set(const Hull3<double>&, int, bool);
template Hull3<Exact> simplify_set(const Hull3<Exact>&, int, bool);

}  // namespace tgq::detail

namespace tgq {
namespace {

template <class NT>
Polytope3 simplify_public(const Polytope3& set, int max_vertices, bool conservative) {
    std::vector<detail::V3<NT>> pts;
    const bool have_exact = static_cast<Eigen::Index>(set.exact_vertices.size()) == set.vertices.rows();
    for (Eigen::Index i = 0; i < set.vertices.rows(); ++i) {
        detail::V3<NT> p;
        for (int k = 0; k < 3; ++k) {
            if constexpr (detail::Num<NT>::exact) {
                if (have_exact) {
                    p[k] = NT(set.exact_vertices[i][k]);
                    continue;
                }
            }
            const double x = set.vertices(i, k);
            if (!std::isfinite(x))
                throw InvalidInput("set.vertices", "finite numbers", std::to_string(x));
            p[k] = detail::Num<NT>::from(x);
        }
        pts.push_back(p);
    }
    if (pts.empty()) {
        if (max_vertices < 4)
            throw InvalidInput("simplify", "at least 4 vertices (0: no simplification)", std::to_string(max_vertices));
        return set;
    }
    return detail::to_public(detail::simplify_set(detail::hull3(pts), max_vertices, conservative));
}

}  // namespace

Polytope3 simplify_force_set(const Polytope3& set, int max_vertices, bool conservative, Arithmetic arithmetic) {
    if (arithmetic == Arithmetic::Exact) return simplify_public<detail::Exact>(set, max_vertices, conservative);
    return simplify_public<double>(set, max_vertices, conservative);
}

Polytope3 simplified_object_force_set(const Grasp& grasp, int contact, int max_vertices, bool conservative,
                                      Arithmetic arithmetic) {
    if (contact < 0 || contact >= static_cast<int>(grasp.contacts.size()))
        throw InvalidInput("contact", "an index in [0, " + std::to_string(grasp.contacts.size()) + ")", std::to_string(contact));
    if (max_vertices < 4)  // 0 would silently mean "unsimplified" below
        throw InvalidInput("simplify", "at least 4 vertices", std::to_string(max_vertices));
    detail::StageOptions o;
    o.simplify = max_vertices;
    o.conservative = conservative;
    if (arithmetic == Arithmetic::Exact) return detail::to_public(detail::contact_sets<detail::Exact>(grasp, o, contact)[contact].object);
    return detail::to_public(detail::contact_sets<double>(grasp, o, contact)[contact].object);
}

}  // namespace tgq
