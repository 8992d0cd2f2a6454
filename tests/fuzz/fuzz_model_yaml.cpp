// libFuzzer target: the C++ model file reader (seapkm/io/model_yaml.hpp, parse_model_yaml), then
// the home sample and a small motion solved on the model it built. Its documented error is
// seapkm::ModelError (a std::invalid_argument, one line); anything else is a finding. yaml-cpp
// itself comes prebuilt and is not instrumented: the coverage is that of seapkm's reader.
#include <string>

#include <seapkm/io/model_yaml.hpp>

#include "fuzz_common.hpp"

extern "C" int LLVMFuzzerTestOneInput(const unsigned char* bytes, size_t size) {
  seapkm::TaskDerivatives x = seapkm::TaskDerivatives::Zero();
  try {
    const seapkm::ModelFile f = seapkm::parse_model_yaml(std::string(reinterpret_cast<const char*>(bytes), size), "fuzz");
    seapkm::PkmData data(f.model);
    seapkm_fuzz::solve_and_check(f.model, data, x);
    for (int j = 0; j < f.model.task_dof; ++j) x.row(j) << 1e-3, 1e-2, 1e-1, 1.0, 10.0;
    seapkm_fuzz::solve_and_check(f.model, data, x);
  } catch (const seapkm::ModelError& e) {
    const std::string msg = e.what();
    if (msg.empty() || msg.find('\n') != std::string::npos) seapkm_fuzz::finding("ModelError message not one line");
  }
  return 0;
}
