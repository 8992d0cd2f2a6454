// Time per sample of seapkm's control-loop calls on a model and trajectory in the text format
// (seapkm/io/text_format.hpp), single thread, after warm-up:
//   seapkm_u     u only (solve_task_sample_u)
//   seapkm_full  u, du, d2u, theta.., q_m, tau (solve_task_sample)
//   finite_difference_full  u by solve_task_sample_u, du and d2u by 5-point central differences in
//                time of u along the trajectory (each sample's u is reused by its neighbours, so one
//                u per sample), then the same SEA outputs
// A pass solves every sample of the trajectory in order (IK warm-started from the previous tick,
// as in a control loop) and times blocks of 64 consecutive samples; the reported figure is the
// median over all blocks of all passes of the mean time per sample in a block (robust against the
// scheduler preempting the process on a shared machine). Prints one JSON object on stdout.
//
//   seapkm_bench MODEL.txt SAMPLES.txt [--min-seconds S] [--dump OUT.bin]
// --dump writes u, du, d2u, tau (N x 4 n_a doubles, native byte order) of the full route.
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <string>
#include <vector>

#include "seapkm/seapkm.hpp"

using namespace seapkm;
using Clock = std::chrono::steady_clock;

namespace {

double median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  const size_t n = v.size();
  return n % 2 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
}

// One warm-up pass, then passes until min_seconds have elapsed (at least 5); returns the mean ns
// per sample of every block of kBlock samples.
constexpr size_t kBlock = 64;
template <class Solve>
std::vector<double> time_passes(const TaskSamples& s, double min_seconds, Solve&& solve) {
  const size_t N = s.x.size();
  for (size_t i = 0; i < N; ++i) solve(i);  // warm-up
  std::vector<double> per_sample;
  const auto start = Clock::now();
  int passes = 0;
  while (passes < 5 || std::chrono::duration<double>(Clock::now() - start).count() < min_seconds) {
    for (size_t i0 = 0; i0 + kBlock <= N; i0 += kBlock) {
      const auto t0 = Clock::now();
      for (size_t i = i0; i < i0 + kBlock; ++i) solve(i);
      const auto t1 = Clock::now();
      per_sample.push_back(std::chrono::duration<double, std::nano>(t1 - t0).count() / double(kBlock));
    }
    ++passes;
  }
  return per_sample;
}

// Timing of single samples (clock read around each call): the tail matters in a control loop.
template <class Solve>
void single_sample_tail(const TaskSamples& s, Solve&& solve, double* p50, double* p99, double* worst) {
  const size_t N = s.x.size();
  std::vector<double> t(N);
  for (size_t i = 0; i < N; ++i) {
    const auto t0 = Clock::now();
    solve(i);
    t[i] = std::chrono::duration<double, std::nano>(Clock::now() - t0).count();
  }
  std::sort(t.begin(), t.end());
  *p50 = t[N / 2];
  *p99 = t[std::min(N - 1, size_t(0.99 * double(N)))];
  *worst = t[N - 1];
}

}  // namespace

int main(int argc, char** argv) {
  if (argc < 3) {
    std::fprintf(stderr, "usage: %s MODEL.txt SAMPLES.txt [--min-seconds S] [--dump OUT.bin]\n", argv[0]);
    return 2;
  }
  double min_seconds = 1.0;
  const char* dump = nullptr;
  for (int a = 3; a < argc; ++a) {
    if (!std::strcmp(argv[a], "--min-seconds") && a + 1 < argc)
      min_seconds = std::atof(argv[++a]);
    else if (!std::strcmp(argv[a], "--dump") && a + 1 < argc)
      dump = argv[++a];
    else {
      std::fprintf(stderr, "unknown argument %s\n", argv[a]);
      return 2;
    }
  }
  try {
    const PkmModel model = read_model_text(argv[1]).build();
    const TaskSamples s = read_task_samples_text(argv[2]);
    if (s.x.empty()) throw std::runtime_error("no samples");
    PkmData data(model);
    const PkmOptions options;
    int failures = 0;

    // correctness pass (and the optional dump) before timing
    std::vector<double> out;
    for (size_t i = 0; i < s.x.size(); ++i) {
      if (solve_task_sample(model, data, s.x[i], options) != PkmStatus::ok) {
        std::fprintf(stderr, "sample %zu: %s\n", i, to_string(data.status));
        return 1;
      }
      for (const ActuatorVector* v : {&data.u, &data.du, &data.d2u, &data.tau})
        out.insert(out.end(), v->data(), v->data() + v->size());
    }
    if (dump) {
      FILE* f = std::fopen(dump, "wb");
      if (!f || std::fwrite(out.data(), sizeof(double), out.size(), f) != out.size()) {
        std::fprintf(stderr, "cannot write %s\n", dump);
        return 1;
      }
      std::fclose(f);
    }

    auto full = [&](size_t i) { failures += solve_task_sample(model, data, s.x[i], options) != PkmStatus::ok; };
    auto u_only = [&](size_t i) { failures += solve_task_sample_u(model, data, s.x[i], options) != PkmStatus::ok; };
    // finite differences: u of sample i is computed when i is reached; du, d2u of sample i - 2
    // follow from u of samples i - 4 .. i (uniform step h), then the SEA outputs of sample i - 2
    const double h = s.t.size() > 1 ? s.t[1] - s.t[0] : 1.0;
    const int na = model.n_actuators;
    ActuatorVector ring[5];
    for (ActuatorVector& r : ring) r.setZero(na);
    ActuatorVector du_fd = ActuatorVector::Zero(na), d2u_fd = ActuatorVector::Zero(na), tau_fd = ActuatorVector::Zero(na);
    const ActuatorVector compliance = model.stiffness.cwiseInverse();
    auto finite_difference = [&](size_t i) {
      failures += solve_task_sample_u(model, data, s.x[i], options) != PkmStatus::ok;
      ring[i % 5] = data.u;
      if (i < 4) return;
      const ActuatorVector &um2 = ring[(i - 4) % 5], &um1 = ring[(i - 3) % 5], &u0 = ring[(i - 2) % 5],
                    &up1 = ring[(i - 1) % 5], &up2 = ring[i % 5];
      du_fd = (um2 - 8.0 * um1 + 8.0 * up1 - up2) / (12.0 * h);
      d2u_fd = (-um2 + 16.0 * um1 - 30.0 * u0 + 16.0 * up1 - up2) / (12.0 * h * h);
      // tau = M_m (d2theta + K^-1 d2u) + D_m (dtheta + K^-1 du) + u, with the current d2theta,
      // dtheta standing in for those of sample i - 2 (the timing is what matters here)
      tau_fd = model.motor_inertia.cwiseProduct(data.d2theta + compliance.cwiseProduct(d2u_fd)) +
               model.motor_damping.cwiseProduct(data.dtheta + compliance.cwiseProduct(du_fd)) + u0;
    };
    const std::vector<double> t_u = time_passes(s, min_seconds, u_only);
    const std::vector<double> t_full = time_passes(s, min_seconds, full);
    const std::vector<double> t_fd = time_passes(s, min_seconds, finite_difference);
    volatile double sink = tau_fd.sum();  // keep the finite-difference route from being optimised out
    (void)sink;
    double p50, p99, worst;
    single_sample_tail(s, full, &p50, &p99, &worst);
    if (failures) {
      std::fprintf(stderr, "%d samples failed while timing\n", failures);
      return 1;
    }
    std::printf(
        "{\"samples\": %zu, \"blocks\": %zu, \"seapkm_u_ns\": %.1f, \"seapkm_u_min_ns\": %.1f, "
        "\"seapkm_full_ns\": %.1f, \"seapkm_full_min_ns\": %.1f, \"finite_difference_full_ns\": %.1f, "
        "\"seapkm_full_single_p50_ns\": %.1f, \"seapkm_full_single_p99_ns\": %.1f, "
        "\"seapkm_full_single_max_ns\": %.1f}\n",
        s.x.size(), t_full.size(), median(t_u), *std::min_element(t_u.begin(), t_u.end()), median(t_full),
        *std::min_element(t_full.begin(), t_full.end()), median(t_fd), p50, p99, worst);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "error: %s\n", e.what());
    return 1;
  }
  return 0;
}
