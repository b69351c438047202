#pragma once
/// The Hill-type muscle–tendon model of De Groote et al. (2016) in the
/// implicit form with normalised tendon force F̃ᵀ as the state and its time
/// derivative as a control (Falisse et al. 2019a), and De Groote et al. (2009)
/// activation dynamics as two linear inequalities (docs/theory.md section 9,
/// eqs. 60–72).
#include <Eigen/Core>
#include <vector>

namespace sprintsim::muscle {

/// A dimensionless curve value with its first two derivatives.
struct CurveValue {
  double f = 0, df = 0, d2f = 0;
};

/// f_a(l̃ᴹ): three Gaussians (eq. 60); f_a(1) ≈ 1.
CurveValue calc_active_force_length(double fiber_length_norm);
/// f_p(l̃ᴹ) = (exp(k_pe (l̃ᴹ − 1)/e₀) − o)/(exp(k_pe) − 1), k_pe 4, e₀ 0.6, o = exp(k_pe (l̃₀ − 1)/e₀)
/// (eqs. 61, 61a): zero at l̃₀ = `zero_length`. l̃₀ = 1 is De Groote 2016's curve (1 at 1.6,
/// slightly negative below 1, down to −1/(exp(k_pe) − 1)); l̃₀ = 0.2 is Falisse et al.'s code (the
/// paper's): the same curve raised by (1 − o)/(exp(k_pe) − 1) ≈ 0.0186, >= 0 above 0.2.
CurveValue calc_passive_force_length(double fiber_length_norm, double zero_length = 1.0);
/// f_v(ṽᴹ) = d₁ ln(d₂ ṽ + d₃ + √((d₂ ṽ + d₃)² + 1)) + d₄, ṽ ∈ [−1, 1] (eq. 62); f_v(0) ≈ 1.
CurveValue calc_force_velocity(double fiber_velocity_norm);
/// The inverse of f_v: ṽ = (sinh((f − d₄)/d₁) − d₃)/d₂.
double calc_force_velocity_inverse(double f);
/// f_T(l̃ᵀ) = c₁ exp(k_T (l̃ᵀ − c₂)) − c₃, c₁ 0.2, c₂ 0.995, c₃ 0.25 (eq. 63); ≈ 0 at l̃ᵀ = 1.
CurveValue calc_tendon_force_length(double tendon_length_norm, double stiffness = 35.0);
/// Its inverse l̃ᵀ(F̃ᵀ) = ln((F̃ᵀ + c₃)/c₁)/k_T + c₂ (eq. 64).
CurveValue calc_tendon_length_from_force(double tendon_force_norm, double stiffness = 35.0);

struct MuscleParameters {
  double max_isometric_force = 0;      ///< Fᴹ₀ [N], strength scale already applied
  double optimal_fiber_length = 0;     ///< lᴹ₀ [m]
  double tendon_slack_length = 0;      ///< lᵀₛ [m]
  double pennation_at_optimal = 0;     ///< α₀ [rad]
  double max_contraction_velocity = 12;  ///< [lᴹ₀/s]
  double tendon_stiffness = 35;        ///< k_T [-]
  double fiber_damping = 0.01;         ///< β [-] (Falisse et al. 2019a)
  double passive_zero_length = 1.0;    ///< l̃₀ where f_p = 0 (eq. 61a), in [0, 1]; 1: De Groote 2016
};

/// Inputs x = [a, F̃ᵀ, dF̃ᵀ/dt, lᴹᵀ, vᴹᵀ] of the equilibrium.
constexpr int kEquilibriumInputs = 5;

struct EquilibriumResult {
  double residual = 0;  ///< (a f_a f_v + f_p + β ṽ) cos α − F̃ᵀ (eq. 69), dimensionless
  Eigen::Matrix<double, 1, kEquilibriumInputs> jacobian = Eigen::Matrix<double, 1, kEquilibriumInputs>::Zero();
  Eigen::Matrix<double, kEquilibriumInputs, kEquilibriumInputs> hessian =
      Eigen::Matrix<double, kEquilibriumInputs, kEquilibriumInputs>::Zero();
  bool has_hessian = false;
  // Values along the way, for reports:
  double fiber_length_norm = 0, fiber_velocity_norm = 0, cos_pennation = 0, tendon_length_norm = 0;
  double tendon_force = 0;  ///< Fᵀ = Fᴹ₀ F̃ᵀ [N]
};

/// The Hill-equilibrium residual with its exact first (and, on request,
/// second) derivatives: the fibre term's in closed form (docs/theory.md eq.
/// 69b) and the chain rule through the tendon (eq. 69a).
EquilibriumResult calc_equilibrium(const MuscleParameters& p, double activation, double tendon_force_norm,
                                   double tendon_force_norm_rate, double mtu_length, double mtu_speed,
                                   bool with_hessian = false);

/// Per-MTU outputs of calc_equilibria, kEquilibriumValues doubles each: the
/// residual, its gradient over (a, F̃ᵀ, dF̃ᵀ/dt, lᴹᵀ, vᴹᵀ), the upper triangle of its
/// Hessian ((0,0), (0,1) … (0,4), (1,1) … (4,4); when asked), l̃ᴹ, ṽᴹ, cos α, l̃ᵀ.
enum EquilibriumValue : int {
  kResidual = 0,
  kGradient = 1,
  kHessianUpper = 6,
  kFiberLengthNorm = 21,
  kFiberVelocityNorm = 22,
  kCosPennation = 23,
  kTendonLengthNorm = 24,
  kEquilibriumValues = 25
};

/// Parameters of many MTUs, checked, with the per-MTU constants of the kernel
/// packed four MTUs at a time.
struct EquilibriumSet {
  std::vector<MuscleParameters> parameters;
  std::vector<double> packed;  ///< per group of four: lᴹ₀, w = lᴹ₀ sin α₀, vᴹmax, lᵀₛ, k_T, β, o (eq. 61a) (× 4 lanes)
};
/// Throws (naming the field) when a parameter is missing or non-positive.
EquilibriumSet make_equilibrium_set(std::vector<MuscleParameters> parameters);

/// The equilibria of all MTUs of `set` at once: out[i · kEquilibriumValues + k]
/// for MTU i. On CPUs with AVX2 and FMA four at a time (the same closed form on
/// four lanes, glibc's vector exp and log); equal to calc_equilibrium to rounding.
void calc_equilibria(const EquilibriumSet& set, const double* activation, const double* tendon_force_norm,
                     const double* tendon_force_norm_rate, const double* mtu_length, const double* mtu_speed,
                     bool with_hessian, double* out);

/// The same residual and derivatives by dual numbers over all five inputs
/// (nested for the Hessian): the reference `calc_equilibrium` is tested
/// against and the benchmark's baseline.
EquilibriumResult calc_equilibrium_reference(const MuscleParameters& p, double activation, double tendon_force_norm,
                                             double tendon_force_norm_rate, double mtu_length, double mtu_speed,
                                             bool with_hessian = false);

/// De Groote et al. 2009 activation dynamics as two linear inequalities on the
/// control ȧ (eqs. 70–71): g₁ = ȧ + a/τ_deact ≥ 0, g₂ = ȧ − (1 − a)/τ_act ≤ 0.
struct ActivationConstraints {
  double lower = 0, upper = 0;            ///< g₁, g₂
  double dlower_da = 0, dupper_da = 0;    ///< 1/τ_deact, 1/τ_act
  double dlower_dadot = 1, dupper_dadot = 1;
};
ActivationConstraints calc_activation_constraints(double activation, double activation_rate, double tau_act = 0.015,
                                                  double tau_deact = 0.060);

}  // namespace sprintsim::muscle
