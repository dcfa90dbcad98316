// DesignTemplate and quality_many. The parameter matrix is read in place
// (a C-contiguous float64 copy only if it is not one already) and the GIL is
// released for the whole batch; results come back as numpy arrays.
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include "arithmetic.hpp"
#include "tgq/batch.hpp"
#include "tgq/errors.hpp"

namespace py = pybind11;

namespace {

std::vector<std::vector<tgq::SlotTarget>> to_slots(const py::sequence& slots) {
    std::vector<std::vector<tgq::SlotTarget>> out;
    for (std::size_t k = 0; k < slots.size(); ++k) {
        const std::string field = "slots[" + std::to_string(k) + "]";
        py::object slot = slots[k];
        if (!py::isinstance<py::sequence>(slot) || py::isinstance<py::str>(slot))
            throw tgq::InvalidInput(field, "a list of (path, coefficient) pairs", py::repr(slot).cast<std::string>());
        std::vector<tgq::SlotTarget> targets;
        for (py::handle t : slot.cast<py::sequence>()) {
            py::sequence pair;
            if (py::isinstance<py::sequence>(t) && !py::isinstance<py::str>(t)) pair = t.cast<py::sequence>();
            if (pair.size() != 2 || !py::isinstance<py::str>(pair[0]) ||
                !(py::isinstance<py::float_>(pair[1]) || py::isinstance<py::int_>(pair[1])) ||
                py::isinstance<py::bool_>(pair[1]))
                throw tgq::InvalidInput(field, "a list of (path, coefficient) pairs", py::repr(t).cast<std::string>());
            targets.push_back({pair[0].cast<std::string>(), pair[1].cast<double>()});
        }
        out.push_back(std::move(targets));
    }
    return out;
}

}  // namespace

void bind_batch(py::module_& m) {
    py::class_<tgq::DesignTemplate>(m, "DesignTemplate")
        .def(py::init([](const tgq::Grasp& g, const py::sequence& slots) { return tgq::DesignTemplate(g, to_slots(slots)); }),
             py::arg("grasp"), py::arg("slots"))
        .def_property_readonly("parameters", &tgq::DesignTemplate::parameters)
        .def_property_readonly("grasp", &tgq::DesignTemplate::grasp)
        .def("instantiate",
             [](const tgq::DesignTemplate& t, const std::vector<double>& p) {
                 if (static_cast<int>(p.size()) != t.parameters())
                     throw tgq::InvalidInput("parameters", std::to_string(t.parameters()) + " numbers (one per slot)",
                                             std::to_string(p.size()) + " numbers");
                 return t.instantiate(p.data());
             },
             py::arg("parameters"));
    m.def("quality_many",
          [](const tgq::DesignTemplate& t, py::array parameters, tgq::Arithmetic arithmetic, bool certified,
             int simplify, bool conservative, bool certify_on_failure, int threads, int max_iterations) {
              if (parameters.ndim() != 2)
                  throw tgq::InvalidInput("parameters", "a 2-D array (rows x " + std::to_string(t.parameters()) + ")",
                                          "an array with " + std::to_string(parameters.ndim()) + " dimensions");
              auto p = py::array_t<double, py::array::c_style | py::array::forcecast>::ensure(parameters);
              if (!p) throw tgq::InvalidInput("parameters", "an array of numbers", "a non-numeric array");
              tgq::BatchOptions o;
              o.quality.arithmetic = arithmetic;
              o.quality.certified = certified;
              o.quality.simplify = simplify;
              o.quality.conservative = conservative;
              o.quality.max_iterations = max_iterations;
              o.certify_on_failure = certify_on_failure;
              o.threads = threads;
              const int rows = static_cast<int>(p.shape(0)), cols = static_cast<int>(p.shape(1));
              tgq::BatchResult r;
              {
                  py::gil_scoped_release release;
                  r = tgq::quality_many(t, p.data(), rows, cols, o);
              }
              py::array_t<double> value(rows), seconds(rows);
              py::array_t<bool> fc(rows), cert(rows);
              py::array_t<int8_t> status(rows);
              py::list message;
              for (int i = 0; i < rows; ++i) {
                  value.mutable_at(i) = r.value[i];
                  seconds.mutable_at(i) = r.seconds[i];
                  fc.mutable_at(i) = r.force_closure[i] != 0;
                  cert.mutable_at(i) = r.certified[i] != 0;
                  status.mutable_at(i) = static_cast<int8_t>(r.status[i]);
                  message.append(r.message[i]);
              }
              py::dict d;
              d["value"] = value;
              d["force_closure"] = fc;
              d["status"] = status;
              d["message"] = message;
              d["seconds"] = seconds;
              d["certified"] = cert;
              return d;
          },
          py::arg("template"), py::arg("parameters"), py::arg("arithmetic") = "float", py::arg("certified") = false,
          py::arg("simplify") = 0, py::arg("conservative") = false, py::arg("certify_on_failure") = false,
          py::arg("threads") = 0, py::arg("max_iterations") = 200000);
}
