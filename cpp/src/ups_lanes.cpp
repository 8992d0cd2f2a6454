// The lane route's glue (docs/performance.md "Limbs as SIMD lanes"): the lane constants of an
// eligible model, the run-time choice of the kernel, and one sample's limbs through it.
#include "ups_lanes.hpp"

#include <atomic>
#include <cmath>
#include <cstdlib>
#include <cstring>

#include "seapkm/algorithm/simd.hpp"
#include "seapkm/model/pkm_data.hpp"
#include "ups_lanes_glue.hpp"

namespace seapkm {

namespace {

bool cpu_has(SimdPath path) noexcept {
  switch (path) {
    case SimdPath::scalar:
    case SimdPath::generic: return true;
#if defined(SEAPKM_LANES_X86) && (defined(__GNUC__) || defined(__clang__))
    case SimdPath::avx2: return __builtin_cpu_supports("avx2") && __builtin_cpu_supports("fma");
    case SimdPath::avx512:
      return __builtin_cpu_supports("avx512f") && __builtin_cpu_supports("avx2") && __builtin_cpu_supports("fma");
#else
    default: return false;
#endif
  }
  return false;
}

SimdPath best_supported() noexcept {
  for (SimdPath p : {SimdPath::avx512, SimdPath::avx2})
    if (cpu_has(p)) return p;
  return SimdPath::generic;
}

SimdPath initial_path() noexcept {
  const char* env = std::getenv("SEAPKM_SIMD");
  SimdPath want = best_supported();
  if (env != nullptr) {
    if (!std::strcmp(env, "scalar")) want = SimdPath::scalar;
    else if (!std::strcmp(env, "generic") || !std::strcmp(env, "sse2")) want = SimdPath::generic;
    else if (!std::strcmp(env, "avx2")) want = SimdPath::avx2;
    else if (!std::strcmp(env, "avx512")) want = SimdPath::avx512;
  }
  return cpu_has(want) ? want : best_supported();
}

std::atomic<int>& path_slot() noexcept {
  static std::atomic<int> slot(static_cast<int>(initial_path()));
  return slot;
}

void set(double (&dst)[lanes::kLanes], int l, double v) noexcept {
  dst[l] = v;
}
void set3(double (&dst)[3][lanes::kLanes], int l, const Vector3& v) noexcept {
  for (int i = 0; i < 3; ++i) dst[i][l] = v[i];
}
void set_angle(double (&dst)[3][lanes::kLanes], int l, double t) noexcept {
  dst[0][l] = t;
  dst[1][l] = std::cos(t);
  dst[2][l] = std::sin(t);
}

}  // namespace

const char* to_string(SimdPath path) noexcept {
  switch (path) {
    case SimdPath::scalar: return "scalar";
    case SimdPath::generic: return "generic";
    case SimdPath::avx2: return "avx2";
    case SimdPath::avx512: return "avx512";
  }
  return "unknown";
}

SimdPath simd_path() noexcept { return static_cast<SimdPath>(path_slot().load(std::memory_order_relaxed)); }

bool simd_path_supported(SimdPath path) noexcept { return cpu_has(path); }

bool set_simd_path(SimdPath path) noexcept {
  if (!cpu_has(path)) return false;
  path_slot().store(static_cast<int>(path), std::memory_order_relaxed);
  return true;
}

bool uses_simd_lanes(const PkmModel& model) noexcept { return model.lane_model != nullptr; }

std::shared_ptr<const lanes::LaneModel> make_lane_model(const PkmModel& model) {
  using lanes::kLanes;
  if (model.L != lanes::kLimbs || !model.twist_space_square || model.redundant ||
      model.n_actuators != lanes::kLimbs)
    return nullptr;
  const int nd = model.limb_dynamic_bodies[0];
  if (nd < 1 || nd > 5) return nullptr;
  const int ka = model.actuator_joint[0];
  for (int l = 0; l < model.L; ++l) {
    const ChainModel& c = model.limbs[l];
    if (!model.ups[l].valid || c.n != 6 || model.limb_dynamic_bodies[l] != nd) return nullptr;
    if (model.actuator_limb[l] != l || model.actuator_joint[l] != ka) return nullptr;
    for (int k = 0; k < 5; ++k) {
      const bool prismatic = k == 2;
      if (!c.B_is_translation[k]) return nullptr;
      if (c.screw_kind[k] != (prismatic ? ScrewKind::translation : ScrewKind::rotation)) return nullptr;
      // the lanes use one axis for the closed form and the chain: they must agree exactly
      const Vector3 e = prismatic ? Vector3(c.X[k].tail<3>()) : Vector3(c.X[k].head<3>());
      if (e != c.joint_specs[k].axis) return nullptr;
      if (k < nd && c.massless(k) != model.limbs[0].massless(k)) return nullptr;
    }
    if (c.type[5] != JointType::revolute) return nullptr;
  }
  auto m = std::make_shared<lanes::LaneModel>();  // value-initialised: all zero
  m->n_dyn = nd;
  m->u_mirror = m->s_mirror = 1;
  for (int l = 0; l < lanes::kLimbs; ++l) {
    m->u_mirror &= model.ups[l].u_mirror ? 1 : 0;
    m->s_mirror &= model.ups[l].s_mirror ? 1 : 0;
  }
  m->actuated_joint = ka;
  for (int k = 0; k < nd; ++k) m->massless[k] = model.limbs[0].massless(k) ? 1 : 0;
  for (int i = 0; i < 3; ++i) m->gravity[i] = model.gravity[i];
  std::memcpy(m->platform_home_R, model.platform_home.R.data(), sizeof m->platform_home_R);
  for (int lane = 0; lane < kLanes; ++lane) {
    const int l = lane < lanes::kLimbs ? lane : 0;  // padding lanes: copies of limb 0
    const ChainModel& c = model.limbs[l];
    const UpsGeometry& g = model.ups[l];
    const auto& j = c.joint_specs;
    for (int k = 0; k < 6; ++k) {
      for (int i = 0; i < 3; ++i) m->axis[k][i][lane] = j[k].axis[i];
      m->lower[k][lane] = c.lower[k];
      m->upper[k][lane] = c.upper[k];
    }
    set3(m->base_center, lane, g.base_center);
    set3(m->platform_point, lane, g.platform_point);
    set(m->home_length, lane, g.home_length);
    set3(m->home_direction, lane, g.home_direction);
    set(m->prismatic_sign, lane, g.prismatic_sign);
    // the constants of the two-axis subproblems, as ups_inverse_kinematics.cpp forms them
    {
      const Vector3 &e1 = j[0].axis, &e2 = j[1].axis, &p = g.home_direction;
      const double c12 = e1.dot(e2);
      set(m->u_c12, lane, c12);
      set(m->u_den, lane, c12 * c12 - 1.0);
      const Vector3 n = e1.cross(e2);
      set3(m->u_n, lane, n);
      set(m->u_nn, lane, n.squaredNorm());
      set(m->u_e2p, lane, e2.dot(p));
      set(m->u_pp, lane, p.squaredNorm());
    }
    {
      const Vector3 &e1 = j[3].axis, &e2 = j[4].axis, &p = j[5].axis;
      const double c12 = e1.dot(e2);
      set(m->s_c12, lane, c12);
      set(m->s_den, lane, c12 * c12 - 1.0);
      const Vector3 n = e1.cross(e2);
      set3(m->s_n, lane, n);
      set(m->s_nn, lane, n.squaredNorm());
      set(m->s_e2p, lane, e2.dot(p));
      set(m->s_pp, lane, p.squaredNorm());
      set3(m->s_v, lane, p.unitOrthogonal());
    }
    set_angle(m->u_phi, lane, g.u_phi);
    set_angle(m->s_phi, lane, g.s_phi);
    set_angle(m->s_psi, lane, g.s_psi);
    for (int k = 0; k < 5; ++k) {
      set3(m->X_axis[k], lane, k == 2 ? Vector3(c.X[k].tail<3>()) : Vector3(c.X[k].head<3>()));
      set3(m->B_r[k], lane, c.B[k].r);
    }
    for (int i = 0; i < 6; ++i) m->X5[i][lane] = c.X[5][i];
    for (int i = 0; i < 9; ++i) m->B5_R[i][lane] = c.B[5].R.data()[i];
    set3(m->B5_r, lane, c.B[5].r);
    for (int k = 0; k < nd; ++k) {
      const SpatialInertia& I = c.M[k];
      set(m->mass[k], lane, I.mass);
      set3(m->com[k], lane, I.com);
      for (int i = 0; i < 9; ++i) m->Theta[k][i][lane] = I.Theta.data()[i];
    }
  }
  return m;
}

bool solve_limbs_lanes(const PkmModel& model, PkmData& data, const PkmOptions& options, bool full) noexcept {
  const SimdPath path = simd_path();
  if (path == SimdPath::scalar || model.lane_model == nullptr) return false;
  const lanes::LaneModel& m = *model.lane_model;
  lanes::LaneInput in;
  lanes::LaneOutput out;
  std::memcpy(in.R_p, data.C_p.R.data(), sizeof in.R_p);
  std::memcpy(in.r_p, data.C_p.r.data(), sizeof in.r_p);
  const Matrix3 RpRh = data.C_p.R * model.platform_home.R.transpose();
  std::memcpy(in.RpRh, RpRh.data(), sizeof in.RpRh);
  std::memcpy(in.V[0], data.V_p.data(), sizeof in.V[0]);
  std::memcpy(in.V[1], data.dV_p.data(), sizeof in.V[1]);
  std::memcpy(in.V[2], data.d2V_p.data(), sizeof in.V[2]);
  std::memcpy(in.V[3], data.d3V_p.data(), sizeof in.V[3]);
  for (int lane = 0; lane < lanes::kLanes; ++lane) {
    const int l = lane < lanes::kLimbs ? lane : 0;
    for (int k = 0; k < 6; ++k) in.q_near[k][lane] = data.q(k, l);
  }
  in.half_tolerance = 0.5 * options.newton_tolerance;
  in.max_condition = options.max_condition;
  in.check_limits = options.check_joint_limits ? 1 : 0;
  in.full = full ? 1 : 0;
  switch (path) {
#if defined(SEAPKM_LANES_X86)
    case SimdPath::avx512: lanes::solve_avx512(m, in, out); break;
    case SimdPath::avx2: lanes::solve_avx2(m, in, out); break;
#endif
    default: lanes::solve_generic(m, in, out); break;
  }
  for (int l = 0; l < lanes::kLimbs; ++l)
    if (!out.ok[l]) return false;  // the scalar route redoes the sample and reports the failure

  const int nd = m.n_dyn, ka = m.actuated_joint;
  Matrix6X* qs[5] = {&data.q, &data.dq, &data.d2q, &data.d3q, &data.d4q};
  const int orders = full ? 5 : 3;  // as the scalar route: the u-only call leaves d3q, d4q
  for (int l = 0; l < lanes::kLimbs; ++l) {
    ChainData& cd = data.limb[l];
    for (int d = 0; d < orders; ++d)
      for (int k = 0; k < 6; ++k) (*qs[d])(k, l) = out.q[d][k][l];
    for (int k = 0; k < 6; ++k) {
      double* R = cd.C[k].R.data();
      for (int i = 0; i < 9; ++i) R[i] = out.C_R[k][i][l];
      for (int i = 0; i < 3; ++i) cd.C[k].r[i] = out.C_r[k][i][l];
      cd.Q[k] = out.Q[0][k][l];
      if (full) {
        cd.dQ[k] = out.Q[1][k][l];
        cd.d2Q[k] = out.Q[2][k][l];
      }
    }
    for (int k = 0; k < nd; ++k)
      for (int i = 0; i < 6; ++i) cd.V[k][i] = out.V[k][i][l];
    double* Ji = data.limb_J_inv[l].data();
    for (int i = 0; i < 36; ++i) Ji[i] = out.J_inv[i][l];
    data.limb_condition[l] = out.cond[l];
    for (int i = 0; i < 6; ++i) {
      data.b[i] += out.w[0][i][l];
      data.A(i, l) = out.a[0][i][l];
    }
    if (full)
      for (int i = 0; i < 6; ++i) {
        data.db[i] += out.w[1][i][l];
        data.d2b[i] += out.w[2][i][l];
        data.dA(i, l) = out.a[1][i][l];
        data.d2A(i, l) = out.a[2][i][l];
      }
    data.theta[l] = data.q(ka, l);
    data.dtheta[l] = data.dq(ka, l);
    data.d2theta[l] = data.d2q(ka, l);
  }
  return true;
}

}  // namespace seapkm
