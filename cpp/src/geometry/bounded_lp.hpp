// The project's linear program (private): see BoundedLP.
#pragma once

#include <algorithm>
#include <cmath>
#include <limits>
#include <vector>

#include "geometry/linalg.hpp"
#include "geometry/number.hpp"
#include "tgq/errors.hpp"

namespace tgq::detail {

// The project's linear program (private): a bounded-variable simplex on a
// dense tableau, for the fingertip force sets' support queries and the
// whole-hand support program.
//
// max c.x over {x in [lo, hi] : A x = 0} has a box (some variables bounded
// below only) and r equality rows (one row for the paper's 4-joint fingers),
// so its tableau is r x (columns + r) and a pivot costs O(r columns). A
// program with variables unbounded above can be unbounded: maximise() then
// returns false with the ray the objective grows along. Objectives are
// lexicographic: maximise c0, then c1 among the maximisers of c0, then c2.
// With three independent force directions the optimum's image G T is one
// point, a vertex of the force set, so every support point is a vertex and
// exactly tied directions (the sets' big planar faces) still give vertices.
// The lexicographic order is the simplex over the ordered field R(e) with
// cost c0 + e c1 + e^2 c2, so a reduced cost's sign is that of its first
// nonzero level and Bland's rule still terminates. The basis is kept between
// queries: neighbouring facet normals start from a nearly optimal basis.
// The same code runs on doubles (tolerances relative to each sum's terms)
// and on rationals (exact signs).
//
// Pricing: Bland's rule (the first improving variable) by default; the
// fingertip stage keeps it, its sets are pinned bit for bit. Largest takes
// the variable of largest first-level reduced cost, which needs far fewer
// pivots on programs of a hundred columns, and falls back to Bland's rule
// after a run of degenerate pivots, so it cannot cycle.
enum class Pricing { Bland, Largest };

template <class NT>
class BoundedLP {
public:
    /// `a`: r x l rows of A x = 0; `lo`, `hi`: the l bounds; `bounded_above`
    /// (empty: all): which hi apply. `tscale`, `a_scale`: sizes of x and of
    /// A's entries, for the float tolerances.
    BoundedLP(const Matrix<NT>& a, const std::vector<NT>& lo, const std::vector<NT>& hi, double tscale, double a_scale,
              const std::vector<char>& bounded_above = {}, Pricing pricing = Pricing::Bland)
        : r_(a.rows), l_(a.cols), nv_(a.cols + a.rows), tscale_(tscale), a_scale_(std::max(1.0, a_scale)),
          pricing_(pricing) {
        // Phase 1: every tension at its lower bound, and one artificial
        // s_i >= 0 per row absorbing the residual: A T + D s = 0 with
        // D = diag(-sign(A lo)), so s = |A lo| is a feasible basis.
        tab_.assign(static_cast<std::size_t>(r_) * nv_, NT(0));
        lo_ = lo;
        hi_ = hi;
        lo_.resize(nv_, NT(0));
        hi_.resize(nv_, NT(0));
        has_hi_.assign(nv_, 1);
        for (int j = 0; j < static_cast<int>(bounded_above.size()) && j < l_; ++j) has_hi_[j] = bounded_above[j];
        upper_.assign(nv_, 0);
        basic_.resize(r_);
        row_of_.assign(nv_, -1);
        x_.assign(nv_, NT(0));
        for (int j = 0; j < l_; ++j) x_[j] = lo_[j];
        for (int i = 0; i < r_; ++i) {
            NT rho(0);
            for (int j = 0; j < l_; ++j) rho += a(i, j) * lo_[j];
            const bool neg = rho > NT(0);  // D_ii = -sign(rho): row i of D^-1 [A | D] = D_ii A_i | e_i
            for (int j = 0; j < l_; ++j) at(i, j) = neg ? NT(-a(i, j)) : a(i, j);
            at(i, l_ + i) = NT(1);
            basic_[i] = l_ + i;
            row_of_[l_ + i] = i;
            has_hi_[l_ + i] = 0;
        }
        update_basics();
        if constexpr (!Num<NT>::exact) m0_ = tab_;
        refresh_row_sizes();
        if (r_ == 0) { feasible_ = true; return; }
        std::vector<std::vector<NT>> phase1(1, std::vector<NT>(nv_, NT(0)));
        for (int i = 0; i < r_; ++i) phase1[0][l_ + i] = NT(-1);
        Given given{phase1};
        if (!run(given)) throw NumericalFailure("linear program: phase 1 unbounded (internal error)");
        NT infeasibility(0);
        for (int i = 0; i < r_; ++i) infeasibility += x_[l_ + i];
        feasible_ = Num<NT>::sign(infeasibility, tscale_ * a_scale_) <= 0;
        // From now on the artificials are fixed at zero: a basic one can
        // only leave the basis by a degenerate pivot, never move.
        for (int i = 0; i < r_; ++i) {
            has_hi_[l_ + i] = 1;
            hi_[l_ + i] = NT(0);
            if (row_of_[l_ + i] < 0) { upper_[l_ + i] = 0; x_[l_ + i] = NT(0); }
        }
        update_basics();
        if constexpr (!Num<NT>::exact) refactor();
    }

    bool feasible() const { return feasible_; }
    int variables() const { return nv_; }
    int rows() const { return r_; }
    /// The variables of the last optimum (the first l are the program's).
    const NT* tensions() const { return x_.data(); }
    const NT* values() const { return x_.data(); }

    /// Lexicographic maximum of levels.level(0), level(1), ... (each nv
    /// entries, artificials at 0; a level is asked for only when the ones
    /// before it tie, so a lazy source never forms most tie-breakers).
    /// False when the program is unbounded: ray() then holds a direction of
    /// the feasible set along which the objective grows, and values() the
    /// basic solution it starts from.
    template <class Levels>
    bool maximise(Levels& levels) {
        const bool bounded = run(levels);
        if constexpr (!Num<NT>::exact)
            if (drifted()) refactor();  // the point's tensions, and the next query's start
        return bounded;
    }

    /// After an unbounded maximise(): the ray, nv entries (0 on the
    /// artificials), A ray = 0 and ray >= 0 on every variable at its lower
    /// bound with no upper one.
    const std::vector<NT>& ray() const { return ray_; }

    /// The basic variable of every row and which nonbasic variables sit at
    /// their upper bound: with the program's data, all a basis needs.
    const std::vector<int>& basis() const { return basic_; }
    const std::vector<char>& at_upper() const { return upper_; }

    /// Pivots and bound flips so far (all queries).
    int pivots() const { return pivots_; }
    /// Float: the smallest pivot so far, over the largest entry of its row.
    double smallest_pivot() const { return smallest_pivot_; }

private:
    struct Given {  // levels held in full
        std::vector<std::vector<NT>>& c;
        int count() const { return static_cast<int>(c.size()); }
        const std::vector<NT>& level(int k) { return c[k]; }
    };

    NT& at(int i, int j) { return tab_[static_cast<std::size_t>(i) * nv_ + j]; }
    const NT& at(int i, int j) const { return tab_[static_cast<std::size_t>(i) * nv_ + j]; }
    bool fixed(int j) const { return has_hi_[j] && !(lo_[j] < hi_[j]); }

    // Float: whether the current point misses the balance rows by more than
    // 1e-13 of the tensions' and rows' scales: far above the rounding of one
    // pivot's update (so sets that do not drift keep their bits), far below
    // the 3-D stages' eps = 1e-10.
    bool drifted() const {
        double worst = 0;
        for (int i = 0; i < r_; ++i) {
            double s = 0;
            for (int j = 0; j < nv_; ++j) s += m0_[static_cast<std::size_t>(i) * nv_ + j] * x_[j];
            worst = std::max(worst, std::fabs(s));
        }
        return worst > 1e-13 * tscale_ * a_scale_;
    }

    // Float: the tableau afresh, B^-1 [A | D] from the initial one and the
    // current basis, by elimination with partial pivoting; done after phase
    // 1 and after each query whose point drifted(). Updated pivot by pivot
    // only, over the few hundred pivots of a set's queries, the rounding
    // drifts: a random finger's support points missed the balance rows by
    // 2.6e-8 of the tension scale, and its set was 2e-8 of its size off the
    // exact one; refactored, 2e-15 and 1.4e-15. A basis singular to rounding
    // keeps the updated tableau.
    void refactor() {
        if (r_ == 0) return;
        std::vector<double>& b = scratch_b_;
        std::vector<double>& x = scratch_x_;
        b.resize(static_cast<std::size_t>(r_) * r_);
        x = m0_;
        for (int i = 0; i < r_; ++i)
            for (int k = 0; k < r_; ++k) b[i * r_ + k] = m0_[static_cast<std::size_t>(i) * nv_ + basic_[k]];
        for (int c = 0; c < r_; ++c) {
            int p = c;
            for (int i = c + 1; i < r_; ++i)
                if (std::fabs(b[i * r_ + c]) > std::fabs(b[p * r_ + c])) p = i;
            if (!(std::fabs(b[p * r_ + c]) > 0)) return;
            if (p != c) {
                for (int k = 0; k < r_; ++k) std::swap(b[c * r_ + k], b[p * r_ + k]);
                for (int j = 0; j < nv_; ++j) std::swap(x[static_cast<std::size_t>(c) * nv_ + j], x[static_cast<std::size_t>(p) * nv_ + j]);
            }
            for (int i = 0; i < r_; ++i) {
                if (i == c || b[i * r_ + c] == 0) continue;
                const double f = b[i * r_ + c] / b[c * r_ + c];
                for (int k = c; k < r_; ++k) b[i * r_ + k] -= f * b[c * r_ + k];
                for (int j = 0; j < nv_; ++j) x[static_cast<std::size_t>(i) * nv_ + j] -= f * x[static_cast<std::size_t>(c) * nv_ + j];
            }
        }
        for (int i = 0; i < r_; ++i) {
            const double d = b[i * r_ + i];
            for (int j = 0; j < nv_; ++j) x[static_cast<std::size_t>(i) * nv_ + j] /= d;
        }
        // Row k of B^-1 [A | D] belongs to basic_[k]; the elimination above
        // kept B's column order, so row k is already basic_[k]'s.
        for (int i = 0; i < r_; ++i)
            for (int k = 0; k < r_; ++k) x[static_cast<std::size_t>(i) * nv_ + basic_[k]] = i == k ? 1.0 : 0.0;
        tab_.swap(x);
        update_basics();
        refresh_row_sizes();
    }

    // Largest pricing, float: each row's largest entry. An entry within eps
    // of it is zero to the ratio test, so it must be zero to the reduced
    // costs too: else a column whose only "improvement" is such an entry
    // (rounding left by earlier pivots) enters, no row bounds it, and a
    // bounded program looks unbounded.
    void refresh_row_sizes() {
        if constexpr (!Num<NT>::exact) {
            if (pricing_ != Pricing::Largest) return;
            row_size_.assign(r_, 0.0);
            for (int i = 0; i < r_; ++i)
                for (int j = 0; j < nv_; ++j) row_size_[i] = std::max(row_size_[i], std::fabs(at(i, j)));
        }
    }
    bool negligible(int i, int j) const {
        if constexpr (Num<NT>::exact) return false;
        else return pricing_ == Pricing::Largest && std::fabs(at(i, j)) <= Num<NT>::eps * row_size_[i];
    }

    // x_B = -B^-1 N x_N, from the nonbasic values (no drift on doubles).
    void update_basics() {
        for (int i = 0; i < r_; ++i) {
            NT s(0);
            for (int j = 0; j < nv_; ++j)
                if (row_of_[j] < 0 && x_[j] != NT(0) && at(i, j) != NT(0)) s -= at(i, j) * x_[j];
            x_[basic_[i]] = s;
        }
    }

    // Sign of the reduced cost of nonbasic j at level c: c_j - sum_i c_B(i) tab(i, j).
    int reduced_sign(const std::vector<NT>& c, int j) const {
        NT d = c[j];
        double terms = 0;  // float: the tolerance is relative to the terms summed
        if constexpr (!Num<NT>::exact) terms = std::fabs(c[j]);
        for (int i = 0; i < r_; ++i) {
            const NT& cb = c[basic_[i]];
            if (cb == NT(0) || at(i, j) == NT(0) || negligible(i, j)) continue;
            const NT t = cb * at(i, j);
            if constexpr (!Num<NT>::exact) terms += Num<NT>::magnitude(t);
            d -= t;
        }
        if constexpr (Num<NT>::exact) return CGAL::sign(d);
        else return Num<NT>::sign(d, terms);
    }

    // Entering variable: the first (Bland) nonbasic, non-fixed variable
    // whose lexicographic reduced cost improves the objective in the
    // direction it can move; with Largest pricing (and not `bland`), among
    // those improving at the first level, the one improving it fastest.
    template <class Levels>
    int entering(Levels& levels, bool bland, int& dir) {
        int q = -1;
        double best = 0;
        for (int j = 0; j < nv_; ++j) {
            if (row_of_[j] >= 0 || fixed(j)) continue;
            if (pricing_ == Pricing::Largest && !bland) {
                const double d = reduced_value(levels.level(0), j);
                const double gain = upper_[j] ? -d : d;
                if (gain > best && (upper_[j] ? -1 : 1) * reduced_sign(levels.level(0), j) > 0) {
                    best = gain;
                    q = j;
                    dir = upper_[j] ? -1 : 1;
                }
                continue;
            }
            int s = 0;
            for (int k = 0; k < levels.count() && s == 0; ++k) s = reduced_sign(levels.level(k), j);
            if (s > 0 && !upper_[j]) { dir = 1; return j; }
            if (s < 0 && upper_[j]) { dir = -1; return j; }
        }
        // Nothing improves at the first level: the later levels' ties, by Bland.
        if (q >= 0 || pricing_ != Pricing::Largest || bland) return q;
        tie_ = true;
        return entering(levels, true, dir);
    }

    // Float value of a reduced cost (its sign is reduced_sign's to decide).
    double reduced_value(const std::vector<NT>& c, int j) const {
        NT d = c[j];
        for (int i = 0; i < r_; ++i)
            if (c[basic_[i]] != NT(0) && at(i, j) != NT(0) && !negligible(i, j)) d -= c[basic_[i]] * at(i, j);
        return Num<NT>::to_double(d);
    }

    template <class Levels>
    bool run(Levels& levels) {
        const int cap = 200 * (nv_ + 10);
        int degenerate = 0;  // consecutive pivots that did not move
        int ties = 0;        // Largest: pivots chosen by the tie-break levels alone
        for (int iter = 0;; ++iter) {
            if (iter > cap) throw NumericalFailure("linear program: the simplex did not converge");
            int dir = 0;
            tie_ = false;
            const int q = entering(levels, degenerate > 2 * nv_, dir);
            // Float: where the first level's reduced costs are zero only to
            // rounding, the tie-break levels can cycle through bases of one
            // optimal face without a degenerate pivot (the paper's 2N fingers
            // have antagonist tendons of opposite moment arms). The point is
            // then optimal for the first level already; only the choice of
            // vertex among its ties is given up.
            if (tie_ && pricing_ == Pricing::Largest && !Num<NT>::exact && ++ties > 2 * nv_ + 20) return true;
            if (q < 0) return true;
            ++pivots_;
            // Ratio test: the entering variable moves by dir * theta; basic
            // i changes by -tab(i, q) dir theta. Ties go to the smallest
            // variable index (Bland), the entering one's own bound flip included.
            int leave = -1;  // row; -1: bound flip of q
            bool leave_up = false;
            double leave_rel = 1;  // float: |pivot| over its row's largest entry
            NT theta(0);
            bool bounded = false;
            if (has_hi_[q]) { theta = hi_[q] - lo_[q]; bounded = true; }
            for (int i = 0; i < r_; ++i) {
                const NT& t = at(i, q);
                if (t == NT(0)) continue;
                double row_rel = 1;
                if constexpr (!Num<NT>::exact) {
                    double rs = 0;
                    for (int j = 0; j < nv_; ++j) rs = std::max(rs, std::fabs(at(i, j)));
                    if (Num<NT>::sign(t, rs) == 0) continue;
                    row_rel = std::fabs(t) / rs;
                }
                const int b = basic_[i];
                const bool up = (t < NT(0)) == (dir > 0);  // basic b increases
                if (up && !has_hi_[b]) continue;
                NT th = up ? NT((hi_[b] - x_[b]) / (t < NT(0) ? NT(-t) : t)) : NT((x_[b] - lo_[b]) / (t < NT(0) ? NT(-t) : t));
                if constexpr (!Num<NT>::exact) th = std::max(th, 0.0);
                const int cur = leave < 0 ? q : basic_[leave];
                if (!bounded || th < theta || (th == theta && b < cur && (bounded))) {
                    theta = th;
                    leave = i;
                    leave_up = up;
                    leave_rel = row_rel;
                    bounded = true;
                }
            }
            if (!bounded) {
                ray_.assign(nv_, NT(0));
                ray_[q] = NT(dir);
                for (int i = 0; i < r_; ++i) ray_[basic_[i]] = NT(-dir) * at(i, q);
                return false;
            }
            degenerate = theta == NT(0) ? degenerate + 1 : 0;
            if (leave < 0) {
                upper_[q] = dir > 0;
                x_[q] = dir > 0 ? hi_[q] : lo_[q];
                update_basics();
                continue;
            }
            // Pivot: q enters at row `leave`, its basic variable leaves at the bound it reached.
            smallest_pivot_ = std::min(smallest_pivot_, leave_rel);
            const int b = basic_[leave];
            const NT piv = at(leave, q);
            for (int j = 0; j < nv_; ++j)
                if (at(leave, j) != NT(0)) at(leave, j) /= piv;
            for (int i = 0; i < r_; ++i) {
                if (i == leave || at(i, q) == NT(0)) continue;
                const NT f = at(i, q);
                for (int j = 0; j < nv_; ++j)
                    if (at(leave, j) != NT(0)) at(i, j) -= f * at(leave, j);
                at(i, q) = NT(0);
            }
            basic_[leave] = q;
            row_of_[q] = leave;
            row_of_[b] = -1;
            upper_[b] = leave_up;
            x_[b] = leave_up ? hi_[b] : lo_[b];
            upper_[q] = 0;
            update_basics();
            refresh_row_sizes();
        }
    }

    int r_, l_, nv_;
    double tscale_, a_scale_;
    Pricing pricing_;
    std::vector<NT> ray_;
    std::vector<NT> tab_;       // r x nv: B^-1 [A | D]
    std::vector<NT> m0_;        // float: the initial tableau [A | D] (rows signed as in phase 1)
    std::vector<double> scratch_b_, scratch_x_;
    std::vector<double> row_size_;  // Largest, float: refresh_row_sizes()  // refactor()'s, kept to avoid reallocation
    std::vector<int> basic_;    // row -> variable
    std::vector<int> row_of_;   // variable -> row, -1 when nonbasic
    std::vector<char> upper_;   // nonbasic at its upper bound
    std::vector<NT> lo_, hi_;
    std::vector<char> has_hi_;  // artificials have none in phase 1
    std::vector<NT> x_;
    bool feasible_ = false;
    int pivots_ = 0;
    double smallest_pivot_ = 1;
    bool tie_ = false;  // the last entering variable came from the tie-break levels
};

}  // namespace tgq::detail
