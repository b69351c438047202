#pragma once
// The Hill-equilibrium kernel of De Groote et al. (2016) in closed form
// (docs/theory.md eqs. 60–69b), written once for a scalar and for four lanes.
// Private to src/muscle: degroote2016.cpp instantiates it for double,
// equilibrium_avx2.cpp (compiled for AVX2 and FMA) for four doubles.
#include <cmath>

namespace sprintsim::muscle::kernel {

// De Groote et al. 2016, Table 1 (the same values as Falisse's Faparam/Fvparam).
inline constexpr double kB[3][4] = {{0.814483478343008, 1.055033428970575, 0.162384573599574, 0.063303448465465},
                             {0.433004984392647, 0.716775413397760, -0.029947116970696, 0.200356847296188},
                             {0.1, 1.0, 0.353553390593274 /* 0.5·√0.5 */, 0.0}};
inline constexpr double kD1 = -0.318323436899127, kD2 = -8.149156043475250, kD3 = -0.374121508647863,
                 kD4 = 0.885644059915004;
inline constexpr double kPE = 4.0, kE0 = 0.6;
inline constexpr double kC1 = 0.2, kC2 = 0.995, kC3 = 0.25;


/// Parameters per group of four MTUs in EquilibriumSet::packed: l₀, w, v_max, lᵀ_s, k_T, β, o (eq. 61a).
inline constexpr int kParameters = 7, kPacked = 4 * kParameters;

/// Outputs of the equilibrium kernel, per lane.
enum : int { kRes = 0, kJac = 1, kHess = 6, kLM = 21, kVM = 22, kCos = 23, kLT = 24, kOut = 25 };

/// The Hill equilibrium h = G(a, x, y) − F̃ᵀ (eq. 69a) with its gradient and, when
/// `hessian`, the upper triangle of its Hessian (15 values, (0,0), (0,1) … (4,4)) over
/// (a, F̃ᵀ, dF̃ᵀ/dt, lᴹᵀ, vᴹᵀ). G = (a f_a(l̃ᴹ) f_v(ṽᴹ) + f_p(l̃ᴹ) + β ṽᴹ) cos α with x = lᴹᵀ − lᵀ
/// (the fibre's length along the tendon) and y = vᴹᵀ − vᵀ; its derivatives in closed form
/// (eq. 69b), then the chain rule through x(F̃ᵀ, lᴹᵀ) and y(F̃ᵀ, dF̃ᵀ/dt, vᴹᵀ). Written once for
/// a scalar T (one MTU) and for four lanes (four MTUs); `M` supplies exp, log and sqrt.
template <class T, class M>
inline void equilibrium_kernel(const T& l0, const T& w, const T& vmax, const T& ls,
                                                              const T& kT, const T& beta, const T& po, const T& a, const T& F,
                                                              const T& dF, const T& lMT, const T& vMT, bool hessian,
                                                              T* out) {
  // Tendon (64–65): u = F̃ᵀ + c₃, lˢ/(k_T u) = ∂(lᵀ)/∂F̃ᵀ.
  const T u = F + kC3, iu = 1.0 / u, lk = ls * iu / kT;
  const T lT = M::log(u * (1.0 / kC1)) / kT + kC2;
  const T x = lMT - ls * lT, y = vMT - dF * lk;
  const T xF = -lk, xFF = lk * iu, yF = lk * dF * iu, yD = -lk, yFF = -2.0 * yF * iu, yFD = lk * iu;
  // Fibre (66–68) and its x-derivatives.
  const T il0 = 1.0 / l0, w2 = w * w;
  const T lM = M::sqrt(x * x + w2), inv = 1.0 / lM, inv2 = inv * inv;
  const T c = x * inv, c1 = w2 * inv2 * inv, c2 = -3.0 * x * c1 * inv2;  // cos α and its x-derivatives
  const T l = lM * il0, l1 = c * il0, l2 = c1 * il0;                     // l̃ᴹ
  const T k = il0 / vmax;
  const T v = k * y * c, vx = k * y * c1, vy = k * c, vxx = k * y * c2, vxy = k * c1;  // ṽᴹ (v_yy = 0)
  // Active force–length (60): three Gaussians g = b₀ exp(−u²/2), u = (l − b₁)/(b₂ + b₃ l).
  T fa = 0.0 * l, fa1 = fa, fa2 = fa;
  for (const auto& b : kB) {
    const T iden = 1.0 / (b[2] + b[3] * l), g_u = (l - b[1]) * iden;
    const T u1 = (b[2] + b[1] * b[3]) * iden * iden, u2 = -2.0 * b[3] * u1 * iden;
    const T g = b[0] * M::exp(-0.5 * g_u * g_u);
    fa += g;
    fa1 -= g * g_u * u1;
    fa2 += g * (g_u * g_u * u1 * u1 - u1 * u1 - g_u * u2);
  }
  // Passive force–length (61) and force–velocity (62).
  constexpr double kp = kPE / kE0;
  const double ipe = 1.0 / (std::exp(kPE) - 1.0);  // (61a): f_p = (exp(k_pe (l − 1)/e₀) − o)/(exp(k_pe) − 1)
  const T ep = M::exp(kp * (l - 1.0)) * ipe;
  const T fp = ep - po * ipe, fp1 = kp * ep, fp2 = kp * kp * ep;
  const T z = kD2 * v + kD3, sq = M::sqrt(z * z + 1.0), is = 1.0 / sq;
  const T fv = kD1 * M::log(z + sq) + kD4, fv1 = kD1 * kD2 * is, fv2 = -fv1 * kD2 * z * is * is;
  // B = a f_a f_v + f_p + β ṽ; G = B cos α.
  const T B = a * fa * fv + fp + beta * v;
  const T Ba = fa * fv, fal = fa1 * l1;  // fal = ∂f_a/∂x
  const T Bx = a * (fal * fv + fa * fv1 * vx) + fp1 * l1 + beta * vx;
  const T By = (a * fa * fv1 + beta) * vy;
  const T Gx = Bx * c + B * c1, Gy = By * c;
  out[kRes] = B * c - F;
  // ∇h = Jᵀ ∇G − e_F with J = ∂(a, x, y)/∂(a, F̃ᵀ, dF̃ᵀ/dt, lᴹᵀ, vᴹᵀ).
  out[kJac + 0] = Ba * c;
  out[kJac + 1] = Gx * xF + Gy * yF - 1.0;
  out[kJac + 2] = Gy * yD;
  out[kJac + 3] = Gx;
  out[kJac + 4] = Gy;
  out[kLM] = l;
  out[kVM] = v;
  out[kCos] = c;
  out[kLT] = lT;
  if (!hessian) return;
  const T Bax = fal * fv + fa * fv1 * vx, Bay = fa * fv1 * vy;
  const T Bxx = a * ((fa2 * l1 * l1 + fa1 * l2) * fv + 2.0 * fal * fv1 * vx + fa * (fv2 * vx * vx + fv1 * vxx)) +
                fp2 * l1 * l1 + fp1 * l2 + beta * vxx;
  const T Bxy = a * (fal * fv1 * vy + fa * (fv2 * vx * vy + fv1 * vxy)) + beta * vxy;
  const T Byy = a * fa * fv2 * vy * vy;
  const T Gax = Bax * c + Ba * c1, Gay = Bay * c;
  const T Gxx = Bxx * c + 2.0 * Bx * c1 + B * c2, Gxy = Bxy * c + By * c1, Gyy = Byy * c;
  // ∇²h = Jᵀ ∇²G J + G_x ∇²x + G_y ∇²y; (Ja, Jx, Jy) per input: a (1, 0, 0), F̃ᵀ (0, xF, yF),
  // dF̃ᵀ/dt (0, 0, yD), lᴹᵀ (0, 1, 0), vᴹᵀ (0, 0, 1); G_aa = 0.
  T* H = out + kHess;
  H[0] = 0.0 * c;                                 // (a, a)
  H[1] = Gax * xF + Gay * yF;                     // (a, F)
  H[2] = Gay * yD;                                // (a, dF)
  H[3] = Gax;                                     // (a, lMT)
  H[4] = Gay;                                     // (a, vMT)
  H[5] = xF * xF * Gxx + 2.0 * xF * yF * Gxy + yF * yF * Gyy + Gx * xFF + Gy * yFF;  // (F, F)
  H[6] = xF * yD * Gxy + yF * yD * Gyy + Gy * yFD;  // (F, dF)
  H[7] = xF * Gxx + yF * Gxy;                     // (F, lMT)
  H[8] = xF * Gxy + yF * Gyy;                     // (F, vMT)
  H[9] = yD * yD * Gyy;                           // (dF, dF)
  H[10] = yD * Gxy;                               // (dF, lMT)
  H[11] = yD * Gyy;                               // (dF, vMT)
  H[12] = Gxx;                                    // (lMT, lMT)
  H[13] = Gxy;                                    // (lMT, vMT)
  H[14] = Gyy;                                    // (vMT, vMT)
}


#if defined(__GNUC__) && defined(__x86_64__) && !defined(__clang__)
#define SPRINTSIM_AVX2_KERNELS 1
/// Four equilibria at once on a CPU with AVX2 and FMA (the caller checks):
/// packed = (lᴹ₀, w, vᴹmax, lᵀₛ, k_T, β, o) × 4 lanes; a … vMT: four values each;
/// out: kOut values per MTU, one MTU after the other.
void equilibria4_avx2(const double* packed, const double* a, const double* F, const double* dF, const double* lMT,
                      const double* vMT, bool hessian, double* out);
#endif

}  // namespace sprintsim::muscle::kernel
