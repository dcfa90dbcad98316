#include "tgq/friction_cone.hpp"

#include <cmath>

#include "stages/stages.hpp"
#include "tgq/errors.hpp"

namespace tgq::detail {

Cone friction_cone_of(const Contact& c) {
    const Eigen::Vector3d n = c.normal.normalized();
    Eigen::Vector3d ref = c.has_cone_reference ? c.cone_reference : Eigen::Vector3d::UnitX();
    Eigen::Vector3d t = ref - ref.dot(n) * n;
    // "Parallel" is decided relative to |ref|, so scaled references agree.
    if (!c.has_cone_reference && t.norm() <= 1e-12 * ref.norm()) {
        ref = Eigen::Vector3d::UnitY();
        t = ref - ref.dot(n) * n;
    }
    t.normalize();
    const Eigen::Vector3d b = n.cross(t);
    Cone cone;
    cone.normal = {n(0), n(1), n(2)};
    const double pi = std::acos(-1.0);
    for (int j = 0; j < c.cone_edges; ++j) {
        const double th = 2.0 * pi * j / c.cone_edges;
        const Eigen::Vector3d e = n + c.friction * (std::cos(th) * t + std::sin(th) * b);
        cone.edges.push_back({e(0), e(1), e(2)});
    }
    return cone;
}

}  // namespace tgq::detail

namespace tgq {

Eigen::MatrixX3d friction_cone(const Grasp& grasp, int contact) {
    if (contact < 0 || contact >= static_cast<int>(grasp.contacts.size()))
        throw InvalidInput("contact", "an index in [0, " + std::to_string(grasp.contacts.size()) + ")", std::to_string(contact));
    const detail::Cone cone = detail::friction_cone_of(grasp.contacts[contact]);
    Eigen::MatrixX3d e(cone.edges.size(), 3);
    for (std::size_t j = 0; j < cone.edges.size(); ++j)
        for (int i = 0; i < 3; ++i) e(j, i) = cone.edges[j][i];
    return e;
}

}  // namespace tgq
