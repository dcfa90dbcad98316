#include "tgq/fingertip_force_set.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <map>
#include <numeric>
#include <optional>
#include <set>
#include <sstream>

#include "geometry/bounded_lp.hpp"
#include "geometry/growing_hull.hpp"
#include "geometry/linalg.hpp"
#include "stages/stages.hpp"
#include "stages/unit_scale.hpp"
#include "tgq/errors.hpp"

namespace tgq::detail {
namespace {

// Upper bound on candidate basic solutions of the reference enumeration;
// beyond it the enumeration would take minutes.
constexpr double kMaxCandidates = 5e7;

double choose(int n, int k) {
    double r = 1;
    for (int i = 1; i <= k; ++i) r = r * (n - k + i) / i;
    return r;
}

// The fingertip force set is the image under f = G T (the force whose joint
// torques J^T f balance the tendons' R T; slice_of says how G is formed) of
// the tension polytope P = {T in [lo, hi] : A T = 0}, A = N^T R with N
// spanning null(J) (J the 3 x k Jacobian): those are exactly the tensions
// whose joint torques a fingertip force can balance.
template <class NT>
struct Slice {
    int l = 0;
    Matrix<NT> a;  // rank x l, independent balance rows (reduced row echelon form)
    Matrix<NT> g;  // 3 x l, tensions -> fingertip force
    std::vector<NT> lo, hi;
    double tscale = 1;   // largest max tension (float tolerances)
    double a_scale = 0;  // largest |A| entry
};

template <class NT>
Slice<NT> slice_of(const Finger& finger, const FingerKinematics& kin, const std::string& field) {
    const int n = finger.joints();
    const int l = finger.tendons();
    const bool coupled = finger.coupling.size() > 0;
    const int k = coupled ? static_cast<int>(finger.coupling.cols()) : n;
    Slice<NT> s;
    s.l = l;

    Matrix<NT> jac(3, k), arms(k, l);
    for (int i = 0; i < 3; ++i)
        for (int j = 0; j < k; ++j) {
            if (!coupled) { jac(i, j) = Num<NT>::from(kin.joint_jacobian(i, j)); continue; }
            NT sum(0);
            for (int q = 0; q < n; ++q) sum += Num<NT>::from(kin.joint_jacobian(i, q)) * Num<NT>::from(finger.coupling(q, j));
            jac(i, j) = sum;
        }
    for (int i = 0; i < k; ++i)
        for (int j = 0; j < l; ++j) {
            if (!coupled) { arms(i, j) = Num<NT>::from(finger.moment_arms(i, j)); continue; }
            NT sum(0);
            for (int q = 0; q < n; ++q) sum += Num<NT>::from(finger.coupling(q, i)) * Num<NT>::from(finger.moment_arms(q, j));
            arms(i, j) = sum;
        }
    s.lo.resize(l);
    s.hi.resize(l);
    double tscale = 0;
    for (int j = 0; j < l; ++j) {
        s.lo[j] = Num<NT>::from(finger.min_tensions.size() ? finger.min_tensions(j) : 0.0);
        s.hi[j] = Num<NT>::from(finger.max_tensions(j));
        tscale = std::max(tscale, finger.max_tensions(j));
    }
    s.tscale = tscale == 0 ? 1 : tscale;

    // Constraint rows A = N^T R, reduced to independent rows; N well
    // conditioned (null_space_pivoted), or float A inherits the condition of
    // whichever three joint columns come first.
    std::vector<int> pivot_joints;
    const auto null = null_space_pivoted(jac, &pivot_joints);
    Matrix<NT> a(static_cast<int>(null.size()), l);
    for (int r = 0; r < a.rows; ++r)
        for (int j = 0; j < l; ++j) {
            NT sum(0);
            for (int q = 0; q < k; ++q) sum += null[r][q] * arms(q, j);
            a(r, j) = sum;
        }
    const int rank_a = a.rows ? static_cast<int>(rref(a).size()) : 0;
    s.a_scale = max_magnitude(a);
    if constexpr (!Num<NT>::exact) {
        // Rounding residue of entries that are zero in exact arithmetic
        // (e.g. a tendon that does not cross the null-space joints) must not
        // act as a pivot: it would turn noise into a spurious vertex.
        for (auto& x : a.a)
            if (Num<NT>::sign(x, s.a_scale) == 0) x = NT(0);
    }
    s.a = Matrix<NT>(rank_a, l);
    for (int r = 0; r < rank_a; ++r)
        for (int j = 0; j < l; ++j) s.a(r, j) = a(r, j);

    // The map itself: on the slice, J^T f = R T has exactly one solution f,
    // and the three pivot joints' rows of it determine f, f = J_B^-T (R T)_B.
    // J_B is the block complete pivoting chose, as well conditioned as J;
    // the normal equations (J J^T)^-1 J R would square J's condition, and
    // near a straight posture (condition 2e5) put the float set 2.6e-7 of its
    // size off the exact one. Where J J^T is singular to the float tolerance
    // the posture is refused as before: there the float set cannot be trusted
    // whichever rows define it.
    Matrix<NT> jjt(3, 3);
    for (int i = 0; i < 3; ++i)
        for (int j = 0; j < 3; ++j) {
            NT sum(0);
            for (int q = 0; q < k; ++q) sum += jac(i, q) * jac(j, q);
            jjt(i, j) = sum;
        }
    std::vector<NT> probe(3, NT(0));
    if (pivot_joints.size() != 3 || !solve(jjt, probe))
        throw DegenerateInput(field + ".posture", "the fingertip Jacobian is singular at the posture");
    Matrix<NT> jbt(3, 3);  // J_B^T: row r is joint pivot_joints[r]'s column of J
    for (int r = 0; r < 3; ++r)
        for (int i = 0; i < 3; ++i) jbt(r, i) = jac(i, pivot_joints[r]);
    s.g = Matrix<NT>(3, l);
    for (int r = 0; r < 3; ++r)
        for (int j = 0; j < l; ++j) s.g(r, j) = arms(pivot_joints[r], j);
    if (!solve_columns(jbt, s.g)) throw DegenerateInput(field + ".posture", "the fingertip Jacobian is singular at the posture");
    return s;
}

// Fingertip forces of lexicographic support queries: lexmax(u0, u1, u2) is
// the point of the force set maximising u0.f, then u1.f, then u2.f.
template <class NT>
class ForceOracle {
public:
    explicit ForceOracle(const Slice<NT>& s)
        : s_(s), lp_(s.a, s.lo, s.hi, s.tscale, s.a_scale), force_of_(s.g),
          costs_(3, std::vector<NT>(lp_.variables(), NT(0))) {}
    bool feasible() const { return lp_.feasible(); }
    V3<NT> lexmax(const std::array<V3<NT>, 3>& u) {
        Lazy levels{*this, u, {false, false, false}};
        // The slice is a box: every variable is bounded.
        if (!lp_.maximise(levels)) throw NumericalFailure("fingertip force set: unbounded support program");
        ++queries_;
        V3<NT> f;
        force_of_(lp_.tensions(), f.data());
        return f;
    }
    int queries() const { return queries_; }
    int pivots() const { return lp_.pivots(); }
    double smallest_pivot() const { return lp_.smallest_pivot(); }
    /// The tensions of the last query's point.
    const NT* tensions() const { return lp_.tensions(); }

private:
    // c_k = G^T u_k on the tensions, 0 on the artificials, formed when the
    // simplex first asks for level k.
    struct Lazy {
        ForceOracle& o;
        const std::array<V3<NT>, 3>& u;
        std::array<bool, 3> ready;
        int count() const { return 3; }
        const std::vector<NT>& level(int k) {
            if (!ready[k]) {
                for (int j = 0; j < o.s_.l; ++j)
                    o.costs_[k][j] = o.s_.g(0, j) * u[k][0] + o.s_.g(1, j) * u[k][1] + o.s_.g(2, j) * u[k][2];
                ready[k] = true;
            }
            return o.costs_[k];
        }
    };

    const Slice<NT>& s_;
    BoundedLP<NT> lp_;
    MatVec<NT> force_of_;
    std::vector<std::vector<NT>> costs_;
    int queries_ = 0;
};

// Two directions completing u to a basis, for the lexicographic tie-break.
template <class NT>
std::array<V3<NT>, 3> completed(const V3<NT>& u) {
    const auto d = to_double(u);
    int m = 0;
    for (int k = 1; k < 3; ++k)
        if (std::fabs(d[k]) < std::fabs(d[m])) m = k;
    V3<NT> e{NT(0), NT(0), NT(0)};
    e[m] = NT(1);
    const V3<NT> v = cross(u, e);
    return {u, v, cross(u, v)};
}

// The points found so far, each once (float: within eps * scale).
template <class NT>
class PointSet {
public:
    /// True when p is new; index() is then, or else, the index of p's point.
    bool insert(const V3<NT>& p) {
        if constexpr (Num<NT>::exact) {
            auto [it, added] = seen_.emplace(p, static_cast<int>(pts_.size()));
            last_ = it->second;
            if (!added) return false;
            scale_ = std::max(scale_, magnitude(p));
        } else {
            // Only points within the tolerance in x can match: look there.
            const double s = std::max(scale_, magnitude(p));
            const double tol = Num<double>::eps * s;
            for (auto it = by_x_.lower_bound(p[0] - tol); it != by_x_.end() && it->first <= p[0] + tol; ++it) {
                const auto& q = pts_[it->second];
                if (Num<NT>::compare(p[0], q[0], s) == 0 && Num<NT>::compare(p[1], q[1], s) == 0 &&
                    Num<NT>::compare(p[2], q[2], s) == 0) {
                    last_ = it->second;
                    return false;
                }
            }
            scale_ = s;
            last_ = static_cast<int>(pts_.size());
            by_x_.emplace(p[0], last_);
        }
        pts_.push_back(p);
        return true;
    }
    int index() const { return last_; }
    /// Sorted, so that the result does not depend on the order of discovery.
    std::vector<V3<NT>> sorted() const {
        std::vector<V3<NT>> v = pts_;
        std::sort(v.begin(), v.end());
        return v;
    }
    const std::vector<V3<NT>>& points() const { return pts_; }
    /// Largest |coordinate| so far (1 while all are zero): the tolerances' scale.
    double scale() const { return scale_ > 0 ? scale_ : 1.0; }

private:
    std::vector<V3<NT>> pts_;
    std::map<V3<NT>, int> seen_;      // exact
    std::multimap<double, int> by_x_;  // float
    double scale_ = 0;
    int last_ = -1;
};

// The force set from its support function, output-sensitively: grow the
// hull S of support points; query every facet of conv(S); a point beyond
// one is a new vertex; when no facet is violated, F lies in conv(S) (it
// lies in each of conv(S)'s halfspaces), and S is F's vertices. That
// stopping argument needs no face to be complete when it is tested: a facet
// whose plane supports F but holds only part of F's face there is passed,
// and the missing vertices of that face, being outside conv(S), violate
// some other facet and are found through it. So exact ties (the paper's
// sets are full of coplanar vertices) need no special case, and the
// rational run finds exactly F's vertex set, the enumeration's. Every point
// is a lexicographic maximum, so a vertex of F, and every triangle is asked
// once: about 3 |vert F| queries of 2 pivots each (measured, l = 8..40),
// memory linear in the output.
//
// Solid sets grow in GrowingHull, whose triangles, merged, are the result
// (hull3 on the final points would cost more than everything else: its
// triple test is cubic in the vertex count). Sets that are still flat, and
// float runs whose tolerances upset the incremental hull, take rounds of
// hull3 (query every face of hull3(S), add what is beyond, repeat).
template <class NT>
Hull3<NT> support_hull(const Slice<NT>& slice, double* smallest_pivot = nullptr) {
    ForceOracle<NT> oracle(slice);
    struct Report {  // the program's smallest pivot, on every way out
        const ForceOracle<NT>& o;
        double* out;
        ~Report() {
            if (out) *out = std::min(*out, o.smallest_pivot());
        }
    } report{oracle, smallest_pivot};
    if (!oracle.feasible()) return hull3(std::vector<V3<NT>>{});
    PointSet<NT> found;
    for (int k = 0; k < 3; ++k)
        for (int sgn = -1; sgn <= 1; sgn += 2) {
            std::array<V3<NT>, 3> u;
            for (int m = 0; m < 3; ++m) {
                u[m] = {NT(0), NT(0), NT(0)};
                u[m][(k + m) % 3] = NT(sgn);
            }
            found.insert(oracle.lexmax(u));
        }
    auto beyond = [&](const Halfspace3<NT>& hs, const V3<NT>& p) {
        const auto ad = to_double(hs.a);
        const double tol = Num<double>::eps * std::sqrt(ad[0] * ad[0] + ad[1] * ad[1] + ad[2] * ad[2]) * found.scale();
        return sign_affine(hs.a, p, hs.b, tol) > 0;
    };
    // Rounds of hull3; with `until_solid`, returns as soon as S spans 3-D.
    std::set<std::vector<V3<NT>>> supporting;
    auto rounds = [&](bool until_solid) {
        // Each round adds a vertex of F; the cap only guards the float path
        // against a hull that keeps dropping a point it is given.
        for (int round = 0; round < 100000; ++round) {
            Hull3<NT> h = hull3(found.sorted());
            if (until_solid && h.dimension == 3) return h;
            bool grew = false;
            auto query = [&](const Halfspace3<NT>& hs) {
                // Beyond: a new vertex. On the plane: the halfspace holds,
                // and p (a vertex of F's face there) is kept when new.
                const V3<NT> p = oracle.lexmax(completed(hs.a));
                if (found.insert(p)) grew = true;
                return !beyond(hs, p);
            };
            if (h.dimension == 3) {
                for (std::size_t f = 0; f < h.faces.size(); ++f) {
                    std::vector<V3<NT>> key;
                    for (int v : h.faces[f]) key.push_back(h.vertices[v]);
                    std::sort(key.begin(), key.end());
                    if (supporting.count(key)) continue;
                    if (query(h.facets[f])) supporting.insert(std::move(key));
                }
            } else {
                for (const auto& hs : h.halfspaces) query(hs);
            }
            if (!grew) return h;
        }
        throw NumericalFailure("fingertip force set: the support hull did not converge");
    };
    Hull3<NT> h = rounds(true);
    if (h.dimension < 3) return h;  // F is flat (or a segment, or a point)

    const std::vector<V3<NT>>& pts = found.points();
    GrowingHull<NT> grow(pts, found.scale());
    const std::optional<std::array<int, 4>> found_tet = tetrahedron(pts, 0.0);
    if (!found_tet) return rounds(false);  // (not reached: the rounds above made S solid)
    const std::array<int, 4> tet = *found_tet;
    grow.start(tet[0], tet[1], tet[2], tet[3]);
    std::vector<int> queue;
    std::vector<char> in_hull(pts.size(), 0);
    for (int v : tet) in_hull[v] = 1;
    bool intact = true;
    const std::size_t initial = pts.size();
    for (std::size_t i = 0; i < initial && intact; ++i) {
        if (in_hull[i]) continue;
        for (std::size_t t = 0; t < grow.tris.size(); ++t)
            if (grow.tris[t].alive && grow.side(static_cast<int>(t), pts[i]) > 0) {
                intact = grow.insert(static_cast<int>(i), static_cast<int>(t), queue);
                in_hull[i] = 1;
                break;
            }
    }
    queue.clear();
    for (std::size_t t = 0; t < grow.tris.size(); ++t)
        if (grow.tris[t].alive) queue.push_back(static_cast<int>(t));
    while (!queue.empty() && intact) {
        const int t = queue.back();
        queue.pop_back();
        if (!grow.tris[t].alive) continue;
        const Halfspace3<NT> hs = grow.tris[t].h;
        const V3<NT> p = oracle.lexmax(completed(hs.a));
        // On the plane: the triangle supports F; p, a vertex of F's face
        // there, is kept when new (it may lie outside this triangle, and is
        // then found again, beyond a neighbour, and inserted).
        if (found.insert(p)) in_hull.push_back(0);
        const int i = found.index();
        if (!beyond(hs, p) || in_hull[i]) continue;  // supports F (or, float: p is within rounding of a hull point)
        intact = grow.insert(i, t, queue);
        in_hull[i] = 1;
    }
    // Every triangle of a closed convex triangulation of conv(S) supports F
    // (float: to within its tolerance), so S holds F's vertices. A float
    // merge of nearly coplanar triangles can tilt a face's plane past that
    // tolerance (a random grasp's set had its own vertices 8.2e-9 of its size
    // beyond one, against eps = 1e-10): such a hull goes to the rounds, as
    // grown_hull hands its sets to hull3.
    if (intact) {
        Hull3<NT> h = grow.merged();
        if constexpr (Num<NT>::exact) return h;
        else if (grow.beneath_all(h)) return h;
    }
    return rounds(false);
}

// The reference algorithm: every basic solution of P (r free tensions, the
// rest at a bound) mapped to its force, then hulled. Exponential in l; kept
// for the tests that check support_hull against it.
// A basic solution of the slice: the tensions in `subset` solve the
// balance rows, every other one sits at its upper bound where `upper` has
// its bit, else at its lower bound.
struct Basis {
    std::vector<int> subset;
    std::uint64_t upper = 0;
};

template <class NT>
std::vector<V3<NT>> enumerated_points(const Slice<NT>& slice, const std::string& field,
                                      std::vector<Basis>* bases = nullptr, double* smallest_pivot = nullptr) {
    const int l = slice.l;
    const int rank_a = slice.a.rows;
    const Matrix<NT>& a = slice.a;
    const std::vector<NT>& lo = slice.lo;
    const std::vector<NT>& hi = slice.hi;
    const double tscale = slice.tscale;
    const double a_scale = slice.a_scale;
    const double work = choose(l, rank_a) * std::ldexp(1.0, l - rank_a);
    if (work > kMaxCandidates) {
        std::ostringstream got;
        got << l << " tendons with " << rank_a << " independent balance constraints ("
            << work << " candidate vertices)";
        throw InvalidInput(field + ".moment_arms", "a routing whose tension polytope has at most 5e7 candidate vertices", got.str());
    }
    // Degenerate vertices of P are reached from many bases (on the 2N
    // baseline 320 basic solutions are 43 distinct tensions). Exact: the
    // feasible T are deduplicated before each is mapped to its force G T,
    // a rational product; float: mapping is cheaper than sorting, and
    // unique_points merges the forces anyway.
    std::vector<NT> tensions;  // row-major, l per tension
    const MatVec<NT> force_of(slice.g);
    std::vector<int> subset(rank_a);
    for (int i = 0; i < rank_a; ++i) subset[i] = i;
    // Scratch of every subset, sized once (l - r free tensions each).
    const std::size_t r = static_cast<std::size_t>(l - rank_a);
    std::vector<char> in_s(l);
    std::vector<int> rest;
    rest.reserve(r);
    Matrix<NT> as(rank_a, rank_a), rhs(rank_a, static_cast<int>(r));
    std::vector<std::vector<NT>> coef(r, std::vector<NT>(rank_a));
    std::vector<std::array<std::vector<NT>, 2>> term(r);  // term[c][up][i] = coef[c][i] * bound
    for (auto& tc : term)
        for (auto& v : tc) v.resize(rank_a);
    std::vector<std::vector<NT>> partial(r + 1, std::vector<NT>(rank_a, NT(0)));
    std::vector<int> up(r, -1);
    std::vector<NT> t(l);
    while (true) {
        std::fill(in_s.begin(), in_s.end(), 0);
        for (int s : subset) in_s[s] = 1;
        rest.clear();
        for (int j = 0; j < l; ++j) if (!in_s[j]) rest.push_back(j);
        // T_S = -A_S^-1 A_rest T_rest, every column of A_rest in one
        // elimination of A_S (none to solve when no tension is free).
        for (int i = 0; i < rank_a; ++i)
            for (int c = 0; c < rank_a; ++c) as(i, c) = a(i, subset[c]);
        double pivot = 1;  // the subset's smallest pivot, kept only where it gives a point
        for (std::size_t c = 0; c < rest.size(); ++c)
            for (int i = 0; i < rank_a; ++i) rhs(i, static_cast<int>(c)) = -a(i, rest[c]);
        const bool singular = r > 0 && !solve_columns(as, rhs, a_scale, &pivot);
        if (!singular)
            for (std::size_t c = 0; c < rest.size(); ++c)
                for (int i = 0; i < rank_a; ++i) coef[c][i] = rhs(i, static_cast<int>(c));
        if (!singular) {
            // The free tensions' bound patterns, depth first: partial[d] is
            // the sum of the first d columns' terms, shared by the 2^(r-d)
            // patterns below it, so each pattern costs about two additions
            // per row instead of r multiply-adds (same summation order).
            for (std::size_t c = 0; c < r; ++c)
                for (int hi_side = 0; hi_side < 2; ++hi_side) {
                    const NT& bound = hi_side ? hi[rest[c]] : lo[rest[c]];
                    for (int i = 0; i < rank_a; ++i) term[c][hi_side][i] = coef[c][i] * bound;
                }
            std::fill(up.begin(), up.end(), -1);
            for (std::size_t d = 0;;) {
                if (d == r) {
                    bool feasible = true;
                    for (int i = 0; i < rank_a && feasible; ++i) {
                        const NT& s = partial[r][i];
                        t[subset[i]] = s;
                        feasible = Num<NT>::compare(s, lo[subset[i]], tscale) >= 0 &&
                                   Num<NT>::compare(hi[subset[i]], s, tscale) >= 0;
                    }
                    if (feasible) {
                        if (smallest_pivot) *smallest_pivot = std::min(*smallest_pivot, pivot);
                        tensions.insert(tensions.end(), t.begin(), t.end());
                        if (bases) {
                            Basis b{subset, 0};
                            for (std::size_t c = 0; c < r; ++c)
                                if (up[c] == 1) b.upper |= std::uint64_t(1) << rest[c];
                            bases->push_back(std::move(b));
                        }
                    }
                    if (d-- == 0) break;
                    continue;
                }
                // A tendon with lo == hi has one bound, not two.
                if (++up[d] > 1 || (up[d] == 1 && lo[rest[d]] == hi[rest[d]])) {
                    up[d] = -1;
                    if (d-- == 0) break;
                    continue;
                }
                t[rest[d]] = up[d] ? hi[rest[d]] : lo[rest[d]];
                for (int i = 0; i < rank_a; ++i) partial[d + 1][i] = partial[d][i] + term[d][up[d]][i];
                ++d;
            }
        }
        // Next subset in lexicographic order.
        int i = rank_a - 1;
        while (i >= 0 && subset[i] == l - rank_a + i) --i;
        if (i < 0) break;
        ++subset[i];
        for (int j = i + 1; j < rank_a; ++j) subset[j] = subset[j - 1] + 1;
    }

    const std::size_t count = l ? tensions.size() / l : 0;
    std::vector<std::size_t> rows(count);
    std::iota(rows.begin(), rows.end(), 0);
    if constexpr (Num<NT>::exact) {
        auto row = [&](std::size_t r) { return tensions.begin() + static_cast<std::ptrdiff_t>(r * l); };
        std::sort(rows.begin(), rows.end(), [&](std::size_t a, std::size_t b) {
            return std::lexicographical_compare(row(a), row(a) + l, row(b), row(b) + l);
        });
        rows.erase(std::unique(rows.begin(), rows.end(),
                               [&](std::size_t a, std::size_t b) { return std::equal(row(a), row(a) + l, row(b)); }),
                   rows.end());
    }
    if (bases && rows.size() != count) {  // exact: one basis per distinct tension kept
        std::vector<Basis> kept;
        for (std::size_t r : rows) kept.push_back(std::move((*bases)[r]));
        *bases = std::move(kept);
    }
    std::vector<V3<NT>> forces(rows.size());
    for (std::size_t r = 0; r < rows.size(); ++r) force_of(&tensions[rows[r] * l], forces[r].data());
    return forces;
}


template <class NT>
Hull3<NT> enumerated_hull(const Slice<NT>& slice, const std::string& field, double* smallest_pivot = nullptr) {
    return hull3_grown(enumerated_points(slice, field, nullptr, smallest_pivot));
}

// The exact set from the float enumeration's combinatorics, proved exact.
//
// The exact enumeration forms every basic solution in rationals and hulls
// them all (33-52 distinct forces on the paper's fingers for 12-17
// vertices): most of the exact stages' cost. Here the float enumeration
// says which bases give the vertices; only those are formed in rationals
// (T_S solved from the balance rows, the rest at their bounds) and checked
// exactly to lie within their bounds, so the exact points V lie in F and
// conv(V) in F. Each facet a.x <= b of conv(V) (exact hull3) is then shown
// to hold on all of F by LP duality. For the columns S of a basis of the
// tension T* of a vertex on the facet, y = A_S^-T c_S with c = G^T a gives
// reduced costs d = c - A^T y, zero on S; if every other d_j has the sign
// that T*_j's bound allows (d_j > 0 only where T*_j = hi_j, d_j < 0 only
// where T*_j = lo_j), then for every T in the slice
//     c.T = d.T <= sum_j max(d_j lo_j, d_j hi_j) = d.T* = c.T* = a.v = b.
// Such a basis exists whenever the facet is valid: T* is then optimal, and
// the simplex method, started at any basis of T*, only pivots degenerately
// and stops at an optimal basis of T*. So the proof tries the r-subsets S
// at which T* is basic; the signs are read off doubles with an error
// bound, in rationals only where that cannot tell. A facet no dual proves
// (float merged a cluster of exact vertices ~1e-31 wide into one, as on the
// paper's N+1 finger) goes to the exact support oracle, whose optimum is on
// the plane (the LP's own proof) or a vertex of F beyond it, added before
// the next round of hull3. With every facet proved, F = conv(V), the exact
// enumeration's vertex set. Where float cannot serve (a flat set, a rank
// that rounding changed, a tolerance that refused the finger) there is no
// answer, and the caller enumerates exactly.
std::optional<Hull3<Exact>> proved_from_float(const Finger& finger, const FingerKinematics& kin,
                                              const std::string& field, const Slice<Exact>& ex) {
    const int l = ex.l, r = ex.a.rows;
    Slice<double> fs;
    std::vector<Basis> bases;
    std::vector<V3<double>> forces;
    try {
        fs = slice_of<double>(finger, kin, field);
        if (fs.a.rows != r) return std::nullopt;
        forces = enumerated_points(fs, field, &bases);
    } catch (const Error&) {
        return std::nullopt;  // float's tolerances refused what exact accepts
    }
    const Hull3<double> fh = hull3(forces);
    if (fh.dimension != 3) return std::nullopt;

    // Exact points of the float vertices' bases. Near a degenerate vertex
    // some bases that float accepts are infeasible in rationals (the
    // once-rounded inputs split the vertex by ~1e-31): every basis whose
    // float force is the vertex to float's tolerance is tried in turn.
    const MatVec<Exact> force_of(ex.g);
    double scale = 0;
    for (const auto& f : forces) scale = std::max(scale, magnitude(f));
    const double tol = Num<double>::eps * (scale > 0 ? scale : 1.0);
    std::vector<V3<Exact>> pts;
    std::vector<std::vector<Exact>> tension;  // of pts[k]
    std::vector<char> in_s(l);
    auto exact_point = [&](const Basis& b, std::vector<Exact>& t, V3<Exact>& f) {
        t.assign(l, Exact(0));
        std::fill(in_s.begin(), in_s.end(), 0);
        for (int j : b.subset) in_s[j] = 1;
        for (int j = 0; j < l; ++j)
            if (!in_s[j]) t[j] = (b.upper >> j) & 1 ? ex.hi[j] : ex.lo[j];
        Matrix<Exact> as(r, r);
        std::vector<Exact> rhs(r, Exact(0));
        for (int i = 0; i < r; ++i) {
            for (int c = 0; c < r; ++c) as(i, c) = ex.a(i, b.subset[c]);
            for (int j = 0; j < l; ++j)
                if (!in_s[j] && ex.a(i, j) != Exact(0)) rhs[i] -= ex.a(i, j) * t[j];
        }
        if (!solve(as, rhs)) return false;
        for (int c = 0; c < r; ++c) {
            const int j = b.subset[c];
            if (rhs[c] < ex.lo[j] || ex.hi[j] < rhs[c]) return false;
            t[j] = rhs[c];
        }
        force_of(t.data(), f.data());
        return true;
    };
    for (const auto& v : fh.vertices) {
        bool found = false;
        std::vector<Exact> t;
        V3<Exact> f;
        for (std::size_t i = 0; i < forces.size() && !found; ++i)
            if (std::fabs(forces[i][0] - v[0]) <= tol && std::fabs(forces[i][1] - v[1]) <= tol &&
                std::fabs(forces[i][2] - v[2]) <= tol)
                found = exact_point(bases[i], t, f);
        if (!found) return std::nullopt;
        pts.push_back(f);
        tension.push_back(std::move(t));
    }
    // M^S = A_S^-1 A for each r-subset S of columns (y = A_S^-T c_S gives
    // d_j = c_j - sum_k c_{S_k} M^S_kj), formed when first needed.
    std::vector<std::vector<int>> subsets;
    {
        std::vector<int> sub(r);
        std::iota(sub.begin(), sub.end(), 0);
        while (true) {
            subsets.push_back(sub);
            int i = r - 1;
            while (i >= 0 && sub[i] == l - r + i) --i;
            if (i < 0) break;
            ++sub[i];
            for (int k = i + 1; k < r; ++k) sub[k] = sub[k - 1] + 1;
        }
    }
    struct Dual {
        int state = 0;  // 0 not formed, 1 formed, -1 A_S singular
        Matrix<Exact> m;
        std::vector<double> md;  // m rounded
    };
    std::vector<Dual> duals(subsets.size());
    auto dual = [&](std::size_t k) -> const Dual* {
        Dual& d = duals[k];
        if (d.state == 0) {
            Matrix<Exact> as(r, r);
            for (int i = 0; i < r; ++i)
                for (int c = 0; c < r; ++c) as(i, c) = ex.a(i, subsets[k][c]);
            d.m = Matrix<Exact>(r, l);
            for (int i = 0; i < r; ++i)
                for (int j = 0; j < l; ++j) d.m(i, j) = ex.a(i, j);
            d.state = solve_columns(as, d.m) ? 1 : -1;
            for (const auto& x : d.m.a) d.md.push_back(CGAL::to_double(x));
        }
        return d.state > 0 ? &d : nullptr;
    };
    std::vector<double> gd;  // G rounded, row-major
    for (const auto& x : ex.g.a) gd.push_back(CGAL::to_double(x));
    Matrix<Exact> gt(l, 3);
    for (int j = 0; j < l; ++j)
        for (int i = 0; i < 3; ++i) gt(j, i) = ex.g(i, j);
    const MatVec<Exact> cost_of(gt);

    // True when the dual of a basis of t (the exact tension of a point on
    // the plane) proves a.x <= b on F. Signs of d_j are read off doubles
    // where they clear an error bound: the inputs' rounding and a few
    // operations give errors below 16 eps times the sum of the terms'
    // magnitudes, and 1e-12 times that sum is far above it (under any
    // rounding mode); the rest are decided in rationals.
    std::vector<double> cd(l), cm(l);
    std::vector<Exact> c;
    std::vector<int> at(l);  // +1 at hi, -1 at lo, 2 fixed (both), 0 between
    auto dual_proof = [&](const Halfspace3<Exact>& hs, const std::vector<Exact>& t) {
        for (int j = 0; j < l; ++j) {
            const bool hi = t[j] == ex.hi[j], lo = t[j] == ex.lo[j];
            at[j] = hi && lo ? 2 : (hi ? 1 : (lo ? -1 : 0));
        }
        const V3<double> a = to_double(hs.a);
        for (int j = 0; j < l; ++j) {
            cd[j] = gd[j] * a[0] + gd[l + j] * a[1] + gd[2 * l + j] * a[2];
            cm[j] = std::fabs(gd[j] * a[0]) + std::fabs(gd[l + j] * a[1]) + std::fabs(gd[2 * l + j] * a[2]);
        }
        c.clear();  // exact costs, formed only if doubles cannot tell
        for (std::size_t k = 0; k < subsets.size(); ++k) {
            const std::vector<int>& sub = subsets[k];
            std::fill(in_s.begin(), in_s.end(), 0);
            for (int j : sub) in_s[j] = 1;
            bool basic = true;  // t is the basic solution of S
            for (int j = 0; j < l && basic; ++j) basic = in_s[j] || at[j] != 0;
            if (!basic) continue;
            const Dual* d = dual(k);
            if (!d) continue;
            // At its upper bound t_j needs d_j >= 0, at its lower d_j <= 0.
            bool ok = true;
            for (int j = 0; j < l && ok; ++j) {
                if (in_s[j] || at[j] == 2) continue;
                double v = cd[j], mag = cm[j];
                for (int q = 0; q < r; ++q) {
                    v -= cd[sub[q]] * d->md[q * l + j];
                    mag += cm[sub[q]] * std::fabs(d->md[q * l + j]);
                }
                v *= at[j];
                const double err = 1e-12 * mag + 1e-300;
                if (v > err) continue;
                if (v < -err) { ok = false; continue; }
                if (c.empty()) {
                    c.resize(l);
                    cost_of(hs.a.data(), c.data());
                }
                Exact e = c[j];
                for (int q = 0; q < r; ++q) e -= c[sub[q]] * d->m(q, j);
                ok = CGAL::sign(e) * at[j] >= 0;
            }
            if (ok) return true;
        }
        return false;
    };

    // Rounds of hull3: a facet no dual proves (float merged a cluster of
    // exact vertices, or missed one) is asked of the exact support oracle;
    // its optimum is on the plane (proved by the LP itself) or a vertex of
    // F beyond it, added for the next round. Each round adds a vertex of F.
    std::optional<ForceOracle<Exact>> oracle;
    std::set<std::pair<V3<Exact>, Exact>> proven;
    std::map<V3<Exact>, int> point_of;
    for (std::size_t k = 0; k < pts.size(); ++k) point_of.emplace(pts[k], static_cast<int>(k));
    for (int round = 0;; ++round) {
        Hull3<Exact> h = hull3(pts);
        if (h.dimension != 3) return std::nullopt;
        const int held = static_cast<int>(pts.size());
        bool grew = false;
        for (std::size_t f = 0; f < h.facets.size(); ++f) {
            const auto& hs = h.facets[f];
            auto key = std::make_pair(hs.a, hs.b);
            if (proven.count(key)) continue;
            const int v = point_of.at(h.vertices[h.faces[f][0]]);
            if (!dual_proof(hs, tension[v])) {
                if (!oracle) oracle.emplace(ex);
                const V3<Exact> p = oracle->lexmax(completed(hs.a));
                if (sign_affine(hs.a, p, hs.b, 0) > 0) {
                    // Beyond this round's hull: new, or found this round already.
                    const auto [it, added] = point_of.emplace(p, static_cast<int>(pts.size()));
                    if (!added && it->second < held) return std::nullopt;
                    if (added) {
                        pts.push_back(p);
                        tension.emplace_back(oracle->tensions(), oracle->tensions() + l);
                    }
                    grew = true;
                    continue;
                }
            }
            proven.insert(std::move(key));
        }
        if (!grew) return h;
    }
}

}  // namespace

// Up to these many candidate bases (choose(l, r) 2^(l-r)) the enumeration is
// faster than the support hull, whose queries each solve a linear program
// (measured on random 4-joint fingers: float, l = 6 (192 candidates) 0.20
// ms against 0.23 ms, l = 7 2.3 ms against 0.5-1.5 ms; exact, where every
// query's rational pivots cost more, the two meet near l = 10). Both give
// the same set, exactly in rationals.
// Float, above kEnumerateFloat bases the support hull is faster whether the
// distinct forces are few or many (the paper's 2N baseline finger, 1024
// bases and 33 distinct forces: 62 us against the enumeration's 124 us,
// measured 2026-12-17 on one core). An earlier rule kept the enumeration for few forces,
// for the float bits tgq.sensitivity's finite-difference tests were measured
// with; those tests had been failing on the support hull because of a fold
// in it (GrowingHull::insert, fixed), not because of the bits.
// Exact, above kEnumerateFloat bases, the float enumeration's vertices are
// proved exact (proved_from_float: 2N finger 19.2M -> 7.2M instructions);
// below, the exact enumeration is cheap and hulls as fast (N+1 finger,
// 80 bases, whose split cluster costs the proof two rounds of hull3).
constexpr double kEnumerateFloat = 256;
constexpr double kEnumerateExact = 8192;
constexpr double kIllConditionedPivot = 1e-6;

template <class NT>
Hull3<NT> fingertip_set(const Finger& finger, const FingerKinematics& kin, const std::string& field) {
    const Slice<NT> slice = slice_of<NT>(finger, kin, field);
    const double work = choose(slice.l, slice.a.rows) * std::ldexp(1.0, slice.l - slice.a.rows);
    if constexpr (Num<NT>::exact) {
        if (work > kEnumerateFloat && work <= kEnumerateExact)
            if (auto h = proved_from_float(finger, kin, field, slice)) return std::move(*h);
        if (work <= kEnumerateExact) return enumerated_hull(slice, field);
    }
    if constexpr (Num<NT>::exact) {
        return support_hull(slice);
    } else {
        // A basis whose pivot is below kIllConditionedPivot of its row (or of
        // the balance rows, enumerating) carries an error of about 2^-52 over
        // that pivot, past the 3-D stages' eps: two tendons nearly parallel in
        // the slice (a 2x2 minor 2.5e-10 of the largest) put a random
        // finger's float set 1.6e-7 of its size off the exact one. Such a
        // finger gets its exact set, rounded, instead.
        double pivot = 1;
        Hull3<NT> h = work <= kEnumerateFloat ? enumerated_hull(slice, field, &pivot) : support_hull(slice, &pivot);
        if (pivot >= kIllConditionedPivot) return h;
        const Hull3<Exact> e = fingertip_set<Exact>(finger, kin, field);
        std::vector<V3<double>> rounded;
        rounded.reserve(e.vertices.size());
        for (const auto& v : e.vertices) rounded.push_back(to_double(v));
        return hull3(rounded);
    }
}

template <class NT>
Hull3<NT> fingertip_set_support(const Finger& finger, const FingerKinematics& kin, const std::string& field) {
    return support_hull(slice_of<NT>(finger, kin, field));
}

template <class NT>
Hull3<NT> fingertip_set_enumerated(const Finger& finger, const FingerKinematics& kin, const std::string& field) {
    return enumerated_hull(slice_of<NT>(finger, kin, field), field);
}

template Hull3<double> fingertip_set(const Finger&, const FingerKinematics&, const std::string&);
template Hull3<Exact> fingertip_set(const Finger&, const FingerKinematics&, const std::string&);
template Hull3<double> fingertip_set_enumerated(const Finger&, const FingerKinematics&, const std::string&);
template Hull3<Exact> fingertip_set_enumerated(const Finger&, const FingerKinematics&, const std::string&);
std::optional<Hull3<Exact>> fingertip_set_proved(const Finger& finger, const FingerKinematics& kin,
                                                 const std::string& field) {
    return proved_from_float(finger, kin, field, slice_of<Exact>(finger, kin, field));
}

template Hull3<double> fingertip_set_support(const Finger&, const FingerKinematics&, const std::string&);
template Hull3<Exact> fingertip_set_support(const Finger&, const FingerKinematics&, const std::string&);

namespace {

// Kinematics of the finger at the unit scale (unit_scale.hpp) with the
// fingertip position in the finger's own units; `unit` receives the scaled
// finger. Returns the tension exponent k.
int unit_scaled_kinematics(const Finger& finger, const std::string& field, FingerKinematics& kin, Finger& unit) {
    // Only the tension scale reaches the forces; the length scale only the
    // fingertip position, which is brought back exactly.
    const int k = tension_exponent(finger);
    const int m = length_exponent(finger);
    unit = scale_lengths(scale_tensions(finger, -k), -m);
    try {
        kin = finger_kinematics(unit, field);
    } catch (const DegenerateInput&) {
        finger_kinematics(finger, field);  // the message in the file's units
        throw;
    }
    kin.fingertip = kin.fingertip.unaryExpr([m](double x) { return std::ldexp(x, m); });  // exact
    return k;
}

bool same_matrix(const Eigen::MatrixXd& a, const Eigen::MatrixXd& b) {
    return a.rows() == b.rows() && a.cols() == b.cols() && a == b;
}

}  // namespace

int unit_scaled_fingertip_set(const Finger& finger, const std::string& field, FingerKinematics& kin,
                              Hull3<double>& tip) {
    Finger unit;
    const int k = unit_scaled_kinematics(finger, field, kin, unit);
    tip = fingertip_set<double>(unit, kin, field);  // (the set does not use the fingertip position)
    return k;
}

bool same_design_but_base(const Finger& a, const Finger& b) {
    return same_matrix(a.dh, b.dh) && same_matrix(a.posture, b.posture) && same_matrix(a.moment_arms, b.moment_arms) &&
           same_matrix(a.max_tensions, b.max_tensions) && same_matrix(a.min_tensions, b.min_tensions) &&
           same_matrix(a.coupling, b.coupling);
}

int rebased_fingertip_set(const Finger& finger, const std::string& field, const Finger& like,
                          const Hull3<double>& like_tip, FingerKinematics& kin, Hull3<double>& tip) {
    Finger unit;
    const int k = unit_scaled_kinematics(finger, field, kin, unit);  // its fingertip and rank check
    // With A the base rotation, every Jacobian column is (A a) x (A d) =
    // cof(A) (a x d), cof(A) = det(A) A^-T, so J = cof(A) J_own (J_own in
    // the base frame) and J^T f = R T gives f = A / det(A) times the
    // base-frame force: F = A / det(A) F_own for each finger, hence
    // F = M F_like with M = (det A_like / det A) A A_like^-1 (A A_like^T
    // for exact rotations; the bases are orthonormal only to 1e-9).
    const Eigen::Matrix3d a = finger.base.topLeftCorner<3, 3>(), b = like.base.topLeftCorner<3, 3>();
    const Eigen::Matrix3d m = (b.determinant() / a.determinant()) * a * b.inverse();
    const Eigen::Matrix3d mt_inv = m.inverse().transpose();  // normals: a'.(M x) = a.x
    auto map = [](const Eigen::Matrix3d& t, const V3<double>& v) {
        const Eigen::Vector3d r = t * Eigen::Vector3d(v[0], v[1], v[2]);
        return V3<double>{r(0), r(1), r(2)};
    };
    tip = like_tip;
    for (auto& v : tip.vertices) v = map(m, v);
    for (auto& h : tip.facets) h.a = map(mt_inv, h.a);   // offsets unchanged; det M > 0 keeps
    for (auto& h : tip.halfspaces) h.a = map(mt_inv, h.a);  // the faces counter-clockwise
    return k;
}

}  // namespace tgq::detail

namespace tgq {

Polytope3 fingertip_force_set(const Grasp& grasp, int finger, Arithmetic arithmetic) {
    if (finger < 0 || finger >= static_cast<int>(grasp.fingers.size()))
        throw InvalidInput("finger", "an index in [0, " + std::to_string(grasp.fingers.size()) + ")", std::to_string(finger));
    detail::require_minkowski(grasp);
    const std::string field = "fingers[" + std::to_string(finger) + "]";
    const Finger& f = grasp.fingers[finger];
    if (arithmetic == Arithmetic::Exact)
        return detail::to_public(detail::fingertip_set<detail::Exact>(f, finger_kinematics(f, field), field));
    // Float: built at the unit scale and brought back, as in the pipeline
    // (at tensions x 1e80 the direct build lost 9 of the 17 vertices).
    FingerKinematics kin;
    detail::Hull3<double> tip;
    const int k = detail::unit_scaled_fingertip_set(f, field, kin, tip);
    detail::unscale(tip, k);
    return detail::to_public(tip);
}

}  // namespace tgq
