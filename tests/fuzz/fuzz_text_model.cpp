// libFuzzer target: the plain-text model reader (seapkm/io/text_format.hpp), the model's
// validation (PkmSpec::build), then the home sample and a small motion solved on what was built.
#include <sstream>
#include <stdexcept>
#include <string>

#include "fuzz_common.hpp"

extern "C" int LLVMFuzzerTestOneInput(const unsigned char* bytes, size_t size) {
  std::istringstream in(std::string(reinterpret_cast<const char*>(bytes), size));
  seapkm::PkmSpec spec;
  try {
    spec = seapkm::read_model_text(in, "fuzz");
  } catch (const std::runtime_error&) {
    return 0;
  }
  try {
    const seapkm::PkmModel model = spec.build();
    seapkm::PkmData data(model);
    seapkm::TaskDerivatives x = seapkm::TaskDerivatives::Zero();
    seapkm_fuzz::solve_and_check(model, data, x);  // home, at rest
    for (int j = 0; j < model.task_dof; ++j) x.row(j) << 1e-3, 1e-2, 1e-1, 1.0, 10.0;
    seapkm_fuzz::solve_and_check(model, data, x);  // a small motion, warm-started
  } catch (const std::invalid_argument&) {
    return 0;
  }
  return 0;
}
