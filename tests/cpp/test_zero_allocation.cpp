// No heap allocation after the data structures are built, and thread safety of a shared model.
//
// Three independent detectors:
//  * the global operator new / new[] (all overloads: plain, nothrow, aligned, aligned nothrow) are
//    replaced by counting versions;
//  * malloc, calloc, realloc, memalign, posix_memalign, aligned_alloc are interposed with counting
//    versions (Eigen's heap goes through malloc, not operator new);
//  * Eigen's own check, EIGEN_RUNTIME_NO_MALLOC with set_is_malloc_allowed(false). That check is an
//    eigen_assert, compiled out under NDEBUG (Release), so eigen_assert is routed to a counter here.
// Counters are thread_local, so each thread measures only its own allocations.
//
// EIGEN_RUNTIME_NO_MALLOC and eigen_assert must be defined before any Eigen header in this TU.
#define EIGEN_RUNTIME_NO_MALLOC
#include <atomic>
namespace alloc_probe {
inline std::atomic<long> eigen_assert_failures{0};
}
#define eigen_assert(x)                                                                     \
  do {                                                                                      \
    if (!(x)) ::alloc_probe::eigen_assert_failures.fetch_add(1, std::memory_order_relaxed); \
  } while (false)

#include <cerrno>
#include <cstdlib>
#include <cstring>
#include <new>
#include <thread>

#include "general_models.hpp"
#include "test_helpers.hpp"

// ------------------------------------------------------------------------------------------------
// Counting allocators

namespace alloc_probe {
thread_local long new_calls = 0;
thread_local long malloc_calls = 0;
}  // namespace alloc_probe

extern "C" {
void* __libc_malloc(std::size_t);
void* __libc_calloc(std::size_t, std::size_t);
void* __libc_realloc(void*, std::size_t);
void* __libc_memalign(std::size_t, std::size_t);
void __libc_free(void*);

void* malloc(std::size_t n) noexcept {
  ++alloc_probe::malloc_calls;
  return __libc_malloc(n);
}
void* calloc(std::size_t a, std::size_t b) noexcept {
  ++alloc_probe::malloc_calls;
  return __libc_calloc(a, b);
}
void* realloc(void* p, std::size_t n) noexcept {
  ++alloc_probe::malloc_calls;
  return __libc_realloc(p, n);
}
void free(void* p) noexcept { __libc_free(p); }
void* memalign(std::size_t a, std::size_t n) noexcept {
  ++alloc_probe::malloc_calls;
  return __libc_memalign(a, n);
}
void* aligned_alloc(std::size_t a, std::size_t n) noexcept {
  ++alloc_probe::malloc_calls;
  return __libc_memalign(a, n);
}
int posix_memalign(void** out, std::size_t a, std::size_t n) noexcept {
  ++alloc_probe::malloc_calls;
  void* p = __libc_memalign(a, n);
  if (!p) return ENOMEM;
  *out = p;
  return 0;
}
}

namespace {
void* counted_new(std::size_t n, std::size_t align = 0) {
  ++alloc_probe::new_calls;
  if (n == 0) n = 1;
  void* p = align > alignof(std::max_align_t) ? __libc_memalign(align, n) : __libc_malloc(n);
  return p;
}
}  // namespace

void* operator new(std::size_t n) {
  void* p = counted_new(n);
  if (!p) throw std::bad_alloc();
  return p;
}
void* operator new[](std::size_t n) {
  void* p = counted_new(n);
  if (!p) throw std::bad_alloc();
  return p;
}
void* operator new(std::size_t n, const std::nothrow_t&) noexcept { return counted_new(n); }
void* operator new[](std::size_t n, const std::nothrow_t&) noexcept { return counted_new(n); }
void* operator new(std::size_t n, std::align_val_t a) {
  void* p = counted_new(n, static_cast<std::size_t>(a));
  if (!p) throw std::bad_alloc();
  return p;
}
void* operator new[](std::size_t n, std::align_val_t a) {
  void* p = counted_new(n, static_cast<std::size_t>(a));
  if (!p) throw std::bad_alloc();
  return p;
}
void* operator new(std::size_t n, std::align_val_t a, const std::nothrow_t&) noexcept {
  return counted_new(n, static_cast<std::size_t>(a));
}
void* operator new[](std::size_t n, std::align_val_t a, const std::nothrow_t&) noexcept {
  return counted_new(n, static_cast<std::size_t>(a));
}
void operator delete(void* p) noexcept { __libc_free(p); }
void operator delete[](void* p) noexcept { __libc_free(p); }
void operator delete(void* p, std::size_t) noexcept { __libc_free(p); }
void operator delete[](void* p, std::size_t) noexcept { __libc_free(p); }
void operator delete(void* p, const std::nothrow_t&) noexcept { __libc_free(p); }
void operator delete[](void* p, const std::nothrow_t&) noexcept { __libc_free(p); }
void operator delete(void* p, std::align_val_t) noexcept { __libc_free(p); }
void operator delete[](void* p, std::align_val_t) noexcept { __libc_free(p); }
void operator delete(void* p, std::size_t, std::align_val_t) noexcept { __libc_free(p); }
void operator delete[](void* p, std::size_t, std::align_val_t) noexcept { __libc_free(p); }
void operator delete(void* p, std::align_val_t, const std::nothrow_t&) noexcept { __libc_free(p); }
void operator delete[](void* p, std::align_val_t, const std::nothrow_t&) noexcept { __libc_free(p); }

namespace seapkm_test {
namespace {

using namespace seapkm;

// Allocations of the calling thread between construction and stop().
class AllocationProbe {
 public:
  AllocationProbe()
      : new0_(alloc_probe::new_calls), malloc0_(alloc_probe::malloc_calls),
        eigen0_(alloc_probe::eigen_assert_failures.load()) {
    Eigen::internal::set_is_malloc_allowed(false);
  }
  void stop() {
    Eigen::internal::set_is_malloc_allowed(true);
    news = alloc_probe::new_calls - new0_;
    mallocs = alloc_probe::malloc_calls - malloc0_;
    eigen = alloc_probe::eigen_assert_failures.load() - eigen0_;
  }
  long news = -1, mallocs = -1, eigen = -1;

 private:
  long new0_, malloc0_, eigen0_;
};

#define EXPECT_NO_ALLOCATION(probe, what)                             \
  do {                                                                \
    EXPECT_EQ((probe).news, 0) << what << ": operator new calls";     \
    EXPECT_EQ((probe).mallocs, 0) << what << ": malloc-family calls"; \
    EXPECT_EQ((probe).eigen, 0) << what << ": Eigen heap (assert)";   \
  } while (false)

// __attribute__((noinline)) helpers so the optimiser cannot elide the positive controls
__attribute__((noinline)) double touch_vector(std::vector<double>& v) { return v.empty() ? 0.0 : v[0]; }
__attribute__((noinline)) double touch_eigen(const Eigen::VectorXd& v) { return v.size() ? v[0] : 0.0; }

TEST(ZeroAllocation, ProbeDetectsAllocations) {
  // positive controls: each detector must see an allocation it is meant to see
  {
    AllocationProbe probe;
    std::vector<double>* v = new std::vector<double>(16, 1.0);
    const double x = touch_vector(*v);
    delete v;
    probe.stop();
    EXPECT_EQ(x, 1.0);
    EXPECT_GE(probe.news, 2);
  }
  {
    AllocationProbe probe;
    const Eigen::VectorXd v = Eigen::VectorXd::Constant(64, 2.0);
    const double x = touch_eigen(v);
    probe.stop();
    EXPECT_EQ(x, 2.0);
    EXPECT_GE(probe.mallocs, 1);
    EXPECT_GE(probe.eigen, 1);
  }
  {
    AllocationProbe probe;
    void* p = std::malloc(100);
    std::memset(p, 0, 100);
    std::free(p);
    probe.stop();
    EXPECT_GE(probe.mallocs, 1);
  }
}

TEST(ZeroAllocation, ChainAlgorithmsDoNotAllocate) {
  // one probe around each algorithm call, so a failure names the algorithm
  const char* names[] = {"forward_kinematics", "twist_derivatives", "terminal_jacobian",
                         "jacobian_derivatives", "inverse_dynamics_backward", "inverse_dynamics_dt"};
  for (int i = 0; i < 10; ++i) {
    Rng rng(11000 + i);
    const ChainSpec spec = random_chain_spec(rng, 1 + i, 0.25, i % 2 == 1);
    const ChainModel model = spec.build();
    ChainData data(model);
    const JointTrajectory traj(rng, model.n, 0.2, 0.8, 0.5, 1.5);
    // inputs as Eigen::VectorXd allocated up front, so the Ref parameters bind without temporaries
    Eigen::VectorXd q(model.n), dq(model.n), d2q(model.n), d3q(model.n), d4q(model.n);
    TipWrench tip;
    tip.W = rng.vec6(-1.0, 1.0);
    long news[6] = {0}, mallocs[6] = {0}, eigen[6] = {0};
    auto measure = [&](int a, auto&& call) {
      AllocationProbe probe;
      call();
      probe.stop();
      news[a] += probe.news, mallocs[a] += probe.mallocs, eigen[a] += probe.eigen;
    };
    double checksum = 0.0;
    for (int tick = 0; tick < 100; ++tick) {
      const double t = 0.01 * tick;
      for (int k = 0; k < model.n; ++k) {
        const double arg = traj.w[k] * t + traj.phi[k], a = traj.a[k], w = traj.w[k];
        q[k] = a * std::sin(arg);
        dq[k] = a * w * std::cos(arg);
        d2q[k] = -a * w * w * std::sin(arg);
        d3q[k] = -a * w * w * w * std::cos(arg);
        d4q[k] = a * w * w * w * w * std::sin(arg);
      }
      measure(0, [&] { forward_kinematics(model, data, q); });
      measure(1, [&] { twist_derivatives(model, data, dq, d2q, d3q, d4q, 3, true); });
      measure(2, [&] { terminal_jacobian(model, data); });
      measure(3, [&] { jacobian_derivatives(model, data, dq, d2q, d3q, 3); });
      measure(4, [&] { inverse_dynamics_backward(model, data, dq, d2q, tip, 2); });
      measure(5, [&] { inverse_dynamics_dt(model, data, q, dq, d2q, d3q, d4q, tip); });
      checksum += data.d2Q[0] + data.d3J(0, 0);
    }
    for (int a = 0; a < 6; ++a) {
      EXPECT_EQ(news[a], 0) << names[a] << ", chain " << i << " (n = " << model.n << "): operator new calls";
      EXPECT_EQ(mallocs[a], 0) << names[a] << ", chain " << i << ": malloc-family calls";
      EXPECT_EQ(eigen[a], 0) << names[a] << ", chain " << i << ": Eigen heap (assert)";
    }
    EXPECT_TRUE(std::isfinite(checksum));
  }
}

// The 6-UPS platform along a smooth task trajectory
struct PkmRun {
  std::vector<TaskDerivatives> x;
  explicit PkmRun(std::uint64_t seed, int ticks, double dt = 1e-3) {
    Rng rng(seed);
    const TaskTrajectory traj(rng);
    x.reserve(ticks);
    for (int i = 0; i < ticks; ++i) x.push_back(traj(dt * i));
  }
  // a trajectory of a general model's task coordinates
  PkmRun(const GeneralModel& g, std::uint64_t seed, int ticks, double dt = 1e-3) {
    Rng rng(seed);
    const GeneralTrajectory traj(g, rng);
    x.reserve(ticks);
    for (int i = 0; i < ticks; ++i) x.push_back(traj(dt * i));
  }
};

struct PkmOutputs {
  std::vector<ActuatorVector> u, du, d2u, tau, qm, dqm, d2qm;
  std::vector<int> status;
  long news = -1, mallocs = -1;
  explicit PkmOutputs(size_t n) : u(n), du(n), d2u(n), tau(n), qm(n), dqm(n), d2qm(n), status(n, -1) {}
};

// Solves every tick into preallocated outputs; counts the calling thread's allocations.
void run_ticks(const PkmModel& model, PkmData& data, const PkmRun& run, PkmOutputs& out) {
  const long n0 = alloc_probe::new_calls, m0 = alloc_probe::malloc_calls;
  for (size_t i = 0; i < run.x.size(); ++i) {
    out.status[i] = static_cast<int>(solve_task_sample(model, data, run.x[i]));
    out.u[i] = data.u, out.du[i] = data.du, out.d2u[i] = data.d2u, out.tau[i] = data.tau;
    out.qm[i] = data.qm, out.dqm[i] = data.dqm, out.d2qm[i] = data.d2qm;
  }
  out.news = alloc_probe::new_calls - n0;
  out.mallocs = alloc_probe::malloc_calls - m0;
}

TEST(ZeroAllocation, PkmSolverDoesNotAllocate) {
  const GoughStewart gs = make_gough_stewart();
  const PkmModel model = gs.model();
  PkmData data(model);
  const PkmRun run(12000, 500);
  PkmOutputs out(run.x.size());
  int not_ok = 0;

  AllocationProbe probe;
  for (size_t i = 0; i < run.x.size(); ++i) {
    const PkmStatus s = solve_task_sample(model, data, run.x[i]);
    if (s != PkmStatus::ok) ++not_ok;
    out.u[i] = data.u;
  }
  // the pose entry point and the assembly alone as well
  const PkmStatus s2 = solve_pose_sample(model, data, data.C_p, data.V_p, data.dV_p, data.d2V_p, data.d3V_p);
  const PkmStatus s3 = actuator_forces(model, data, PkmOptions());
  probe.stop();

  EXPECT_NO_ALLOCATION(probe, "solve_task_sample x " << run.x.size());
  EXPECT_EQ(not_ok, 0);
  EXPECT_EQ(s2, PkmStatus::ok);
  EXPECT_EQ(s3, PkmStatus::ok);
  EXPECT_TRUE(out.u.back().allFinite());
}

TEST(ZeroAllocation, FailingSamplesDoNotAllocate) {
  GoughStewartOptions opt;
  opt.stroke_lower = -0.2, opt.stroke_upper = 0.2;
  const PkmModel model = make_gough_stewart(opt).model();
  PkmData data(model);
  TaskDerivatives far = TaskDerivatives::Zero();
  far(0, 0) = 5.0;
  TaskDerivatives bad = TaskDerivatives::Zero();
  bad(3, 2) = std::numeric_limits<double>::quiet_NaN();
  AllocationProbe probe;
  const PkmStatus s1 = solve_task_sample(model, data, far);
  const PkmStatus s2 = solve_task_sample(model, data, bad);
  probe.stop();
  EXPECT_NO_ALLOCATION(probe, "failing samples");
  EXPECT_NE(s1, PkmStatus::ok);
  EXPECT_EQ(s2, PkmStatus::non_finite_input);
}

bool bitwise_equal(const std::vector<ActuatorVector>& a, const std::vector<ActuatorVector>& b) {
  if (a.size() != b.size()) return false;
  for (size_t i = 0; i < a.size(); ++i)
    if (a[i].size() != b[i].size() || std::memcmp(a[i].data(), b[i].data(), sizeof(double) * a[i].size()) != 0)
      return false;
  return true;
}

void expect_bitwise_equal(const PkmOutputs& a, const PkmOutputs& b, const char* who) {
  EXPECT_EQ(a.status, b.status) << who;
  EXPECT_TRUE(bitwise_equal(a.u, b.u)) << who << ": u";
  EXPECT_TRUE(bitwise_equal(a.du, b.du)) << who << ": du";
  EXPECT_TRUE(bitwise_equal(a.d2u, b.d2u)) << who << ": d2u";
  EXPECT_TRUE(bitwise_equal(a.tau, b.tau)) << who << ": tau";
  EXPECT_TRUE(bitwise_equal(a.qm, b.qm)) << who << ": qm";
  EXPECT_TRUE(bitwise_equal(a.dqm, b.dqm)) << who << ": dqm";
  EXPECT_TRUE(bitwise_equal(a.d2qm, b.d2qm)) << who << ": d2qm";
}

// Two threads sharing one model, each with its own PkmData built before they start, started
// together to maximise overlap.
void run_two_threads(const PkmModel& model, const PkmRun& runA, const PkmRun& runB, PkmOutputs& outA,
                     PkmOutputs& outB) {
  PkmData dA(model), dB(model);
  std::atomic<int> ready{0};
  auto worker = [&](PkmData& d, const PkmRun& run, PkmOutputs& out) {
    ready.fetch_add(1);
    while (ready.load() < 2) {
    }
    run_ticks(model, d, run, out);
  };
  std::thread tA(worker, std::ref(dA), std::cref(runA), std::ref(outA));
  std::thread tB(worker, std::ref(dB), std::cref(runB), std::ref(outB));
  tA.join();
  tB.join();
}

TEST(ZeroAllocation, ThreadsSharingOneModelMatchSingleThreadedRun) {
  const GoughStewart gs = make_gough_stewart();
  const PkmModel model = gs.model();  // shared, read-only
  const PkmRun runA(13000, 3000), runB(13001, 3000);

  // reference: single-threaded, one after the other
  PkmOutputs refA(runA.x.size()), refB(runB.x.size());
  {
    PkmData dA(model), dB(model);
    run_ticks(model, dA, runA, refA);
    run_ticks(model, dB, runB, refB);
  }
  // concurrent: each thread its own PkmData, built before the threads start
  PkmOutputs outA(runA.x.size()), outB(runB.x.size());
  run_two_threads(model, runA, runB, outA, outB);

  for (int s : refA.status) ASSERT_EQ(s, static_cast<int>(PkmStatus::ok));
  for (int s : refB.status) ASSERT_EQ(s, static_cast<int>(PkmStatus::ok));
  expect_bitwise_equal(outA, refA, "thread A");
  expect_bitwise_equal(outB, refB, "thread B");
  // and no allocation inside the threads' loops either
  EXPECT_EQ(outA.news + outA.mallocs, 0);
  EXPECT_EQ(outB.news + outB.mallocs, 0);
  // the two trajectories differ, so equality is not trivial
  EXPECT_FALSE(bitwise_equal(outA.u, outB.u));
}

// The planar 3-RRR, the five-bar, the Delta and the redundant 4-RRR: every sample (task and pose
// routes, and a failing sample) without a heap allocation, and two threads sharing one model give
// the single-threaded results bit for bit.
TEST(ZeroAllocation, GeneralModelsDoNotAllocateAndThreadsMatch) {
  for (const GeneralModel& g : general_models()) {
    const PkmModel model = g.model();
    const PkmRun runA(g, 700, 2000), runB(g, 701, 2000);
    PkmOutputs refA(runA.x.size()), refB(runB.x.size());
    {
      PkmData dA(model), dB(model);
      run_ticks(model, dA, runA, refA);
      run_ticks(model, dB, runB, refB);
      AllocationProbe probe;
      const PkmStatus s2 = solve_pose_sample(model, dA, dA.C_p, dA.V_p, dA.dV_p, dA.d2V_p, dA.d3V_p);
      Pose off = dA.C_p;
      off.r += Vector3(0.0, 0.0, 1e-3);
      off.R = off.R * Eigen::AngleAxisd(0.01, Vector3::UnitX()).toRotationMatrix();
      const PkmStatus s3 = solve_pose_sample(model, dA, off, dA.V_p, dA.dV_p, dA.d2V_p, dA.d3V_p);
      probe.stop();
      EXPECT_NO_ALLOCATION(probe, g.name << ": pose route");
      EXPECT_EQ(s2, PkmStatus::ok) << g.name;
      EXPECT_NE(s3, PkmStatus::ok) << g.name;
    }
    EXPECT_EQ(refA.news + refA.mallocs, 0) << g.name;
    for (int s : refA.status) ASSERT_EQ(s, static_cast<int>(PkmStatus::ok)) << g.name;
    for (int s : refB.status) ASSERT_EQ(s, static_cast<int>(PkmStatus::ok)) << g.name;
    PkmOutputs outA(runA.x.size()), outB(runB.x.size());
    run_two_threads(model, runA, runB, outA, outB);
    expect_bitwise_equal(outA, refA, g.name.c_str());
    expect_bitwise_equal(outB, refB, g.name.c_str());
    EXPECT_EQ(outA.news + outA.mallocs + outB.news + outB.mallocs, 0) << g.name;
    EXPECT_FALSE(bitwise_equal(outA.u, outB.u)) << g.name;
  }
}

}  // namespace
}  // namespace seapkm_test
