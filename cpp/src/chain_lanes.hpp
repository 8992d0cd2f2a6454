// Limbs of up to six one-DOF joints (planar 3-RRR, five-bar, Delta, redundant 4-RRR, hexapods of
// limbs other than U-P-S such as 6-RUS) as SIMD lanes, in every model but the hexapod of six U-P-S
// limbs (ups_lanes.hpp): limbs of equal structure form a group, one limb per lane
// (docs/performance.md "Limbs as SIMD lanes", general models). The position IK stays scalar
// (chain_position_ik.hpp); the lanes take what follows it: the left inverse J^+ (J^-1 for six
// joints), dq .. d4q with the Jacobian derivatives and the consistency checks (fewer than six
// joints), the body twists and wrenches with their derivatives, and the projections J^+T Q,
// J^+T e_k with theirs.
//
// As for the U-P-S lanes (ups_lanes.hpp), the kernels (chain_lanes_kernel.inl) are compiled once
// per instruction set in units that include no Eigen header; they see only these plain structs
// (doubles, lane index last).
#pragma once

namespace seapkm {
namespace chain_lanes {

constexpr int kLanes = 8;      // storage lanes per group (AVX-512 width)
constexpr int kMaxJoints = 6;
constexpr int kMaxGroups = 4;  // more distinct limb structures: the scalar route

// One group's constants: limbs of the same joint count, bodies with mass and actuated joints.
struct GroupModel {
  int n = 0;                     // joints per limb
  int n_dyn = 0;                 // bodies 0 .. n_dyn - 1 carry mass (the rest transmit nothing)
  int count = 0;                 // limbs in the group (lanes used; the rest copy lane 0)
  int limb[kLanes] = {};         // model limb index of each lane
  int massless[kMaxJoints] = {}; // body k is massless in every limb of the group
  int n_act = 0;                 // actuated joints per limb
  int act_joint[kMaxJoints] = {};
  double X[kMaxJoints][6][kLanes];  // body-fixed joint screws
  double mass[kMaxJoints][kLanes], com[kMaxJoints][3][kLanes], Theta[kMaxJoints][9][kLanes];
};

struct Model {
  int n_groups = 0;
  double gravity[3] = {0, 0, 0};
  GroupModel group[kMaxGroups];
};

// Per group and sample: what the scalar position IK left (terminal Jacobian, relative poses).
struct GroupInput {
  double J[6][kMaxJoints][kLanes];          // J(i, k), terminal frame
  double C_R[kMaxJoints][9][kLanes];        // C_rel of body k: rotation, column-major
  double C_r[kMaxJoints][3][kLanes];
};

struct SampleInput {
  double V[4][6];  // V_p, dV_p, d2V_p, d3V_p
  double max_condition = 0.0;
  double consistency_tolerance = 0.0;
  int full = 1;    // 1: to d4q, d2Q, d2w; 0: u only (to d2q, Q, w, a)
};

// ok[lane] == 0: that limb needs the scalar route (singular, inconsistent motion, non-finite),
// which then redoes the sample and reports the failure.
struct GroupOutput {
  double dq[4][kMaxJoints][kLanes];    // dq, d2q, d3q, d4q
  double J_plus[kMaxJoints][6][kLanes];
  double cond[kLanes];
  double Q[3][kMaxJoints][kLanes];     // Q, dQ, d2Q
  double V[kMaxJoints][6][kLanes];     // body twists of the bodies with mass (0 .. n_dyn - 1)
  double w[3][6][kLanes];              // J^+T Q and its derivatives
  double a[3][kMaxJoints][6][kLanes];  // J^+T e_k of actuated joint act_joint[j], derivatives
  int ok[kLanes];
};

void solve_group_generic(const GroupModel& g, const double gravity[3], const SampleInput& s, const GroupInput& in,
                         GroupOutput& out) noexcept;
void solve_group_avx2(const GroupModel& g, const double gravity[3], const SampleInput& s, const GroupInput& in,
                      GroupOutput& out) noexcept;
void solve_group_avx512(const GroupModel& g, const double gravity[3], const SampleInput& s, const GroupInput& in,
                        GroupOutput& out) noexcept;

}  // namespace chain_lanes
}  // namespace seapkm
