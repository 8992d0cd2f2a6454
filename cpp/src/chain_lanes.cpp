// The general-limb lane route's glue (docs/performance.md "Limbs as SIMD lanes", general models):
// grouping the limbs of a model into lanes, and one sample's limbs through the kernel of the path
// selected for the U-P-S lanes (seapkm/algorithm/simd.hpp).
#include "chain_lanes_glue.hpp"

#include <cstring>

#include "chain_position_ik.hpp"

#include "seapkm/algorithm/simd.hpp"

namespace seapkm {

namespace {

constexpr int kMaxLaneLimbs = chain_lanes::kMaxGroups * chain_lanes::kLanes;

// limbs of one group: the same joint count, bodies with mass (and which are massless) and
// actuated joints, so one instruction stream serves them all
bool same_structure(const PkmModel& model, int a, int b) {
  const ChainModel &ca = model.limbs[a], &cb = model.limbs[b];
  if (ca.n != cb.n || model.limb_dynamic_bodies[a] != model.limb_dynamic_bodies[b]) return false;
  for (int k = 0; k < model.limb_dynamic_bodies[a]; ++k)
    if (ca.massless(k) != cb.massless(k)) return false;
  const int na = model.limb_actuator_begin[a + 1] - model.limb_actuator_begin[a];
  if (na != model.limb_actuator_begin[b + 1] - model.limb_actuator_begin[b]) return false;
  for (int j = 0; j < na; ++j)
    if (model.actuator_joint[model.limb_actuator_begin[a] + j] != model.actuator_joint[model.limb_actuator_begin[b] + j])
      return false;
  return true;
}

void fill_lane(const PkmModel& model, chain_lanes::GroupModel& g, int lane, int l) {
  const ChainModel& c = model.limbs[l];
  for (int k = 0; k < c.n; ++k)
    for (int i = 0; i < 6; ++i) g.X[k][i][lane] = c.X[k][i];
  for (int k = 0; k < g.n_dyn; ++k) {
    const SpatialInertia& I = c.M[k];
    g.mass[k][lane] = I.mass;
    for (int i = 0; i < 3; ++i) g.com[k][i][lane] = I.com[i];
    for (int i = 0; i < 9; ++i) g.Theta[k][i][lane] = I.Theta.data()[i];
  }
}

}  // namespace

std::shared_ptr<const chain_lanes::Model> make_chain_lane_model(const PkmModel& model) {
  using chain_lanes::kLanes;
  if (model.lane_model != nullptr || model.L < 1 || model.L > kMaxLaneLimbs) return nullptr;
  for (int l = 0; l < model.L; ++l)
    if (model.limbs[l].n > chain_lanes::kMaxJoints || model.limb_dynamic_bodies[l] < 1) return nullptr;
  auto m = std::make_shared<chain_lanes::Model>();  // value-initialised: all zero
  for (int i = 0; i < 3; ++i) m->gravity[i] = model.gravity[i];
  for (int l = 0; l < model.L; ++l) {
    int gi = 0;
    while (gi < m->n_groups && !(m->group[gi].count < kLanes && same_structure(model, m->group[gi].limb[0], l))) ++gi;
    if (gi == m->n_groups) {
      if (gi == chain_lanes::kMaxGroups) return nullptr;
      chain_lanes::GroupModel& g = m->group[m->n_groups++];
      const ChainModel& c = model.limbs[l];
      g.n = c.n;
      g.n_dyn = model.limb_dynamic_bodies[l];
      for (int k = 0; k < g.n_dyn; ++k) g.massless[k] = c.massless(k) ? 1 : 0;
      g.n_act = model.limb_actuator_begin[l + 1] - model.limb_actuator_begin[l];
      for (int j = 0; j < g.n_act; ++j) g.act_joint[j] = model.actuator_joint[model.limb_actuator_begin[l] + j];
    }
    chain_lanes::GroupModel& g = m->group[gi];
    g.limb[g.count++] = l;
  }
  // lanes past a group's limbs compute copies of its first limb (never read)
  for (int gi = 0; gi < m->n_groups; ++gi) {
    chain_lanes::GroupModel& g = m->group[gi];
    for (int lane = 0; lane < kLanes; ++lane) fill_lane(model, g, lane, g.limb[lane < g.count ? lane : 0]);
  }
  return m;
}

bool uses_chain_lanes(const PkmModel& model) noexcept { return model.chain_lane_model != nullptr; }

namespace {

void restore_warm_start(PkmData& data, int L, const double (&q_saved)[kMaxLaneLimbs][6]) noexcept {
  for (int l = 0; l < L; ++l)
    for (int k = 0; k < 6; ++k) data.q(k, l) = q_saved[l][k];
}

// Every limb's position IK as the lanes route computes it; false (q restored, diagnostics clean)
// if one fails: the scalar route then redoes the sample from the same warm start.
bool chain_positions(const PkmModel& model, PkmData& data, const PkmOptions& options,
                     double (&q_saved)[kMaxLaneLimbs][6]) noexcept {
  const int L = model.L;
  for (int l = 0; l < L; ++l)
    for (int k = 0; k < 6; ++k) q_saved[l][k] = data.q(k, l);
  for (int l = 0; l < L; ++l)
    if (!chain_lanes_position_ik(model, data, l, options)) {
      restore_warm_start(data, L, q_saved);
      return false;
    }
  return true;
}

}  // namespace

bool chain_lanes_track_positions(const PkmModel& model, PkmData& data, const PkmOptions& options) noexcept {
  if (simd_path() == SimdPath::scalar || model.chain_lane_model == nullptr) return false;
  double q_saved[kMaxLaneLimbs][6];
  return chain_positions(model, data, options, q_saved);
}

bool solve_limbs_chain_lanes(const PkmModel& model, PkmData& data, const PkmOptions& options, bool full) noexcept {
  using chain_lanes::kLanes;
  const SimdPath path = simd_path();
  if (path == SimdPath::scalar || model.chain_lane_model == nullptr) return false;
  const chain_lanes::Model& m = *model.chain_lane_model;
  const int L = model.L;
  // the warm start, restored if the sample goes to the scalar route, so that it starts where it would have
  double q_saved[kMaxLaneLimbs][6];
  auto to_scalar = [&]() {
    restore_warm_start(data, L, q_saved);
    data.status = PkmStatus::ok;
    data.failed_limb = data.failed_joint = data.failed_order = -1;
    data.failed_value = 0.0;
    return false;
  };
  // the position IK: the scalar route's Newton with cheaper steps (chain_position_ik.cpp); it leaves
  // the poses and the terminal Jacobian for the lanes
  if (!chain_positions(model, data, options, q_saved)) return to_scalar();

  chain_lanes::SampleInput s;
  std::memcpy(s.V[0], data.V_p.data(), sizeof s.V[0]);
  std::memcpy(s.V[1], data.dV_p.data(), sizeof s.V[1]);
  std::memcpy(s.V[2], data.d2V_p.data(), sizeof s.V[2]);
  std::memcpy(s.V[3], data.d3V_p.data(), sizeof s.V[3]);
  s.max_condition = options.max_condition;
  s.consistency_tolerance = options.consistency_tolerance;
  s.full = full ? 1 : 0;
  chain_lanes::GroupInput in;
  chain_lanes::GroupOutput out[chain_lanes::kMaxGroups];
  for (int gi = 0; gi < m.n_groups; ++gi) {
    const chain_lanes::GroupModel& g = m.group[gi];
    for (int lane = 0; lane < kLanes; ++lane) {
      const ChainData& cd = data.limb[g.limb[lane < g.count ? lane : 0]];
      for (int k = 0; k < g.n; ++k) {
        for (int i = 0; i < 6; ++i) in.J[i][k][lane] = cd.J(i, k);
        const double* R = cd.C_rel[k].R.data();
        for (int i = 0; i < 9; ++i) in.C_R[k][i][lane] = R[i];
        for (int i = 0; i < 3; ++i) in.C_r[k][i][lane] = cd.C_rel[k].r[i];
      }
    }
    chain_lanes::GroupOutput& o = out[gi];
    switch (path) {
#if defined(SEAPKM_LANES_X86)
      case SimdPath::avx512: chain_lanes::solve_group_avx512(g, m.gravity, s, in, o); break;
      case SimdPath::avx2: chain_lanes::solve_group_avx2(g, m.gravity, s, in, o); break;
#endif
      default: chain_lanes::solve_group_generic(g, m.gravity, s, in, o); break;
    }
    for (int lane = 0; lane < g.count; ++lane)
      if (!o.ok[lane]) return to_scalar();
  }

  Matrix6X* qs[4] = {&data.dq, &data.d2q, &data.d3q, &data.d4q};
  const int orders = full ? 4 : 2;  // as the scalar route: the u-only call leaves d3q, d4q
  for (int gi = 0; gi < m.n_groups; ++gi) {
    const chain_lanes::GroupModel& g = m.group[gi];
    const chain_lanes::GroupOutput& o = out[gi];
    for (int lane = 0; lane < g.count; ++lane) {
      const int l = g.limb[lane], n = g.n;
      ChainData& cd = data.limb[l];
      for (int d = 0; d < orders; ++d)
        for (int k = 0; k < n; ++k) (*qs[d])(k, l) = o.dq[d][k][lane];
      Matrix6& Jp = data.limb_J_inv[l];
      Jp.setZero();
      for (int k = 0; k < n; ++k)
        for (int i = 0; i < 6; ++i) Jp(k, i) = o.J_plus[k][i][lane];
      data.limb_condition[l] = o.cond[lane];
      for (int k = 0; k < g.n_dyn; ++k)
        for (int i = 0; i < 6; ++i) cd.V[k][i] = o.V[k][i][lane];
      for (int k = 0; k < n; ++k) {
        cd.Q[k] = o.Q[0][k][lane];
        if (full) {
          cd.dQ[k] = o.Q[1][k][lane];
          cd.d2Q[k] = o.Q[2][k][lane];
        }
      }
      for (int i = 0; i < 6; ++i) data.b[i] += o.w[0][i][lane];
      if (full)
        for (int i = 0; i < 6; ++i) {
          data.db[i] += o.w[1][i][lane];
          data.d2b[i] += o.w[2][i][lane];
        }
      for (int j = 0; j < g.n_act; ++j) {
        const int a = model.limb_actuator_begin[l] + j, k = g.act_joint[j];
        for (int i = 0; i < 6; ++i) {
          data.A(i, a) = o.a[0][j][i][lane];
          if (full) {
            data.dA(i, a) = o.a[1][j][i][lane];
            data.d2A(i, a) = o.a[2][j][i][lane];
          }
        }
        data.theta[a] = data.q(k, l);
        data.dtheta[a] = data.dq(k, l);
        data.d2theta[a] = data.d2q(k, l);
      }
    }
  }
  return true;
}

}  // namespace seapkm
