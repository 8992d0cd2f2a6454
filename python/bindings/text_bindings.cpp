// The C++ plain-text readers (seapkm/io/text_format.hpp) from Python, private: for the tests and
// the fuzz harness of the text format (tests/fuzz, docs/reliability.md). A reader's error is a
// RuntimeError (std::runtime_error naming the token), a model's validation error a ValueError.
#include <nanobind/nanobind.h>
#include <nanobind/stl/string.h>

#include <sstream>
#include <string>

#include "common.hpp"
#include "seapkm/io/text_format.hpp"

namespace nb = nanobind;
using namespace seapkm;

void bind_text(nb::module_& m) {
  m.def("_read_model_text", [](nb::bytes text, const std::string& name) {
    std::istringstream in(std::string(text.c_str(), text.size()));
    return read_model_text(in, name).build();
  }, nb::arg("text"), nb::arg("name") = "<text>",
     "PkmModel from the text of a model file (version 1 or 2).");

  m.def("_read_task_samples_text", [](nb::bytes text, const std::string& name) {
    std::istringstream in(std::string(text.c_str(), text.size()));
    const TaskSamples s = read_task_samples_text(in, name);
    const size_t N = s.t.size(), D = size_t(s.task_dof);
    seapkm_py::OutArray t = seapkm_py::new_array({N});
    seapkm_py::OutArray x = seapkm_py::new_array({N, 5, D});
    for (size_t i = 0; i < N; ++i) {
      t.data()[i] = s.t[i];
      for (size_t k = 0; k < 5; ++k)
        for (size_t j = 0; j < D; ++j) x.data()[(i * 5 + k) * D + j] = s.x[i](long(j), long(k));
    }
    return nb::make_tuple(t, x);
  }, nb::arg("text"), nb::arg("name") = "<text>",
     "(t (N,), x (N, 5, D)) from the text of a task-sample file.");
}
