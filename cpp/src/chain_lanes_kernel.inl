// Limbs of fewer than six joints as SIMD lanes, one limb per lane (chain_lanes.hpp). Included by
// chain_lanes_{generic,avx2,avx512}.cpp with
//   SEAPKM_CHAIN_LANES_W      lanes per vector (2, 4 or 8 doubles)
//   SEAPKM_CHAIN_LANES_SOLVE  name of the exported solve function
// GCC/Clang vector extensions lowered to the unit's instruction set; everything but the exported
// function has internal linkage and no Eigen header is included (one unit per instruction set
// must not share inline code with another).
//
// The algorithms are the scalar route's (limb_inverse_kinematics.cpp, jacobian_derivatives.cpp,
// twist_derivatives.cpp, inverse_dynamics_dt.cpp, actuator_forces.cpp) lane-wise; J^+ is the
// scalar route's modified Gram-Schmidt QR (limb_inverse_kinematics.cpp, left_inverse_qr).
#if defined(__x86_64__) || defined(__i386__)
#include <immintrin.h>
#endif
#pragma GCC diagnostic ignored "-Wuninitialized"
#pragma GCC diagnostic ignored "-Wmaybe-uninitialized"

#include "chain_lanes.hpp"

namespace seapkm {
namespace chain_lanes {
namespace {

constexpr int W = SEAPKM_CHAIN_LANES_W;
typedef double vd __attribute__((vector_size(W * 8)));
typedef long long vl __attribute__((vector_size(W * 8)));

inline vd ld(const double* p) noexcept {
  vd v;
  __builtin_memcpy(&v, p, sizeof v);
  return v;
}
inline void st(double* p, vd v) noexcept { __builtin_memcpy(p, &v, sizeof v); }
inline vd bc(double s) noexcept {
  vd v = {};
  return v + s;
}
inline vd vsqrt(vd a) noexcept {
#if SEAPKM_CHAIN_LANES_W == 8 && defined(__AVX512F__)
  return (vd)_mm512_sqrt_pd((__m512d)a);
#elif SEAPKM_CHAIN_LANES_W == 4 && defined(__AVX__)
  return (vd)_mm256_sqrt_pd((__m256d)a);
#elif SEAPKM_CHAIN_LANES_W == 2 && defined(__SSE2__)
  return (vd)_mm_sqrt_pd((__m128d)a);
#else
  vd r;
  for (int i = 0; i < W; ++i) r[i] = __builtin_sqrt(a[i]);
  return r;
#endif
}
constexpr long long kAbsMask = 0x7fffffffffffffffLL;
inline vd vabs(vd a) noexcept { return (vd)((vl)a & kAbsMask); }
inline vd vmax(vd a, vd b) noexcept { return a > b ? a : b; }

struct v3 {
  vd x, y, z;
};
inline v3 operator+(const v3& a, const v3& b) noexcept { return {a.x + b.x, a.y + b.y, a.z + b.z}; }
inline v3 operator-(const v3& a, const v3& b) noexcept { return {a.x - b.x, a.y - b.y, a.z - b.z}; }
inline v3 operator-(const v3& a) noexcept { return {-a.x, -a.y, -a.z}; }
inline v3 operator*(vd s, const v3& a) noexcept { return {s * a.x, s * a.y, s * a.z}; }
inline vd dot(const v3& a, const v3& b) noexcept { return a.x * b.x + a.y * b.y + a.z * b.z; }
inline v3 cross(const v3& a, const v3& b) noexcept {
  return {a.y * b.z - a.z * b.y, a.z * b.x - a.x * b.z, a.x * b.y - a.y * b.x};
}
inline v3 zero3() noexcept { return {bc(0), bc(0), bc(0)}; }

// 3 x 3, column-major
struct m3 {
  v3 c[3];
};
inline v3 mul(const m3& M, const v3& v) noexcept { return v.x * M.c[0] + v.y * M.c[1] + v.z * M.c[2]; }
inline v3 mulT(const m3& M, const v3& v) noexcept { return {dot(M.c[0], v), dot(M.c[1], v), dot(M.c[2], v)}; }

struct v6 {
  v3 h, t;  // angular, linear (twists); moment, force (wrenches)
};
inline v6 operator+(const v6& a, const v6& b) noexcept { return {a.h + b.h, a.t + b.t}; }
inline v6 operator-(const v6& a, const v6& b) noexcept { return {a.h - b.h, a.t - b.t}; }
inline v6 operator*(vd s, const v6& a) noexcept { return {s * a.h, s * a.t}; }
inline v6 operator*(double s, const v6& a) noexcept { return {bc(s) * a.h, bc(s) * a.t}; }
inline v6& operator+=(v6& a, const v6& b) noexcept { return a = a + b; }
inline v6& operator-=(v6& a, const v6& b) noexcept { return a = a - b; }
inline vd dot6(const v6& a, const v6& b) noexcept { return dot(a.h, b.h) + dot(a.t, b.t); }
inline v6 zero6() noexcept { return {zero3(), zero3()}; }
// ad_X Y and ad_X^T W (seapkm/lie/adjoint.hpp)
inline v6 ad(const v6& X, const v6& Y) noexcept { return {cross(X.h, Y.h), cross(X.t, Y.h) + cross(X.h, Y.t)}; }
inline v6 ad_dual(const v6& X, const v6& Wr) noexcept {
  return {-cross(X.h, Wr.h) - cross(X.t, Wr.t), -cross(X.h, Wr.t)};
}
inline vd& comp(v6& a, int i) noexcept {
  v3& b = i < 3 ? a.h : a.t;
  const int j = i % 3;
  return j == 0 ? b.x : (j == 1 ? b.y : b.z);
}
inline vd comp(const v6& a, int i) noexcept { return comp(const_cast<v6&>(a), i); }
inline v6 bc6(const double* p) noexcept {
  return {{bc(p[0]), bc(p[1]), bc(p[2])}, {bc(p[3]), bc(p[4]), bc(p[5])}};
}

// A pose C = (R, r): Ad_C^-1 on a twist, Ad_C^-T on a wrench (seapkm/lie/adjoint.hpp)
struct pose {
  m3 R;
  v3 r;
};
inline v6 Ad_inv(const pose& C, const v6& X) noexcept { return {mulT(C.R, X.h), mulT(C.R, X.t - cross(C.r, X.h))}; }
inline v6 Ad_inv_T(const pose& C, const v6& Wr) noexcept {
  const v3 f = mul(C.R, Wr.t);
  return {mul(C.R, Wr.h) + cross(C.r, f), f};
}

// spatial inertia (mass, com, Theta about the frame origin) applied to a twist
struct inertia {
  vd m;
  v3 c;
  m3 Theta;
};
inline v6 apply(const inertia& I, const v6& V) noexcept {
  return {mul(I.Theta, V.h) + I.m * cross(I.c, V.t), I.m * (V.t - cross(I.c, V.h))};
}

// rhs - J x checked as the scalar route's consistent(): |rhs - J x|_inf <= tol (|rhs|_inf + 1e-3)
inline vl consistent(const v6 (&J)[kMaxJoints], int n, const v6& rhs, const vd* x, double tol) noexcept {
  vd res = bc(0), mag = bc(0);
  for (int i = 0; i < 6; ++i) {
    vd r = comp(rhs, i);
    mag = vmax(mag, vabs(r));
    for (int k = 0; k < n; ++k) r -= comp(J[k], i) * x[k];
    res = vmax(res, vabs(r));
  }
  return res <= tol * (mag + 1e-3);
}

// x = J^+ rhs (rows of J^+ as 6-vectors)
inline void solve_rates(const v6 (&Jp)[kMaxJoints], int n, const v6& rhs, vd* x) noexcept {
  for (int k = 0; k < n; ++k) x[k] = dot6(Jp[k], rhs);
}

// J^+T y for a joint-space y
inline v6 project(const v6 (&Jp)[kMaxJoints], int n, const vd* y) noexcept {
  v6 r = zero6();
  for (int k = 0; k < n; ++k) r += y[k] * Jp[k];
  return r;
}

void solve_chunk(const GroupModel& g, const double gravity[3], const SampleInput& s, const GroupInput& in,
                 GroupOutput& out, int o) noexcept {
  const int n = g.n, nd = g.n_dyn;
  const bool full = s.full != 0;
  vl ok = bc(0) == 0.0;  // all true

  // terminal Jacobian columns
  v6 J[kMaxJoints];
  for (int k = 0; k < n; ++k)
    for (int i = 0; i < 6; ++i) comp(J[k], i) = ld(in.J[i][k] + o);

  // J^+ = R^-1 Q^T from J = Q R by modified Gram-Schmidt (Q: n orthonormal columns, R upper):
  // rounding grows with cond(J), where the normal equations' grows with cond(J)^2
  // (docs/performance.md, general models); the rows of J^+ by back substitution
  v6 Qc[kMaxJoints];
  vd R[kMaxJoints][kMaxJoints], inv_diag[kMaxJoints];
  for (int j = 0; j < n; ++j) {
    v6 v = J[j];
    for (int i = 0; i < j; ++i) {
      R[i][j] = dot6(Qc[i], v);
      v = v - R[i][j] * Qc[i];
    }
    vd d = dot6(v, v);
    ok &= d > 0.0;
    d = d > 0.0 ? d : bc(1.0);  // a singular lane fails; keep the others finite
    inv_diag[j] = 1.0 / vsqrt(d);
    Qc[j] = inv_diag[j] * v;
  }
  v6 Jp[kMaxJoints];  // rows of J^+
  for (int k = n - 1; k >= 0; --k) {
    v6 r = Qc[k];
    for (int m = k + 1; m < n; ++m) r = r - R[k][m] * Jp[m];
    Jp[k] = inv_diag[k] * r;
  }
  // 1-norm condition number |J|_1 |J^+|_1, as the scalar route
  {
    vd nJ = bc(0), nJp = bc(0);
    for (int k = 0; k < n; ++k) {
      vd c = bc(0);
      for (int i = 0; i < 6; ++i) c += vabs(comp(J[k], i));
      nJ = vmax(nJ, c);
    }
    for (int i = 0; i < 6; ++i) {
      vd c = bc(0);
      for (int k = 0; k < n; ++k) c += vabs(comp(Jp[k], i));
      nJp = vmax(nJp, c);
    }
    const vd cond = nJ * nJp;
    ok &= cond <= s.max_condition;
    st(out.cond + o, cond);
  }

  // dq .. d4q, each order after the Jacobian derivative it needs (suffix sums over j > k)
  const double tol = s.consistency_tolerance;
  const v6 Vp = bc6(s.V[0]), dVp = bc6(s.V[1]), d2Vp = bc6(s.V[2]), d3Vp = bc6(s.V[3]);
  vd q1[kMaxJoints], q2[kMaxJoints], q3[kMaxJoints] = {}, q4[kMaxJoints] = {};
  v6 dJ[kMaxJoints], d2J[kMaxJoints], d3J[kMaxJoints], S[kMaxJoints], dS[kMaxJoints];
  solve_rates(Jp, n, Vp, q1);
  if (n < 6) ok &= consistent(J, n, Vp, q1, tol);
  {
    v6 T = zero6();
    for (int k = n - 1; k >= 0; --k) {
      S[k] = T;
      dJ[k] = k == n - 1 ? zero6() : ad(J[k], T);  // the terminal column is constant
      T += q1[k] * J[k];
    }
    v6 rhs = dVp;
    for (int k = 0; k < n; ++k) rhs -= q1[k] * dJ[k];
    solve_rates(Jp, n, rhs, q2);
    if (n < 6) ok &= consistent(J, n, rhs, q2, tol);
  }
  if (full) {
    v6 T = zero6();
    for (int k = n - 1; k >= 0; --k) {
      dS[k] = T;
      d2J[k] = k == n - 1 ? zero6() : ad(dJ[k], S[k]) + ad(J[k], T);
      T += q1[k] * dJ[k] + q2[k] * J[k];
    }
    v6 rhs = d2Vp;
    for (int k = 0; k < n; ++k) rhs -= (2.0 * q2[k]) * dJ[k] + q1[k] * d2J[k];
    solve_rates(Jp, n, rhs, q3);
    if (n < 6) ok &= consistent(J, n, rhs, q3, tol);
    T = zero6();
    for (int k = n - 1; k >= 0; --k) {
      d3J[k] = k == n - 1 ? zero6() : ad(d2J[k], S[k]) + 2.0 * ad(dJ[k], dS[k]) + ad(J[k], T);
      T += q1[k] * d2J[k] + (2.0 * q2[k]) * dJ[k] + q3[k] * J[k];
    }
    rhs = d3Vp;
    for (int k = 0; k < n; ++k) rhs -= (3.0 * q3[k]) * dJ[k] + (3.0 * q2[k]) * d2J[k] + q1[k] * d3J[k];
    solve_rates(Jp, n, rhs, q4);
    if (n < 6) ok &= consistent(J, n, rhs, q4, tol);
  }

  // twists of the bodies with mass, base to tip (the ground at rest, gravity as its acceleration)
  v6 X[kMaxJoints], V[kMaxJoints], dV[kMaxJoints], d2V[kMaxJoints], d3V[kMaxJoints];
  pose C[kMaxJoints];
  for (int k = 0; k < nd; ++k) {
    for (int i = 0; i < 6; ++i) comp(X[k], i) = ld(g.X[k][i] + o);
    for (int c = 0; c < 3; ++c) {
      C[k].R.c[c] = {ld(in.C_R[k][3 * c] + o), ld(in.C_R[k][3 * c + 1] + o), ld(in.C_R[k][3 * c + 2] + o)};
    }
    C[k].r = {ld(in.C_r[k][0] + o), ld(in.C_r[k][1] + o), ld(in.C_r[k][2] + o)};
  }
  {
    v6 sV = zero6(), sdV = zero6(), sd2V = zero6(), sd3V = zero6();
    sdV.t = {bc(-gravity[0]), bc(-gravity[1]), bc(-gravity[2])};
    for (int k = 0; k < nd; ++k) {
      const bool base = k == 0;
      const v6& Xk = X[k];
      V[k] = (base ? zero6() : Ad_inv(C[k], sV)) + q1[k] * Xk;
      const v6 aV = ad(Xk, V[k]);
      dV[k] = Ad_inv(C[k], sdV) - q1[k] * aV + q2[k] * Xk;
      if (full) {
        const v6 Ad_d2V_prev = base ? zero6() : Ad_inv(C[k], sd2V);
        d2V[k] = Ad_d2V_prev - ad(Xk, q2[k] * V[k] + (2.0 * q1[k]) * dV[k] + (q1[k] * q1[k]) * aV) + q3[k] * Xk;
        d3V[k] = (base ? zero6() : Ad_inv(C[k], sd3V)) - q1[k] * ad(Xk, Ad_d2V_prev) -
                 ad(Xk, q3[k] * V[k] + (3.0 * q2[k]) * dV[k] + (2.0 * q1[k]) * d2V[k] +
                            ad(Xk, (q1[k] * q1[k]) * dV[k] + (2.0 * q1[k] * q2[k]) * V[k])) +
                 q4[k] * Xk;
        sd2V = d2V[k];
        sd3V = d3V[k];
      }
      sV = V[k];
      sdV = dV[k];
    }
  }

  // wrenches tip to base and the joint forces; the outer massless bodies transmit nothing
  vd Q[3][kMaxJoints];
  for (int k = 0; k < n; ++k) Q[0][k] = Q[1][k] = Q[2][k] = bc(0);
  {
    v6 Wo = zero6(), dWo = zero6(), d2Wo = zero6();
    for (int k = nd - 1; k >= 0; --k) {
      v6 Wk = Wo, dWk = dWo, d2Wk = d2Wo;
      if (!g.massless[k]) {
        inertia I;
        I.m = ld(g.mass[k] + o);
        I.c = {ld(g.com[k][0] + o), ld(g.com[k][1] + o), ld(g.com[k][2] + o)};
        for (int c = 0; c < 3; ++c)
          I.Theta.c[c] = {ld(g.Theta[k][3 * c] + o), ld(g.Theta[k][3 * c + 1] + o), ld(g.Theta[k][3 * c + 2] + o)};
        const v6 MV = apply(I, V[k]), MdV = apply(I, dV[k]);
        Wk += MdV - ad_dual(V[k], MV);
        if (full) {
          const v6 Md2V = apply(I, d2V[k]);
          dWk += Md2V - ad_dual(V[k], MdV) - ad_dual(dV[k], MV);
          d2Wk += apply(I, d3V[k]) - ad_dual(V[k], Md2V) - 2.0 * ad_dual(dV[k], MdV) - ad_dual(d2V[k], MV);
        }
      }
      const v6& Xk = X[k];
      Q[0][k] = dot6(Xk, Wk);
      if (full) {
        Q[1][k] = dot6(Xk, dWk);
        Q[2][k] = dot6(Xk, d2Wk);
      }
      if (k == 0) break;
      if (full) {
        const v6 aW = ad_dual(Xk, Wk), adW = ad_dual(Xk, dWk);
        d2Wo = Ad_inv_T(C[k], d2Wk - (2.0 * q1[k]) * adW + (q1[k] * q1[k]) * ad_dual(Xk, aW) - q2[k] * aW);
        dWo = Ad_inv_T(C[k], dWk - q1[k] * ad_dual(Xk, Wk));
      }
      Wo = Ad_inv_T(C[k], Wk);
    }
  }

  // w = J^+T Q and a = J^+T e_k with their derivatives (actuator_forces.cpp)
  {
    const v6 w = project(Jp, n, Q[0]);
    v6 dw = zero6(), d2w = zero6();
    if (full) {
      vd y[kMaxJoints];
      for (int k = 0; k < n; ++k) y[k] = Q[1][k] - dot6(dJ[k], w);
      dw = project(Jp, n, y);
      for (int k = 0; k < n; ++k) y[k] = Q[2][k] - 2.0 * dot6(dJ[k], dw) - dot6(d2J[k], w);
      d2w = project(Jp, n, y);
    }
    for (int i = 0; i < 6; ++i) {
      st(out.w[0][i] + o, comp(w, i));
      st(out.w[1][i] + o, comp(dw, i));
      st(out.w[2][i] + o, comp(d2w, i));
    }
    for (int j = 0; j < g.n_act; ++j) {
      const v6& a = Jp[g.act_joint[j]];
      v6 da = zero6(), d2a = zero6();
      if (full) {
        vd y[kMaxJoints];
        for (int k = 0; k < n; ++k) y[k] = -dot6(dJ[k], a);
        da = project(Jp, n, y);
        for (int k = 0; k < n; ++k) y[k] = -(2.0 * dot6(dJ[k], da) + dot6(d2J[k], a));
        d2a = project(Jp, n, y);
      }
      for (int i = 0; i < 6; ++i) {
        st(out.a[0][j][i] + o, comp(a, i));
        st(out.a[1][j][i] + o, comp(da, i));
        st(out.a[2][j][i] + o, comp(d2a, i));
      }
    }
  }

  // every result finite (an overflow goes to the scalar route, which reports it)
  vd sum = bc(0);
  for (int k = 0; k < n; ++k) {
    st(out.dq[0][k] + o, q1[k]);
    st(out.dq[1][k] + o, q2[k]);
    st(out.dq[2][k] + o, q3[k]);
    st(out.dq[3][k] + o, q4[k]);
    for (int i = 0; i < 6; ++i) st(out.J_plus[k][i] + o, comp(Jp[k], i));
    st(out.Q[0][k] + o, Q[0][k]);
    st(out.Q[1][k] + o, Q[1][k]);
    st(out.Q[2][k] + o, Q[2][k]);
    if (k < nd)
      for (int i = 0; i < 6; ++i) st(out.V[k][i] + o, comp(V[k], i));
    sum += q1[k] * 0.0 + q2[k] * 0.0 + q3[k] * 0.0 + q4[k] * 0.0 + Q[0][k] * 0.0 + Q[1][k] * 0.0 + Q[2][k] * 0.0;
  }
  ok &= sum == 0.0;  // NaN or Inf anywhere makes the sum NaN
  for (int i = 0; i < W; ++i) out.ok[o + i] = ok[i] ? 1 : 0;
}

}  // namespace

void SEAPKM_CHAIN_LANES_SOLVE(const GroupModel& g, const double gravity[3], const SampleInput& s,
                              const GroupInput& in, GroupOutput& out) noexcept {
  for (int o = 0; o < g.count; o += W) solve_chunk(g, gravity, s, in, out, o);
}

}  // namespace chain_lanes
}  // namespace seapkm
