// The six U-P-S limbs of a hexapod in SIMD lanes, one limb per lane (docs/performance.md "Limbs
// as SIMD lanes"). Included by ups_lanes_{generic,avx2,avx512}.cpp with
//   SEAPKM_LANES_W       lanes per vector (2, 4 or 8 doubles)
//   SEAPKM_LANES_SOLVE   name of the exported solve function
//   SEAPKM_LANES_ATAN2   name of the exported atan2 (tests)
// The vectors are GCC/Clang vector extensions, lowered to the unit's instruction set. Everything
// but the two exported functions has internal linkage (anonymous namespace) and no Eigen header is
// included, so no inline function or template instance compiled for one instruction set can be
// shared with a unit compiled for another.
//
// The algorithms are the scalar route's, lane-wise and in the same order of operations where
// that is cheap: the closed-form U-P-S inverse kinematics (both branches, chosen by the same
// distance to the warm start, the second from the first where the axes allow; cos/sin of each angle from the closed form's own (x, y) pair instead
// of sincos of the angle), forward kinematics on the sparse screws, the terminal Jacobian from
// the world poses, its block inverse (docs/performance.md, second pass, item 5), dq .. d4q with
// the Jacobian derivatives (docs/theory.md), the twists and wrenches of the bodies with mass, and
// the projections J^-T Q, J^-T e_k with their derivatives.
#if defined(__x86_64__) || defined(__i386__)
#include <immintrin.h>
#endif
// GCC 12 warns about the undefined pass-through operand inside its own AVX-512 intrinsics
#pragma GCC diagnostic ignored "-Wuninitialized"
#pragma GCC diagnostic ignored "-Wmaybe-uninitialized"

#include "ups_lanes.hpp"

namespace seapkm {
namespace lanes {
namespace {

constexpr int W = SEAPKM_LANES_W;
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
#if SEAPKM_LANES_W == 8 && defined(__AVX512F__)
  return (vd)_mm512_sqrt_pd((__m512d)a);
#elif SEAPKM_LANES_W == 4 && defined(__AVX__)
  return (vd)_mm256_sqrt_pd((__m256d)a);
#elif SEAPKM_LANES_W == 2 && defined(__SSE2__)
  return (vd)_mm_sqrt_pd((__m128d)a);
#else
  vd r;
  for (int i = 0; i < W; ++i) r[i] = __builtin_sqrt(a[i]);
  return r;
#endif
}
constexpr long long kAbs = 0x7fffffffffffffffLL;
inline vd vabs(vd a) noexcept { return (vd)((vl)a & kAbs); }
inline vd vcopysign(vd mag, vd sgn) noexcept { return (vd)(((vl)mag & kAbs) | ((vl)sgn & ~kAbs)); }
inline vl vsignbit(vd a) noexcept { return ((vl)a & ~kAbs) != 0; }
inline bool any(vl m) noexcept {
  for (int i = 0; i < W; ++i)
    if (m[i]) return true;
  return false;
}

struct v3 {
  vd x, y, z;
};
inline v3 operator+(const v3& a, const v3& b) noexcept { return {a.x + b.x, a.y + b.y, a.z + b.z}; }
inline v3 operator-(const v3& a, const v3& b) noexcept { return {a.x - b.x, a.y - b.y, a.z - b.z}; }
inline v3 operator-(const v3& a) noexcept { return {-a.x, -a.y, -a.z}; }
inline v3 operator*(vd s, const v3& a) noexcept { return {s * a.x, s * a.y, s * a.z}; }
inline v3 operator*(double s, const v3& a) noexcept { return {s * a.x, s * a.y, s * a.z}; }
inline v3& operator+=(v3& a, const v3& b) noexcept { return a = a + b; }
inline v3& operator-=(v3& a, const v3& b) noexcept { return a = a - b; }
inline vd dot(const v3& a, const v3& b) noexcept { return a.x * b.x + a.y * b.y + a.z * b.z; }
inline v3 cross(const v3& a, const v3& b) noexcept {
  return {a.y * b.z - a.z * b.y, a.z * b.x - a.x * b.z, a.x * b.y - a.y * b.x};
}
inline v3 zero3() noexcept { return {bc(0), bc(0), bc(0)}; }
inline v3 ld3(const double (&a)[3][kLanes], int o) noexcept { return {ld(a[0] + o), ld(a[1] + o), ld(a[2] + o)}; }
inline v3 bc3(const double* p) noexcept { return {bc(p[0]), bc(p[1]), bc(p[2])}; }
inline void st3(double (&a)[3][kLanes], int o, const v3& v) noexcept {
  st(a[0] + o, v.x);
  st(a[1] + o, v.y);
  st(a[2] + o, v.z);
}

// 3 x 3, column-major: m[c][r]
struct m3 {
  v3 c[3];
};
inline v3 mul(const m3& M, const v3& v) noexcept { return v.x * M.c[0] + v.y * M.c[1] + v.z * M.c[2]; }
inline v3 mulT(const m3& M, const v3& v) noexcept { return {dot(M.c[0], v), dot(M.c[1], v), dot(M.c[2], v)}; }
inline m3 mul(const m3& A, const m3& B) noexcept { return {{mul(A, B.c[0]), mul(A, B.c[1]), mul(A, B.c[2])}}; }
inline m3 mulTN(const m3& A, const m3& B) noexcept {  // A^T B
  return {{mulT(A, B.c[0]), mulT(A, B.c[1]), mulT(A, B.c[2])}};
}
inline m3 bcm(const double* p) noexcept { return {{bc3(p), bc3(p + 3), bc3(p + 6)}}; }

// R = cos q I + sin q [e]x + (1 - cos q) e e^T from the pair (c, s)
inline m3 axis_rotation(const v3& e, vd c, vd s) noexcept {
  const vd t = 1.0 - c;
  const vd x = e.x, y = e.y, z = e.z;
  m3 R;
  R.c[0] = {c + t * x * x, t * x * y + s * z, t * x * z - s * y};
  R.c[1] = {t * x * y - s * z, c + t * y * y, t * y * z + s * x};
  R.c[2] = {t * x * z + s * y, t * y * z - s * x, c + t * z * z};
  return R;
}

struct v6 {
  v3 h, t;  // angular, linear (twists); moment, force (wrenches)
};
inline v6 operator+(const v6& a, const v6& b) noexcept { return {a.h + b.h, a.t + b.t}; }
inline v6 operator-(const v6& a, const v6& b) noexcept { return {a.h - b.h, a.t - b.t}; }
inline v6 operator-(const v6& a) noexcept { return {-a.h, -a.t}; }
inline v6 operator*(vd s, const v6& a) noexcept { return {s * a.h, s * a.t}; }
inline v6 operator*(double s, const v6& a) noexcept { return {s * a.h, s * a.t}; }
inline v6& operator+=(v6& a, const v6& b) noexcept { return a = a + b; }
inline vd dot6(const v6& a, const v6& b) noexcept { return dot(a.h, b.h) + dot(a.t, b.t); }
inline v6 zero6() noexcept { return {zero3(), zero3()}; }
inline v6 ad(const v6& X, const v6& Y) noexcept { return {cross(X.h, Y.h), cross(X.t, Y.h) + cross(X.h, Y.t)}; }
inline v6 ad_dual(const v6& X, const v6& Wr) noexcept {
  return {-cross(X.h, Wr.h) - cross(X.t, Wr.t), -cross(X.h, Wr.t)};
}
inline v6 bc6(const double* p) noexcept { return {bc3(p), bc3(p + 3)}; }
inline vd comp(const v6& a, int i) noexcept {
  const v3& b = i < 3 ? a.h : a.t;
  const int j = i % 3;
  return j == 0 ? b.x : (j == 1 ? b.y : b.z);
}
inline void set_comp(v6& a, int i, vd v) noexcept {
  v3& b = i < 3 ? a.h : a.t;
  const int j = i % 3;
  (j == 0 ? b.x : (j == 1 ? b.y : b.z)) = v;
}

// Lane-wise atan2 (y, x) to about 1 ulp: t = min / max of |y|, |x| in [0, 1], shifted by
// atan(c) with c in {0, tan(pi/8), 1} so that u = (t - c) / (1 + t c) is within tan(pi/16) of
// zero (one division), atan(u) by its Taylor series to u^23 (remainder < 1e-18 relative), then
// the octant and quadrant. The offsets atan(c) and pi/2, pi are carried as two doubles.
inline vd vatan2(vd y, vd x) noexcept {
  const vd ax = vabs(x), ay = vabs(y);
  const vl swap = ay > ax;
  const vd num = swap ? ax : ay, den = swap ? ay : ax;
  const vl m1 = num > 0.19891236737965800691 * den;  // t > tan(pi/16)
  const vl m2 = num > 0.66817863791929891999 * den;  // t > tan(3 pi/16)
  const vd c = m2 ? bc(1.0) : (m1 ? bc(0.41421356237309503) : bc(0.0));
  const vd off_hi = m2 ? bc(0.7853981633974483) : (m1 ? bc(0.39269908169872414) : bc(0.0));
  const vd off_lo = m2 ? bc(3.061616997868383e-17) : (m1 ? bc(3.060132146563891e-18) : bc(0.0));
  const vd dd = den + c * num;
  vd u = (num - c * den) / dd;
  u = dd == 0.0 ? bc(0.0) : u;  // x = y = 0
  const vd s = u * u;
  // atan(u) = u + u s P(s), P(s) = sum_{k=1..11} (-1)^k s^(k-1) / (2k + 1)
  vd p = bc(-1.0 / 23.0);
  p = p * s + 1.0 / 21.0;
  p = p * s - 1.0 / 19.0;
  p = p * s + 1.0 / 17.0;
  p = p * s - 1.0 / 15.0;
  p = p * s + 1.0 / 13.0;
  p = p * s - 1.0 / 11.0;
  p = p * s + 1.0 / 9.0;
  p = p * s - 1.0 / 7.0;
  p = p * s + 1.0 / 5.0;
  p = p * s - 1.0 / 3.0;
  vd r = off_hi + (u + (u * s * p + off_lo));
  r = swap ? (1.5707963267948966 - r) + 6.123233995736766e-17 : r;
  r = vsignbit(x) ? (3.141592653589793 - r) + 1.2246467991473532e-16 : r;
  return vcopysign(r, y);
}

// An angle with its cosine and sine from the pair it is the argument of.
struct angle {
  vd t, c, s;
};
inline angle make_angle(vd y, vd x) noexcept {
#ifdef SEAPKM_LANES_EXACT_TRIG
  angle a;
  for (int i = 0; i < W; ++i) {
    a.t[i] = __builtin_atan2(y[i], x[i]);
    a.c[i] = __builtin_cos(a.t[i]);
    a.s[i] = __builtin_sin(a.t[i]);
  }
  return a;
#endif
  const vd r = vsqrt(x * x + y * y);
  const vl z = r == 0.0;
  return {vatan2(y, x), z ? bc(1.0) : x / r, z ? bc(0.0) : y / r};
}

// The angle pairs of the second branches (docs/theory.md section 4): t + pi, phi - t, t + psi
// for a constant (phi, cos phi, sin phi) given as the v3 (t, c, s)
inline angle turned_by_pi(const angle& a) noexcept {
  constexpr double kPi = 3.14159265358979323846;
  return {a.t + kPi, -a.c, -a.s};
}
inline angle reflected(const v3& phi, const angle& a) noexcept {
  return {phi.x - a.t, phi.y * a.c + phi.z * a.s, phi.z * a.c - phi.y * a.s};
}
inline angle turned_by(const v3& psi, const angle& a) noexcept {
  return {a.t + psi.x, a.c * psi.y - a.s * psi.z, a.s * psi.y + a.c * psi.z};
}

// Subproblem 1: the angle about the unit axis e that turns p into q (components along e ignored)
inline angle rotation_angle(const v3& e, const v3& p, const v3& q) noexcept {
  const v3 pp = p - dot(e, p) * e;
  const v3 qq = q - dot(e, q) * e;
  return make_angle(dot(e, cross(pp, qq)), dot(pp, qq));
}

// near + remainder(angle - near, 2 pi), as the scalar route (which skips the remainder below pi).
// For pi < |d| < 9 (< 3 pi) the remainder is d -+ 2 pi, and that subtraction is exact (Sterbenz:
// |d| lies within a factor 2 of 2 pi), so it equals std::remainder; beyond that libm's.
inline vd wrap_near(vd a, vd near) noexcept {
  constexpr double kPi = 3.14159265358979323846, k2Pi = 2.0 * kPi, kOnce = 9.0;
  vd d = a - near;
  const vd ad = vabs(d);
  const vl once = (ad > kPi) & (ad < kOnce);
  d = once ? d - vcopysign(bc(k2Pi), d) : d;
  const vl far = ~(ad < kOnce);
  if (any(far))
    for (int i = 0; i < W; ++i)
      if (far[i]) d[i] = __builtin_remainder(d[i], k2Pi);
  return near + d;
}

// exp(-e t) v from the pair (c, s) of t
inline v3 rotate_back(const v3& e, vd c, vd s, const v3& v) noexcept {
  return (c * v - s * cross(e, v)) + ((1.0 - c) * dot(e, v)) * e;
}

// Inverse of [c0 c1 c2] by cofactors (rows c1 x c2, c2 x c0, c0 x c1 over det), column-major
inline m3 inverse3(const m3& M, vl& ok) noexcept {
  const v3 r0 = cross(M.c[1], M.c[2]), r1 = cross(M.c[2], M.c[0]), r2 = cross(M.c[0], M.c[1]);
  const vd det = dot(M.c[0], r0);
  ok &= det != 0.0;
  const vd inv = 1.0 / det;
  const v3 a = inv * r0, b = inv * r1, c = inv * r2;  // rows
  return {{{a.x, b.x, c.x}, {a.y, b.y, c.y}, {a.z, b.z, c.z}}};
}

// Ad_C^-1 X for C = (R, r): (R^T w; R^T (v - r x w))
inline v6 Ad_inv_apply(const m3& R, const v3& r, const v6& X) noexcept {
  return {mulT(R, X.h), mulT(R, X.t - cross(r, X.h))};
}
// translation-only C = (I, r)
inline v6 Ad_inv_apply_t(const v3& r, const v6& X) noexcept { return {X.h, X.t - cross(r, X.h)}; }
// Ad_C^-T W: (R m + r x f; f), f = R n
inline v6 Ad_inv_transpose_apply(const m3& R, const v3& r, const v6& Wr) noexcept {
  const v3 f = mul(R, Wr.t);
  return {mul(R, Wr.h) + cross(r, f), f};
}
inline v6 Ad_inv_transpose_apply_t(const v3& r, const v6& Wr) noexcept { return {Wr.h + cross(r, Wr.t), Wr.t}; }

// sparse screws: revolute X = (e; 0), prismatic X = (0; e)
inline v6 ad_screw(bool prismatic, const v3& e, const v6& Y) noexcept {
  if (prismatic) return {zero3(), cross(e, Y.h)};
  return {cross(e, Y.h), cross(e, Y.t)};
}
inline v6 ad_dual_screw(bool prismatic, const v3& e, const v6& Wr) noexcept {
  if (prismatic) return {cross(Wr.t, e), zero3()};
  return {cross(Wr.h, e), cross(Wr.t, e)};
}
inline vd screw_dot(bool prismatic, const v3& e, const v6& Wr) noexcept {
  return prismatic ? dot(e, Wr.t) : dot(e, Wr.h);
}
inline void add_screw(bool prismatic, v6& V, const v3& e, vd q) noexcept {
  if (prismatic)
    V.t += q * e;
  else
    V.h += q * e;
}

// Spatial inertia applied to a twist: (Theta w + m d x v; m (v - d x w))
struct inertia {
  vd m;
  v3 d;
  m3 Theta;
};
inline v6 apply(const inertia& I, const v6& V) noexcept {
  return {mul(I.Theta, V.h) + I.m * cross(I.d, V.t), I.m * (V.t - cross(I.d, V.h))};
}

// J^-1 x with J^-1 column-major (Ji[c] the column c)
inline v6 mat_vec(const v6 Ji[6], const v6& x) noexcept {
  v6 y = comp(x, 0) * Ji[0];
  for (int c = 1; c < 6; ++c) y += comp(x, c) * Ji[c];
  return y;
}
// J^-T x: component c is column c . x
inline v6 mat_T_vec(const v6 Ji[6], const v6& x) noexcept {
  v6 y;
  for (int c = 0; c < 6; ++c) set_comp(y, c, dot6(Ji[c], x));
  return y;
}
// sum_k M_k x_k over the columns M_k of a Jacobian (derivative) and a joint vector
inline v6 jac_vec(const v6 M[6], const vd x[6], int n) noexcept {
  v6 y = x[0] * M[0];
  for (int k = 1; k < n; ++k) y += x[k] * M[k];
  return y;
}

void solve_group(const LaneModel& M, const LaneInput& in, LaneOutput& out, const int o) noexcept {
  vl ok = bc(0.0) == 0.0;
  const m3 R_p = bcm(in.R_p);
  const v3 r_p = bc3(in.r_p);
  vd qn[6];
  for (int k = 0; k < 6; ++k) qn[k] = ld(in.q_near[k] + o);
  v3 e[6];
  for (int k = 0; k < 6; ++k) e[k] = ld3(M.axis[k], o);

  // ---- closed-form position IK (ups_inverse_kinematics.cpp) ----
  vd q[6];
  angle A[6];  // chosen angles of the revolutes with their cos/sin
  const v3 leg = (mul(R_p, ld3(M.platform_point, o)) + r_p) - ld3(M.base_center, o);
  const vd length = vsqrt(dot(leg, leg));
  ok &= length > 1e-9;
  q[2] = ld(M.prismatic_sign + o) * (length - ld(M.home_length + o));
  {
    const v3 p = ld3(M.home_direction, o);
    const v3 qv2 = {leg.x / length, leg.y / length, leg.z / length};
    const vd c12 = ld(M.u_c12 + o), den = ld(M.u_den + o), e2p = ld(M.u_e2p + o);
    const vd e1q = dot(e[0], qv2);
    const vd alpha = (c12 * e2p - e1q) / den;
    const vd beta = (c12 * e1q - e2p) / den;
    const v3 n = ld3(M.u_n, o);
    vd gamma2 = (ld(M.u_pp + o) - alpha * alpha - beta * beta - 2.0 * alpha * beta * c12) / ld(M.u_nn + o);
    ok &= ~(gamma2 < -1e-10);
    gamma2 = gamma2 < 0.0 ? bc(0.0) : gamma2;
    const vd gamma = vsqrt(gamma2);
    angle a1[2], a2[2];
    vd t1[2], t2[2], dist[2];
    for (int s = 0; s < (M.u_mirror ? 1 : 2); ++s) {
      const v3 c = (alpha * e[0] + beta * e[1]) + (s == 0 ? gamma : -gamma) * n;
      a2[s] = rotation_angle(e[1], p, c);
      a1[s] = rotation_angle(e[0], c, qv2);
    }
    if (M.u_mirror) {  // the second solution (t1 + pi, phi - t2), as ups_inverse_kinematics.cpp
      a1[1] = turned_by_pi(a1[0]);
      a2[1] = reflected(ld3(M.u_phi, o), a2[0]);
    }
    for (int s = 0; s < 2; ++s) {
      t1[s] = wrap_near(a1[s].t, qn[0]);
      t2[s] = wrap_near(a2[s].t, qn[1]);
      dist[s] = vabs(t1[s] - qn[0]) + vabs(t2[s] - qn[1]);
    }
    const vl second = dist[1] < dist[0];
    q[0] = second ? t1[1] : t1[0];
    q[1] = second ? t2[1] : t2[0];
    A[0] = {q[0], second ? a1[1].c : a1[0].c, second ? a1[1].s : a1[0].s};
    A[1] = {q[1], second ? a2[1].c : a2[0].c, second ? a2[1].s : a2[0].s};
  }
  // forward kinematics of the U: R_0, R_1 = R_U
  const m3 R0 = axis_rotation(e[0], A[0].c, A[0].s);
  const m3 Rrel1 = axis_rotation(e[1], A[1].c, A[1].s);
  const m3 R1 = mul(R0, Rrel1);
  {
    // spherical joint: R_S = R_U^T R_p R_home^T = exp(e3 q3) exp(e4 q4) exp(e5 q5)
    const m3 R_S = mulTN(R1, bcm(in.RpRh));
    const v3 p = e[5];
    const v3 qv = mul(R_S, e[5]);
    const vd c12 = ld(M.s_c12 + o), den = ld(M.s_den + o), e2p = ld(M.s_e2p + o);
    const vd e1q = dot(e[3], qv);
    const vd alpha = (c12 * e2p - e1q) / den;
    const vd beta = (c12 * e1q - e2p) / den;
    const v3 n = ld3(M.s_n, o);
    vd gamma2 = (ld(M.s_pp + o) - alpha * alpha - beta * beta - 2.0 * alpha * beta * c12) / ld(M.s_nn + o);
    ok &= ~(gamma2 < -1e-10);
    gamma2 = gamma2 < 0.0 ? bc(0.0) : gamma2;
    const vd gamma = vsqrt(gamma2);
    const v3 v = ld3(M.s_v, o);
    const v3 R_S_v = mul(R_S, v);
    angle a4[2], a5[2], a6[2];
    vd t4[2], t5[2], t6[2], dist[2];
    for (int s = 0; s < (M.s_mirror ? 1 : 2); ++s) {
      const v3 c = (alpha * e[3] + beta * e[4]) + (s == 0 ? gamma : -gamma) * n;
      a5[s] = rotation_angle(e[4], p, c);
      a4[s] = rotation_angle(e[3], c, qv);
      const v3 w = rotate_back(e[3], a4[s].c, a4[s].s, R_S_v);
      a6[s] = rotation_angle(e[5], v, rotate_back(e[4], a5[s].c, a5[s].s, w));
    }
    if (M.s_mirror) {  // the second solution (t4 + pi, phi - t5, t6 + psi)
      a4[1] = turned_by_pi(a4[0]);
      a5[1] = reflected(ld3(M.s_phi, o), a5[0]);
      a6[1] = turned_by(ld3(M.s_psi, o), a6[0]);
    }
    for (int s = 0; s < 2; ++s) {
      t4[s] = wrap_near(a4[s].t, qn[3]);
      t5[s] = wrap_near(a5[s].t, qn[4]);
      t6[s] = wrap_near(a6[s].t, qn[5]);
      dist[s] = vabs(t4[s] - qn[3]) + vabs(t5[s] - qn[4]) + vabs(t6[s] - qn[5]);
    }
    const vl second = dist[1] < dist[0];
    q[3] = second ? t4[1] : t4[0];
    q[4] = second ? t5[1] : t5[0];
    q[5] = second ? t6[1] : t6[0];
    A[3] = {q[3], second ? a4[1].c : a4[0].c, second ? a4[1].s : a4[0].s};
    A[4] = {q[4], second ? a5[1].c : a5[0].c, second ? a5[1].s : a5[0].s};
    A[5] = {q[5], second ? a6[1].c : a6[0].c, second ? a6[1].s : a6[0].s};
  }

  // ---- forward kinematics (forward_kinematics.cpp): relative and world poses ----
  v3 B_r[5];
  for (int k = 0; k < 5; ++k) B_r[k] = ld3(M.B_r[k], o);
  m3 R_rel[6], R[6];
  v3 r_rel[6], r[6];
  R_rel[0] = R0;
  r_rel[0] = B_r[0];
  R[0] = R0;
  r[0] = B_r[0];
  R_rel[1] = Rrel1;
  r_rel[1] = B_r[1];
  R[1] = R1;
  r[1] = mul(R0, B_r[1]) + r[0];
  r_rel[2] = q[2] * e[2] + B_r[2];  // prismatic: R_rel = I
  R[2] = R1;
  r[2] = mul(R1, r_rel[2]) + r[1];
  for (int k = 3; k < 5; ++k) {
    R_rel[k] = axis_rotation(e[k], A[k].c, A[k].s);
    r_rel[k] = B_r[k];
    R[k] = mul(R[k - 1], R_rel[k]);
    r[k] = mul(R[k - 1], B_r[k]) + r[k - 1];
  }
  v6 X5;
  for (int i = 0; i < 6; ++i) set_comp(X5, i, ld(M.X5[i] + o));
  {
    // tip joint, general screw: C_rel = B_5 exp(X_5 q_5)
    const m3 RM = axis_rotation(X5.h, A[5].c, A[5].s);
    const v3 nv = cross(X5.h, X5.t);
    const v3 rM = (nv - mul(RM, nv)) + (dot(X5.h, X5.t) * q[5]) * X5.h;
    m3 B5R;
    for (int c = 0; c < 3; ++c) B5R.c[c] = {ld(M.B5_R[3 * c] + o), ld(M.B5_R[3 * c + 1] + o), ld(M.B5_R[3 * c + 2] + o)};
    R_rel[5] = mul(B5R, RM);
    r_rel[5] = mul(B5R, rM) + ld3(M.B5_r, o);
    R[5] = mul(R[4], R_rel[5]);
    r[5] = mul(R[4], r_rel[5]) + r[4];
  }
  {
    // residual of the closed form: |R_n - R_p|_F / sqrt 2 and the position error
    vd e_rot2 = bc(0.0);
    for (int c = 0; c < 3; ++c) {
      const v3 d = R[5].c[c] - R_p.c[c];
      e_rot2 += dot(d, d);
    }
    const v3 dp = r[5] - r_p;
    const vd residual = vsqrt(0.5 * e_rot2 + dot(dp, dp));
    ok &= residual <= in.half_tolerance;
  }
  if (in.check_limits)
    for (int k = 0; k < 6; ++k) ok &= ~(q[k] < ld(M.lower[k] + o)) & ~(q[k] > ld(M.upper[k] + o));

  // ---- terminal Jacobian (jacobian_derivatives.cpp) ----
  v6 J[6];
  J[5] = X5;
  for (int k = 4; k >= 0; --k) {
    if (k == 2) {
      J[k] = {zero3(), mulT(R[5], mul(R[k], e[k]))};
    } else {
      const v3 w = mul(R[k], e[k]);
      J[k] = {mulT(R[5], w), mulT(R[5], cross(r[k] - r[5], w))};
    }
  }
  // ---- block inverse of the U-P-S Jacobian (limb_inverse_kinematics.cpp) ----
  v6 Ji[6];
  {
    const v3 s = ld3(M.platform_point, o);
    m3 Mm, WS;
    Mm.c[0] = J[0].t - cross(s, J[0].h);
    Mm.c[1] = J[1].t - cross(s, J[1].h);
    Mm.c[2] = J[2].t;
    WS.c[0] = J[3].h;
    WS.c[1] = J[4].h;
    WS.c[2] = J[5].h;
    const m3 P = inverse3(Mm, ok);
    const m3 Q = inverse3(WS, ok);
    // K = Q (W_U P_{0:2}), W_U = [J_0 J_1] angular parts
    m3 T;
    for (int c = 0; c < 3; ++c) {
      const v3 pc = P.c[c];
      T.c[c] = pc.x * J[0].h + pc.y * J[1].h;
    }
    const m3 K = mul(Q, T);
    // X S with S = skew(s): column j of X S = X S e_j; S e_0 = (0, sz, -sy) etc.
    auto times_skew = [&](const m3& X) {
      m3 Y;
      Y.c[0] = s.z * X.c[1] - s.y * X.c[2];
      Y.c[1] = s.x * X.c[2] - s.z * X.c[0];
      Y.c[2] = s.y * X.c[0] - s.x * X.c[1];
      return Y;
    };
    const m3 PS = times_skew(P), KS = times_skew(K);
    for (int c = 0; c < 3; ++c) {
      Ji[c] = {-PS.c[c], Q.c[c] + KS.c[c]};
      Ji[c + 3] = {P.c[c], -K.c[c]};
    }
  }
  // exact 1-norm condition number |J|_1 |J^-1|_1
  {
    vd nJ = bc(0.0), nJi = bc(0.0);
    for (int c = 0; c < 6; ++c) {
      const vd a = (vabs(J[c].h.x) + vabs(J[c].h.y) + vabs(J[c].h.z)) + (vabs(J[c].t.x) + vabs(J[c].t.y) + vabs(J[c].t.z));
      const vd b =
          (vabs(Ji[c].h.x) + vabs(Ji[c].h.y) + vabs(Ji[c].h.z)) + (vabs(Ji[c].t.x) + vabs(Ji[c].t.y) + vabs(Ji[c].t.z));
      nJ = a > nJ ? a : nJ;
      nJi = b > nJi ? b : nJi;
    }
    const vd cond = nJ * nJi;
    ok &= cond <= in.max_condition;
    st(out.cond + o, cond);
    for (int c = 0; c < 6; ++c) {
      vl finite = bc(0.0) == 0.0;
      for (int i = 0; i < 6; ++i) {
        const vd x = comp(Ji[c], i);
        finite &= (x - x) == 0.0;
      }
      ok &= finite;
    }
  }

  // ---- dq .. d4q with the Jacobian derivatives (limb_inverse_kinematics.cpp) ----
  const v6 Vp = bc6(in.V[0]), dVp = bc6(in.V[1]), d2Vp = bc6(in.V[2]), d3Vp = bc6(in.V[3]);
  vd dq[6], d2q[6], d3q[6], d4q[6];
  v6 dJ[6], d2J[6], d3J[6], S[6], dS[6];
  auto split = [](const v6& x, vd* out6) {
    for (int i = 0; i < 6; ++i) out6[i] = comp(x, i);
  };
  split(mat_vec(Ji, Vp), dq);
  dJ[5] = zero6();
  {
    v6 Tt = dq[5] * J[5];
    for (int k = 4; k >= 0; --k) {
      S[k] = Tt;
      dJ[k] = ad(J[k], Tt);
      Tt += dq[k] * J[k];
    }
  }
  split(mat_vec(Ji, dVp - jac_vec(dJ, dq, 5)), d2q);
  const bool full = in.full != 0;  // else u only: kinematics to d2q, twists to dV, wrenches W
  for (int k = 0; k < 6; ++k) d3q[k] = d4q[k] = bc(0.0);
  if (full) {
  d2J[5] = zero6();
  {
    v6 Tt = d2q[5] * J[5];
    for (int k = 4; k >= 0; --k) {
      dS[k] = Tt;
      d2J[k] = ad(dJ[k], S[k]) + ad(J[k], Tt);
      Tt += dq[k] * dJ[k] + d2q[k] * J[k];
    }
  }
  split(mat_vec(Ji, (d2Vp - 2.0 * jac_vec(dJ, d2q, 5)) - jac_vec(d2J, dq, 5)), d3q);
  d3J[5] = zero6();
  {
    v6 Tt = d3q[5] * J[5];
    for (int k = 4; k >= 0; --k) {
      d3J[k] = (ad(d2J[k], S[k]) + 2.0 * ad(dJ[k], dS[k])) + ad(J[k], Tt);
      if (k > 0) Tt += (dq[k] * d2J[k] + (2.0 * d2q[k]) * dJ[k]) + d3q[k] * J[k];
    }
  }
  split(mat_vec(Ji, ((d3Vp - 3.0 * jac_vec(dJ, d3q, 5)) - 3.0 * jac_vec(d2J, d2q, 5)) - jac_vec(d3J, dq, 5)), d4q);
  }

  // ---- twists of the bodies with mass (twist_derivatives.cpp) ----
  const int nd = M.n_dyn;
  v6 V[5], dV[5], d2V[5], d3V[5];
  {
    v6 sV = zero6(), sdV = zero6(), sd2V = zero6(), sd3V = zero6();
    sdV.t = -bc3(M.gravity);
    for (int k = 0; k < nd; ++k) {
      const bool pr = k == 2;
      const v3& ek = e[k];
      const vd q1 = dq[k], q2 = d2q[k], q3 = d3q[k], q4 = d4q[k];
      auto Ainv = [&](const v6& X) { return pr ? Ad_inv_apply_t(r_rel[k], X) : Ad_inv_apply(R_rel[k], r_rel[k], X); };
      const bool base = k == 0;
      V[k] = base ? zero6() : Ainv(sV);
      add_screw(pr, V[k], ek, q1);
      const v6 aV = ad_screw(pr, ek, V[k]);
      dV[k] = Ainv(sdV) - q1 * aV;
      add_screw(pr, dV[k], ek, q2);
      sV = V[k];
      sdV = dV[k];
      if (!full) continue;
      const v6 Ad_d2V_prev = base ? zero6() : Ainv(sd2V);
      d2V[k] = Ad_d2V_prev - ad_screw(pr, ek, (q2 * V[k] + (2.0 * q1) * dV[k]) + (q1 * q1) * aV);
      add_screw(pr, d2V[k], ek, q3);
      d3V[k] = ((base ? zero6() : Ainv(sd3V)) - q1 * ad_screw(pr, ek, Ad_d2V_prev)) -
               ad_screw(pr, ek,
                        ((q3 * V[k] + (3.0 * q2) * dV[k]) + (2.0 * q1) * d2V[k]) +
                            ad_screw(pr, ek, (q1 * q1) * dV[k] + (2.0 * q1 * q2) * V[k]));
      add_screw(pr, d3V[k], ek, q4);
      sd2V = d2V[k];
      sd3V = d3V[k];
    }
  }
  // ---- wrenches, backward (inverse_dynamics_dt.cpp); bodies nd.. are massless and carry nothing ----
  vd Qf[3][6];
  for (int k = 0; k < 6; ++k) Qf[0][k] = Qf[1][k] = Qf[2][k] = bc(0.0);
  {
    v6 Wo = zero6(), dWo = zero6(), d2Wo = zero6();
    for (int k = nd - 1; k >= 0; --k) {
      const bool pr = k == 2;
      const v3& ek = e[k];
      v6 Wk = Wo, dWk = dWo, d2Wk = d2Wo;
      if (!M.massless[k]) {
        inertia I;
        I.m = ld(M.mass[k] + o);
        I.d = ld3(M.com[k], o);
        for (int c = 0; c < 3; ++c)
          I.Theta.c[c] = {ld(M.Theta[k][3 * c] + o), ld(M.Theta[k][3 * c + 1] + o), ld(M.Theta[k][3 * c + 2] + o)};
        const v6 MV = apply(I, V[k]), MdV = apply(I, dV[k]);
        Wk += MdV - ad_dual(V[k], MV);
        if (full) {
          const v6 Md2V = apply(I, d2V[k]);
          dWk += (Md2V - ad_dual(V[k], MdV)) - ad_dual(dV[k], MV);
          d2Wk += ((apply(I, d3V[k]) - ad_dual(V[k], Md2V)) - 2.0 * ad_dual(dV[k], MdV)) - ad_dual(d2V[k], MV);
        }
      }
      Qf[0][k] = screw_dot(pr, ek, Wk);
      Qf[1][k] = screw_dot(pr, ek, dWk);
      Qf[2][k] = screw_dot(pr, ek, d2Wk);
      if (k == 0) break;
      const vd q1 = dq[k], q2 = d2q[k];
      auto AT = [&](const v6& X) {
        return pr ? Ad_inv_transpose_apply_t(r_rel[k], X) : Ad_inv_transpose_apply(R_rel[k], r_rel[k], X);
      };
      if (!full) {
        Wo = AT(Wk);
        continue;
      }
      const v6 aW = ad_dual_screw(pr, ek, Wk);
      const v6 adW = ad_dual_screw(pr, ek, dWk);
      d2Wo = AT(((d2Wk - (2.0 * q1) * adW) + (q1 * q1) * ad_dual_screw(pr, ek, aW)) - q2 * aW);
      dWo = AT(dWk - q1 * aW);
      Wo = AT(Wk);
    }
  }

  // ---- projections (actuator_forces.cpp): w = J^-T Q, a = J^-T e_k and derivatives ----
  auto joint6 = [](const vd* x) {
    v6 y;
    for (int i = 0; i < 6; ++i) set_comp(y, i, x[i]);
    return y;
  };
  auto JT = [](const v6 Mc[6], const v6& x) {  // M^T x of a Jacobian derivative (column k . x)
    v6 y;
    for (int k = 0; k < 6; ++k) set_comp(y, k, dot6(Mc[k], x));
    return y;
  };
  const v6 Qv = joint6(Qf[0]), dQv = joint6(Qf[1]), d2Qv = joint6(Qf[2]);
  const v6 w = mat_T_vec(Ji, Qv);
  const int ka = M.actuated_joint;
  v6 a;
  for (int c = 0; c < 6; ++c) set_comp(a, c, comp(Ji[c], ka));
  v6 dw = zero6(), d2w = zero6(), da = zero6(), d2a = zero6();
  if (full) {
    dw = mat_T_vec(Ji, dQv - JT(dJ, w));
    d2w = mat_T_vec(Ji, (d2Qv - 2.0 * JT(dJ, dw)) - JT(d2J, w));
    da = -mat_T_vec(Ji, JT(dJ, a));
    d2a = -mat_T_vec(Ji, 2.0 * JT(dJ, da) + JT(d2J, a));
  }

  // ---- outputs ----
  for (int k = 0; k < 6; ++k) {
    st(out.q[0][k] + o, q[k]);
    st(out.q[1][k] + o, dq[k]);
    st(out.q[2][k] + o, d2q[k]);
    st(out.q[3][k] + o, d3q[k]);
    st(out.q[4][k] + o, d4q[k]);
    for (int c = 0; c < 3; ++c) {
      st(out.C_R[k][3 * c] + o, R[k].c[c].x);
      st(out.C_R[k][3 * c + 1] + o, R[k].c[c].y);
      st(out.C_R[k][3 * c + 2] + o, R[k].c[c].z);
    }
    st3(out.C_r[k], o, r[k]);
    st(out.Q[0][k] + o, Qf[0][k]);
    st(out.Q[1][k] + o, Qf[1][k]);
    st(out.Q[2][k] + o, Qf[2][k]);
    for (int i = 0; i < 6; ++i) {
      st(out.J_inv[6 * k + i] + o, comp(Ji[k], i));
    }
    st(out.w[0][k] + o, comp(w, k));
    st(out.w[1][k] + o, comp(dw, k));
    st(out.w[2][k] + o, comp(d2w, k));
    st(out.a[0][k] + o, comp(a, k));
    st(out.a[1][k] + o, comp(da, k));
    st(out.a[2][k] + o, comp(d2a, k));
  }
  for (int k = 0; k < nd; ++k)
    for (int i = 0; i < 6; ++i) st(out.V[k][i] + o, comp(V[k], i));
  for (int i = 0; i < W; ++i) out.ok[o + i] = ok[i] != 0;
}

}  // namespace

void SEAPKM_LANES_SOLVE(const LaneModel& m, const LaneInput& in, LaneOutput& out) noexcept {
  for (int o = 0; o < kLimbs; o += W) solve_group(m, in, out, o);
}

void SEAPKM_LANES_ATAN2(const double* y, const double* x, double* r, int n) noexcept {
  for (int i = 0; i < n; i += W) {
    double yy[W] = {}, xx[W] = {}, rr[W];
    for (int j = 0; j < W && i + j < n; ++j) {
      yy[j] = y[i + j];
      xx[j] = x[i + j];
    }
    st(rr, vatan2(ld(yy), ld(xx)));
    for (int j = 0; j < W && i + j < n; ++j) r[i + j] = rr[j];
  }
}

}  // namespace lanes
}  // namespace seapkm
