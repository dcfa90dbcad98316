#include "tgq/fingertip_force_set.hpp"

#include <algorithm>
#include <array>
#include <numeric>
#include <sstream>

#include "linalg.hpp"
#include "stages.hpp"
#include "tgq/errors.hpp"

namespace tgq::detail {
namespace {

// Upper bound on candidate basic solutions; beyond it the enumeration would
// take minutes, and the user should hear that instead of waiting.
constexpr double kMaxCandidates = 5e7;

double choose(int n, int k) {
    double r = 1;
    for (int i = 1; i <= k; ++i) r = r * (n - k + i) / i;
    return r;
}

}  // namespace

template <class NT>
Hull3<NT> fingertip_set(const Finger& finger, const FingerKinematics& kin, const std::string& field) {
    // The set is the image under f = (J J^T)^-1 J R T of the tension polytope
    // P = {T in [lo, hi] : N^T R T = 0}, N spanning null(J): those are exactly
    // the tensions whose joint torques a fingertip force can balance. Every
    // vertex of P is a basic solution (r free tensions, the rest at a bound),
    // so enumerating bases finds them all, for any null-space dimension.
    const int n = finger.joints();
    const int l = finger.tendons();
    const bool coupled = finger.coupling.size() > 0;
    const int k = coupled ? static_cast<int>(finger.coupling.cols()) : n;

    Matrix<NT> jac(3, k), arms(k, l);
    for (int i = 0; i < 3; ++i)
        for (int j = 0; j < k; ++j) {
            if (!coupled) { jac(i, j) = Num<NT>::from(kin.joint_jacobian(i, j)); continue; }
            NT s(0);
            for (int q = 0; q < n; ++q) s += Num<NT>::from(kin.joint_jacobian(i, q)) * Num<NT>::from(finger.coupling(q, j));
            jac(i, j) = s;
        }
    for (int i = 0; i < k; ++i)
        for (int j = 0; j < l; ++j) {
            if (!coupled) { arms(i, j) = Num<NT>::from(finger.moment_arms(i, j)); continue; }
            NT s(0);
            for (int q = 0; q < n; ++q) s += Num<NT>::from(finger.coupling(q, i)) * Num<NT>::from(finger.moment_arms(q, j));
            arms(i, j) = s;
        }
    std::vector<NT> lo(l), hi(l);
    double tscale = 0;
    for (int j = 0; j < l; ++j) {
        lo[j] = Num<NT>::from(finger.min_tensions.size() ? finger.min_tensions(j) : 0.0);
        hi[j] = Num<NT>::from(finger.max_tensions(j));
        tscale = std::max(tscale, finger.max_tensions(j));
    }
    if (tscale == 0) tscale = 1;

    // Constraint rows A = N^T R, reduced to independent rows.
    const auto null = null_space(jac);
    Matrix<NT> a(static_cast<int>(null.size()), l);
    for (int r = 0; r < a.rows; ++r)
        for (int j = 0; j < l; ++j) {
            NT s(0);
            for (int q = 0; q < k; ++q) s += null[r][q] * arms(q, j);
            a(r, j) = s;
        }
    const int rank_a = a.rows ? static_cast<int>(rref(a).size()) : 0;
    const double a_scale = max_magnitude(a);
    if constexpr (!Num<NT>::exact) {
        // Rounding residue of entries that are zero in exact arithmetic
        // (e.g. a tendon that does not cross the null-space joints) must not
        // act as a pivot: it would turn noise into a spurious vertex.
        for (auto& x : a.a)
            if (Num<NT>::sign(x, a_scale) == 0) x = NT(0);
    }

    const double work = choose(l, rank_a) * std::ldexp(1.0, l - rank_a);
    if (work > kMaxCandidates) {
        std::ostringstream got;
        got << l << " tendons with " << rank_a << " independent balance constraints ("
            << work << " candidate vertices)";
        throw InvalidInput(field + ".moment_arms", "a routing whose tension polytope has at most 5e7 candidate vertices", got.str());
    }

    // G = (J J^T)^-1 J R maps tensions to fingertip forces.
    Matrix<NT> jjt(3, 3);
    for (int i = 0; i < 3; ++i)
        for (int j = 0; j < 3; ++j) {
            NT s(0);
            for (int q = 0; q < k; ++q) s += jac(i, q) * jac(j, q);
            jjt(i, j) = s;
        }
    Matrix<NT> g(3, l);
    for (int j = 0; j < l; ++j) {
        std::vector<NT> b(3);
        for (int i = 0; i < 3; ++i) {
            NT s(0);
            for (int q = 0; q < k; ++q) s += jac(i, q) * arms(q, j);
            b[i] = s;
        }
        if (!solve(jjt, b)) throw DegenerateInput(field + ".posture", "the fingertip Jacobian is singular at the posture");
        for (int i = 0; i < 3; ++i) g(i, j) = b[i];
    }
    // Degenerate vertices of P are reached from many bases (on the 2N
    // baseline 320 basic solutions are 43 distinct tensions). Exact: the
    // feasible T are deduplicated before each is mapped to its force G T,
    // a rational product; float: mapping is cheaper than sorting, and
    // unique_points merges the forces anyway.
    std::vector<NT> tensions;  // row-major, l per tension
    std::vector<int> subset(rank_a);
    for (int i = 0; i < rank_a; ++i) subset[i] = i;
    while (true) {
        std::vector<bool> in_s(l, false);
        for (int s : subset) in_s[s] = true;
        std::vector<int> rest;
        for (int j = 0; j < l; ++j) if (!in_s[j]) rest.push_back(j);
        // T_S = -A_S^-1 A_rest T_rest, one column of A_rest at a time.
        Matrix<NT> as(rank_a, rank_a);
        for (int i = 0; i < rank_a; ++i)
            for (int c = 0; c < rank_a; ++c) as(i, c) = a(i, subset[c]);
        std::vector<std::vector<NT>> coef(rest.size());
        bool singular = false;
        for (std::size_t c = 0; c < rest.size() && !singular; ++c) {
            std::vector<NT> b(rank_a);
            for (int i = 0; i < rank_a; ++i) b[i] = -a(i, rest[c]);
            singular = !solve(as, b, a_scale);
            coef[c] = std::move(b);
        }
        if (!singular) {
            // The free tensions' bound patterns, depth first: partial[d] is
            // the sum of the first d columns' terms, shared by the 2^(r-d)
            // patterns below it, so each pattern costs about two additions
            // per row instead of r multiply-adds (same summation order).
            const std::size_t r = rest.size();
            std::vector<std::array<std::vector<NT>, 2>> term(r);  // term[c][up][i] = coef[c][i] * bound
            for (std::size_t c = 0; c < r; ++c)
                for (int up = 0; up < 2; ++up) {
                    const NT& bound = up ? hi[rest[c]] : lo[rest[c]];
                    term[c][up].resize(rank_a);
                    for (int i = 0; i < rank_a; ++i) term[c][up][i] = coef[c][i] * bound;
                }
            std::vector<std::vector<NT>> partial(r + 1, std::vector<NT>(rank_a, NT(0)));
            std::vector<int> up(r, -1);
            std::vector<NT> t(l);
            for (std::size_t d = 0;;) {
                if (d == r) {
                    bool feasible = true;
                    for (int i = 0; i < rank_a && feasible; ++i) {
                        const NT& s = partial[r][i];
                        t[subset[i]] = s;
                        feasible = Num<NT>::compare(s, lo[subset[i]], tscale) >= 0 &&
                                   Num<NT>::compare(hi[subset[i]], s, tscale) >= 0;
                    }
                    if (feasible) tensions.insert(tensions.end(), t.begin(), t.end());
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
    const MatVec<NT> force_of(g);
    std::vector<V3<NT>> forces(rows.size());
    for (std::size_t r = 0; r < rows.size(); ++r) force_of(&tensions[rows[r] * l], forces[r].data());
    return hull3(forces);
}

template Hull3<double> fingertip_set(const Finger&, const FingerKinematics&, const std::string&);
template Hull3<Exact> fingertip_set(const Finger&, const FingerKinematics&, const std::string&);

}  // namespace tgq::detail

namespace tgq {

Polytope3 fingertip_force_set(const Grasp& grasp, int finger, Arithmetic arithmetic) {
    if (finger < 0 || finger >= static_cast<int>(grasp.fingers.size()))
        throw InvalidInput("finger", "an index in [0, " + std::to_string(grasp.fingers.size()) + ")", std::to_string(finger));
    const std::string field = "fingers[" + std::to_string(finger) + "]";
    const Finger& f = grasp.fingers[finger];
    const FingerKinematics kin = finger_kinematics(f, field);
    if (arithmetic == Arithmetic::Exact) return detail::to_public(detail::fingertip_set<detail::Exact>(f, kin, field));
    return detail::to_public(detail::fingertip_set<double>(f, kin, field));
}

}  // namespace tgq
