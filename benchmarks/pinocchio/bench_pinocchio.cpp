// The same outputs as seapkm's full sample (u, du, d2u of the actuators of a 6-DOF, one actuator per
// limb PKM, e.g. a 6-UPS hexapod) computed with Pinocchio in C++, against the same model and
// trajectory files (text format v2, seapkm/io/text_format.hpp), timed in one process and
// interleaved with seapkm's own call (one pass of every route per round).
//
// Each limb is a Pinocchio model (joint k = Pinocchio joint k + 1, joint frames at home with world
// orientation); the platform body is lumped onto limb 0's last joint, so limb 0's RNEA includes the
// platform's Newton-Euler wrench. Everything is projected in the world frame: with J_l = data.J
// (spatial Jacobian of the last joint's subtree, world frame, equal for all limbs up to the common
// platform pose) the actuation equations are A u = b, a_l = J_l^-T e_k, b = sum_l J_l^-T tau_l, and
// u does not depend on the frame.
//
// Routes (per sample; the limb IK q..d3q / q..d4q is seapkm's, see below):
//   pinocchio_cpp_full   lean: one computeRNEADerivatives per limb (tau, dtau/dq, dtau/dv, M, J, dJ
//                        in one pass); u by A u = b; du by the chain rule (dtau = dtau/dq dq +
//                        dtau/dv d2q + M d3q, d(J^-T) = -J^-T dJ^T J^-T); d2u by central differences of
//                        du along the trajectory (NON-CAUSAL: sample i's d2u needs du of sample i + 1).
//   pinocchio_cpp_exact  exact: computeRNEADerivatives + ComputeRNEASecondOrderDerivatives per limb;
//                        d2tau from the four second-order tensors and d4q; d2J column i =
//                        oa_i x J_i + ov_i x dJ_i (Pinocchio has no d2J: three cross products per
//                        column from data.ov, data.oa); d2u from the second derivative of A u = b.
//                        Causal, no lookahead.
//   *_ik variants        the same with seapkm's IK (platform_motion, limb_position_ik,
//                        limb_derivative_ik to order 3 / 4) inside the timed loop ("counted on both
//                        sides"); without the suffix the IK is computed once before timing and read.
//   seapkm_full          solve_task_sample, the same samples, in the same rounds.
// Timing as in bench_seapkm.cpp: median over blocks of 64 consecutive samples of the thread's CPU
// time per sample, the routes interleaved pass by pass. Errors: max over all samples where the route is defined (the central difference: samples 1 .. N-2)
// of |route - seapkm| / max over all samples |seapkm|, per quantity. Prints one JSON object.
//
//   seapkm_bench_pinocchio MODEL.txt SAMPLES.txt [--min-seconds S]
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <ctime>
#include <functional>
#include <string>
#include <vector>

#include <Eigen/LU>
#include <pinocchio/algorithm/rnea-derivatives.hpp>
#include <pinocchio/algorithm/rnea-second-order-derivatives.hpp>
#include <pinocchio/multibody/data.hpp>
#include <pinocchio/multibody/joint/joints.hpp>
#include <pinocchio/multibody/model.hpp>

#include "seapkm/algorithm/limb_inverse_kinematics.hpp"
#include "seapkm/algorithm/platform_motion.hpp"
#include "seapkm/seapkm.hpp"

using Clock = std::chrono::steady_clock;
using seapkm::Matrix6;
using seapkm::Vector3;
using seapkm::Vector6;

namespace {

double median(std::vector<double> v) {
  if (v.empty()) return 0.0;
  std::sort(v.begin(), v.end());
  const size_t n = v.size();
  return n % 2 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
}

struct Limb {
  pinocchio::Model m;
  pinocchio::Data d;
  int actuated = 0;  // joint index of the actuator
};

pinocchio::Model limb_model(const seapkm::LimbSpec& ls, const Vector3& gravity, const seapkm::PlatformSpec* platform) {
  pinocchio::Model m;
  pinocchio::JointIndex parent = 0;
  Vector3 prev = Vector3::Zero();
  for (size_t k = 0; k < ls.joints.size(); ++k) {
    const seapkm::JointSpec& j = ls.joints[k];
    const Vector3 axis = j.axis.normalized();
    const bool revolute = j.type == seapkm::JointType::revolute;
    const Vector3 origin = revolute ? j.point : prev;
    const pinocchio::SE3 placement(Eigen::Matrix3d::Identity(), origin - prev);
    const std::string name = "j" + std::to_string(k);
    if (revolute)
      parent = m.addJoint(parent, pinocchio::JointModelRevoluteUnaligned(axis), placement, name);
    else
      parent = m.addJoint(parent, pinocchio::JointModelPrismaticUnaligned(axis), placement, name);
    const seapkm::BodySpec& b = ls.bodies[k];
    if (b.mass > 0)
      m.appendBodyToJoint(parent, pinocchio::Inertia(b.mass, b.com - origin, pinocchio::Symmetric3(b.inertia)),
                          pinocchio::SE3::Identity());
    prev = origin;
  }
  if (platform) {
    const pinocchio::SE3 jMp(platform->home.R, platform->home.r - prev);
    m.appendBodyToJoint(parent,
                        pinocchio::Inertia(platform->mass, platform->com, pinocchio::Symmetric3(platform->inertia)),
                        jMp);
  }
  m.gravity = pinocchio::Motion(gravity, Vector3::Zero());
  return m;
}

inline Vector6 motion_cross(const Vector6& a, const Vector6& b) {  // Pinocchio's (v; w) ordering
  Vector6 r;
  r.head<3>() = a.tail<3>().cross(b.head<3>()) + a.head<3>().cross(b.tail<3>());
  r.tail<3>() = a.tail<3>().cross(b.tail<3>());
  return r;
}

// per-sample inputs of the Pinocchio routes: seapkm's limb joint values and derivatives
struct LimbMotion {
  Matrix6 q, dq, d2q, d3q, d4q;  // column l = limb l
};

struct Out {
  Vector6 u, du, d2u;
};

class PinRoutes {
 public:
  PinRoutes(const seapkm::PkmSpec& spec, const seapkm::PkmModel& model) {
    for (int l = 0; l < model.L; ++l) {
      Limb limb;
      limb.m = limb_model(spec.limbs[l], spec.gravity, l == 0 ? &spec.platform : nullptr);
      limb.d = pinocchio::Data(limb.m);
      limb.actuated = model.actuator_joint[model.limb_actuator_begin[l]];
      limbs.push_back(std::move(limb));
    }
  }

  // u, du (lean route) of one sample
  void lean(const LimbMotion& x, Out& o) {
    Matrix6 A, dA;
    Vector6 b = Vector6::Zero(), db = Vector6::Zero();
    for (size_t l = 0; l < limbs.size(); ++l) {
      Limb& L = limbs[l];
      pinocchio::computeRNEADerivatives(L.m, L.d, x.q.col(l), x.dq.col(l), x.d2q.col(l));
      L.d.M.triangularView<Eigen::StrictlyLower>() = L.d.M.transpose().triangularView<Eigen::StrictlyLower>();
      const Vector6 Q = L.d.tau;
      const Vector6 dQ = L.d.dtau_dq * x.dq.col(l) + L.d.dtau_dv * x.d2q.col(l) + L.d.M * x.d3q.col(l);
      const Matrix6 J = L.d.J, dJ = L.d.dJ;
      lu.compute(J.transpose());
      const Vector6 w = lu.solve(Q);
      const Vector6 a = lu.solve(Vector6::Unit(L.actuated));
      A.col(l) = a;
      dA.col(l) = -lu.solve(dJ.transpose() * a);
      b += w;
      db += lu.solve(dQ - dJ.transpose() * w);
    }
    lu.compute(A);
    o.u = lu.solve(b);
    o.du = lu.solve(db - dA * o.u);
  }

  // u, du, d2u (exact route) of one sample
  void exact(const LimbMotion& x, Out& o) {
    Matrix6 A, dA, d2A;
    Vector6 b = Vector6::Zero(), db = Vector6::Zero(), d2b = Vector6::Zero();
    for (size_t l = 0; l < limbs.size(); ++l) {
      Limb& L = limbs[l];
      pinocchio::Data& d = L.d;
      const auto q = x.q.col(l), dq = x.dq.col(l), d2q = x.d2q.col(l), d3q = x.d3q.col(l), d4q = x.d4q.col(l);
      pinocchio::ComputeRNEASecondOrderDerivatives(L.m, d, q, dq, d2q);
      pinocchio::computeRNEADerivatives(L.m, d, q, dq, d2q);
      d.M.triangularView<Eigen::StrictlyLower>() = d.M.transpose().triangularView<Eigen::StrictlyLower>();
      const Vector6 Q = d.tau;
      const Vector6 dQ = d.dtau_dq * dq + d.dtau_dv * d2q + d.M * d3q;
      // d2tau = dtau/dq d2q + dtau/dv d3q + M d4q + H_qq(dq, dq) + 2 H_qv(dq, d2q) + H_vv(d2q, d2q)
      //         + 2 H_aq(d3q, dq); tensors T(i, j, k) = d2 tau_i / dj dk. Index order checked against
      //         central differences of dtau along the motion: d2tau_dqdv(i, j, k) has q along the
      //         columns j and v along the pages k; d2tau_dadq(i, j, k) a along j, q along k.
      Vector6 d2Q = d.dtau_dq * d2q + d.dtau_dv * d3q + d.M * d4q;
      for (int k = 0; k < 6; ++k)
        for (int j = 0; j < 6; ++j) {
          const double cqq = dq[j] * dq[k], cvq = 2.0 * dq[j] * d2q[k], cvv = d2q[j] * d2q[k],
                       caq = 2.0 * d3q[j] * dq[k];
          for (int i = 0; i < 6; ++i)
            d2Q[i] += d.d2tau_dqdq(i, j, k) * cqq + d.d2tau_dqdv(i, j, k) * cvq + d.d2tau_dvdv(i, j, k) * cvv +
                      d.d2tau_dadq(i, j, k) * caq;
        }
      const Matrix6 J = d.J, dJ = d.dJ;
      Matrix6 d2J;
      for (int i = 0; i < 6; ++i) {
        const Vector6 ov = d.ov[i + 1].toVector(), oa = d.oa[i + 1].toVector();
        d2J.col(i) = motion_cross(oa, J.col(i)) + motion_cross(ov, dJ.col(i));
      }
      lu.compute(J.transpose());
      const Vector6 w = lu.solve(Q);
      const Vector6 dw = lu.solve(dQ - dJ.transpose() * w);
      const Vector6 d2w = lu.solve(d2Q - 2.0 * (dJ.transpose() * dw) - d2J.transpose() * w);
      const Vector6 a = lu.solve(Vector6::Unit(L.actuated));
      const Vector6 da = -lu.solve(dJ.transpose() * a);
      const Vector6 d2a = -lu.solve(2.0 * (dJ.transpose() * da) + d2J.transpose() * a);
      A.col(l) = a;
      dA.col(l) = da;
      d2A.col(l) = d2a;
      b += w;
      db += dw;
      d2b += d2w;
    }
    lu.compute(A);
    o.u = lu.solve(b);
    o.du = lu.solve(db - dA * o.u);
    o.d2u = lu.solve(d2b - 2.0 * dA * o.du - d2A * o.u);
  }

  std::vector<Limb> limbs;
  Eigen::PartialPivLU<Matrix6> lu;
};

// seapkm's IK alone: platform motion, then each limb's position and derivative IK up to max_order
bool seapkm_ik(const seapkm::PkmModel& model, seapkm::PkmData& data, const seapkm::TaskDerivatives& x,
               const seapkm::PkmOptions& options, int max_order, LimbMotion& out) {
  seapkm::platform_motion(model, data, x);
  for (int l = 0; l < model.L; ++l) {
    if (seapkm::limb_position_ik(model, data, l, options) != seapkm::PkmStatus::ok) return false;
    if (seapkm::limb_derivative_ik(model, data, l, options, max_order) != seapkm::PkmStatus::ok) return false;
  }
  out.q = data.q;
  out.dq = data.dq;
  out.d2q = data.d2q;
  out.d3q = data.d3q;
  if (max_order >= 4) out.d4q = data.d4q;
  return true;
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

struct ErrorAcc {  // max |route - ref| over the route's samples, max |ref| over all samples
  double num = 0, den = 0;
  double t_at = 0;
  void ref(const seapkm::ActuatorVector& r) { den = std::max(den, r.cwiseAbs().maxCoeff()); }
  void add(const Vector6& v, const seapkm::ActuatorVector& r, double t) {
    const double e = (v - Vector6(r)).cwiseAbs().maxCoeff();
    if (e > num) {
      num = e;
      t_at = t;
    }
  }
  double rel() const { return den > 0 ? num / den : num; }
};

}  // namespace

int main(int argc, char** argv) {
  if (argc < 3) {
    std::fprintf(stderr, "usage: %s MODEL.txt SAMPLES.txt [--min-seconds S]\n", argv[0]);
    return 2;
  }
  double min_seconds = 2.0;
  for (int a = 3; a < argc; ++a) {
    if (!std::strcmp(argv[a], "--min-seconds") && a + 1 < argc)
      min_seconds = std::atof(argv[++a]);
    else {
      std::fprintf(stderr, "unknown argument %s\n", argv[a]);
      return 2;
    }
  }
  try {
    const seapkm::PkmSpec spec = seapkm::read_model_text(argv[1]);
    const seapkm::PkmModel model = spec.build();
    const seapkm::TaskSamples s = seapkm::read_task_samples_text(argv[2]);
    const size_t N = s.x.size();
    if (N < 3) throw std::runtime_error("too few samples");
    if (!model.twist_space_square || model.L != 6)
      throw std::runtime_error("written for 6 limbs with one actuator each and six task coordinates");
    for (const seapkm::LimbSpec& l : spec.limbs)
      if (l.joints.size() != 6) throw std::runtime_error("written for limbs of six joints");
    const double h = s.t[1] - s.t[0];
    const seapkm::PkmOptions options;

    // reference (seapkm) and the limb motions, once
    seapkm::PkmData data(model);
    std::vector<seapkm::ActuatorVector> ref_u(N), ref_du(N), ref_d2u(N);
    std::vector<LimbMotion> motion(N);
    for (size_t i = 0; i < N; ++i) {
      if (seapkm::solve_task_sample(model, data, s.x[i], options) != seapkm::PkmStatus::ok)
        throw std::runtime_error("seapkm failed at sample " + std::to_string(i));
      ref_u[i] = data.u;
      ref_du[i] = data.du;
      ref_d2u[i] = data.d2u;
      motion[i].q = data.q;
      motion[i].dq = data.dq;
      motion[i].d2q = data.d2q;
      motion[i].d3q = data.d3q;
      motion[i].d4q = data.d4q;
    }

    PinRoutes pin(spec, model);
    // accuracy over the whole trajectory
    ErrorAcc lean_u, lean_du, lean_d2u, ex_u, ex_du, ex_d2u;
    {
      std::vector<Out> lean(N), ex(N);
      for (size_t i = 0; i < N; ++i) {
        pin.lean(motion[i], lean[i]);
        pin.exact(motion[i], ex[i]);
      }
      for (size_t i = 0; i < N; ++i) {
        for (ErrorAcc* e : {&lean_u, &ex_u}) e->ref(ref_u[i]);
        for (ErrorAcc* e : {&lean_du, &ex_du}) e->ref(ref_du[i]);
        for (ErrorAcc* e : {&lean_d2u, &ex_d2u}) e->ref(ref_d2u[i]);
        lean_u.add(lean[i].u, ref_u[i], s.t[i]);
        lean_du.add(lean[i].du, ref_du[i], s.t[i]);
        if (i > 0 && i + 1 < N) lean_d2u.add((lean[i + 1].du - lean[i - 1].du) / (2.0 * h), ref_d2u[i], s.t[i]);
        ex_u.add(ex[i].u, ref_u[i], s.t[i]);
        ex_du.add(ex[i].du, ref_du[i], s.t[i]);
        ex_d2u.add(ex[i].d2u, ref_d2u[i], s.t[i]);
      }
    }

    // the timed routes
    Out o;
    Vector6 ring[3];
    for (Vector6& r : ring) r.setZero();
    Vector6 d2u_cd = Vector6::Zero();
    double sink = 0;
    LimbMotion lm;
    seapkm::PkmData ik_data(model);
    int failures = 0;
    // lean: du of sample i, then d2u of sample i - 1 by the central difference of du (i - 2, i)
    auto lean_step = [&](size_t i, const LimbMotion& x) {
      pin.lean(x, o);
      ring[i % 3] = o.du;
      if (i >= 2) d2u_cd = (ring[i % 3] - ring[(i - 2) % 3]) / (2.0 * h);
      sink += d2u_cd[0] + o.u[0];
    };
    auto lean_pre = [&](size_t i) { lean_step(i, motion[i]); };
    auto lean_ik = [&](size_t i) {
      failures += !seapkm_ik(model, ik_data, s.x[i], options, 3, lm);
      lean_step(i, lm);
    };
    auto exact_pre = [&](size_t i) {
      pin.exact(motion[i], o);
      sink += o.d2u[0];
    };
    auto exact_ik = [&](size_t i) {
      failures += !seapkm_ik(model, ik_data, s.x[i], options, 4, lm);
      pin.exact(lm, o);
      sink += o.d2u[0];
    };
    auto ik3 = [&](size_t i) {
      failures += !seapkm_ik(model, ik_data, s.x[i], options, 3, lm);
      sink += lm.d3q(0, 0);
    };
    auto full = [&](size_t i) {
      failures += seapkm::solve_task_sample(model, data, s.x[i], options) != seapkm::PkmStatus::ok;
      sink += data.d2u[0];
    };
    struct Route {
      const char* key;
      std::function<void(size_t)> f;
      std::vector<double> t;
    };
    std::vector<Route> routes = {{"seapkm_full_ns", full, {}},
                                 {"pinocchio_cpp_full_ns", lean_ik, {}},
                                 {"pinocchio_cpp_full_dyn_ns", lean_pre, {}},
                                 {"pinocchio_cpp_exact_ns", exact_ik, {}},
                                 {"pinocchio_cpp_exact_dyn_ns", exact_pre, {}},
                                 {"seapkm_ik3_ns", ik3, {}}};
    for (Route& r : routes) {  // warm-up
      std::vector<double> dummy;
      time_pass(std::min<size_t>(N, 8 * kBlock), r.f, dummy);
    }
    const auto start = Clock::now();
    int rounds = 0;
    while (rounds < 3 || std::chrono::duration<double>(Clock::now() - start).count() < min_seconds) {
      for (Route& r : routes) time_pass(N, r.f, r.t);  // interleaved: one pass of each per round
      ++rounds;
    }
    if (failures) throw std::runtime_error(std::to_string(failures) + " samples failed while timing");
    std::printf("{\"samples\": %zu, \"rounds\": %d, \"pinocchio_version\": \"%s\"", N, rounds, PINOCCHIO_VERSION);
    for (const Route& r : routes) std::printf(", \"%s\": %.1f", r.key, median(r.t));
    std::printf(
        ", \"pinocchio_cpp_full_u_rel_err\": %.3e, \"pinocchio_cpp_full_du_rel_err\": %.3e, "
        "\"pinocchio_cpp_full_d2u_rel_err\": %.3e, \"pinocchio_cpp_full_d2u_err_at_s\": %.4f, "
        "\"pinocchio_cpp_exact_u_rel_err\": %.3e, \"pinocchio_cpp_exact_du_rel_err\": %.3e, "
        "\"pinocchio_cpp_exact_d2u_rel_err\": %.3e}\n",
        lean_u.rel(), lean_du.rel(), lean_d2u.rel(), lean_d2u.t_at, ex_u.rel(), ex_du.rel(), ex_d2u.rel());
    volatile double keep = sink;  // the timed results are used
    (void)keep;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "error: %s\n", e.what());
    return 1;
  }
  return 0;
}
