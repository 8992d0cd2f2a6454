// A 1 kHz feed-forward loop over a platform trajectory: per tick the SEA motor force tau from the
// task coordinates and their derivatives, with seapkm's control-loop call.
//
//   control_loop MODEL.yaml SAMPLES.txt [--every K] [--realtime]
//
// MODEL.yaml is a model file (docs/formats.md), read by the library itself with the checks and
// error messages of the Python package, e.g. examples/models/recupera_torso.yaml. SAMPLES.txt is
// a stream of task samples (seapkm/io/text_format.hpp) written from a trajectory file:
//   python examples/cpp/export_text.py examples/models/recupera_torso.yaml \
//          examples/trajectories/torso_rehab.yaml out/   # out/samples.txt at 1 kHz
// Prints "t tau_1 .. tau_n" every K ticks (default 100) and a summary line. --realtime sleeps to
// each 1 ms tick as a real loop would; without it the ticks run back to back.
#include <algorithm>
#include <chrono>
#include <optional>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <thread>

#include <seapkm/seapkm.hpp>

int main(int argc, char** argv) {
  if (argc < 3) {
    std::fprintf(stderr, "usage: %s MODEL.yaml SAMPLES.txt [--every K] [--realtime]\n", argv[0]);
    return 2;
  }
  int every = 100;
  bool realtime = false;
  for (int a = 3; a < argc; ++a) {
    if (!std::strcmp(argv[a], "--every") && a + 1 < argc)
      every = std::max(1, std::atoi(argv[++a]));
    else if (!std::strcmp(argv[a], "--realtime"))
      realtime = true;
    else {
      std::fprintf(stderr, "unknown argument %s\n", argv[a]);
      return 2;
    }
  }

  // before the loop: everything that allocates (model, data, reading the files)
  seapkm::TaskSamples samples;
  std::optional<seapkm::ModelFile> file;
  try {
    file.emplace(seapkm::read_model_yaml(argv[1]));  // validates the model and its topology
    samples = seapkm::read_task_samples_text(argv[2]);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "error: %s\n", e.what());  // names the file and the field
    return 1;
  }
  const seapkm::PkmModel& model = file->model;  // shared by all threads of a controller
  if (samples.task_dof != model.task_dof) {
    std::fprintf(stderr, "error: %s has %d task coordinates per sample, the model %d\n", argv[2], samples.task_dof,
                 model.task_dof);
    return 1;
  }
  seapkm::PkmData data(model);  // one per thread
  const seapkm::PkmOptions options;

  using Clock = std::chrono::steady_clock;
  const auto period = std::chrono::microseconds(1000);
  auto next = Clock::now();
  double worst_us = 0.0, total_us = 0.0;
  std::printf("# t");
  for (int i_a = 0; i_a < model.n_actuators; ++i_a) std::printf(" tau_%d", i_a + 1);
  std::printf("\n");
  for (size_t i = 0; i < samples.x.size(); ++i) {
    // one tick: no allocation, no locks, no I/O inside solve_task_sample
    const auto t0 = Clock::now();
    const seapkm::PkmStatus status = seapkm::solve_task_sample(model, data, samples.x[i], options);
    const double us = std::chrono::duration<double, std::micro>(Clock::now() - t0).count();
    worst_us = std::max(worst_us, us);
    total_us += us;
    if (status != seapkm::PkmStatus::ok) {
      std::fprintf(stderr, "tick %zu (t = %g s): %s (limb %d)\n", i, samples.t[i], seapkm::to_string(status),
                   data.failed_limb);
      return 1;
    }
    if (i % every == 0) {
      std::printf("%.6f", samples.t[i]);
      for (int i_a = 0; i_a < model.n_actuators; ++i_a) std::printf(" %.12e", data.tau[i_a]);
      std::printf("\n");
    }
    if (realtime) {
      next += period;
      std::this_thread::sleep_until(next);
    }
  }
  std::printf("# ticks %zu failures 0 mean_us %.2f worst_us %.2f\n", samples.x.size(),
              total_us / double(std::max<size_t>(1, samples.x.size())), worst_us);
  return 0;
}
