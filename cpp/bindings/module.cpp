// tgq._core: the private extension module. Each concept binds itself in its
// own bind_<concept>.cpp; the errors come first so every later binding can
// throw them.
#include <pybind11/pybind11.h>

namespace py = pybind11;

void bind_errors(py::module_& m);
void bind_grasp(py::module_& m);
void bind_polytope(py::module_& m);
void bind_kinematics(py::module_& m);
void bind_fingertip_force_set(py::module_& m);
void bind_friction_cone(py::module_& m);
void bind_object_force_set(py::module_& m);
void bind_contact_wrenches(py::module_& m);
void bind_grasp_wrench_set(py::module_& m);
void bind_quality(py::module_& m);
void bind_simplify(py::module_& m);
void bind_batch(py::module_& m);

PYBIND11_MODULE(_core, m) {
    m.doc() = "tgq C++ core (private: use the tgq package)";
    bind_errors(m);
    bind_grasp(m);
    bind_polytope(m);
    bind_kinematics(m);
    bind_fingertip_force_set(m);
    bind_friction_cone(m);
    bind_object_force_set(m);
    bind_contact_wrenches(m);
    bind_grasp_wrench_set(m);
    bind_quality(m);
    bind_simplify(m);
    bind_batch(m);
}
