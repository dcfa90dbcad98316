// The whole-hand support program (private): h_W(u) for any tgq-grasp/2
// grasp as one linear program per direction, over every contact's friction
// pyramid and every tendon's tension at once.
//
//   max u . sum_g alpha_g w_g   over alpha >= 0, t in [t_min, t_max],
//   subject to, at every independent joint coordinate of the hand,
//   sum_g alpha_g (C^T J_c^T e_g)_i = sum_j (C^T R)_ij t_j.
//
// Generators g: each pyramid edge e of each contact c, with wrench
// w = [e; lambda (d_c x e)]; at a soft contact each edge twice, with
// +-lambda gamma (n . e) n added to the torque. The soft contact's set
// {(f, s) : f in the pyramid, |s| <= gamma n . f} is exactly the cone of
// those doubled generators: s = gamma (n . f) theta with theta in [-1, 1]
// splits every edge's weight into (1 + theta)/2 and (1 - theta)/2. Torsion
// loads no joint, so both copies load the joints as the edge does.
//
// Consecutive queries share the simplex basis (BoundedLP keeps it), so a
// query from a neighbouring facet's normal needs few pivots. Ties are broken
// lexicographically towards the largest wrench (levels u, e_1, ..., e_6), so
// every support point is a vertex of W, as the Minkowski route's are.
#pragma once

#include <memory>
#include <vector>

#include "geometry/bounded_lp.hpp"
#include "geometry/hull6.hpp"
#include "tgq/grasp.hpp"
#include "tgq/kinematics.hpp"

namespace tgq::detail {

/// Thrown by HandSupport when the program is unbounded along u: W has the
/// recession direction `ray` (u . ray > 0).
struct UnboundedSupport {
    V6<double> ray;
};

/// The data of the program: the balance rows over generators and tendons.
template <class NT>
struct HandProgram {
    int generators = 0;              ///< alpha columns first
    int tendons = 0;                 ///< then one column per tendon (private ones finger by finger, then shared)
    int joint_rows = 0;              ///< independent joint coordinates of the hand
    std::vector<V6<NT>> wrench;      ///< per generator
    Matrix<NT> a;                    ///< rows: joints, then (with a box) the 6 wrench coordinates
    std::vector<NT> lo, hi;          ///< per column
    std::vector<char> bounded_above; ///< per column
    double tscale = 1, a_scale = 0;
};

/// How the program's bounds are set.
struct ProgramBox {
    bool box = false;   ///< add w_i in [-half, half] with rows sum alpha w - w = 0
    double half = 0;    ///< a power of two (exact in both arithmetics)
    /// Recession test: tendons fixed at 0 and w fixed at `fixed` (a point of
    /// the recession cone C of W is then exactly a feasible solution).
    bool recession = false;
    V6<double> fixed{};
};

template <class NT>
HandProgram<NT> hand_program(const Grasp& grasp, const HandKinematics& kin, const ProgramBox& box = {});

/// h_W(u) with its support point, for the expanding iteration.
template <class NT>
class HandSupport {
public:
    HandSupport(const Grasp& grasp, const HandKinematics& kin, const ProgramBox& box = {});
    /// False when no tensions in their bounds balance any contact forces: W is empty.
    bool feasible() const { return lp_->feasible(); }
    /// Upper bound of |coordinate| over W (the largest of the 12 axis
    /// supports, found on construction). Throws UnboundedSupport.
    double scale() const { return scale_; }
    std::size_t queries() const { return queries_; }
    int pivots() const { return lp_->pivots(); }
    /// Lexicographic support point; `parts` is the basis (its basic
    /// variables, then -1, then the nonbasic ones at an upper bound), which
    /// determines the point. Throws UnboundedSupport where h_W(u) = +inf.
    SupportPoint<NT> operator()(const V6<NT>& u);

private:
    struct Levels;
    HandProgram<NT> p_;
    std::unique_ptr<BoundedLP<NT>> lp_;
    std::vector<std::vector<NT>> costs_;
    double scale_ = 1;
    std::size_t queries_ = 0;
};

/// True when the recession cone of W is all of wrench space: it holds
/// e_1, ..., e_6 and -(e_1 + ... + e_6), whose positive hull is R^6. Each is
/// one feasibility program (phase 1 of the recession test program).
template <class NT>
bool recession_spans(const Grasp& grasp, const HandKinematics& kin);

}  // namespace tgq::detail
