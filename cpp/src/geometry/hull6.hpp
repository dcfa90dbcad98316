// Incremental convex hull in R^6 driven by support queries (private).
//
// The grasp wrench set K is the Minkowski sum of the contacts' wrench sets;
// its support function is the sum of theirs, h_K(u) = sum_i max_j u.w_ij, so
// a support point of K costs O(sum of m_i) instead of O(prod m_i). Hull6
// keeps an inner polytope Q = conv(support points of K) as a simplicial
// complex (beneath-beyond insertion with neighbour links) and refines it
// only where asked: the quality loop refines the facet nearest the origin
// (an expanding-polytope iteration), the full enumeration refines every
// facet until each one supports K. Templated on the number type: with exact
// rationals every visibility and stopping decision is exact.
#pragma once

#include <algorithm>
#include <array>
#include <cstdint>
#include <limits>
#include <map>
#include <string>
#include <type_traits>
#include <vector>

#include "geometry/filtered.hpp"
#include "geometry/linalg.hpp"
#include "geometry/number.hpp"

#include <CGAL/FPU.h>
#include <CGAL/Gmpz.h>
#include <CGAL/Interval_nt.h>
#include "tgq/errors.hpp"

namespace tgq::detail {

/// Exact path: interval enclosures of 6-vectors, so that most sign
/// decisions skip the reduced rational products (filtered.hpp).
inline Box6 box_of(const V6<Exact>& v) { return to_iv(v); }

/// Determinant of an integer matrix by Bareiss' fraction-free elimination.
template <std::size_t N>
CGAL::Gmpz bareiss_det(std::array<std::array<CGAL::Gmpz, N>, N> a) {
    int sgn = 1;
    CGAL::Gmpz prev(1);
    for (std::size_t k = 0; k + 1 < N; ++k) {
        if (a[k][k] == 0) {
            std::size_t r = k + 1;
            while (r < N && a[r][k] == 0) ++r;
            if (r == N) return CGAL::Gmpz(0);
            std::swap(a[k], a[r]);
            sgn = -sgn;
        }
        for (std::size_t i = k + 1; i < N; ++i)
            for (std::size_t j = k + 1; j < N; ++j)
                a[i][j] = CGAL::integral_division(a[i][j] * a[k][k] - a[i][k] * a[k][j], prev);
        prev = a[k][k];
    }
    return sgn > 0 ? a[N - 1][N - 1] : CGAL::Gmpz(-a[N - 1][N - 1]);
}

/// Normal of the hyperplane through 6 rational points: the vector c of
/// signed 5x5 minors of the edge matrix E (rows p_i - p_0), so that
/// det[x; E] = x . c, divided by the gcd of its entries (a positive factor).
/// Hence det[p_0; ...; p_5] has the sign of p_0 . result. Scaling an edge
/// row does not turn the normal, so each row is made integral by its own
/// denominator and the minors are computed fraction-free (Bareiss), which
/// avoids the gcd work of rational elimination. Throws NumericalFailure
/// when the points are affinely dependent.
/// The rational row d times l, the lcm of its denominators (returned in l):
/// an integer row, for fraction-free elimination.
inline std::array<CGAL::Gmpz, 6> integral_row(const V6<Exact>& d, CGAL::Gmpz& l) {
    l = 1;
    for (const auto& x : d) l = l / CGAL::gcd(l, x.denominator()) * x.denominator();
    std::array<CGAL::Gmpz, 6> r;
    for (int j = 0; j < 6; ++j) r[j] = CGAL::integral_division(d[j].numerator() * l, d[j].denominator());
    return r;
}

// The pivot rule of det6's elimination: the entry of largest magnitude
// among those known to be nonzero (float: != 0; intervals: excluding zero,
// by their least magnitude); rows whose entry is known to be 0 are skipped.
inline bool known_nonzero(double x) { return x != 0; }
inline bool known_nonzero(const Iv& x) { return x.inf() > 0 || x.sup() < 0; }
inline double pivot_magnitude(double x) { return std::fabs(x); }
inline double pivot_magnitude(const Iv& x) { return x.inf() > 0 ? x.inf() : -x.sup(); }
inline bool is_zero(double x) { return x == 0; }
inline bool is_zero(const Iv& x) { return x.inf() == 0 && x.sup() == 0; }

/// det[r_0; ...; r_5], the one 6x6 determinant of the float, interval and
/// exact paths. Exact: fraction-free (each row made integral by its own
/// denominator, then Bareiss): rational elimination was the largest cost of
/// the exact enumeration, one determinant per boundary simplex. Float and
/// intervals: Gaussian elimination with the solvers' pivoting rule (largest
/// magnitude). Intervals (under the rounding of filtered.hpp): an enclosure
/// of the determinant, since elimination with pivots that exclude zero is
/// an exact method whose every step the intervals enclose; where a column
/// has no such pivot it is the whole line (undecided), not 0.
template <class NT>
NT det6(const std::array<V6<NT>, 6>& rows) {
    if constexpr (std::is_same_v<NT, Exact>) {
        std::array<std::array<CGAL::Gmpz, 6>, 6> m;
        CGAL::Gmpz scale(1), l;
        for (int i = 0; i < 6; ++i) {
            m[i] = integral_row(rows[i], l);
            scale *= l;
        }
        return Exact(bareiss_det(m)) / Exact(scale);
    } else {
        std::array<V6<NT>, 6> m = rows;
        NT det(1);
        for (int c = 0; c < 6; ++c) {
            int best = -1;
            double mag = 0;
            for (int i = c; i < 6; ++i)
                if (known_nonzero(m[i][c]) && (best < 0 || pivot_magnitude(m[i][c]) > mag)) {
                    best = i;
                    mag = pivot_magnitude(m[i][c]);
                }
            if (best < 0) {
                if constexpr (std::is_same_v<NT, Iv>) return Iv::largest();
                else return NT(0);
            }
            if (best != c) { std::swap(m[c], m[best]); det = -det; }
            det *= m[c][c];
            for (int i = c + 1; i < 6; ++i) {
                if (is_zero(m[i][c])) continue;
                const NT f = m[i][c] / m[c][c];
                for (int j = c; j < 6; ++j) m[i][j] -= f * m[c][j];
            }
        }
        return det;
    }
}

/// The cofactor vector w of a 5x6 integer matrix m (w_j = (-1)^j times the
/// minor without column j, so that det[x; m] = x . w), by one fraction-free
/// elimination and a back substitution, a third of the work of six minors:
/// w spans the null space of m, and the null vector whose entry at a free
/// column f is w_f = (-1)^f det(m without column f) is w itself, an integer
/// vector, so every division is exact. Pivot columns are taken in order,
/// passing over a column with no nonzero entry left; f is the column passed
/// over (the last one when none is). With f fixed at 5, a normal with w_5 =
/// 0 (the leading 5x5 block singular, frequent on the paper's symmetric
/// baselines) needed the six minors instead: 17 % of the instructions of an
/// exact 2N two-finger quality. False when m has rank below 5.
inline bool cofactors_by_elimination(std::array<std::array<CGAL::Gmpz, 6>, 5> a, std::array<CGAL::Gmpz, 6>& w) {
    std::array<int, 6> col{};  // col[k]: pivot column of step k (k < 5); col[5]: the free column
    int sgn = 1, free_col = -1;
    CGAL::Gmpz prev(1);
    for (int k = 0, c = 0; k < 5; ++k, ++c) {
        int r = -1;
        for (; c < 6; ++c) {
            for (r = k; r < 5 && a[r][c] == 0; ++r) {}
            if (r < 5) break;
            if (free_col >= 0) return false;  // a second column without a pivot: rank < 5
            free_col = c;
        }
        if (c == 6) return false;
        if (r != k) {
            std::swap(a[k], a[r]);
            sgn = -sgn;
        }
        col[k] = c;
        for (int i = k + 1; i < 5; ++i) {
            for (int j = c + 1; j < 6; ++j) a[i][j] = CGAL::integral_division(a[i][j] * a[k][c] - a[i][c] * a[k][j], prev);
            a[i][c] = 0;
        }
        prev = a[k][c];
    }
    if (free_col < 0) free_col = 5;
    col[5] = free_col;
    // The pivot columns, in increasing order, are m without free_col, and
    // Bareiss' last pivot is sgn times their determinant. The free column
    // is zero from the row where it was passed over on (later steps combine
    // only those rows), so the steps that skip it change nothing there.
    const CGAL::Gmpz minor = sgn > 0 ? a[4][col[4]] : CGAL::Gmpz(-a[4][col[4]]);
    for (auto& x : w) x = 0;
    w[free_col] = free_col % 2 ? CGAL::Gmpz(-minor) : minor;
    for (int i = 4; i >= 0; --i) {
        CGAL::Gmpz s = a[i][free_col] * w[free_col];
        for (int j = i + 1; j < 5; ++j) s += a[i][col[j]] * w[col[j]];
        w[col[i]] = -CGAL::integral_division(s, a[i][col[i]]);
    }
    return true;
}

inline V6<Exact> exact_normal(const std::array<const V6<Exact>*, 6>& p) {
    std::array<std::array<CGAL::Gmpz, 6>, 5> m;
    CGAL::Gmpz l;
    for (int i = 0; i < 5; ++i) m[i] = integral_row(sub(*p[i + 1], *p[0]), l);
    std::array<CGAL::Gmpz, 6> w;
    if (!cofactors_by_elimination(m, w))
        throw NumericalFailure("degenerate 6-D simplex in exact hull (internal error)");
    CGAL::Gmpz g(0);
    for (int j = 0; j < 6; ++j) g = CGAL::gcd(g, w[j]);
    if (g == 0) throw NumericalFailure("degenerate 6-D simplex in exact hull (internal error)");
    V6<Exact> u;
    for (int j = 0; j < 6; ++j) u[j] = Exact(CGAL::integral_division(w[j], g));
    return u;
}

/// One Householder step k of unit_normal (k a constant, so that every
/// loop below has a fixed length and unrolls). The reflection vector
/// overwrites column k in place (only it is read later), and each sum runs
/// over j = k..5 in that order, so the arithmetic is the same as a plain
/// loop's, operation for operation.
template <int K>
inline void householder_step(std::array<std::array<double, 6>, 5>& e, std::array<double, 5>& hb, double& alpha) {
    // Pivot: the remaining column with the largest norm below row k
    // (recomputed, not downdated: five columns of at most six rows).
    int piv = K;
    double best = -1;
    for (int c = K; c < 5; ++c) {
        double n2 = 0;
        for (int j = K; j < 6; ++j) n2 += e[c][j] * e[c][j];
        if (n2 > best) { best = n2; piv = c; }
    }
    if (piv != K) std::swap(e[K], e[piv]);
    const double norm = std::sqrt(best);
    alpha = e[K][K] > 0 ? -norm : norm;
    auto& w = e[K];
    w[K] -= alpha;
    double ww = 0;
    for (int j = K; j < 6; ++j) ww += w[j] * w[j];
    hb[K] = ww > 0 ? 2 / ww : 0;
    for (int c = K + 1; c < 5; ++c) {
        double t = 0;
        for (int j = K; j < 6; ++j) t += w[j] * e[c][j];
        t *= hb[K];
        for (int j = K; j < 6; ++j) e[c][j] -= t * w[j];
    }
}

/// q <- H_k q for the reflection householder_step<K> left in column k.
template <int K>
inline void apply_reflection(const std::array<std::array<double, 6>, 5>& e, const std::array<double, 5>& hb,
                             V6<double>& q) {
    double t = 0;
    for (int j = K; j < 6; ++j) t += e[K][j] * q[j];
    t *= hb[K];
    for (int j = K; j < 6; ++j) q[j] -= t * e[K][j];
}

/// Unit normal of the hyperplane spanned by five edge vectors in R^6 (the
/// last column of Q in a column-pivoted Householder QR of the 6x5 matrix
/// [e_0 ... e_4]), and kappa = |R_00| / |R_44|, which column pivoting makes
/// an estimate of the edge matrix's condition number. Written out for the
/// fixed size, one step per template instance: this is the hot loop of the
/// float 6-D hull, and Eigen's dynamic-block ColPivHouseholderQR spent
/// most of its time in bookkeeping, and a loop over the step (variable
/// lengths) twice the instructions of the unrolled steps.
inline V6<double> unit_normal(std::array<std::array<double, 6>, 5> e, double& kappa) {
    std::array<double, 5> hb{};  // 2 / (v . v) of each reflection, 0 for the identity
    std::array<double, 5> alpha{};  // R_kk up to sign
    householder_step<0>(e, hb, alpha[0]);
    householder_step<1>(e, hb, alpha[1]);
    householder_step<2>(e, hb, alpha[2]);
    householder_step<3>(e, hb, alpha[3]);
    householder_step<4>(e, hb, alpha[4]);
    const double r0 = std::fabs(alpha[0]), r4 = std::fabs(alpha[4]);
    kappa = r4 > 0 ? r0 / r4 : std::numeric_limits<double>::infinity();
    V6<double> q{0, 0, 0, 0, 0, 1};  // Q e_6 = H_0 H_1 ... H_4 e_6
    apply_reflection<4>(e, hb, q);
    apply_reflection<3>(e, hb, q);
    apply_reflection<2>(e, hb, q);
    apply_reflection<1>(e, hb, q);
    apply_reflection<0>(e, hb, q);
    return q;
}

/// A support point of K with its provenance: the index of the chosen
/// wrench in every contact's set.
template <class NT>
struct SupportPoint {
    V6<NT> p;
    std::vector<int> parts;
};

/// h(u) = sum over contacts of max_j u . w_ij, with ties broken towards the
/// lexicographically largest wrench so that support points are vertices.
template <class NT>
class SupportFunction {
public:
    explicit SupportFunction(const std::vector<std::vector<V6<NT>>>& sets) : sets_(sets) {
        for (const auto& s : sets)
            for (const auto& w : s) scale_ = std::max(scale_, magnitude(w));
        scale_ *= static_cast<double>(std::max<std::size_t>(sets.size(), 1));
        if (scale_ == 0) scale_ = 1;
        if constexpr (Num<NT>::exact)
            for (const auto& s : sets) {
                boxes_.emplace_back();
                ints_.emplace_back();
                for (const auto& w : s) {
                    boxes_.back().push_back(box_of(w));
                    ints_.back().push_back(integral(w));
                }
            }
    }
    /// Upper bound of |coordinate| over K: the scale of float tolerances.
    double scale() const { return scale_; }
    std::size_t queries() const { return queries_; }

    SupportPoint<NT> operator()(const V6<NT>& u) {
        ++queries_;
        SupportPoint<NT> out;
        out.p.fill(NT(0));
        out.parts.resize(sets_.size());
        double un = 0;
        if constexpr (!Num<NT>::exact) un = std::sqrt(dot(u, u));
        if constexpr (Num<NT>::exact) {
            exact_support(u, out);
            return out;
        }
        for (std::size_t i = 0; i < sets_.size(); ++i) {
            const auto& s = sets_[i];
            int best = 0;
            NT best_v = dot(u, s[0]);
            for (int j = 1; j < static_cast<int>(s.size()); ++j) {
                const NT v = dot(u, s[j]);
                const int c = Num<NT>::sign(v - best_v, un * scale_);
                if (c > 0 || (c == 0 && s[best] < s[j])) {
                    if (c > 0 || v > best_v || Num<NT>::exact) best_v = v;
                    best = j;
                }
            }
            out.parts[i] = best;
            out.p = add(out.p, s[best]);
        }
        return out;
    }

private:
    // Exact: only the wrenches whose interval reaches the largest lower
    // bound can be the maximum; the others are never multiplied out. The
    // normal is scaled by a power of two into double range first (the
    // sign of every comparison is unchanged). (Not filtered_sign: this
    // filter prunes the candidates of an argmax, one interval pass for the
    // whole set, rather than deciding one sign.)
    void exact_support(const V6<NT>& u, SupportPoint<NT>& out) {
        long top = std::numeric_limits<long>::min();
        for (const auto& x : u)
            if (x != 0)
                top = std::max(top, static_cast<long>(mpz_sizeinbase(mpq_numref(x.mpq()), 2)) -
                                        static_cast<long>(mpz_sizeinbase(mpq_denref(x.mpq()), 2)));
        if (top == std::numeric_limits<long>::min()) top = 0;
        Box6 ub;
        for (int k = 0; k < 6; ++k) ub[k] = scaled_interval(u[k], top);
        bool integral_u = true;  // facet normals are (exact_normal)
        for (const auto& x : u) integral_u = integral_u && mpz_cmp_ui(mpq_denref(x.mpq()), 1) == 0;
        std::vector<int>& cand = cand_;
        for (std::size_t i = 0; i < sets_.size(); ++i) {
            const auto& s = sets_[i];
            cand.clear();
            {
                CGAL::Protect_FPU_rounding<true> guard;
                dots_.resize(s.size());
                double lower = -std::numeric_limits<double>::infinity();
                for (std::size_t j = 0; j < s.size(); ++j) {
                    dots_[j] = dot(ub, boxes_[i][j]);
                    lower = std::max(lower, dots_[j].inf());
                }
                for (std::size_t j = 0; j < s.size(); ++j)
                    if (!(dots_[j].sup() < lower)) cand.push_back(static_cast<int>(j));
            }
            int best = cand[0];
            if (cand.size() > 1 && integral_u) {
                // u . w = (u . y) / e on each wrench's integer form: the
                // comparison (u . y_j) e_best vs (u . y_best) e_j needs no gcd.
                Z best_t, t, lhs, rhs;
                dot_int(u, ints_[i][best], best_t);
                for (std::size_t c = 1; c < cand.size(); ++c) {
                    const int j = cand[c];
                    dot_int(u, ints_[i][j], t);
                    mpz_mul(lhs.get(), t.get(), ints_[i][best].e.get());
                    mpz_mul(rhs.get(), best_t.get(), ints_[i][j].e.get());
                    const int cmp = mpz_cmp(lhs.get(), rhs.get());
                    if (cmp > 0 || (cmp == 0 && s[best] < s[j])) {
                        best = j;
                        best_t = t;
                    }
                }
            } else if (cand.size() > 1) {
                NT best_v = dot(u, s[best]);
                for (std::size_t c = 1; c < cand.size(); ++c) {
                    const int j = cand[c];
                    const NT v = dot(u, s[j]);
                    if (v > best_v || (v == best_v && s[best] < s[j])) {
                        best_v = v;
                        best = j;
                    }
                }
            }  // (a lone candidate is the maximum)
            out.parts[i] = best;
            out.p = add(out.p, s[best]);
        }
    }

    // A wrench as integers over one positive denominator: w = y / e.
    struct IntWrench {
        std::array<Z, 6> y;
        Z e;
    };
    static IntWrench integral(const V6<NT>& w) {
        IntWrench r;
        to_integers(w, r.e, r.y);
        return r;
    }
    // t = u . w.y, for an integral u
    static void dot_int(const V6<NT>& u, const IntWrench& w, Z& t) {
        mpz_set_ui(t.get(), 0);
        for (int k = 0; k < 6; ++k) mpz_addmul(t.get(), mpq_numref(u[k].mpq()), w.y[k].get());
    }

    const std::vector<std::vector<V6<NT>>>& sets_;
    std::vector<std::vector<Box6>> boxes_;  // exact: sets_ as intervals
    std::vector<std::vector<IntWrench>> ints_;  // exact: sets_ as integers
    std::vector<Iv> dots_;                  // exact: scratch
    std::vector<int> cand_;                 // exact: scratch
    double scale_ = 0;
    std::size_t queries_ = 0;
};

template <class NT>
class Hull6 {
public:
    struct Facet {
        std::array<int, 6> v{};   ///< point ids
        std::array<int, 6> nb{};  ///< nb[k]: facet across the ridge without v[k]
        V6<NT> u;                 ///< outward normal (not unit)
        NT b;                     ///< u . x <= b on Q
        double tol = 0;           ///< float: |u.x - b| below this is "on" (see new_facet)
        double err = 0;           ///< float: estimated error of the unit normal u
        /// Float, lazy hulls only: u is the cheap normal from the two facets
        /// at its horizon ridge and b is lowered so that b / |u| is a lower
        /// bound of the facet's distance key. Side tests decide on it where it
        /// is clear of its error band and finalize() it where not.
        bool pending = false;
        bool alive = false;
        bool verified = false;    ///< its hyperplane supports K
        unsigned mark = 0;
        unsigned gen = 0;         ///< bumped on reuse, so queued ids can go stale
        /// +-1: orientation of the ordered simplex v within the boundary
        /// complex, consistent across every ridge. It is combinatorial (set
        /// when the facet is made, from the facet it replaces), so it stays
        /// right where rounding folds the complex (the full enumeration's
        /// volume relies on that).
        signed char orient = 1;
    };

    std::vector<SupportPoint<NT>> points;
    std::vector<Facet> facets;
    V6<NT> interior;  ///< strictly inside Q (centroid of the first simplex)
    double scale = 1;  ///< size of K, for float tolerances
    /// Float: defer the QR normal of each facet made by insert() until
    /// finalize() (the expanding iteration tests only a few of them).
    bool lazy = false;
    /// Ridge keys of two words at every size (they are one word while the ids
    /// fit in 16 bits): lets a test compare the two pairings on small hulls.
    bool wide_ridge_keys = false;

    /// Gives a pending facet its QR normal, offset and tolerance; true when
    /// it was pending (its key may then have grown).
    bool finalize(int f) {
        if (!facets[f].pending) return false;
        plane_by_qr(f);
        return true;
    }

    int add_point(SupportPoint<NT> p) {
        known_.emplace(p.parts, static_cast<int>(points.size()));
        points.push_back(std::move(p));
        return static_cast<int>(points.size()) - 1;
    }

    void forget_last() {
        known_.erase(points.back().parts);
        points.pop_back();
    }

    /// True when a support point with the same provenance is already held.
    /// On the float path a facet whose normal carries rounding error can see
    /// one of Q's own vertices as "beyond"; inserting it again would create
    /// zero-volume simplices, so callers treat such a facet as supporting.
    bool holds(const SupportPoint<NT>& p) const { return known_.count(p.parts) > 0; }

    /// Signed test of point q against facet f: >0 beyond, 0 on, <0 beneath.
    /// Exact: `qb`, q's interval box, lets most tests skip the rationals.
    int side(int f, const V6<NT>& q, const Box6* qb = nullptr) const {
        const Facet& F = facets[f];
        if constexpr (Num<NT>::exact) {
            auto exactly = [&] { return static_cast<int>(CGAL::compare(dot(F.u, q), F.b)); };
            if (!qb) return exactly();
            return filtered_sign([&] { return AffineValue{}(fbox_[f].first, *qb, fbox_[f].second); }, exactly);
        } else {
            if (F.pending) {
                const int s = pending_side(F, q, 1);
                if (s != 2) return s;
                const_cast<Hull6*>(this)->finalize(f);  // fills a cache: the plane keeps its meaning
            }
            return Num<NT>::sign_within(dot(F.u, q) - F.b, F.tol);
        }
    }

    /// True when facet f's hyperplane supports K, given sp = support(u_f):
    /// sp is not beyond it, or (float) sp is already a vertex of Q, whose
    /// facet normal merely carries rounding error. A held point well beyond
    /// the facet means Q is no longer convex and f proves nothing: that
    /// throws NumericalFailure (`what` names the caller) rather than let a
    /// wrong number through.
    bool supports(int f, const SupportPoint<NT>& sp, const char* what) const {
        Box6 spb{};
        if constexpr (Num<NT>::exact) spb = box_of(sp.p);
        const int beyond = side(f, sp.p, Num<NT>::exact ? &spb : nullptr);
        if (beyond > 0 && !holds(sp)) return false;
        if (beyond > 0 && side_within(f, sp.p, kBarely) > 0)
            throw NumericalFailure(std::string(what) + ": the float hull lost convexity on these near-degenerate sets; use exact arithmetic");
        return true;
    }

    /// Float: throws NumericalFailure (`what` names the caller) when a
    /// vertex of Q lies well beyond one of `ids`. Facets verified to support
    /// K, with Q inside K, cannot have one; a facet that has one comes from a
    /// complex that rounding left non-convex. Exact: nothing to check.
    void require_beneath(const std::vector<int>& ids, const char* what) const {
        if constexpr (!Num<NT>::exact) {
            for (int f : ids)
                for (const auto& p : points)
                    if (side_within(f, p.p, kBarely) > 0)
                        throw NumericalFailure(std::string(what) + ": a facet of the float hull has one of its vertices beyond it (not convex) on these near-degenerate sets; use exact arithmetic");
        }
    }

    /// side() with the facet's tolerance widened by `factor`.
    int side_within(int f, const V6<NT>& q, double factor) const {
        const Facet& F = facets[f];
        if (F.pending) {
            const int s = pending_side(F, q, factor);
            if (s != 2) return s;
            const_cast<Hull6*>(this)->finalize(f);  // as in side()
        }
        return Num<NT>::sign_within(dot(F.u, q) - F.b, F.tol * factor);
    }

    double unorm(const Facet& F) const {
        if constexpr (Num<NT>::exact) return 0.0;
        else return std::sqrt(dot(F.u, F.u));
    }

    /// Builds the first simplex from 7 affinely independent point ids.
    void init_simplex(const std::array<int, 7>& ids) {
        facets.reserve(1024);  // see expand() in quality.cpp
        interior.fill(NT(0));
        for (int id : ids) interior = add(interior, points[id].p);
        interior = scale_v(interior, NT(1) / NT(7));
        if constexpr (Num<NT>::exact) interior_box_ = box_of(interior);
        std::array<int, 7> fid{};
        for (int i = 0; i < 7; ++i) {
            std::array<int, 6> v{};
            int k = 0;
            for (int j = 0; j < 7; ++j) if (j != i) v[k++] = ids[j];
            fid[i] = new_facet(v);
            facets[fid[i]].orient = i % 2 ? -1 : 1;  // the boundary of a simplex
        }
        for (int i = 0; i < 7; ++i) {
            Facet& F = facets[fid[i]];
            for (int k = 0; k < 6; ++k) {
                const int j = static_cast<int>(std::find(ids.begin(), ids.end(), F.v[k]) - ids.begin());
                F.nb[k] = fid[j];
            }
        }
    }

    /// Inserts point id q, which must be strictly beyond facet `start`.
    /// Returns the ids of the new facets (valid until the next insert).
    const std::vector<int>& insert(int q, int start) {
        const V6<NT>& p = points[q].p;
        Box6 pb{};
        if constexpr (Num<NT>::exact) pb = box_of(p);
        ++epoch_;
        std::vector<int>& visible = visible_;  // scratch kept across calls
        std::vector<int>& stack = stack_;
        visible.assign(1, start);
        stack.assign(1, start);
        facets[start].mark = epoch_;
        while (!stack.empty()) {
            const int f = stack.back();
            stack.pop_back();
            // Float: a point barely beyond f and on the plane of a neighbour g
            // lies (nearly) in the affine hull of their common ridge; keeping
            // g would join it to that ridge as a zero-volume simplex whose
            // normal is noise. Such a g is taken down too (its region is then
            // re-triangulated through p, which is exact when p is on it).
            const bool barely = !Num<NT>::exact && side_within(f, p, kBarely) == 0;
            for (int g : facets[f].nb) {
                if (facets[g].mark == epoch_ || facets[g].mark == epoch_ + 1) continue;
                const int sg = side(g, p, Num<NT>::exact ? &pb : nullptr);
                if (sg > 0 || (sg == 0 && barely)) {
                    facets[g].mark = epoch_;
                    visible.push_back(g);
                    stack.push_back(g);
                } else if (sg < 0) {
                    facets[g].mark = epoch_ + 1;  // seen, not visible
                }  // on but not (yet) next to a barely-beyond facet: may be reached again
            }
        }
        std::vector<int>& created = created_;
        created.clear();
        // Ridge keys pack the four ids other than q: into one word while
        // every id fits in 16 bits (the quality's hulls hold tens of
        // points), else into two.
        const std::size_t unmatched = points.size() <= 0xFFFF && !wide_ridge_keys ? cone_from(q, visible, table1_)
                                                                                  : cone_from(q, visible, table2_);
        for (int f : visible) {
            facets[f].alive = false;
            free_.push_back(f);
        }
        epoch_ += 2;
        if (unmatched)
            throw NumericalFailure("6-D hull update left " + std::to_string(unmatched) +
                                   " unmatched ridges (inconsistent float visibility); use exact=True");
        return created;
    }

    /// Float: "barely beyond" a facet is within this many of its tolerances
    /// (see insert); a held point farther beyond means Q lost convexity.
    /// The band it spans, from tol() to kBarely * tol() = Num<double>::eps,
    /// reaches the resolution of the 3-D stages that built K: a point that
    /// far beyond a facet is off by more than any tolerance the float path
    /// uses anywhere, not by a 6-D side test's rounding.
    static constexpr double kBarely = 1e3;
    /// Relative tolerance of the float path's 6-D sign decisions, derived
    /// from the 3-D one (Num<double>::eps = 1e-10, so this is 1e-13 to the
    /// bit). It must lie between two bounds. Below: the rounding of a side
    /// test u.q - b, with b = u.p_0 itself rounded and |p| <= sqrt(6) scale
    /// on K, is at most 2 gamma_6 |u| |p| <= 2 * 6 * 2^-53 * 2.45 |u| scale
    /// = 3.3e-15 |u| scale (Higham, ch. 3): tol() is 30 times that. Above:
    /// distinct vertices of the contact sets are at least eps * scale apart
    /// (unique_points merges closer ones), so 6-D decisions at that level
    /// would merge distinct support points: tol() is kBarely times finer.
    /// Pinned by test_hull6's force-closure case (the origin 3e-13 and
    /// 3e-14 of the size from a facet).
    static constexpr double kRelTol = Num<double>::eps / kBarely;
    static constexpr double tol() { return kRelTol; }

private:
    // A ridge of a new facet through the new point, keyed by its other four
    // ids, sorted and packed (Key: one word of 16-bit ids, or two of 32):
    // live in this insert() when stamp is the current one, then either
    // paired or waiting in (facet, slot).
    using Key2 = std::pair<std::uint64_t, std::uint64_t>;
    template <class Key>
    struct Slot {
        Key key{};
        unsigned stamp = 0;
        bool paired = false;
        int facet = -1, slot = -1;
    };
    std::vector<int> visible_, stack_, created_;  // scratch of insert(), kept to avoid reallocation
    template <class Key>
    struct Table {
        std::vector<Slot<Key>> slots;
        unsigned stamp = 0;
    };
    Table<std::uint64_t> table1_;
    Table<Key2> table2_;

    // The product's high half folded in: the low bits of k * C alone
    // depend only on the low bits of k (the largest id's).
    static std::size_t hash(std::uint64_t k) {
        const std::uint64_t h = k * 0x9E3779B97F4A7C15ull;
        return static_cast<std::size_t>(h ^ (h >> 32));
    }
    static std::size_t hash(const Key2& k) {
        return static_cast<std::size_t>((k.first * 0x9E3779B97F4A7C15ull) ^ (k.second * 0xC2B2AE3D27D4EB4Full) ^
                                        (k.second >> 29));
    }
    // The key of the ridge of sorted ids a < b < c < d.
    static std::uint64_t key_of(std::uint64_t a, std::uint64_t b, std::uint64_t c, std::uint64_t d, std::uint64_t*) {
        return a << 48 | b << 32 | c << 16 | d;
    }
    static Key2 key_of(std::uint64_t a, std::uint64_t b, std::uint64_t c, std::uint64_t d, Key2*) {
        return {a << 32 | b, c << 32 | d};
    }

    // The cone of new facets from point q over the horizon of `visible`
    // (insert()'s second half): each new facet replaces a visible one next
    // to a facet that stays, and the new facets meet each other across
    // ridges through q, each listed once per side (the hot loop of the
    // float path), which are paired through a hash table in creation
    // order: the first two with a key pair up, then the next two, so that a
    // ridge listed more than twice (a pinched horizon, possible under float
    // tolerances) pairs deterministically and an odd one out is counted.
    // The table keeps its size across calls and marks its live slots with a
    // stamp per call, so no call clears it; the pairing does not depend on
    // its size, layout or key width. Returns the count of unmatched ridges.
    template <class Key>
    std::size_t cone_from(int q, const std::vector<int>& visible, Table<Key>& t) {
        std::vector<int>& created = created_;
        std::size_t ridges = 0;  // new facets, 5 open ridges each
        for (int f : visible)
            for (int g : facets[f].nb) ridges += facets[g].mark != epoch_;
        std::vector<Slot<Key>>& table = t.slots;
        std::size_t cap = std::max<std::size_t>(table.size(), 16);
        while (cap < 10 * ridges) cap <<= 1;
        if (cap != table.size() || ++t.stamp == 0) {
            table.assign(cap, Slot<Key>{});
            t.stamp = 1;
        }
        const unsigned stamp = t.stamp;
        std::size_t unmatched = 0;
        auto open_ridge = [&](const Key& key, int facet, int slot) {
            std::size_t h = hash(key) & (cap - 1);
            while (table[h].stamp == stamp && table[h].key != key) h = (h + 1) & (cap - 1);
            Slot<Key>& sl = table[h];
            if (sl.stamp != stamp || sl.paired) {
                sl.key = key;
                sl.stamp = stamp;
                sl.paired = false;
                sl.facet = facet;
                sl.slot = slot;
                ++unmatched;
                return;
            }
            facets[sl.facet].nb[sl.slot] = facet;
            facets[facet].nb[slot] = sl.facet;
            sl.paired = true;
            --unmatched;
        };
        for (int f : visible) {
            for (int k = 0; k < 6; ++k) {
                const int g = facets[f].nb[k];
                if (facets[g].mark == epoch_) continue;  // interior ridge
                std::array<int, 6> v{};
                int m = 0;
                for (int j = 0; j < 6; ++j) if (j != k) v[m++] = facets[f].v[j];
                v[5] = q;
                const int nf = new_facet(v, f, g);
                Facet& N = facets[nf];
                // N replaces f next to g across the ridge (f without v[k]):
                // (ridge, q) takes the orientation of (ridge, v[k]), and
                // moving v[k] from slot k to the end has parity 5 - k.
                N.orient = static_cast<signed char>((5 - k) % 2 ? -facets[f].orient : facets[f].orient);
                N.nb[5] = g;
                for (int& s : facets[g].nb) if (s == f) s = nf;
                // The ridge without N.v[j] is the five ids, sorted, without
                // that one (still sorted). Each key occurs once per facet, so
                // taking them in sorted order keeps every key's occurrences
                // in creation order, all the pairing depends on.
                std::array<std::uint64_t, 5> sorted{};  // id << 3 | slot
                for (int i = 0; i < 5; ++i) {
                    const std::uint64_t x = (std::uint64_t(static_cast<std::uint32_t>(v[i])) << 3) | std::uint64_t(i);
                    int t = i;
                    for (; t > 0 && sorted[t - 1] > x; --t) sorted[t] = sorted[t - 1];
                    sorted[t] = x;
                }
                std::array<std::uint64_t, 5> id{};
                for (int i = 0; i < 5; ++i) id[i] = sorted[i] >> 3;
                Key* tag = nullptr;
                open_ridge(key_of(id[1], id[2], id[3], id[4], tag), nf, static_cast<int>(sorted[0] & 7));
                open_ridge(key_of(id[0], id[2], id[3], id[4], tag), nf, static_cast<int>(sorted[1] & 7));
                open_ridge(key_of(id[0], id[1], id[3], id[4], tag), nf, static_cast<int>(sorted[2] & 7));
                open_ridge(key_of(id[0], id[1], id[2], id[4], tag), nf, static_cast<int>(sorted[3] & 7));
                open_ridge(key_of(id[0], id[1], id[2], id[3], tag), nf, static_cast<int>(sorted[4] & 7));
                created.push_back(nf);
            }
        }
        return unmatched;
    }
    unsigned epoch_ = 1;
    std::vector<int> free_;
    std::map<std::vector<int>, int> known_;
    // Exact: each facet's normal and offset as intervals, both scaled by
    // the same power of two, and the interior point's box.
    std::vector<std::pair<Box6, Iv>> fbox_;
    Box6 interior_box_{};

    // parent, horizon: the visible facet this one replaces and the facet
    // beyond their common ridge (-1 for the first simplex).
    int new_facet(const std::array<int, 6>& v, int parent = -1, int horizon = -1) {
        int id;
        if (!free_.empty()) { id = free_.back(); free_.pop_back(); }
        else { id = static_cast<int>(facets.size()); facets.emplace_back(); }
        Facet& F = facets[id];
        F.v = v;
        F.nb.fill(-1);
        F.alive = true;
        F.verified = false;
        F.mark = 0;
        F.pending = false;
        ++F.gen;
        if constexpr (!Num<NT>::exact) {
            if (!(lazy && parent >= 0 && pending_plane(id, parent, horizon))) plane_by_qr(id);
            return id;
        }
        double kappa = 1;
        F.u = normal_of(v, kappa);
        const V6<NT>& p0 = points[v[0]].p;
        if constexpr (Num<NT>::exact) {
            // The normal is integral (exact_normal): its bit length gives
            // the power of two that brings it into double range.
            long top = 0;
            for (const auto& x : F.u) top = std::max(top, static_cast<long>(mpz_sizeinbase(mpq_numref(x.mpq()), 2)));
            if (fbox_.size() < facets.size()) fbox_.resize(facets.size());
            Box6& ub = fbox_[id].first;
            for (int k = 0; k < 6; ++k) ub[k] = scaled_interval(F.u[k], top);
            // u . (interior - p0) > 0: u points inwards (never 0: the
            // interior point is strictly inside).
            const Box6 p0b = box_of(p0);
            const int inward = filtered_sign([&] { return dot(ub, interior_box_) - dot(ub, p0b); },
                                             [&] { return CGAL::sign(dot(F.u, sub(interior, p0))); });
            if (inward > 0) {
                for (auto& x : F.u) x = -x;
                for (auto& x : ub) x = -x;
            }
            F.b = dot(F.u, p0);
            fbox_[id].second = scaled_interval(F.b, top);
        }
        return id;
    }

    // Float: the side of q that the QR plane would give with its tolerance
    // times `factor`, when the pending plane already decides it, else 2.
    // The QR normal's error is of the order of the pending one's estimate
    // (both follow the simplex's shape), so its tolerance is taken as at
    // most 64 times that estimate; the two planes differ by at most about
    // 2 err |q - p_0| <= 10 err scale on K.
    int pending_side(const Facet& F, const V6<NT>& q, double factor) const {
        if constexpr (Num<NT>::exact) {
            return 2;
        } else {
            const double v = dot(F.u, q) - dot(F.u, points[F.v[0]].p);
            const double band = scale * (factor * std::max(tol(), 64 * F.err) + 10 * F.err);
            return v > band ? 1 : (v < -band ? -1 : 2);
        }
    }

    // Float: the facet's unit normal by QR of its edges, outward.
    void plane_by_qr(int id) {
        Facet& F = facets[id];
        double kappa = 1;
        F.u = normal_of(F.v, kappa);
        const V6<NT>& p0 = points[F.v[0]].p;
        if (dot(F.u, sub(interior, p0)) > NT(0))
            for (auto& x : F.u) x = -x;
        F.b = dot(F.u, p0);
        F.pending = false;
        // The float normal of a thin simplex is only as good as eps times its
        // condition number; deciding sides finer than that error makes
        // visibility inconsistent, and a point then joins a horizon ridge
        // whose affine hull it lies in, creating a zero-volume simplex whose
        // normal is noise (and a polytope that is no longer convex). Points
        // within the error count as on the plane, which never creates one.
        F.err = kNormalErr * kappa;
        F.tol = unorm(F) * scale * std::max(tol(), F.err);
    }

    // Float, lazy: a provisional plane for facet id = (ridge v[0..4], new
    // point v[5]) from the two finalized unit normals u_f (parent, which
    // sees v[5]) and u_g (horizon, which does not) at that ridge. Both are
    // orthogonal to the ridge, so the new normal is the combination of them
    // orthogonal to d = v[5] - v[0]: (-u_g.d) u_f + (u_f.d) u_g, which has
    // nonnegative weights (no cancellation) when visibility was decided
    // right. Its error: the parents' errors in the ridge's directions, which
    // turning the normal to stay orthogonal to d amplifies by at most
    // 1 + |d| / h for the height h >= max(|u_f.d|, |u_g.d|) of the new point
    // over the ridge, and the rounding of the weights. The offset is then
    // lowered by a margin well above that error so that the distance key
    // is a lower bound of the QR one, the order the iteration relies on.
    // A pending parent passes its own estimate on, so estimates grow along
    // chains of pending facets until one exceeds kLazyMaxErr (the new point
    // near the ridge's affine hull, or a long chain): then false, use the QR.
    bool pending_plane(int id, int parent, int horizon) {
        const Facet& P = facets[parent];
        const Facet& G = facets[horizon];
        const V6<NT>& p0 = points[facets[id].v[0]].p;
        const V6<NT> d = sub(points[facets[id].v[5]].p, p0);
        const double a = dot(P.u, d), c = dot(G.u, d);
        V6<NT> w;
        for (int j = 0; j < 6; ++j) w[j] = -c * P.u[j] + a * G.u[j];
        const double wn = std::sqrt(dot(w, w)), dn = std::sqrt(dot(d, d));
        const double h = std::max(std::fabs(a), std::fabs(c));
        if (!(wn > 0) || !(h > 0)) return false;
        const double err = (std::max(P.err, G.err) + kNormalErr) * (std::fabs(a) + std::fabs(c)) / wn * (1 + dn / h);
        if (!(err <= kLazyMaxErr)) return false;
        Facet& F = facets[id];
        for (int j = 0; j < 6; ++j) F.u[j] = w[j] / wn;
        if (dot(F.u, sub(interior, p0)) > 0) return false;  // inward: visibility was marginal here
        // |x| <= sqrt(6) scale on K; 8 times the estimate covers the QR
        // normal's own error as well (it is of the same order).
        F.b = dot(F.u, p0) - 8 * err * 2.5 * scale;
        F.err = err;
        F.tol = 0;
        F.pending = true;
        return true;
    }

    /// Float: error of a unit normal per unit of condition number. Householder
    /// QR of the 6x5 edge matrix is backward stable with a perturbation of
    /// at most gamma~_{mn} = c m n u relative (Higham, Thm 19.4; m n = 30,
    /// u = 2^-53); the null vector then turns by at most that times the
    /// condition number (first order). With c = 1 that is 30 u = 15 * 2^-52:
    /// 16 * 2^-52. It is an estimate (c is a small constant), which is why every
    /// use of it carries a further margin (kBarely, pending_side's 64).
    static constexpr double kNormalErr = 16 * std::numeric_limits<double>::epsilon();
    /// Float, lazy: largest normal error estimate accepted for a pending plane.
    /// The estimate grows about tenfold per generation of pending facets, so
    /// this sets how long a chain runs before a QR resets it. 1e-8 keeps
    /// pending_side's band below 1e-6 of K's size (most side tests it meets
    /// are far clear of that) and the key's lowering below 2e-7. Against
    /// 1e-10, float instructions per quality fell 3-5 % on Monte Carlo designs
    /// and 4-8 % on the designs late in an optimisation, where the hulls are
    /// largest (benchmarks/instructions.py, --store for the latter). A scan
    /// by hand (benchmarks/README) found larger limits no better: at 1e-4 the
    /// bands are wide enough that side tests finalize most facets anyway.
    static constexpr double kLazyMaxErr = 1e-8;

    V6<NT> normal_of(const std::array<int, 6>& v, double& kappa) const {
        const V6<NT>& p0 = points[v[0]].p;
        V6<NT> u;
        if constexpr (Num<NT>::exact) {
            u = exact_normal({&points[v[0]].p, &points[v[1]].p, &points[v[2]].p, &points[v[3]].p, &points[v[4]].p,
                              &points[v[5]].p});
        } else {
            std::array<std::array<double, 6>, 5> e;
            for (int i = 0; i < 5; ++i)
                for (int j = 0; j < 6; ++j) e[i][j] = points[v[i + 1]].p[j] - p0[j];
            u = unit_normal(e, kappa);
        }
        return u;
    }
};

/// Outcome of building the first simplex of support points.
enum class Start { Ok, Flat, Empty };

/// Seeds `hull` with 7 affinely independent support points of K: the
/// supports along +-e_i first, then along directions orthogonal to the
/// points found so far. K is flat (no interior, so no force closure) exactly
/// when such a direction v has h(v) = -h(-v).
template <class NT, class Support>
Start start_hull(Hull6<NT>& hull, Support& support, const std::vector<std::vector<V6<NT>>>& sets) {
    for (const auto& s : sets)
        if (s.empty()) return Start::Empty;
    hull.scale = support.scale();
    std::vector<int> chosen;
    auto diffs = [&](const std::vector<int>& ids) {
        Matrix<NT> m(static_cast<int>(ids.size()) - 1, 6);
        for (std::size_t i = 1; i < ids.size(); ++i) {
            const V6<NT> d = sub(hull.points[ids[i]].p, hull.points[ids[0]].p);
            for (int j = 0; j < 6; ++j) m(static_cast<int>(i) - 1, j) = d[j];
        }
        return m;
    };
    auto try_add = [&](SupportPoint<NT> sp) {
        if (hull.holds(sp)) return false;
        const int id = hull.add_point(std::move(sp));
        if (chosen.empty()) { chosen.push_back(id); return true; }
        std::vector<int> ids = chosen;
        ids.push_back(id);
        if (rank(diffs(ids)) == static_cast<int>(chosen.size())) { chosen.push_back(id); return true; }
        hull.forget_last();
        return false;
    };
    for (int i = 0; i < 6 && chosen.size() < 7; ++i)
        for (int sgn : {1, -1}) {
            if (chosen.size() >= 7) break;
            V6<NT> u;
            u.fill(NT(0));
            u[i] = NT(sgn);
            try_add(support(u));
        }
    while (chosen.size() < 7) {
        const auto ns = chosen.size() > 1 ? null_space(diffs(chosen)) : std::vector<std::vector<NT>>{};
        if (ns.empty()) return Start::Flat;  // float path: rank decided with tolerance
        V6<NT> v;
        for (int j = 0; j < 6; ++j) v[j] = ns[0][j];
        const V6<NT>& p0 = hull.points[chosen[0]].p;
        const double vn = std::sqrt(dot(to_double(v), to_double(v)));
        bool added = false;
        for (int sgn : {1, -1}) {
            const V6<NT> d = sgn > 0 ? v : scale_v(v, NT(-1));
            SupportPoint<NT> sp = support(d);
            if (Num<NT>::sign_within(dot(d, sp.p) - dot(d, p0), vn * hull.scale * Hull6<NT>::tol()) > 0) {
                added = try_add(std::move(sp));
                if (added) break;
            }
        }
        if (!added) return Start::Flat;
    }
    std::array<int, 7> ids{};
    std::copy(chosen.begin(), chosen.end(), ids.begin());
    hull.init_simplex(ids);
    return Start::Ok;
}

}  // namespace tgq::detail
