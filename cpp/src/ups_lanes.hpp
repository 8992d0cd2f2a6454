// Six U-P-S limbs of a hexapod as SIMD lanes (docs/performance.md "Limbs as SIMD lanes").
//
// The lane kernels (ups_lanes_kernel.inl) are compiled once per instruction set in their own
// translation units (generic = the target's baseline, AVX2+FMA, AVX-512). Those units include
// no Eigen header: Eigen's alignment and inline template instances depend on the instruction set,
// so they exchange data with the rest of the library only through the plain structs below
// (doubles, lane index last, 8 lanes: limbs 0..5, lanes 6 and 7 copies of limb 0).
#pragma once

namespace seapkm {
namespace lanes {

constexpr int kLanes = 8;   // storage lanes (AVX-512 width); 6 limbs used
constexpr int kLimbs = 6;

// Per-limb constants, built once with the model (ups_lanes.cpp: make_lane_model).
struct LaneModel {
  // closed-form IK (seapkm::UpsGeometry and the joint axes as given, world, home)
  double axis[6][3][kLanes];       // joint axes
  double base_center[3][kLanes];
  double platform_point[3][kLanes];  // S centre, platform frame
  double home_length[kLanes];
  double home_direction[3][kLanes];
  double prismatic_sign[kLanes];
  // two-axis subproblems: U (axes 0, 1; p = home direction), S (axes 3, 4; p = axis 5)
  double u_c12[kLanes], u_den[kLanes], u_n[3][kLanes], u_nn[kLanes], u_e2p[kLanes], u_pp[kLanes];
  double s_c12[kLanes], s_den[kLanes], s_n[3][kLanes], s_nn[kLanes], s_e2p[kLanes], s_pp[kLanes];
  double s_v[3][kLanes];           // a unit vector normal to axis 5 (fixes the last angle)
  // second branches without trigonometry where every limb allows it (seapkm::UpsGeometry's
  // u_mirror, s_mirror): the constant angles phi, psi with their cosines and sines
  int u_mirror = 0, s_mirror = 0;
  double u_phi[3][kLanes];         // angle, cos, sin
  double s_phi[3][kLanes], s_psi[3][kLanes];
  // chain: body-fixed screw axes of joints 0..4 (world-aligned body frames), B_k translations,
  // the tip joint's general screw X_5 and B_5 (rotation column-major, translation)
  double X_axis[5][3][kLanes];
  double B_r[5][3][kLanes];
  double X5[6][kLanes];
  double B5_R[9][kLanes], B5_r[3][kLanes];
  // bodies 0 .. n_dyn - 1 (the rest are massless): spatial inertia (mass, com, Theta column-major)
  double mass[5][kLanes], com[5][3][kLanes], Theta[5][9][kLanes];
  double lower[6][kLanes], upper[6][kLanes];
  // shared by all lanes
  double gravity[3];
  double platform_home_R[9];       // column-major
  int n_dyn = 0;                   // bodies with mass (equal for all limbs), <= 5
  int massless[5] = {0, 0, 0, 0, 0};
  int actuated_joint = 2;          // the one actuated joint of every limb
};

// Per-sample input: the platform motion (body twist derivatives, no gravity) and the warm start.
struct LaneInput {
  double R_p[9], r_p[3];           // platform pose, R column-major
  double RpRh[9];                  // R_p R_home^T, column-major
  double V[4][6];                  // V_p, dV_p, d2V_p, d3V_p
  double q_near[6][kLanes];
  double half_tolerance = 0.0;     // the closed form is accepted below this pose residual
  double max_condition = 0.0;
  int check_limits = 1;
  int full = 1;                    // 1: to d4q, d2u; 0: u only (to d2q, the twists to dV, W)
};

// Per-sample output of the lanes (u only: the derivatives beyond d2q, dQ, d2Q, dw, d2w, da, d2a
// are zero). ok[l] == 0: that limb needs the scalar route (unreachable,
// residual, joint limit, condition, non-finite), which then also reports the failure.
struct LaneOutput {
  double q[5][6][kLanes];          // q, dq, d2q, d3q, d4q
  double C_R[6][9][kLanes], C_r[6][3][kLanes];  // world pose of every body, R column-major
  double V[5][6][kLanes];          // body twists of the bodies with mass
  double J_inv[36][kLanes];        // column-major
  double cond[kLanes];
  double Q[3][6][kLanes];          // joint forces Q, dQ, d2Q
  double w[3][6][kLanes];          // J^-T Q and its derivatives
  double a[3][6][kLanes];          // J^-T e_k and its derivatives
  int ok[kLanes];
};

// The kernels, one per instruction set compiled in (ups_lanes_*.cpp)
void solve_generic(const LaneModel& m, const LaneInput& in, LaneOutput& out) noexcept;
void solve_avx2(const LaneModel& m, const LaneInput& in, LaneOutput& out) noexcept;
void solve_avx512(const LaneModel& m, const LaneInput& in, LaneOutput& out) noexcept;

// Lane-wise atan2 of the kernels (tests: accuracy against std::atan2), n values
void atan2_generic(const double* y, const double* x, double* r, int n) noexcept;
void atan2_avx2(const double* y, const double* x, double* r, int n) noexcept;
void atan2_avx512(const double* y, const double* x, double* r, int n) noexcept;

}  // namespace lanes
}  // namespace seapkm
