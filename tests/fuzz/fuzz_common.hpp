// Shared by the libFuzzer targets of the plain-text readers (docs/reliability.md, "Fuzzing").
// The contract checked: a reader either returns or throws std::runtime_error (its documented
// error), PkmSpec::build either returns or throws std::invalid_argument, and a sample solved with
// status ok has finite outputs. Anything else (another exception, std::bad_alloc, a sanitizer
// report, a hang) is a finding: the target aborts and libFuzzer saves the input.
#pragma once

#include <cstdio>
#include <cstdlib>
#include <string>

#include <seapkm/seapkm.hpp>

namespace seapkm_fuzz {

[[noreturn]] inline void finding(const char* what) {
  std::fprintf(stderr, "fuzz finding: %s\n", what);
  std::abort();
}

// Solve one sample; status ok must mean every output is finite.
inline void solve_and_check(const seapkm::PkmModel& model, seapkm::PkmData& data, const seapkm::TaskDerivatives& x) {
  const seapkm::PkmStatus status = seapkm::solve_task_sample(model, data, x);
  if (status != seapkm::PkmStatus::ok) return;
  const int na = model.n_actuators;
  const bool finite = data.u.head(na).allFinite() && data.du.head(na).allFinite() && data.d2u.head(na).allFinite() &&
                      data.tau.head(na).allFinite() && data.qm.head(na).allFinite() &&
                      data.dqm.head(na).allFinite() && data.d2qm.head(na).allFinite() &&
                      data.deflection.head(na).allFinite();
  if (!finite) finding("status ok with a non-finite output");
}

}  // namespace seapkm_fuzz
