// The compiled core of the seapkm Python package (private; re-exported by seapkm/__init__.py).
#include <nanobind/nanobind.h>

namespace nb = nanobind;

void bind_chain(nb::module_& m);
void bind_pkm(nb::module_& m);
void bind_sim(nb::module_& m);
void bind_csv(nb::module_& m);
void bind_text(nb::module_& m);  // text_bindings.cpp (fuzzing, tests)

NB_MODULE(_core, m) {
  m.doc() = "seapkm compiled core";
  bind_chain(m);
  bind_pkm(m);
  bind_sim(m);
  bind_csv(m);
  bind_text(m);
}
