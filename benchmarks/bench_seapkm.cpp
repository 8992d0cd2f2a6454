// Time per sample of seapkm's control-loop calls on a model and trajectory in the text format
// (seapkm/io/text_format.hpp), single thread, after warm-up:
//   seapkm_u     u only (solve_task_sample_u)
//   seapkm_full  u, du, d2u, theta.., q_m, tau (solve_task_sample)
// and the finite-difference routes (u by solve_task_sample_u, du and d2u by differences of u, then
// the same SEA outputs), labelled by lookahead and cost in u-solves per sample:
//   finite_difference_full  5-point central differences of u in time along the trajectory
//                (sample i needs u of samples i - 2 .. i + 2: lookahead 2 samples, NON-CAUSAL;
//                each u is reused by its neighbours: 1 u-solve per sample)
//   fd_causal    5-point backward differences of u over the current and the 4 past samples
//                (du 4th order, d2u 3rd order in h; lookahead 0, causal; 1 u-solve per sample)
//   fd_local3    u at t and t +- delta, the task motion at t +- delta from the current sample's
//                Taylor polynomial (x .. d4x; its derivatives at t are exact, so the stencil is the
//                only error); central 3-point differences (lookahead 0; 3 u-solves per sample)
//   fd_local5    the same with t +- 10 delta, t +- 20 delta, 5-point (lookahead 0; 5 u-solves per sample)
// A pass solves every sample of the trajectory in order (IK warm-started from the previous tick,
// as in a control loop) and times blocks of 64 consecutive samples by the thread's CPU clock; the
// reported figure is the median over all blocks of all passes of the mean time per sample in a
// block (robust against the scheduler running other jobs on a shared machine). The routes are
// interleaved: one pass of each per round. Errors of the difference routes: max over every sample where the route is
// defined (all but the first / last samples its stencil lacks) of |route - seapkm| / max over all
// samples |seapkm|. Also the core clock from a timed chain of dependent 64-bit multiplies
// (3 cycles each on current x86 cores), the fastest of 400 repetitions of ~1 ms. Prints one JSON object on stdout.
//
//   seapkm_bench MODEL.txt SAMPLES.txt [--min-seconds S] [--local-step D] [--dump OUT.bin]
// --dump writes u, du, d2u, tau (N x 4 n_a doubles, native byte order) of the full route.
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <ctime>
#include <functional>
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

constexpr size_t kBlock = 64;

// CPU time of this thread in ns: unlike a wall clock it stops while the scheduler runs other jobs
// on this core (the machine is shared), so a preempted block does not count the other job's time
inline double thread_ns() {
  timespec ts;
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
  return 1e9 * double(ts.tv_sec) + double(ts.tv_nsec);
}

// one pass over all samples: the mean CPU ns per sample of every block of kBlock samples appended
template <class Solve>
void time_pass(size_t N, Solve&& solve, std::vector<double>& per_sample) {
  for (size_t i0 = 0; i0 + kBlock <= N; i0 += kBlock) {
    const double t0 = thread_ns();
    for (size_t i = i0; i < i0 + kBlock; ++i) solve(i);
    per_sample.push_back((thread_ns() - t0) / double(kBlock));
  }
}

// Core clock in GHz: a chain of dependent 64-bit integer multiplies (latency 3 cycles on Intel since
// Nehalem and on AMD Zen), the fastest of several repetitions (the least disturbed by other jobs).
double measure_clock_ghz() {
#if defined(__x86_64__) && (defined(__GNUC__) || defined(__clang__))
  double best = 0.0;
  for (int rep = 0; rep < 400; ++rep) {  // short repetitions (~1 ms), so that some run unpreempted
    unsigned long long x = 3, y = 5;
    constexpr long kIter = 100'000;  // 8 multiplies per iteration
    const auto t0 = Clock::now();
    for (long i = 0; i < kIter; ++i)
      asm volatile(
          "imul %1, %0\n\timul %1, %0\n\timul %1, %0\n\timul %1, %0\n\t"
          "imul %1, %0\n\timul %1, %0\n\timul %1, %0\n\timul %1, %0"
          : "+r"(x)
          : "r"(y));
    const double ns = std::chrono::duration<double, std::nano>(Clock::now() - t0).count();
    best = std::max(best, 3.0 * 8.0 * double(kIter) / ns);
  }
  return best;
#else
  return 0.0;
#endif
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
    std::fprintf(stderr, "usage: %s MODEL.txt SAMPLES.txt [--min-seconds S] [--local-step D] [--dump OUT.bin]\n", argv[0]);
    return 2;
  }
  double min_seconds = 1.0;
  double local_step = 3e-4;  // s, delta of the local 3-point stencil (the 5-point one: 10 delta)
  const char* dump = nullptr;
  for (int a = 3; a < argc; ++a) {
    if (!std::strcmp(argv[a], "--min-seconds") && a + 1 < argc)
      min_seconds = std::atof(argv[++a]);
    else if (!std::strcmp(argv[a], "--local-step") && a + 1 < argc)
      local_step = std::atof(argv[++a]);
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

    // finite-difference routes: step(i) is called when sample i arrives; it sets fd_at to the sample
    // whose du_fd, d2u_fd, tau_fd it has just computed (or -1 while the stencil is not full)
    const size_t N = s.x.size();
    const double h = N > 1 ? s.t[1] - s.t[0] : 1.0;
    const int na = model.n_actuators;
    ActuatorVector ring[5];
    for (ActuatorVector& r : ring) r.setZero(na);
    ActuatorVector du_fd = ActuatorVector::Zero(na), d2u_fd = ActuatorVector::Zero(na), tau_fd = ActuatorVector::Zero(na);
    long fd_at = -1;
    const ActuatorVector compliance = model.stiffness.cwiseInverse();
    // tau = M_m (d2theta + K^-1 d2u) + D_m (dtheta + K^-1 du) + u, with the current d2theta, dtheta
    // (for the central route they stand in for those of sample i - 2: the timing is what matters)
    auto sea = [&](const ActuatorVector& u0) {
      tau_fd = model.motor_inertia.cwiseProduct(data.d2theta + compliance.cwiseProduct(d2u_fd)) +
               model.motor_damping.cwiseProduct(data.dtheta + compliance.cwiseProduct(du_fd)) + u0;
    };
    auto central5 = [&](size_t i) {  // du, d2u of sample i - 2 from u of samples i - 4 .. i
      failures += solve_task_sample_u(model, data, s.x[i], options) != PkmStatus::ok;
      ring[i % 5] = data.u;
      if (i < 4) {
        fd_at = -1;
        return;
      }
      const ActuatorVector &um2 = ring[(i - 4) % 5], &um1 = ring[(i - 3) % 5], &u0 = ring[(i - 2) % 5],
                           &up1 = ring[(i - 1) % 5], &up2 = ring[i % 5];
      du_fd = (um2 - 8.0 * um1 + 8.0 * up1 - up2) / (12.0 * h);
      d2u_fd = (-um2 + 16.0 * um1 - 30.0 * u0 + 16.0 * up1 - up2) / (12.0 * h * h);
      sea(u0);
      fd_at = long(i) - 2;
    };
    auto causal5 = [&](size_t i) {  // du, d2u of sample i from u of samples i - 4 .. i
      failures += solve_task_sample_u(model, data, s.x[i], options) != PkmStatus::ok;
      ring[i % 5] = data.u;
      if (i < 4) {
        fd_at = -1;
        return;
      }
      const ActuatorVector &u4 = ring[(i - 4) % 5], &u3 = ring[(i - 3) % 5], &u2 = ring[(i - 2) % 5],
                           &u1 = ring[(i - 1) % 5], &u0 = ring[i % 5];
      du_fd = (25.0 * u0 - 48.0 * u1 + 36.0 * u2 - 16.0 * u3 + 3.0 * u4) / (12.0 * h);
      d2u_fd = (35.0 * u0 - 104.0 * u1 + 114.0 * u2 - 56.0 * u3 + 11.0 * u4) / (12.0 * h * h);
      sea(u0);
      fd_at = long(i);
    };
    // local stencils: u at the current sample's Taylor polynomial evaluated at t + k delta
    PkmData off_data[4] = {PkmData(model), PkmData(model), PkmData(model), PkmData(model)};
    ActuatorVector u_off[4];
    auto taylor = [](const TaskDerivatives& x, double d) {
      TaskDerivatives y;
      for (int m = 0; m < 5; ++m) {
        y.col(m) = x.col(4);
        for (int k = 3; k >= m; --k) y.col(m) = x.col(k) + (d / double(k - m + 1)) * y.col(m);
      }
      return y;
    };
    auto local = [&](size_t i, int points) {  // du, d2u of sample i from u at t, t +- delta (, t +- 2 delta)
      failures += solve_task_sample_u(model, data, s.x[i], options) != PkmStatus::ok;
      const double d = points == 3 ? local_step : 10.0 * local_step;
      const double offs[4] = {-d, d, -2.0 * d, 2.0 * d};
      for (int k = 0; k < points - 1; ++k) {
        failures += solve_task_sample_u(model, off_data[k], taylor(s.x[i], offs[k]), options) != PkmStatus::ok;
        u_off[k] = off_data[k].u;
      }
      const ActuatorVector& u0 = data.u;
      if (points == 3) {
        du_fd = (u_off[1] - u_off[0]) / (2.0 * d);
        d2u_fd = (u_off[1] - 2.0 * u0 + u_off[0]) / (d * d);
      } else {
        du_fd = (u_off[2] - 8.0 * u_off[0] + 8.0 * u_off[1] - u_off[3]) / (12.0 * d);
        d2u_fd = (-u_off[2] + 16.0 * u_off[0] - 30.0 * u0 + 16.0 * u_off[1] - u_off[3]) / (12.0 * d * d);
      }
      sea(u0);
      fd_at = long(i);
    };
    auto local3 = [&](size_t i) { local(i, 3); };
    auto local5 = [&](size_t i) { local(i, 5); };

    struct Route {
      std::string key;
      std::function<void(size_t)> f;
      bool fd;
      std::vector<double> t;
      double du_err = 0, d2u_err = 0;
    };
    std::vector<Route> routes = {{"seapkm_u", u_only, false, {}},
                                 {"seapkm_full", full, false, {}},
                                 {"finite_difference_full", central5, true, {}},
                                 {"fd_causal", causal5, true, {}},
                                 {"fd_local3", local3, true, {}},
                                 {"fd_local5", local5, true, {}}};
    // accuracy of the difference routes over the whole trajectory, against the full route
    double den_du = 0, den_d2u = 0;
    for (size_t i = 0; i < N; ++i) {
      den_du = std::max(den_du, Eigen::Map<const Eigen::VectorXd>(&out[(4 * i + 1) * na], na).cwiseAbs().maxCoeff());
      den_d2u = std::max(den_d2u, Eigen::Map<const Eigen::VectorXd>(&out[(4 * i + 2) * na], na).cwiseAbs().maxCoeff());
    }
    for (Route& r : routes) {
      if (!r.fd) continue;
      double e_du = 0, e_d2u = 0;
      for (size_t i = 0; i < N; ++i) {
        r.f(i);
        if (fd_at < 0) continue;
        const size_t j = size_t(fd_at);
        e_du = std::max(e_du, (du_fd - Eigen::Map<const Eigen::VectorXd>(&out[(4 * j + 1) * na], na)).cwiseAbs().maxCoeff());
        e_d2u = std::max(e_d2u, (d2u_fd - Eigen::Map<const Eigen::VectorXd>(&out[(4 * j + 2) * na], na)).cwiseAbs().maxCoeff());
      }
      r.du_err = e_du / den_du;
      r.d2u_err = e_d2u / den_d2u;
    }
    if (failures) {
      std::fprintf(stderr, "%d samples failed in the accuracy pass\n", failures);
      return 1;
    }
    const double clock_ghz = measure_clock_ghz();
    for (Route& r : routes) {  // warm-up
      std::vector<double> dummy;
      time_pass(N, r.f, dummy);
    }
    const auto start = Clock::now();
    int rounds = 0;
    while (rounds < 5 || std::chrono::duration<double>(Clock::now() - start).count() < min_seconds) {
      for (Route& r : routes) time_pass(N, r.f, r.t);  // interleaved: one pass of each per round
      ++rounds;
    }
    volatile double sink = tau_fd.sum();  // keep the finite-difference routes from being optimised out
    (void)sink;
    double p50, p99, worst;
    single_sample_tail(s, full, &p50, &p99, &worst);
    if (failures) {
      std::fprintf(stderr, "%d samples failed while timing\n", failures);
      return 1;
    }
    std::printf("{\"samples\": %zu, \"blocks\": %zu, \"rounds\": %d", N, routes[0].t.size(), rounds);
    for (const Route& r : routes) {
      std::printf(", \"%s_ns\": %.1f, \"%s_min_ns\": %.1f", r.key.c_str(), median(r.t), r.key.c_str(),
                  *std::min_element(r.t.begin(), r.t.end()));
      if (r.fd)
        std::printf(", \"%s_du_rel_err\": %.3e, \"%s_d2u_rel_err\": %.3e", r.key.c_str(), r.du_err, r.key.c_str(),
                    r.d2u_err);
    }
    std::printf(
        ", \"fd_local_step_s\": %.3e, \"clock_ghz\": %.3f, \"seapkm_full_single_p50_ns\": %.1f, "
        "\"seapkm_full_single_p99_ns\": %.1f, \"seapkm_full_single_max_ns\": %.1f}\n",
        local_step, clock_ghz, p50, p99, worst);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "error: %s\n", e.what());
    return 1;
  }
  return 0;
}
