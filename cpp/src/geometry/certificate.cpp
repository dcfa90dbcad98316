#include "geometry/certificate.hpp"

#include "geometry/exact_plane.hpp"
#include "geometry/facet_distance.hpp"

#include <algorithm>
#include <cstdint>
#include <cmath>
#include <limits>
#include <optional>
#include <utility>

namespace tgq::detail {

std::vector<std::vector<int>> match_wrenches(const std::vector<std::vector<V6<double>>>& float_sets,
                                             const std::vector<std::vector<V6<Exact>>>& exact_sets, double tol) {
    std::vector<std::vector<int>> out(float_sets.size());
    for (std::size_t c = 0; c < float_sets.size() && c < exact_sets.size(); ++c) {
        std::vector<V6<double>> rounded;
        for (const auto& w : exact_sets[c]) rounded.push_back(to_double(w));
        for (const auto& w : float_sets[c]) {
            int best = -1;
            double best_d = tol;
            for (std::size_t k = 0; k < rounded.size(); ++k) {
                double d = 0;
                for (int j = 0; j < 6; ++j) d = std::max(d, std::fabs(w[j] - rounded[k][j]));
                if (d <= best_d) { best_d = d; best = static_cast<int>(k); }
            }
            out[c].push_back(best);
        }
    }
    return out;
}

namespace {
/// Parity (+1 even, -1 odd) of the permutation that sorts r, which it sorts.
int sort_parity(std::array<int, 5>& r) {
    int par = 1;
    for (int i = 1; i < 5; ++i)
        for (int j = i; j > 0 && r[j - 1] > r[j]; --j) {
            std::swap(r[j - 1], r[j]);
            par = -par;
        }
    return par;
}

}  // namespace

const char* exact_support_indices(const Hull6<double>& hull, const std::vector<std::vector<V6<Exact>>>& exact_sets,
                                  const std::vector<std::vector<int>>& to_exact, std::vector<int>& alive,
                                  std::vector<std::vector<int>>& idx) {
    const std::size_t nc = exact_sets.size();
    if (to_exact.size() != nc) return "contact count differs between float and exact sets";
    idx.assign(hull.points.size(), {});
    for (std::size_t f = 0; f < hull.facets.size(); ++f) {
        if (!hull.facets[f].alive) continue;
        alive.push_back(static_cast<int>(f));
        for (int v : hull.facets[f].v) {
            if (!idx[v].empty()) continue;
            const auto& parts = hull.points[v].parts;
            if (parts.size() != nc) return "support point with a wrong number of parts";
            for (std::size_t c = 0; c < nc; ++c) {
                const int j = parts[c];
                const int e = j >= 0 && j < static_cast<int>(to_exact[c].size()) ? to_exact[c][j] : -1;
                if (e < 0 || e >= static_cast<int>(exact_sets[c].size())) return "a float wrench has no exact counterpart";
                idx[v].push_back(e);
            }
        }
    }
    return nullptr;
}

namespace {

// Every ridge of the simplices with its boundary sign, keyed by make_key of
// its five sorted ids; true when each ridge's signs sum to zero.
template <class Key, class MakeKey>
bool keyed_ridges_cancel(const std::vector<const std::array<int, 6>*>& simplices, const std::vector<int>& signs,
                         MakeKey make_key) {
    std::vector<std::pair<Key, int>> ridges;
    ridges.reserve(simplices.size() * 6);
    for (std::size_t a = 0; a < simplices.size(); ++a) {
        const auto& v = *simplices[a];
        for (int k = 0; k < 6; ++k) {
            std::array<int, 5> r{};
            for (int i = 0, t = 0; i < 6; ++i)
                if (i != k) r[t++] = v[i];
            const int par = sort_parity(r);
            ridges.emplace_back(make_key(r), signs[a] * par * (k % 2 ? -1 : 1));
        }
    }
    std::sort(ridges.begin(), ridges.end());
    for (std::size_t i = 0; i < ridges.size();) {
        std::size_t j = i;
        int sum = 0;
        while (j < ridges.size() && ridges[j].first == ridges[i].first) sum += ridges[j++].second;
        if (sum != 0) return false;
        i = j;
    }
    return true;
}

}  // namespace

bool ridges_cancel(const std::vector<const std::array<int, 6>*>& simplices, const std::vector<int>& signs) {
    // Point ids below 2^12 pack a sorted ridge into one 64-bit key, which
    // sorts several times faster than the five ints (this sort was 5 % of an
    // exact 2N three-finger quality); larger hulls take the five ints.
    constexpr int kBits = 12;
    bool small = true;
    for (const auto* v : simplices)
        for (int x : *v) small = small && x >= 0 && x < (1 << kBits);
    if (small)
        return keyed_ridges_cancel<std::uint64_t>(simplices, signs, [](const std::array<int, 5>& r) {
            std::uint64_t key = 0;
            for (int x : r) key = key << kBits | static_cast<std::uint64_t>(x);
            return key;
        });
    return keyed_ridges_cancel<std::array<int, 5>>(simplices, signs, [](const std::array<int, 5>& r) { return r; });
}

namespace {

// One attempt with `binding` as the candidate, one method per proof step
// of certificate.hpp; when some facet turns out nearer the origin than it,
// `nearer` receives that facet. A step that fails records why and returns
// false; nothing is assumed of the float run.
class CertifyOnce {
public:
    CertifyOnce(const Hull6<double>& hull, int binding, const std::vector<std::vector<V6<Exact>>>& exact_sets,
                const std::vector<std::vector<int>>& to_exact)
        : hull_(hull), binding_(binding), sets_(exact_sets), to_exact_(to_exact), nc_(exact_sets.size()),
          np_(hull.points.size()) {}

    Certificate run(int& nearer) {
        nearer = -1;
        if (!exact_indices() || !binding_plane() || !binding_plane_supports_k()) return cert_;
        const FacetDistance<Exact> top = facet_distance(top_->u, top_->b, 0.0);
        if (!top.inside) {
            // K lies in u.x <= b <= 0: the origin is not interior, the quality is 0.
            cert_.ok = true;
            cert_.force_closure = false;
            cert_.quality_squared = 0;
            return cert_;
        }
        q2_ = top.key;  // b > 0: the squared distance
        facets_by_intervals();
        if (!facets_exactly(nearer) || !facets_form_a_cycle()) return cert_;
        cert_.ok = true;
        cert_.force_closure = true;
        cert_.quality_squared = q2_;
        return cert_;
    }

private:
    struct Status {
        int sign = 0;      ///< sign of det[p_0; ...; p_5], 0 undecided
        bool far = false;  ///< proven to miss the open ball B(0, q*)
    };

    bool fail(const char* why) {
        cert_.ok = false;
        cert_.failure = why;
        return false;
    }

    const V6<Exact>& point(int v) {
        if (!exact_points_[v]) {
            V6<Exact> s = sets_[0][idx_[v][0]];
            for (std::size_t c = 1; c < nc_; ++c) s = add(s, sets_[c][idx_[v][c]]);
            exact_points_[v] = std::move(s);
        }
        return *exact_points_[v];
    }

    V6<Exact> normal_through(const std::array<int, 6>& v) {
        return exact_normal({&point(v[0]), &point(v[1]), &point(v[2]), &point(v[3]), &point(v[4]), &point(v[5])});
    }

    // Exact wrench indices of every point a facet uses.
    bool exact_indices() {
        if (binding_ < 0 || binding_ >= static_cast<int>(hull_.facets.size()) || !hull_.facets[binding_].alive)
            return fail("no binding facet");
        if (const char* why = exact_support_indices(hull_, sets_, to_exact_, alive_, idx_)) return fail(why);
        wi_ = boxes_of(sets_);
        pi_ = point_boxes(idx_, wi_);
        exact_points_.assign(np_, std::nullopt);
        return true;
    }

    // Upper bound, 1: the hyperplane through the binding facet's exact
    // points, oriented as its float normal.
    bool binding_plane() {
        const auto& F = hull_.facets[binding_];
        V6<Exact> u;
        try {
            u = normal_through(F.v);
        } catch (const NumericalFailure&) {
            return fail("the binding facet is degenerate in exact arithmetic");
        }
        Exact b = dot(u, point(F.v[0]));
        ExactPlane top(std::move(u), std::move(b), np_);
        double along = 0;
        for (int j = 0; j < 6; ++j) along += top.dir[j] * F.u[j];
        if (along == 0) return fail("the binding facet's exact normal is orthogonal to its float normal");
        if (along < 0) top.flip();
        top_.emplace(std::move(top));
        return true;
    }

    // Upper bound, 2: it supports K exactly (per contact, the wrench the
    // first vertex uses maximises the normal), so no wider ball fits.
    bool binding_plane_supports_k() {
        return supports_k(*top_, idx_[hull_.facets[binding_].v[0]], sets_, wi_, cert_.exact_tests) ||
               fail("the binding hyperplane does not support the grasp wrench set");
    }

    // Lower bound, interval pass: orientation and distance of every facet.
    void facets_by_intervals() {
        st_.assign(alive_.size(), Status{});
        const Iv q2i = to_iv(q2_);
        const auto& pi = pi_;
        // One rounding-mode switch for the pass (filtered.hpp's contract):
        // what it leaves undecided, facets_exactly decides.
        CGAL::Protect_FPU_rounding<true> guard;
        for (std::size_t a = 0; a < alive_.size(); ++a) {
            const auto& G = hull_.facets[alive_[a]];
            // Rows p_0 and p_k - p_0, the differences taken contact by
            // contact so that shared wrenches cancel exactly.
            std::array<Box6, 6> m;
            m[0] = pi[G.v[0]];
            for (int k = 1; k < 6; ++k) {
                m[k].fill(Iv(0));
                for (std::size_t c = 0; c < nc_; ++c) {
                    const int ik = idx_[G.v[k]][c], i0 = idx_[G.v[0]][c];
                    if (ik == i0) continue;
                    for (int j = 0; j < 6; ++j) m[k][j] += wi_[c][ik][j] - wi_[c][i0][j];
                }
            }
            const int s = proven_sign(det6(m));
            st_[a].sign = s == 1 || s == -1 ? s : 0;  // a proven 0 is left to the exact pass too
            // The simplex lies in the slab min_k u.p_k <= u.x: its points
            // are at least that far from the origin, over |u|.
            double tmin = std::numeric_limits<double>::infinity();
            Iv uu(0);
            for (int j = 0; j < 6; ++j) uu += Iv(G.u[j]) * Iv(G.u[j]);
            for (int k = 0; k < 6; ++k) {
                Iv t(0);
                for (int j = 0; j < 6; ++j) t += Iv(G.u[j]) * pi[G.v[k]][j];
                tmin = std::min(tmin, t.inf());
            }
            if (tmin > 0) st_[a].far = (Iv(tmin) * Iv(tmin)).inf() > (q2i * uu).sup();
        }
    }

    // u.p >= b for the point v: on the plane's far side (or on it).
    bool on_far_side(ExactPlane& P, int v) {
        return P.side(v, pi_[v], [&]() -> const V6<Exact>& { return point(v); }, cert_.exact_tests) >= 0;
    }

    // Lower bound, exact pass for what the intervals left open: each
    // facet's orientation, and that it misses the open ball (on the far
    // side of a proven plane, or of its own).
    bool facets_exactly(int& nearer) {
        std::vector<ExactPlane> planes;
        planes.push_back(std::move(*top_));
        top_.reset();
        for (std::size_t a = 0; a < alive_.size(); ++a) {
            if (st_[a].sign != 0 && st_[a].far) continue;
            const auto& G = hull_.facets[alive_[a]];
            std::optional<V6<Exact>> c;
            Exact d;
            auto own = [&]() -> bool {
                if (c) return true;
                ++cert_.exact_tests;
                try {
                    c = normal_through(G.v);
                } catch (const NumericalFailure&) {
                    return false;
                }
                d = dot(*c, point(G.v[0]));
                return true;
            };
            if (st_[a].sign == 0) {
                if (!own() || CGAL::sign(d) == 0) return fail("a facet of the float polytope is degenerate in exact arithmetic");
                st_[a].sign = CGAL::sign(d) > 0 ? 1 : -1;
            }
            if (st_[a].far) continue;
            double gn = 0;
            for (double x : G.u) gn += x * x;
            gn = std::sqrt(gn);
            bool far = false;
            // Which proven planes to try: those nearly parallel to G, the
            // planes of G's own facet. The threshold only saves work: every
            // side test below is exact, so no value of it can prove a wrong
            // bound. 1 - 1e-9 admits 4.5e-5 rad: a float normal's error up
            // to that (kNormalErr times a condition number up to 1e10; a
            // thinner simplex costs its own exact normal), and still small
            // against the angles between distinct facets of the paper's sets.
            for (auto& P : planes) {
                double cosine = 0;
                for (int j = 0; j < 6; ++j) cosine += P.dir[j] * G.u[j] / gn;
                if (cosine < 1 - 1e-9) continue;
                far = std::all_of(G.v.begin(), G.v.end(), [&](int v) { return on_far_side(P, v); });
                if (far) break;
            }
            if (!far) {
                if (!own()) return fail("a facet of the float polytope is degenerate in exact arithmetic");
                far = d * d >= q2_ * dot(*c, *c);
                if (!far) {
                    nearer = alive_[a];
                    return fail("a facet of the float polytope is nearer the origin than the binding facet");
                }
                // Orient the plane so that the simplex is on its far side.
                if (CGAL::sign(d) < 0) {
                    for (auto& x : *c) x = -x;
                    d = -d;
                }
                planes.emplace_back(std::move(*c), d, np_);
            }
        }
        return true;
    }

    // The oriented facets must form a cycle: every ridge cancels.
    bool facets_form_a_cycle() {
        std::vector<const std::array<int, 6>*> simplices;
        std::vector<int> signs;
        for (std::size_t a = 0; a < alive_.size(); ++a) {
            simplices.push_back(&hull_.facets[alive_[a]].v);
            signs.push_back(st_[a].sign);
        }
        return ridges_cancel(simplices, signs) || fail("the facets of the float polytope do not close up");
    }

    const Hull6<double>& hull_;
    const int binding_;
    const std::vector<std::vector<V6<Exact>>>& sets_;
    const std::vector<std::vector<int>>& to_exact_;
    const std::size_t nc_, np_;
    Certificate cert_;
    std::vector<int> alive_;
    std::vector<std::vector<int>> idx_;
    std::vector<std::vector<Box6>> wi_;  // the exact sets as intervals
    std::vector<Box6> pi_;               // per point used, as intervals
    std::vector<std::optional<V6<Exact>>> exact_points_;
    std::optional<ExactPlane> top_;
    Exact q2_;
    std::vector<Status> st_;
};

}  // namespace

Certificate certify(const Hull6<double>& hull, int binding, const std::vector<std::vector<V6<Exact>>>& exact_sets,
                    const std::vector<std::vector<int>>& to_exact) {
    // Near-ties the float iteration cannot resolve (facets a few ulps apart)
    // are settled here: a facet proven nearer than the candidate becomes the
    // next candidate. Each step strictly lowers q*, so it ends; the bound
    // only guards against pathological chains.
    int exact_tests = 0;
    for (int round = 0; round < 16; ++round) {
        int nearer = -1;
        Certificate c = CertifyOnce(hull, binding, exact_sets, to_exact).run(nearer);
        exact_tests += c.exact_tests;
        c.exact_tests = exact_tests;
        if (c.ok || nearer < 0 || round == 15) return c;
        binding = nearer;
    }
    return {};
}

}  // namespace tgq::detail
