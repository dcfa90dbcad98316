#include "tgq/contact_wrenches.hpp"

#include <cmath>

#include "stages/stages.hpp"
#include "tgq/errors.hpp"
#include "stages/unit_scale.hpp"

namespace tgq::detail {

void require_minkowski(const Grasp& grasp) {
    // A whole hand's wrench set is not a sum of per-contact sets: its
    // contacts share joints and tendons, so no per-contact set exists.
    // A contact naming no finger is left to the per-contact checks, which
    // name its field (these stages take grasps that were never validated).
    for (const Contact& c : grasp.contacts)
        if (grasp.finger_index(c.finger) < 0) return;
    if (!grasp.is_minkowski())
        throw InvalidInput("grasp",
                           "a grasp whose wrench set is a Minkowski sum of per-contact sets (one fingertip contact "
                           "per finger, no parents, no shared tendons); tgq.quality takes its LP route for others",
                           "a whole-hand grasp");
}

template <class NT>
std::vector<V6<NT>> wrenches_of(const Hull3<NT>& object, const Contact& contact, const Cone& cone,
                                const Eigen::Vector3d& contact_point, const Grasp& grasp) {
    const NT lambda = Num<NT>::from(grasp.torque_scale);
    V3<NT> d, n;
    for (int i = 0; i < 3; ++i) {
        d[i] = Num<NT>::from(contact_point(i)) - Num<NT>::from(grasp.torque_origin(i));
        n[i] = Num<NT>::from(cone.normal[i]);
    }
    const bool soft = contact.torsional_friction > 0;
    const NT lg = lambda * Num<NT>::from(contact.torsional_friction);
    std::vector<V6<NT>> w;
    w.reserve(object.vertices.size() * (soft ? 2 : 1));
    for (const auto& f : object.vertices) {
        const V3<NT> m = scale_v(cross(d, f), lambda);
        if (!soft) {
            w.push_back({f[0], f[1], f[2], m[0], m[1], m[2]});
            continue;
        }
        const V3<NT> tau = scale_v(n, lg * dot(f, n));
        w.push_back({f[0], f[1], f[2], m[0] + tau[0], m[1] + tau[1], m[2] + tau[2]});
        w.push_back({f[0], f[1], f[2], m[0] - tau[0], m[1] - tau[1], m[2] - tau[2]});
    }
    return w;
}

template <class NT>
std::vector<ContactSets<NT>> contact_sets(const Grasp& grasp, const StageOptions& options, int only) {
    require_minkowski(grasp);
    const int nf = static_cast<int>(grasp.fingers.size());
    std::vector<FingerKinematics> kin(nf);
    std::vector<Hull3<NT>> tips(nf);
    std::vector<bool> done(nf, false);
    // Float: each finger's 3-D sets are built from its tensions normalised
    // by a power of two and brought back exactly (unit_scale.hpp), so a
    // finger far stronger or weaker than 1 N gets the same sets, scaled.
    std::vector<int> shift(nf, 0);
    std::vector<ContactSets<NT>> out(grasp.contacts.size());
    for (std::size_t c = 0; c < grasp.contacts.size(); ++c) {
        if (only >= 0 && static_cast<int>(c) != only) continue;
        const Contact& contact = grasp.contacts[c];
        const int fi = grasp.finger_index(contact.finger);
        if (fi < 0)
            throw InvalidInput("contacts[" + std::to_string(c) + "].finger", "the name of a finger", "\"" + contact.finger + "\"");
        if (!done[fi]) {
            const std::string field = "fingers[" + std::to_string(fi) + "]";
            if constexpr (Num<NT>::exact) {
                kin[fi] = finger_kinematics(grasp.fingers[fi], field);
                tips[fi] = fingertip_set<NT>(grasp.fingers[fi], kin[fi], field);
            } else {
                // Exact sets are built per finger: there the Jacobian is the
                // rational value of the float kinematics, which a base map
                // reproduces only to rounding.
                int like = -1;
                for (int fj = 0; fj < nf && like < 0; ++fj)
                    if (done[fj] && same_design_but_base(grasp.fingers[fi], grasp.fingers[fj])) like = fj;
                shift[fi] = like < 0 ? unit_scaled_fingertip_set(grasp.fingers[fi], field, kin[fi], tips[fi])
                                     : rebased_fingertip_set(grasp.fingers[fi], field, grasp.fingers[like],
                                                             tips[like], kin[fi], tips[fi]);
            }
            done[fi] = true;
        }
        const Cone cone = friction_cone_of(contact);
        require_resolved(cone, "contacts[" + std::to_string(c) + "].friction", !Num<NT>::exact);
        out[c].finger = fi;
        out[c].fingertip = tips[fi];
        out[c].object = object_set(tips[fi], cone);
        if (options.simplify != 0) out[c].object = simplify_set(out[c].object, options.simplify, options.conservative);
        out[c].wrenches = wrenches_of(out[c].object, contact, cone, kin[fi].fingertip, grasp);
        if constexpr (!Num<NT>::exact) {
            unscale(out[c].fingertip, shift[fi]);
            unscale(out[c].object, shift[fi]);
            for (auto& w : out[c].wrenches)
                for (double& x : w) x = std::ldexp(x, shift[fi]);
            // Torques are lambda d x f: a torque scale or a lever arm near
            // the top of the double range overflows them (exact has no range).
            for (const auto& w : out[c].wrenches)
                for (double x : w)
                    if (!std::isfinite(x))
                        throw NumericalFailure("contacts[" + std::to_string(c) + "]: a contact wrench (torque_scale times the lever arm times the force) is beyond the double range; use certified=True or exact arithmetic");
        }
    }
    return out;
}

template <class NT>
Polytope3 to_public(const Hull3<NT>& h) {
    Polytope3 p;
    p.dimension = h.dimension;
    p.vertices.resize(h.vertices.size(), 3);
    for (std::size_t i = 0; i < h.vertices.size(); ++i)
        for (int k = 0; k < 3; ++k) {
            if constexpr (Num<NT>::exact) {
                p.vertices(i, k) = to_double_correctly_rounded(h.vertices[i][k]);
            } else {
                p.vertices(i, k) = h.vertices[i][k];
            }
        }
    if constexpr (Num<NT>::exact) {
        for (const auto& v : h.vertices) p.exact_vertices.push_back({to_string(v[0]), to_string(v[1]), to_string(v[2])});
    }
    p.faces = h.faces;
    p.normals.resize(h.facets.size(), 3);
    p.offsets.resize(h.facets.size());
    for (std::size_t i = 0; i < h.facets.size(); ++i) {
        long e = 0;
        double nn = 0;
        const auto a = unit_of(h.facets[i].a, e, nn);  // exact normals may leave double range
        for (int k = 0; k < 3; ++k) p.normals(i, k) = a[k];
        p.offsets(i) = to_double_scaled(h.facets[i].b, e) / nn;
    }
    return p;
}

template std::vector<ContactSets<double>> contact_sets(const Grasp&, const StageOptions&, int);
template std::vector<ContactSets<Exact>> contact_sets(const Grasp&, const StageOptions&, int);
template Polytope3 to_public(const Hull3<double>&);
template Polytope3 to_public(const Hull3<Exact>&);

}  // namespace tgq::detail

namespace tgq {

ContactWrenches contact_wrenches(const Grasp& grasp, int contact, Arithmetic arithmetic) {
    if (contact < 0 || contact >= static_cast<int>(grasp.contacts.size()))
        throw InvalidInput("contact", "an index in [0, " + std::to_string(grasp.contacts.size()) + ")", std::to_string(contact));
    ContactWrenches out;
    const int fi = grasp.finger_index(grasp.contacts[contact].finger);
    if (fi >= 0) out.point = finger_kinematics(grasp.fingers[fi], "fingers[" + std::to_string(fi) + "]").fingertip;
    const auto cone = detail::friction_cone_of(grasp.contacts[contact]);
    out.normal = Eigen::Vector3d(cone.normal[0], cone.normal[1], cone.normal[2]);
    auto fill = [&](const auto& sets) {
        const auto& w = sets[contact].wrenches;
        out.wrenches.resize(w.size(), 6);
        for (std::size_t i = 0; i < w.size(); ++i)
            for (int k = 0; k < 6; ++k) {
                using NT = std::decay_t<decltype(w[i][k])>;
                if constexpr (detail::Num<NT>::exact) {
                    out.wrenches(i, k) = detail::to_double_correctly_rounded(w[i][k]);
                } else {
                    out.wrenches(i, k) = w[i][k];
                }
            }
        using NT = std::decay_t<decltype(w[0][0])>;
        if constexpr (detail::Num<NT>::exact) {
            for (const auto& v : w) {
                std::array<std::string, 6> s;
                for (int k = 0; k < 6; ++k) s[k] = detail::to_string(v[k]);
                out.exact_wrenches.push_back(s);
            }
        }
    };
    if (arithmetic == Arithmetic::Exact) fill(detail::contact_sets<detail::Exact>(grasp, {}, contact));
    else fill(detail::contact_sets<double>(grasp, {}, contact));
    return out;
}

}  // namespace tgq
