// The control-loop API (seapkm/seapkm.hpp): one call per tick into a preallocated PkmData, no heap
// allocation, one shared PkmModel with one PkmData per thread, IK warm-started from the last tick.
//
// This file replaces the global operator new with a counting one, which a test binary may do only
// once; tests/cpp/test_zero_allocation.cpp (in seapkm_tests) already does. So the tests here are
// compiled only into their own executable, seapkm_control_loop_tests (top-level CMakeLists.txt
// defines SEAPKM_CONTROL_LOOP_TESTS for it); in seapkm_tests this file is empty.
#ifdef SEAPKM_CONTROL_LOOP_TESTS

#include <atomic>
#include <cstdlib>
#include <new>
#include <thread>

#include "seapkm/seapkm.hpp"
#include "test_helpers.hpp"

// ------------------------------------------------------------------------------------------------
// counting operator new (every overload), per thread

namespace {
thread_local long g_news = 0;

void* counted(std::size_t n, std::size_t align) {
  ++g_news;
  if (n == 0) n = 1;
  if (align > alignof(std::max_align_t)) {
    void* p = nullptr;
    return posix_memalign(&p, align, n) == 0 ? p : nullptr;
  }
  return std::malloc(n);
}
}  // namespace

void* operator new(std::size_t n) {
  if (void* p = counted(n, 0)) return p;
  throw std::bad_alloc();
}
void* operator new[](std::size_t n) {
  if (void* p = counted(n, 0)) return p;
  throw std::bad_alloc();
}
void* operator new(std::size_t n, std::align_val_t a) {
  if (void* p = counted(n, static_cast<std::size_t>(a))) return p;
  throw std::bad_alloc();
}
void* operator new[](std::size_t n, std::align_val_t a) {
  if (void* p = counted(n, static_cast<std::size_t>(a))) return p;
  throw std::bad_alloc();
}
void* operator new(std::size_t n, const std::nothrow_t&) noexcept { return counted(n, 0); }
void* operator new[](std::size_t n, const std::nothrow_t&) noexcept { return counted(n, 0); }
void* operator new(std::size_t n, std::align_val_t a, const std::nothrow_t&) noexcept {
  return counted(n, static_cast<std::size_t>(a));
}
void* operator new[](std::size_t n, std::align_val_t a, const std::nothrow_t&) noexcept {
  return counted(n, static_cast<std::size_t>(a));
}
void operator delete(void* p) noexcept { std::free(p); }
void operator delete[](void* p) noexcept { std::free(p); }
void operator delete(void* p, std::size_t) noexcept { std::free(p); }
void operator delete[](void* p, std::size_t) noexcept { std::free(p); }
void operator delete(void* p, std::align_val_t) noexcept { std::free(p); }
void operator delete[](void* p, std::align_val_t) noexcept { std::free(p); }
void operator delete(void* p, std::size_t, std::align_val_t) noexcept { std::free(p); }
void operator delete[](void* p, std::size_t, std::align_val_t) noexcept { std::free(p); }
void operator delete(void* p, const std::nothrow_t&) noexcept { std::free(p); }
void operator delete[](void* p, const std::nothrow_t&) noexcept { std::free(p); }

namespace seapkm_test {
namespace {

using namespace seapkm;

constexpr double kDt = 1e-3;  // 1 kHz control loop

// The ticks of one trajectory, computed before any loop.
std::vector<TaskDerivatives> ticks(std::uint64_t seed, int n) {
  Rng rng(seed);
  const TaskTrajectory traj(rng);
  std::vector<TaskDerivatives> x(n);
  for (int i = 0; i < n; ++i) x[i] = traj(i * kDt);
  return x;
}

// Everything a tick outputs, concatenated (u, du, d2u, theta.., q_m.., tau, q..d4q).
std::vector<double> outputs(const PkmData& d) {
  std::vector<double> v;
  for (const ActuatorVector* p : {&d.u, &d.du, &d.d2u, &d.theta, &d.dtheta, &d.d2theta, &d.qm, &d.dqm, &d.d2qm, &d.tau})
    v.insert(v.end(), p->data(), p->data() + p->size());
  for (const Matrix6X* p : {&d.q, &d.dq, &d.d2q, &d.d3q, &d.d4q}) v.insert(v.end(), p->data(), p->data() + p->size());
  return v;
}

double max_rel_diff(const Vector6& a, const Vector6& b) {
  return (a - b).cwiseAbs().maxCoeff() / std::max(1.0, b.cwiseAbs().maxCoeff());
}

TEST(ControlLoop, TicksOfEveryCallDoNotAllocate) {
  const GoughStewart gs = make_gough_stewart();
  const PkmModel model = gs.model();
  PkmData data(model);
  const std::vector<TaskDerivatives> x = ticks(21000, 4000);
  const PkmOptions options;
  int failures = 0;
  // the probe counts: a vector allocates
  long before = g_news;
  { std::vector<double> v(3); }
  ASSERT_GT(g_news, before) << "the counting operator new is not in use";

  before = g_news;
  for (const auto& xi : x) failures += solve_task_sample(model, data, xi, options) != PkmStatus::ok;
  for (const auto& xi : x) failures += solve_task_sample_u(model, data, xi, options) != PkmStatus::ok;
  for (const auto& xi : x) {
    platform_motion(model, data, xi);
    failures += solve_pose_sample(model, data, data.C_p, data.V_p, data.dV_p, data.d2V_p, data.d3V_p, options) !=
                PkmStatus::ok;
  }
  const long news = g_news - before;
  EXPECT_EQ(failures, 0);
  EXPECT_EQ(news, 0) << "operator new called " << news << " times in " << 3 * x.size() << " ticks";
}

TEST(ControlLoop, FailingTicksDoNotAllocate) {
  GoughStewartOptions opt;
  opt.stroke_lower = -0.05;
  opt.stroke_upper = 0.05;
  const GoughStewart gs = make_gough_stewart(opt);
  const PkmModel model = gs.model();
  PkmData data(model);
  TaskDerivatives high = TaskDerivatives::Zero();
  high(2, 0) = 0.2;  // 0.2 m up: every leg beyond its 0.05 m stroke
  TaskDerivatives nan = TaskDerivatives::Zero();
  nan(0, 1) = std::nan("");
  int limit = 0, non_finite = 0;
  const long before = g_news;
  for (int i = 0; i < 1000; ++i) {
    limit += solve_task_sample(model, data, high) == PkmStatus::joint_limit;
    non_finite += solve_task_sample(model, data, nan) == PkmStatus::non_finite_input;
  }
  const long news = g_news - before;  // before any EXPECT (a failing one allocates its message)
  EXPECT_EQ(news, 0);
  EXPECT_EQ(limit, 1000);
  EXPECT_EQ(non_finite, 1000);
}

TEST(ControlLoop, UOnlyCallGivesTheFullCallsU) {
  const GoughStewart gs = make_gough_stewart();
  const PkmModel model = gs.model();
  PkmData full(model), fast(model);
  // the same arithmetic up to u: equal to rounding (1e-13 relative to max(1, |u|))
  for (const auto& xi : ticks(21100, 500)) {
    ASSERT_EQ(solve_task_sample(model, full, xi), PkmStatus::ok);
    ASSERT_EQ(solve_task_sample_u(model, fast, xi), PkmStatus::ok);
    EXPECT_LE(max_rel_diff(fast.u, full.u), 1e-13);
    EXPECT_EQ(fast.theta, full.theta);
    EXPECT_EQ(fast.dtheta, full.dtheta);
    EXPECT_LE(max_rel_diff(fast.d2theta, full.d2theta), 1e-13);
  }
}

TEST(ControlLoop, PoseCallGivesTheTaskCallsOutputs) {
  const GoughStewart gs = make_gough_stewart();
  const PkmModel model = gs.model();
  PkmData by_task(model), by_pose(model);
  // the pose call is the task call minus the platform motion: identical arithmetic, bitwise equal
  for (const auto& xi : ticks(21200, 500)) {
    ASSERT_EQ(solve_task_sample(model, by_task, xi), PkmStatus::ok);
    ASSERT_EQ(solve_pose_sample(model, by_pose, by_task.C_p, by_task.V_p, by_task.dV_p, by_task.d2V_p, by_task.d3V_p),
              PkmStatus::ok);
    ASSERT_EQ(outputs(by_pose), outputs(by_task));
  }
}

TEST(ControlLoop, WarmStartFollowsTheLimbsContinuously) {
  const GoughStewart gs = make_gough_stewart();
  const PkmModel model = gs.model();
  PkmData data(model);
  // joint speeds stay below ~5 rad/s (m/s) on these trajectories: a tick moves a joint by at most
  // ~5e-3; a branch jump of the closed-form IK would move a U or S angle by O(1)
  Matrix6 q_prev;
  bool first = true;
  double worst_step = 0.0, worst_predicted = 0.0;
  for (const auto& xi : ticks(21300, 3000)) {
    ASSERT_EQ(solve_task_sample(model, data, xi), PkmStatus::ok);
    if (!first) {
      worst_step = std::max(worst_step, (data.q - q_prev).cwiseAbs().maxCoeff());
      worst_predicted = std::max(worst_predicted, data.dq.cwiseAbs().maxCoeff() * kDt);
    }
    q_prev = data.q;
    first = false;
  }
  EXPECT_LT(worst_step, 0.05);
  // and the step is what the velocity predicts (to second order): within a factor 2 + slack
  EXPECT_LT(worst_step, 2.0 * worst_predicted + 1e-6);
}

TEST(ControlLoop, ThreadsWithTheirOwnDataMatchASequentialRun) {
  const GoughStewart gs = make_gough_stewart();
  const PkmModel model = gs.model();  // one model, shared read-only
  constexpr int kThreads = 4, kTicks = 1500;
  std::vector<std::vector<TaskDerivatives>> x;
  for (int t = 0; t < kThreads; ++t) x.push_back(ticks(21400 + t, kTicks));

  auto run = [&](PkmData& data, const std::vector<TaskDerivatives>& xs, std::vector<double>& out, long& news,
                 int& failures) {
    const long before = g_news;
    double* o = out.data();
    for (const auto& xi : xs) {
      failures += solve_task_sample(model, data, xi) != PkmStatus::ok;
      for (const ActuatorVector* p : {&data.u, &data.du, &data.d2u, &data.tau, &data.qm}) {
        std::copy(p->data(), p->data() + 6, o);
        o += 6;
      }
    }
    news = g_news - before;
  };
  const size_t size = size_t(kTicks) * 30;
  std::vector<std::vector<double>> ref(kThreads, std::vector<double>(size)), got = ref;
  std::vector<long> news(kThreads, 0);
  std::vector<int> failures(kThreads, 0);
  for (int t = 0; t < kThreads; ++t) {
    PkmData data(model);
    run(data, x[t], ref[t], news[t], failures[t]);
  }
  std::vector<PkmData> datas;
  datas.reserve(kThreads);
  for (int t = 0; t < kThreads; ++t) datas.emplace_back(model);
  std::atomic<int> ready{0};
  std::vector<std::thread> threads;
  for (int t = 0; t < kThreads; ++t)
    threads.emplace_back([&, t] {
      ready.fetch_add(1);
      while (ready.load() < kThreads) std::this_thread::yield();  // overlap the loops
      run(datas[t], x[t], got[t], news[t], failures[t]);
    });
  for (auto& th : threads) th.join();
  for (int t = 0; t < kThreads; ++t) {
    EXPECT_EQ(failures[t], 0) << "thread " << t;
    EXPECT_EQ(news[t], 0) << "thread " << t;
    // the same inputs and arithmetic in every thread: bitwise equal
    EXPECT_TRUE(got[t] == ref[t]) << "thread " << t << " differs from the sequential run";
  }
  EXPECT_FALSE(ref[0] == ref[1]);  // different trajectories: the comparison is not trivial
}

}  // namespace
}  // namespace seapkm_test

#endif  // SEAPKM_CONTROL_LOOP_TESTS
