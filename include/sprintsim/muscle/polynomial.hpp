#pragma once
/// Polynomial surrogates of MTU length in the coordinates an MTU spans
/// (Falisse et al. 2019a): L(q) = Σ_k c_k Π_j q_j^{e_kj} over all monomials of
/// total degree ≤ order, with analytic first and second derivatives; moment
/// arms r_j = −∂L/∂q_j. Fitted by least squares to sampled lengths and moment
/// arms together (docs/theory.md eqs. 75–78).
#include <Eigen/Core>
#include <string>
#include <vector>

namespace sprintsim::muscle {

/// Exponents of every monomial of total degree ≤ order in n variables, in
/// Falisse's order: e₁ = 0..order outermost, the last variable fastest.
Eigen::MatrixXi polynomial_exponents(int n, int order);

struct MtuPolynomial {
  std::string muscle;
  std::vector<std::string> coordinates;  ///< spanned coordinates, in the polynomial's variable order
  std::vector<int> coordinate_index;     ///< their indices in the model's q (filled by the caller)
  int order = 0;
  Eigen::MatrixXi exponents;             ///< terms × n
  Eigen::VectorXd coefficients;          ///< terms
  // Fit report (training poses) and validation (held-out poses) [m]:
  double length_rms = 0, length_max = 0, moment_arm_rms = 0, moment_arm_max = 0;
  double validation_length_rms = 0, validation_moment_arm_rms = 0;
  int samples = 0;
  /// Piecewise MTUs (a ConditionalPathPoint switching inside the sampled
  /// range makes L jump): when switch_variable ≥ 0, pieces[0] holds for
  /// q[switch_variable] ≤ switch_value and pieces[1] above; the errors above
  /// are then those of the two pieces together.
  int switch_variable = -1;
  double switch_value = 0;
  std::vector<MtuPolynomial> pieces;
  /// Short-segment MTUs: when a straight segment of the path passes close to
  /// zero length in the sampled range (glut_max1/2 of the Hamner-type models:
  /// 7 mm), its length has a near-corner no low-order polynomial follows. Then
  /// `segment` holds one polynomial S(q) ≈ d²(q) of that segment's squared
  /// length (smooth), and L(q) = P(q) + √(S(q) + ε²) with ε = segment_smoothing
  /// (eq. 78a); P is this polynomial (or its pieces). Empty otherwise.
  std::vector<MtuPolynomial> segment;
  std::string segment_from, segment_to;  ///< the segment's path points
  double segment_smoothing = 1e-3;       ///< ε [m]
};

struct PolynomialValue {
  double length = 0;
  Eigen::VectorXd dlength;    ///< ∂L/∂q_j (n); moment arms are −dlength
  Eigen::MatrixXd d2length;   ///< ∂²L/∂q_i∂q_j (n × n), when requested
};

/// q_local: the spanned coordinates' values, in the polynomial's order.
PolynomialValue calc_polynomial(const MtuPolynomial& p, const Eigen::VectorXd& q_local, bool with_hessian = false);

/// Least-squares fit of order `order` to samples Q (s × n) with lengths L (s)
/// and moment arms R (s × n, r = −∂L/∂q); moment-arm rows weighted by
/// `moment_arm_weight`. Fills coefficients and the training errors.
MtuPolynomial fit_polynomial(const std::string& muscle, const std::vector<std::string>& coordinates,
                             const Eigen::MatrixXd& Q, const Eigen::VectorXd& L, const Eigen::MatrixXd& R, int order,
                             double moment_arm_weight = 1.0);

/// RMS length and moment-arm errors of p on samples (for validation).
void calc_polynomial_errors(const MtuPolynomial& p, const Eigen::MatrixXd& Q, const Eigen::VectorXd& L,
                            const Eigen::MatrixXd& R, double& length_rms, double& moment_arm_rms,
                            double* length_max = nullptr, double* moment_arm_max = nullptr);

/// Text file: one block per MTU (muscle, coordinates, order, errors, terms).
void write_polynomials(const std::string& path, const std::vector<MtuPolynomial>& polys);
std::vector<MtuPolynomial> read_polynomials(const std::string& path);

}  // namespace sprintsim::muscle
