// libFuzzer target: the plain-text task-sample reader (seapkm/io/text_format.hpp); the samples
// read are then solved (at most 16) on every model of SEAPKM_FUZZ_MODELS (a folder of model text
// files, written by tests/fuzz/make_seeds.py) with the same number of task coordinates.
#include <dirent.h>

#include <cstdlib>
#include <memory>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

#include "fuzz_common.hpp"

namespace {

std::vector<std::unique_ptr<seapkm::PkmModel>>& models() {
  static std::vector<std::unique_ptr<seapkm::PkmModel>> m;
  return m;
}

}  // namespace

extern "C" int LLVMFuzzerInitialize(int*, char***) {
  const char* dir = std::getenv("SEAPKM_FUZZ_MODELS");
  if (!dir) return 0;
  DIR* d = opendir(dir);
  if (!d) seapkm_fuzz::finding("SEAPKM_FUZZ_MODELS: cannot open the folder");
  while (const dirent* e = readdir(d)) {
    const std::string name = e->d_name;
    if (name.size() < 4 || name.compare(name.size() - 4, 4, ".txt") != 0) continue;
    models().push_back(std::make_unique<seapkm::PkmModel>(seapkm::read_model_text(std::string(dir) + "/" + name).build()));
  }
  closedir(d);
  std::fprintf(stderr, "fuzz_text_samples: %zu models from %s\n", models().size(), dir);
  return 0;
}

extern "C" int LLVMFuzzerTestOneInput(const unsigned char* bytes, size_t size) {
  std::istringstream in(std::string(reinterpret_cast<const char*>(bytes), size));
  seapkm::TaskSamples s;
  try {
    s = seapkm::read_task_samples_text(in, "fuzz");
  } catch (const std::runtime_error&) {
    return 0;
  }
  if (s.t.size() != s.x.size() || s.task_dof < 1 || s.task_dof > 6) seapkm_fuzz::finding("inconsistent TaskSamples");
  for (const auto& model : models()) {
    if (model->task_dof != s.task_dof) continue;
    seapkm::PkmData data(*model);
    for (size_t i = 0; i < s.x.size() && i < 16; ++i) seapkm_fuzz::solve_and_check(*model, data, s.x[i]);
  }
  return 0;
}
