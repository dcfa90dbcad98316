#include <pybind11/eigen.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include "tgq/kinematics.hpp"

namespace py = pybind11;

void bind_kinematics(py::module_& m) {
    py::class_<tgq::FingerKinematics>(m, "FingerKinematics")
        .def_readonly("fingertip", &tgq::FingerKinematics::fingertip)
        .def_readonly("joint_jacobian", &tgq::FingerKinematics::joint_jacobian)
        .def_readonly("jacobian", &tgq::FingerKinematics::jacobian)
        .def_readonly("moment_arms", &tgq::FingerKinematics::moment_arms);
    m.def("finger_kinematics", [](const tgq::Finger& f) { return tgq::finger_kinematics(f, "finger"); }, py::arg("finger"));
    py::class_<tgq::HandKinematics>(m, "HandKinematics")
        .def_readonly("joints", &tgq::HandKinematics::joints)
        .def_readonly("joint_offset", &tgq::HandKinematics::joint_offset)
        .def_readonly("points", &tgq::HandKinematics::points)
        .def_readonly("jacobians", &tgq::HandKinematics::jacobians);
    m.def(
        "hand_kinematics",
        [](const tgq::Grasp& g) {
            tgq::validate(g);
            return tgq::hand_kinematics(g);
        },
        py::arg("grasp"));
}
