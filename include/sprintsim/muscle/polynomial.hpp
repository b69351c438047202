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

/// Every monomial of total degree ≤ degree in n variables in graded order (by
/// total degree; within a degree in polynomial_exponents' order), each the
/// product of an earlier one and one variable (docs/theory.md eq. 77a). The
/// basis of a lower degree is a leading part of it, so MTUs that span the same
/// coordinates share one monomial vector.
struct MonomialBasis {
  int n = 0, degree = 0;
  std::vector<int> parent, variable;  ///< monomial t = monomial parent[t] · q[variable[t]] (t ≥ 1)
  int size() const { return static_cast<int>(parent.size()); }
};
MonomialBasis make_monomial_basis(int n, int degree);
/// m[t] for every monomial of b at q (n values); m holds b.size() values.
void calc_monomials(const MonomialBasis& b, const double* q, double* m);

/// A polynomial prepared for fast evaluation (eq. 77a): its value, gradient and
/// Hessian are linear in the monomials, so each monomial contributes one short
/// vector of coefficients, c_t · [1, ∂, ∂²] of its term, accumulated over the
/// monomials of the graded basis of its degree.
struct PolynomialKernel {
  int n = 0, degree = 0;
  int monomials = 0;                   ///< the leading monomials of the graded basis it uses
  int rows = 0;                        ///< 1 + n + n(n+1)/2: value, gradient, Hessian upper triangle by rows
  int padded_rows = 0;                 ///< rows rounded up to a multiple of 4
  /// Monomials of degree ≤ d − 2 reach every row, those of degree d − 1 only the
  /// value and the gradient, those of degree d only the value: three blocks.
  int all_rows_until = 0, gradient_until = 0;  ///< monomials [0, a) · [a, g) · [g, monomials)
  int padded_gradient_rows = 0;        ///< 1 + n rounded up to a multiple of 4
  std::vector<double> by_monomial;     ///< [0, a) × padded rows (row r of monomial t at t·padded_rows + r)
  std::vector<double> gradient_block;  ///< [a, g) × padded gradient rows
  std::vector<double> value_block;     ///< [g, monomials): the value's coefficients
};
PolynomialKernel make_polynomial_kernel(const MtuPolynomial& piece);

/// An MTU's whole surrogate (pieces, short segment) as kernels.
struct PathKernel {
  int n = 0, degree = 0;                 ///< degree: the largest of its kernels'
  int switch_variable = -1;
  double switch_value = 0;
  std::vector<PolynomialKernel> pieces;  ///< one, or two split at the switch
  std::vector<PolynomialKernel> segment; ///< S of eq. 78a, or empty
  double segment_smoothing = 1e-3;
};
PathKernel make_path_kernel(const MtuPolynomial& p);

/// L, ∂L/∂q (n) and, when d2L is not null, ∂²L/∂q² (n × n, row-major) at the
/// spanned coordinates q (n values, the polynomial's order), from the monomials
/// m of a basis of these coordinates of degree ≥ k.degree; equal to
/// calc_polynomial to rounding. n ≤ 8.
void calc_path_kernel(const PathKernel& k, const double* q, const double* m, double& L, double* dL, double* d2L);
/// The same, computing its own monomials (it builds the basis on every call: for
/// one-off evaluations and tests; per-node work goes through calc_path_geometry).
void calc_path_kernel(const PathKernel& k, const double* q, double& L, double* dL, double* d2L);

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
