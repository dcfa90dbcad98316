#include "geometry/hand_support.hpp"

#include <algorithm>
#include <cmath>

#include "stages/stages.hpp"

namespace tgq::detail {

namespace {

// Each finger's balance rows: its independent joint coordinates, the rows of
// C^T when it has a coupling.
struct RowMap {
    std::vector<int> offset;  // per finger: its first row
    int rows = 0;
};

RowMap rows_of(const Grasp& g) {
    RowMap m;
    for (const Finger& f : g.fingers) {
        m.offset.push_back(m.rows);
        m.rows += f.coupling.size() > 0 ? static_cast<int>(f.coupling.cols()) : f.joints();
    }
    return m;
}

// v mapped by finger f's C^T (or as it is), as NT: the joint torques of f.
template <class NT>
std::vector<NT> to_coordinates(const Finger& f, const std::vector<NT>& v) {
    if (f.coupling.size() == 0) return v;
    std::vector<NT> out(static_cast<std::size_t>(f.coupling.cols()), NT(0));
    for (Eigen::Index k = 0; k < f.coupling.cols(); ++k)
        for (int q = 0; q < f.joints(); ++q) out[k] += Num<NT>::from(f.coupling(q, k)) * v[q];
    return out;
}

// The generators of contact c: wrenches and joint loads (columns of A).
template <class NT>
void add_generators(const Grasp& g, const HandKinematics& kin, const RowMap& rows, int c, HandProgram<NT>& p,
                    std::vector<std::vector<NT>>& columns) {
    const Contact& contact = g.contacts[c];
    const Cone cone = friction_cone_of(contact);
    const NT lambda = Num<NT>::from(g.torque_scale);
    V3<NT> d, n;
    for (int i = 0; i < 3; ++i) {
        d[i] = Num<NT>::from(kin.points[c](i)) - Num<NT>::from(g.torque_origin(i));
        n[i] = Num<NT>::from(cone.normal[i]);
    }
    const bool soft = contact.torsional_friction > 0;
    const NT lg = lambda * Num<NT>::from(contact.torsional_friction);
    for (const auto& edge : cone.edges) {
        V3<NT> e;
        for (int i = 0; i < 3; ++i) e[i] = Num<NT>::from(edge[i]);
        std::vector<NT> load(static_cast<std::size_t>(rows.rows), NT(0));
        for (std::size_t f = 0; f < g.fingers.size(); ++f) {
            const Finger& finger = g.fingers[f];
            std::vector<NT> torques(static_cast<std::size_t>(finger.joints()), NT(0));
            bool any = false;
            for (int q = 0; q < finger.joints(); ++q)
                for (int i = 0; i < 3; ++i) {
                    const double jq = kin.jacobians[c](i, kin.joint_offset[f] + q);
                    if (jq == 0) continue;
                    torques[q] += Num<NT>::from(jq) * e[i];
                    any = true;
                }
            if (!any) continue;
            const std::vector<NT> coords = to_coordinates(finger, torques);
            for (std::size_t k = 0; k < coords.size(); ++k) load[rows.offset[f] + k] = coords[k];
        }
        const V3<NT> m = scale_v(cross(d, e), lambda);
        const int copies = soft ? 2 : 1;
        for (int s = 0; s < copies; ++s) {
            V6<NT> w{e[0], e[1], e[2], m[0], m[1], m[2]};
            if (soft) {
                const V3<NT> tau = scale_v(n, lg * dot(e, n));
                for (int i = 0; i < 3; ++i) w[3 + i] = s == 0 ? NT(m[i] + tau[i]) : NT(m[i] - tau[i]);
            }
            p.wrench.push_back(w);
            columns.push_back(load);
        }
    }
}

// The tendons' columns: -C^T R at each finger they cross, private tendons
// finger by finger, then the shared ones.
template <class NT>
void add_tendons(const Grasp& g, const RowMap& rows, const ProgramBox& box, HandProgram<NT>& p,
                 std::vector<std::vector<NT>>& columns) {
    auto add = [&](double lo, double hi, const std::vector<std::pair<int, Eigen::VectorXd>>& arms) {
        std::vector<NT> col(static_cast<std::size_t>(rows.rows), NT(0));
        for (const auto& [f, r] : arms) {
            std::vector<NT> v;
            for (Eigen::Index q = 0; q < r.size(); ++q) v.push_back(Num<NT>::from(-r(q)));
            const std::vector<NT> coords = to_coordinates(g.fingers[f], v);
            for (std::size_t k = 0; k < coords.size(); ++k) col[rows.offset[f] + k] = coords[k];
        }
        columns.push_back(col);
        p.lo.push_back(box.recession ? NT(0) : Num<NT>::from(lo));
        p.hi.push_back(box.recession ? NT(0) : Num<NT>::from(hi));
        p.bounded_above.push_back(1);
        p.tscale = std::max(p.tscale, hi);
        ++p.tendons;
    };
    for (std::size_t f = 0; f < g.fingers.size(); ++f) {
        const Finger& finger = g.fingers[f];
        if (finger.moment_arms.rows() != finger.joints()) continue;  // none of its own
        for (int j = 0; j < finger.tendons(); ++j)
            add(finger.min_tensions.size() ? finger.min_tensions(j) : 0.0, finger.max_tensions(j),
                {{static_cast<int>(f), finger.moment_arms.col(j)}});
    }
    for (const Tendon& t : g.tendons) {
        std::vector<std::pair<int, Eigen::VectorXd>> arms;
        for (std::size_t f = 0; f < g.fingers.size(); ++f) {
            const auto it = g.fingers[f].shared_moment_arms.find(t.name);
            if (it != g.fingers[f].shared_moment_arms.end()) arms.emplace_back(static_cast<int>(f), it->second);
        }
        add(t.min_tension, t.max_tension, arms);
    }
}

}  // namespace

template <class NT>
HandProgram<NT> hand_program(const Grasp& g, const HandKinematics& kin, const ProgramBox& box) {
    HandProgram<NT> p;
    p.tscale = 0;
    const RowMap rows = rows_of(g);
    std::vector<std::vector<NT>> columns;
    for (int c = 0; c < static_cast<int>(g.contacts.size()); ++c) add_generators(g, kin, rows, c, p, columns);
    p.generators = static_cast<int>(columns.size());
    p.lo.assign(p.generators, NT(0));
    p.hi.assign(p.generators, NT(0));
    p.bounded_above.assign(p.generators, 0);
    add_tendons(g, rows, box, p, columns);
    p.joint_rows = rows.rows;
    const bool wrench_rows = box.box || box.recession;
    const int nrows = rows.rows + (wrench_rows ? 6 : 0);
    const int ncols = static_cast<int>(columns.size()) + (wrench_rows ? 6 : 0);
    p.a = Matrix<NT>(nrows, ncols);
    for (int j = 0; j < static_cast<int>(columns.size()); ++j)
        for (int i = 0; i < rows.rows; ++i) p.a(i, j) = columns[j][i];
    if (wrench_rows) {
        // sum_g alpha_g w_g - w = 0, w in the box (or fixed).
        for (int k = 0; k < 6; ++k) {
            for (int j = 0; j < p.generators; ++j) p.a(rows.rows + k, j) = p.wrench[j][k];
            p.a(rows.rows + k, static_cast<int>(columns.size()) + k) = NT(-1);
            const NT lo = box.recession ? Num<NT>::from(box.fixed[k]) : Num<NT>::from(-box.half);
            const NT hi = box.recession ? Num<NT>::from(box.fixed[k]) : Num<NT>::from(box.half);
            p.lo.push_back(lo);
            p.hi.push_back(hi);
            p.bounded_above.push_back(1);
        }
        p.tscale = std::max(p.tscale, box.recession ? 1.0 : box.half);
    }
    if (!(p.tscale > 0)) p.tscale = 1;
    p.a_scale = max_magnitude(p.a);
    return p;
}

template <class NT>
struct HandSupport<NT>::Levels {
    HandSupport& s;
    int count() const { return 7; }
    const std::vector<NT>& level(int k) { return s.costs_[k]; }
};

template <class NT>
HandSupport<NT>::HandSupport(const Grasp& grasp, const HandKinematics& kin, const ProgramBox& box)
    : p_(hand_program<NT>(grasp, kin, box)) {
    lp_ = std::make_unique<BoundedLP<NT>>(p_.a, p_.lo, p_.hi, p_.tscale, p_.a_scale, p_.bounded_above,
                                          Pricing::Largest);
    // Level 0 is the query's; levels 1-6 the tie-breaks towards the
    // lexicographically largest wrench.
    costs_.assign(7, std::vector<NT>(static_cast<std::size_t>(lp_->variables()), NT(0)));
    for (int k = 1; k < 7; ++k)
        for (int g = 0; g < p_.generators; ++g) costs_[k][g] = p_.wrench[g][k - 1];
    if (!lp_->feasible()) return;
    double s = 0;
    for (int i = 0; i < 6; ++i)
        for (int sgn : {1, -1}) {
            V6<NT> u;
            u.fill(NT(0));
            u[i] = NT(sgn);
            try {
                s = std::max(s, std::fabs(Num<NT>::to_double((*this)(u).p[i])));
            } catch (const UnboundedSupport&) {
                // An axis along which the set is unbounded gives no scale; the
                // iteration meets that direction again and handles it.
            }
        }
    scale_ = s > 0 ? s : 1.0;
}

template <class NT>
SupportPoint<NT> HandSupport<NT>::operator()(const V6<NT>& u) {
    ++queries_;
    for (int g = 0; g < p_.generators; ++g) costs_[0][g] = dot(u, p_.wrench[g]);
    Levels levels{*this};
    const bool bounded = lp_->maximise(levels);
    const NT* x = lp_->values();
    if (!bounded) {
        const auto& r = lp_->ray();
        V6<double> ray{};
        double norm = 0;
        for (int k = 0; k < 6; ++k) {
            NT sum(0);
            for (int g = 0; g < p_.generators; ++g)
                if (r[g] != NT(0)) sum += r[g] * p_.wrench[g][k];
            ray[k] = Num<NT>::to_double(sum);
            norm += ray[k] * ray[k];
        }
        norm = std::sqrt(norm);
        for (double& v : ray) v = norm > 0 ? v / norm : 0.0;
        throw UnboundedSupport{ray};
    }
    SupportPoint<NT> out;
    out.p.fill(NT(0));
    for (int g = 0; g < p_.generators; ++g)
        if (x[g] != NT(0)) out.p = add(out.p, scale_v(p_.wrench[g], x[g]));
    out.parts = lp_->basis();
    std::sort(out.parts.begin(), out.parts.end());
    out.parts.push_back(-1);
    const auto& upper = lp_->at_upper();
    for (int j = 0; j < lp_->variables(); ++j)
        if (upper[j] && std::find(lp_->basis().begin(), lp_->basis().end(), j) == lp_->basis().end()) out.parts.push_back(j);
    return out;
}

template <class NT>
bool recession_spans(const Grasp& grasp, const HandKinematics& kin) {
    for (int k = 0; k < 7; ++k) {
        ProgramBox box;
        box.recession = true;
        for (int i = 0; i < 6; ++i) box.fixed[i] = k < 6 ? (i == k ? 1.0 : 0.0) : -1.0;
        const HandProgram<NT> p = hand_program<NT>(grasp, kin, box);
        const BoundedLP<NT> lp(p.a, p.lo, p.hi, p.tscale, p.a_scale, p.bounded_above, Pricing::Largest);
        if (!lp.feasible()) return false;
    }
    return true;
}

template struct HandProgram<double>;
template struct HandProgram<Exact>;
template HandProgram<double> hand_program(const Grasp&, const HandKinematics&, const ProgramBox&);
template HandProgram<Exact> hand_program(const Grasp&, const HandKinematics&, const ProgramBox&);
template class HandSupport<double>;
template class HandSupport<Exact>;
template bool recession_spans<double>(const Grasp&, const HandKinematics&);
template bool recession_spans<Exact>(const Grasp&, const HandKinematics&);

}  // namespace tgq::detail
