#include <pybind11/eigen.h>
#include <pybind11/pybind11.h>

#include "tgq/kinematics.hpp"

namespace py = pybind11;

void bind_kinematics(py::module_& m) {
    py::class_<tgq::FingerKinematics>(m, "FingerKinematics")
        .def_readonly("fingertip", &tgq::FingerKinematics::fingertip)
        .def_readonly("joint_jacobian", &tgq::FingerKinematics::joint_jacobian)
        .def_readonly("jacobian", &tgq::FingerKinematics::jacobian)
        .def_readonly("moment_arms", &tgq::FingerKinematics::moment_arms);
    m.def("finger_kinematics", [](const tgq::Finger& f) { return tgq::finger_kinematics(f, "finger"); }, py::arg("finger"));
}
