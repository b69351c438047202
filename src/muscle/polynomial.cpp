#include "sprintsim/muscle/polynomial.hpp"

#include <Eigen/Dense>
#include <functional>
#include <algorithm>
#include <map>
#include <cmath>
#include <iomanip>
#include <sstream>

#include "sprintsim/core/error.hpp"
#include "sprintsim/core/text.hpp"

namespace sprintsim::muscle {

Eigen::MatrixXi polynomial_exponents(int n, int order) {
  if (n < 1 || order < 0) throw InputError("polynomial with " + std::to_string(n) + " variables and order " + std::to_string(order));
  std::vector<std::vector<int>> rows;
  std::vector<int> e(static_cast<size_t>(n), 0);
  // Recursive enumeration, variable 0 outermost (eq. 75).
  std::function<void(int, int)> rec = [&](int var, int left) {
    if (var == n) {
      rows.push_back(e);
      return;
    }
    for (int k = 0; k <= left; ++k) {
      e[static_cast<size_t>(var)] = k;
      rec(var + 1, left - k);
    }
    e[static_cast<size_t>(var)] = 0;
  };
  rec(0, order);
  Eigen::MatrixXi E(static_cast<Eigen::Index>(rows.size()), n);
  for (size_t r = 0; r < rows.size(); ++r)
    for (int j = 0; j < n; ++j) E(static_cast<Eigen::Index>(r), j) = rows[r][static_cast<size_t>(j)];
  return E;
}

namespace {
// Powers q_j^k for k = 0..order.
Eigen::MatrixXd powers(const Eigen::VectorXd& q, int order) {
  Eigen::MatrixXd P(q.size(), order + 1);
  for (Eigen::Index j = 0; j < q.size(); ++j) {
    P(j, 0) = 1.0;
    for (int k = 1; k <= order; ++k) P(j, k) = P(j, k - 1) * q[j];
  }
  return P;
}
double pw(const Eigen::MatrixXd& P, Eigen::Index j, int e) { return e < 0 ? 0.0 : P(j, e); }

// Row of the design matrix for L and for ∂L/∂q_j at one pose.
void design_rows(const Eigen::MatrixXi& E, const Eigen::VectorXd& q, int order, Eigen::RowVectorXd& value,
                 Eigen::MatrixXd& grad) {
  const Eigen::Index T = E.rows(), n = E.cols();
  const Eigen::MatrixXd P = powers(q, order);
  value.resize(T);
  grad.resize(n, T);
  for (Eigen::Index t = 0; t < T; ++t) {
    double m = 1.0;
    for (Eigen::Index j = 0; j < n; ++j) m *= P(j, E(t, j));
    value[t] = m;
    for (Eigen::Index j = 0; j < n; ++j) {
      const int e = E(t, j);
      if (e == 0) {
        grad(j, t) = 0.0;
        continue;
      }
      double d = e * pw(P, j, e - 1);  // (76)
      for (Eigen::Index k = 0; k < n; ++k)
        if (k != j) d *= P(k, E(t, k));
      grad(j, t) = d;
    }
  }
}
}  // namespace

namespace {
PolynomialValue calc_terms(const MtuPolynomial& p, const Eigen::VectorXd& q, bool with_hessian);
}  // namespace

PolynomialValue calc_polynomial(const MtuPolynomial& p, const Eigen::VectorXd& q, bool with_hessian) {
  PolynomialValue v;
  if (p.switch_variable >= 0) {
    if (p.pieces.size() != 2 || q.size() <= p.switch_variable)
      throw std::logic_error("piecewise polynomial of " + p.muscle + " needs two pieces and its switch variable");
    v = calc_terms(p.pieces[q[p.switch_variable] <= p.switch_value ? 0 : 1], q, with_hessian);
  } else {
    v = calc_terms(p, q, with_hessian);
  }
  if (!p.segment.empty()) {
    // (78a) d = √(S + ε²): ∂d = ∂S / 2d, ∂²d = ∂²S / 2d − ∂S ∂Sᵀ / 4d³.
    const auto S = calc_terms(p.segment.front(), q, with_hessian);
    const double e = p.segment_smoothing;
    const double d = std::sqrt(std::max(S.length + e * e, 1e-12));
    v.length += d;
    v.dlength += S.dlength / (2 * d);
    if (with_hessian) v.d2length += S.d2length / (2 * d) - S.dlength * S.dlength.transpose() / (4 * d * d * d);
  }
  return v;
}

namespace {
PolynomialValue calc_terms(const MtuPolynomial& p, const Eigen::VectorXd& q, bool with_hessian) {
  const Eigen::Index n = p.exponents.cols(), T = p.exponents.rows();
  if (q.size() != n)
    throw InputError("polynomial of " + p.muscle + " takes " + std::to_string(n) + " coordinates, got " + std::to_string(q.size()));
  constexpr int kMaxVars = 8, kMaxOrder = 16;
  if (n > kMaxVars || p.order > kMaxOrder)
    throw InputError("polynomial of " + p.muscle + ": at most " + std::to_string(kMaxVars) + " coordinates and order " +
                     std::to_string(kMaxOrder));
  // Tables D0 = q^e, D1 = e q^(e−1), D2 = e (e−1) q^(e−2) per variable (eqs. 75–77).
  double D0[kMaxVars][kMaxOrder + 1], D1[kMaxVars][kMaxOrder + 1], D2[kMaxVars][kMaxOrder + 1];
  for (Eigen::Index j = 0; j < n; ++j) {
    D0[j][0] = 1.0;
    D1[j][0] = 0.0;
    D2[j][0] = 0.0;
    for (int e = 1; e <= p.order; ++e) {
      D0[j][e] = D0[j][e - 1] * q[j];
      D1[j][e] = e * D0[j][e - 1];
      D2[j][e] = e * (e - 1) * (e >= 2 ? D0[j][e - 2] : 0.0);
    }
  }
  PolynomialValue v;
  v.dlength = Eigen::VectorXd::Zero(n);
  if (with_hessian) v.d2length = Eigen::MatrixXd::Zero(n, n);
  // Per term: prefix and suffix products of the q_j^e_j, so that every "all factors but i"
  // (and "but i and j") product costs one multiplication (O(n²) per term with the Hessian).
  double f[kMaxVars], g[kMaxVars], h[kMaxVars], pre[kMaxVars + 1], suf[kMaxVars + 1];
  bool has[kMaxVars];
  double grad[kMaxVars] = {0}, hess[kMaxVars][kMaxVars] = {{0}};
  const int* E = p.exponents.data();  // column-major: E[t + T j]
  double value = 0;
  for (Eigen::Index t = 0; t < T; ++t) {
    const double c = p.coefficients[t];
    if (c == 0.0) continue;
    for (Eigen::Index j = 0; j < n; ++j) {
      const int e = E[t + T * j];
      has[j] = e > 0;
      f[j] = D0[j][e];
      g[j] = D1[j][e];
      h[j] = D2[j][e];
    }
    pre[0] = c;
    for (Eigen::Index j = 0; j < n; ++j) pre[j + 1] = pre[j] * f[j];
    suf[n] = 1.0;
    for (Eigen::Index j = n - 1; j >= 0; --j) suf[j] = suf[j + 1] * f[j];
    value += pre[n];
    for (Eigen::Index i = 0; i < n; ++i) {
      if (!has[i]) continue;  // e_i = 0: no derivative in q_i
      const double others = pre[i] * suf[i + 1];
      grad[i] += g[i] * others;
      if (!with_hessian) continue;
      hess[i][i] += h[i] * others;
      double mid = pre[i] * g[i];  // c · Π_{k<i} f_k · g_i · Π_{i<k<j} f_k
      for (Eigen::Index j = i + 1; j < n; ++j) {
        if (g[j] != 0.0) hess[i][j] += mid * g[j] * suf[j + 1];
        mid *= f[j];
      }
    }
  }
  v.length = value;
  for (Eigen::Index i = 0; i < n; ++i) {
    v.dlength[i] = grad[i];
    if (!with_hessian) continue;
    v.d2length(i, i) = hess[i][i];
    for (Eigen::Index j = i + 1; j < n; ++j) v.d2length(i, j) = v.d2length(j, i) = hess[i][j];
  }
  return v;
}
}  // namespace

MonomialBasis make_monomial_basis(int n, int degree) {
  if (n < 1 || n > 8 || degree < 0)
    throw InputError("monomial basis of " + std::to_string(n) + " variables and degree " + std::to_string(degree) +
                     ", expected 1 to 8 variables");
  // Graded order (eq. 77a): polynomial_exponents' order, stably sorted by total degree.
  const Eigen::MatrixXi all = polynomial_exponents(n, degree);
  std::vector<int> order(static_cast<size_t>(all.rows()));
  for (size_t i = 0; i < order.size(); ++i) order[i] = static_cast<int>(i);
  std::stable_sort(order.begin(), order.end(), [&](int a, int b) { return all.row(a).sum() < all.row(b).sum(); });
  std::map<std::vector<int>, int> index;
  std::vector<std::vector<int>> mono;
  for (int r : order) {
    std::vector<int> e(static_cast<size_t>(n));
    for (int j = 0; j < n; ++j) e[static_cast<size_t>(j)] = all(r, j);
    index.emplace(e, static_cast<int>(mono.size()));
    mono.push_back(std::move(e));
  }
  MonomialBasis b;
  b.n = n;
  b.degree = degree;
  b.parent.assign(mono.size(), 0);
  b.variable.assign(mono.size(), 0);
  for (size_t t = 1; t < mono.size(); ++t) {
    auto e = mono[t];
    int j = n - 1;
    while (e[static_cast<size_t>(j)] == 0) --j;
    --e[static_cast<size_t>(j)];
    b.parent[t] = index.at(e);
    b.variable[t] = j;
  }
  return b;
}

void calc_monomials(const MonomialBasis& b, const double* q, double* m) {
  m[0] = 1.0;
  const int* par = b.parent.data();
  const int* var = b.variable.data();
  for (int t = 1; t < b.size(); ++t) m[t] = m[par[t]] * q[var[t]];
}

PolynomialKernel make_polynomial_kernel(const MtuPolynomial& p) {
  const int n = static_cast<int>(p.exponents.cols());
  if (p.switch_variable >= 0 || !p.segment.empty())
    throw std::logic_error("make_polynomial_kernel: one piece of " + p.muscle + " at a time (make_path_kernel)");
  int degree = 0;
  for (Eigen::Index t = 0; t < p.exponents.rows(); ++t) degree = std::max(degree, p.exponents.row(t).sum());
  const MonomialBasis basis = make_monomial_basis(n, degree);
  std::map<std::vector<int>, int> index;  // monomial → its place in the basis
  {
    std::vector<std::vector<int>> mono(static_cast<size_t>(basis.size()));
    mono[0].assign(static_cast<size_t>(n), 0);
    for (int t = 1; t < basis.size(); ++t) {
      mono[static_cast<size_t>(t)] = mono[static_cast<size_t>(basis.parent[static_cast<size_t>(t)])];
      ++mono[static_cast<size_t>(t)][static_cast<size_t>(basis.variable[static_cast<size_t>(t)])];
    }
    for (int t = 0; t < basis.size(); ++t) index.emplace(mono[static_cast<size_t>(t)], t);
  }
  PolynomialKernel k;
  k.n = n;
  k.degree = degree;
  k.monomials = basis.size();
  k.rows = 1 + n + n * (n + 1) / 2;
  k.padded_rows = (k.rows + 3) / 4 * 4;
  // Monomials of degree ≤ j: C(n + j, n).
  auto upto = [&](int j) {
    if (j < 0) return 0;
    double c = 1;
    for (int i = 1; i <= n; ++i) c = c * (j + i) / i;
    return static_cast<int>(std::lround(c));
  };
  k.all_rows_until = std::max(1, upto(degree - 2));  // monomial 0 always in the first block
  k.gradient_until = std::max(k.all_rows_until, upto(degree - 1));
  k.padded_gradient_rows = (1 + n + 3) / 4 * 4;
  const auto A = static_cast<size_t>(k.all_rows_until), G = static_cast<size_t>(k.gradient_until);
  k.by_monomial.assign(static_cast<size_t>(k.padded_rows) * A, 0.0);
  k.gradient_block.assign(static_cast<size_t>(k.padded_gradient_rows) * (G - A), 0.0);
  k.value_block.assign(static_cast<size_t>(k.monomials) - G, 0.0);
  auto add = [&](int row, const std::vector<int>& e, double c) {
    const auto t = static_cast<size_t>(index.at(e));
    if (t < A) {
      k.by_monomial[t * static_cast<size_t>(k.padded_rows) + static_cast<size_t>(row)] += c;
    } else if (t < G && row <= n) {
      k.gradient_block[(t - A) * static_cast<size_t>(k.padded_gradient_rows) + static_cast<size_t>(row)] += c;
    } else if (row == 0) {
      k.value_block[t - G] += c;
    } else {
      throw std::logic_error("polynomial kernel of " + p.muscle + ": a derivative term above its degree");
    }
  };
  for (Eigen::Index t = 0; t < p.exponents.rows(); ++t) {
    const double c = p.coefficients[t];
    if (c == 0.0) continue;
    std::vector<int> e(static_cast<size_t>(n));
    for (int j = 0; j < n; ++j) e[static_cast<size_t>(j)] = p.exponents(t, j);
    add(0, e, c);
    int row = 1 + n;
    for (int i = 0; i < n; ++i) {
      const int ei = e[static_cast<size_t>(i)];
      if (ei > 0) {
        auto d = e;
        --d[static_cast<size_t>(i)];
        add(1 + i, d, c * ei);  // (76)
      }
      for (int j = i; j < n; ++j, ++row) {
        auto d = e;
        const int a = d[static_cast<size_t>(i)]--;
        const int b = d[static_cast<size_t>(j)]--;
        if (i == j ? a >= 2 : a >= 1 && b >= 1) add(row, d, c * a * (i == j ? a - 1 : b));  // (77)
      }
    }
  }
  return k;
}

PathKernel make_path_kernel(const MtuPolynomial& p) {
  PathKernel k;
  if (p.switch_variable >= 0) {
    if (p.pieces.size() != 2) throw std::logic_error("piecewise polynomial of " + p.muscle + " needs two pieces");
    k.switch_variable = p.switch_variable;
    k.switch_value = p.switch_value;
    for (const auto& piece : p.pieces) k.pieces.push_back(make_polynomial_kernel(piece));
  } else {
    MtuPolynomial plain = p;
    plain.segment.clear();
    k.pieces.push_back(make_polynomial_kernel(plain));
  }
  if (!p.segment.empty()) {
    k.segment.push_back(make_polynomial_kernel(p.segment.front()));
    k.segment_smoothing = p.segment_smoothing;
  }
  k.n = k.pieces.front().n;
  for (const auto& v : {&k.pieces, &k.segment})
    for (const auto& piece : *v) {
      if (piece.n != k.n) throw std::logic_error("polynomial pieces of " + p.muscle + " span different coordinates");
      k.degree = std::max(k.degree, piece.degree);
    }
  return k;
}

namespace {
// out[r] = Σ_t by_monomial[t][r] m[t] over the kernel's monomials, r < rows (P = padded rows):
// one short vector per monomial; two accumulators take alternate monomials so that
// consecutive multiply–adds do not wait on each other. Compiled twice, for FMA (with AVX) and for
// any x86-64, chosen at load time (GCC function multiversioning).
template <int P, int PG>
#if defined(__GNUC__) && defined(__x86_64__) && !defined(__clang__)
__attribute__((target_clones("fma", "default")))
#endif
void accumulate(const PolynomialKernel& k, const double* m, double* out) {
  static_assert(P % 4 == 0 && PG % 4 == 0 && PG <= P);
  constexpr int V = P / 4, VG = PG / 4;
  typedef double v4 __attribute__((vector_size(32), aligned(8)));  // four doubles, any alignment
  const int A = k.all_rows_until, G = k.gradient_until, M = k.monomials;
  v4 a0[V], a1[V];
  // Block 1: every row.
  const v4* C = reinterpret_cast<const v4*>(k.by_monomial.data());
  for (int r = 0; r < V; ++r) {
    a0[r] = C[r];  // monomial 0 is 1
    a1[r] = v4{0, 0, 0, 0};
  }
  int t = 1;
  for (; t + 1 < A; t += 2) {
    const double m0 = m[t], m1 = m[t + 1];
    const v4* c0 = C + static_cast<size_t>(t) * V;
    const v4* c1 = c0 + V;
    for (int r = 0; r < V; ++r) {
      a0[r] += c0[r] * m0;
      a1[r] += c1[r] * m1;
    }
  }
  if (t < A) {
    const v4* c0 = C + static_cast<size_t>(t) * V;
    for (int r = 0; r < V; ++r) a0[r] += c0[r] * m[t];
  }
  // Block 2: value and gradient.
  const v4* D = reinterpret_cast<const v4*>(k.gradient_block.data());  // row t − A
  for (t = A; t + 1 < G; t += 2) {
    const double m0 = m[t], m1 = m[t + 1];
    const v4* c0 = D + static_cast<size_t>(t - A) * VG;
    const v4* c1 = c0 + VG;
    for (int r = 0; r < VG; ++r) {
      a0[r] += c0[r] * m0;
      a1[r] += c1[r] * m1;
    }
  }
  if (t < G) {
    const v4* c0 = D + static_cast<size_t>(t - A) * VG;
    for (int r = 0; r < VG; ++r) a0[r] += c0[r] * m[t];
  }
  // Block 3: the value.
  const double* E = k.value_block.data();  // entry t − G
  const double* mG = m + G;
  const int top = M - G;
  double s0 = 0, s1 = 0, s2 = 0, s3 = 0;
  for (t = 0; t + 3 < top; t += 4) {
    s0 += E[t] * mG[t];
    s1 += E[t + 1] * mG[t + 1];
    s2 += E[t + 2] * mG[t + 2];
    s3 += E[t + 3] * mG[t + 3];
  }
  for (; t < top; ++t) s0 += E[t] * mG[t];
  for (int r = 0; r < k.rows; ++r) out[r] = a0[r / 4][r % 4] + a1[r / 4][r % 4];
  out[0] += (s0 + s1) + (s2 + s3);
}

void calc_kernel(const PolynomialKernel& k, const double* m, double* out) {
  switch (k.n) {  // rows 3, 6, 10, 15, 21, 28, 36, 45; value and gradient 2 … 9
    case 1: return accumulate<4, 4>(k, m, out);
    case 2: return accumulate<8, 4>(k, m, out);
    case 3: return accumulate<12, 4>(k, m, out);
    case 4: return accumulate<16, 8>(k, m, out);
    case 5: return accumulate<24, 8>(k, m, out);
    case 6: return accumulate<28, 8>(k, m, out);
    case 7: return accumulate<36, 8>(k, m, out);
    case 8: return accumulate<48, 12>(k, m, out);
    default: throw std::logic_error("polynomial kernel with " + std::to_string(k.n) + " variables");
  }
}
}  // namespace

void calc_path_kernel(const PathKernel& k, const double* q, const double* m, double& L, double* dL, double* d2L) {
  const int n = k.n;
  const bool hess = d2L != nullptr;
  const PolynomialKernel& P =
      k.switch_variable < 0 ? k.pieces.front() : k.pieces[q[k.switch_variable] <= k.switch_value ? 0 : 1];
  double v[48], s[48];
  calc_kernel(P, m, v);
  auto unpack = [&](const double* src, double* H) {
    int row = 1 + n;
    for (int i = 0; i < n; ++i)
      for (int j = i; j < n; ++j, ++row) H[i * n + j] = H[j * n + i] = src[row];
  };
  L = v[0];
  for (int i = 0; i < n; ++i) dL[i] = v[1 + i];
  if (hess) unpack(v, d2L);
  if (k.segment.empty()) return;
  // (78a) d = √(S + ε²): ∂d = ∂S / 2d, ∂²d = ∂²S / 2d − ∂S ∂Sᵀ / 4d³.
  calc_kernel(k.segment.front(), m, s);
  const double e = k.segment_smoothing;
  const double d = std::sqrt(std::max(s[0] + e * e, 1e-12));
  L += d;
  for (int i = 0; i < n; ++i) dL[i] += s[1 + i] / (2 * d);
  if (!hess) return;
  double H[64];
  unpack(s, H);
  for (int i = 0; i < n; ++i)
    for (int j = 0; j < n; ++j) d2L[i * n + j] += H[i * n + j] / (2 * d) - s[1 + i] * s[1 + j] / (4 * d * d * d);
}

void calc_path_kernel(const PathKernel& k, const double* q, double& L, double* dL, double* d2L) {
  const MonomialBasis b = make_monomial_basis(k.n, k.degree);
  std::vector<double> m(static_cast<size_t>(b.size()));
  calc_monomials(b, q, m.data());
  calc_path_kernel(k, q, m.data(), L, dL, d2L);
}

void calc_polynomial_errors(const MtuPolynomial& p, const Eigen::MatrixXd& Q, const Eigen::VectorXd& L,
                            const Eigen::MatrixXd& R, double& lrms, double& rrms, double* lmax, double* rmax) {
  double sl = 0, sr = 0, ml = 0, mr = 0;
  for (Eigen::Index s = 0; s < Q.rows(); ++s) {
    const auto v = calc_polynomial(p, Q.row(s).transpose());
    const double el = v.length - L[s];
    sl += el * el;
    ml = std::max(ml, std::abs(el));
    for (Eigen::Index j = 0; j < Q.cols(); ++j) {
      const double er = -v.dlength[j] - R(s, j);
      sr += er * er;
      mr = std::max(mr, std::abs(er));
    }
  }
  lrms = std::sqrt(sl / static_cast<double>(Q.rows()));
  rrms = std::sqrt(sr / static_cast<double>(Q.rows() * Q.cols()));
  if (lmax) *lmax = ml;
  if (rmax) *rmax = mr;
}

MtuPolynomial fit_polynomial(const std::string& muscle, const std::vector<std::string>& coords, const Eigen::MatrixXd& Q,
                             const Eigen::VectorXd& L, const Eigen::MatrixXd& R, int order, double wr) {
  const Eigen::Index n = Q.cols(), s = Q.rows();
  MtuPolynomial p;
  p.muscle = muscle;
  p.coordinates = coords;
  p.order = order;
  p.exponents = polynomial_exponents(static_cast<int>(n), order);
  const Eigen::Index T = p.exponents.rows();
  // Least squares on the stacked system [L rows; √w·(−R) rows] (eq. 78), by a
  // Householder QR with column scaling (normal equations lose too much at order 8).
  const Eigen::Index rows = s * (1 + n);
  Eigen::MatrixXd A(rows, T);
  Eigen::VectorXd b(rows);
  Eigen::RowVectorXd row;
  Eigen::MatrixXd grad;
  const double sw = std::sqrt(wr);
  for (Eigen::Index k = 0; k < s; ++k) {
    design_rows(p.exponents, Q.row(k).transpose(), order, row, grad);
    A.row(k * (1 + n)) = row;
    b[k * (1 + n)] = L[k];
    A.middleRows(k * (1 + n) + 1, n) = sw * grad;
    b.segment(k * (1 + n) + 1, n) = -sw * R.row(k).transpose();
  }
  Eigen::VectorXd scale = A.colwise().norm().transpose();
  for (Eigen::Index t = 0; t < T; ++t) scale[t] = scale[t] > 0 ? 1.0 / scale[t] : 1.0;
  A = A * scale.asDiagonal();
  p.coefficients = scale.asDiagonal() * A.colPivHouseholderQr().solve(b);
  p.samples = static_cast<int>(s);
  calc_polynomial_errors(p, Q, L, R, p.length_rms, p.moment_arm_rms, &p.length_max, &p.moment_arm_max);
  return p;
}

namespace {
void write_piece(std::ostringstream& o, const MtuPolynomial& p) {
  o << "order " << p.order << "\nsamples " << p.samples << "\nerrors " << p.length_rms << " " << p.length_max << " "
    << p.moment_arm_rms << " " << p.moment_arm_max << " " << p.validation_length_rms << " "
    << p.validation_moment_arm_rms << "\nterms " << p.exponents.rows() << "\n";
  for (Eigen::Index t = 0; t < p.exponents.rows(); ++t) {
    for (Eigen::Index j = 0; j < p.exponents.cols(); ++j) o << p.exponents(t, j) << " ";
    o << p.coefficients[t] << "\n";
  }
}
}  // namespace

void write_polynomials(const std::string& path, const std::vector<MtuPolynomial>& polys) {
  std::ostringstream o;
  o << "# sprintsim MTU length polynomials, version 1\n"
       "# L = sum_k c_k prod_j q_j^e_kj (q in radians or metres, L in metres); moment arm r_j = -dL/dq_j\n"
       "# a 'switch NAME VALUE' line splits an MTU into two pieces (NAME <= VALUE, then above)\n"
       "# a 'segment FROM TO EPS' block adds sqrt(S + EPS^2), S = the squared length of that path segment\n";
  o << std::setprecision(17);
  for (const auto& p : polys) {
    o << "muscle " << p.muscle << "\ncoordinates";
    for (const auto& c : p.coordinates) o << " " << c;
    o << "\n";
    if (p.switch_variable >= 0) {
      o << "switch " << p.coordinates[static_cast<size_t>(p.switch_variable)] << " " << p.switch_value << "\n";
      for (const auto& piece : p.pieces) write_piece(o, piece);
    } else {
      write_piece(o, p);
    }
    if (!p.segment.empty()) {
      o << "segment " << p.segment_from << " " << p.segment_to << " " << p.segment_smoothing << "\n";
      write_piece(o, p.segment.front());
    }
    o << "end\n";
  }
  text::write_file_atomic(path, o.str());
}

std::vector<MtuPolynomial> read_polynomials(const std::string& path) {
  std::istringstream in(text::read_file(path, "polynomial file"));
  std::vector<MtuPolynomial> out;
  std::string line;
  int ln = 0;
  // The format's first line names it and its version (as write_polynomials writes it).
  const std::string header = "# sprintsim MTU length polynomials, version ";
  std::getline(in, line);
  ++ln;
  if (!line.empty() && line.back() == '\r') line.pop_back();
  if (!text::starts_with(line, header))
    throw InputError(where(path, 1) + ": not a polynomial file: expected the first line '" + header +
                     "1' (as track_sprint fit-polynomials writes it)");
  if (text::trim(line.substr(header.size())) != "1")
    throw InputError(where(path, 1) + ": polynomial file version " + text::quote_token(text::trim(line.substr(header.size()))) +
                     ", expected version 1");
  std::vector<std::string> tok;
  auto next = [&]() {
    while (std::getline(in, line)) {
      ++ln;
      const auto h = line.find('#');
      if (h != std::string::npos) line = line.substr(0, h);
      tok = text::split_ws(line);
      if (!tok.empty()) return true;
    }
    tok.clear();
    return false;
  };
  auto expect = [&](const char* key, size_t min_size) {
    if (tok.empty() || tok[0] != key || tok.size() < min_size)
      throw InputError(where(path, ln) + ": found " + (tok.empty() ? std::string("an empty line") : text::quote_token(tok[0])) +
                       (tok.empty() || tok[0] != key ? "" : " with too few fields") + ", expected '" + key + " ...'");
  };
  // An integer field in [lo, hi] (a count or an exponent), so a bad file cannot size an array.
  auto integer = [&](const std::string& t, const char* what, int lo, int hi) {
    const double v = text::parse_finite(t, where(path, ln), what);
    if (!(v == std::floor(v) && v >= lo && v <= hi))
      throw InputError(where(path, ln) + ": " + what + ": found " + text::quote_token(t) + ", expected an integer in [" +
                       std::to_string(lo) + ", " + std::to_string(hi) + "]");
    return static_cast<int>(v);
  };
  auto need = [&](const std::string& muscle) {
    if (!next()) throw InputError(path + ": ends inside the block of " + muscle + ", expected 'end'");
  };
  auto read_piece = [&](MtuPolynomial& p, const std::string& muscle, Eigen::Index n) {
    expect("order", 2);
    p.muscle = muscle;
    p.order = integer(tok[1], "order", 0, 50);
    need(muscle);
    expect("samples", 2);
    p.samples = integer(tok[1], "samples", 0, 1000000000);
    need(muscle);
    expect("errors", 7);
    const auto e = text::parse_finite_doubles(line.substr(line.find("errors") + 6), where(path, ln), "errors", 6);
    p.length_rms = e[0];
    p.length_max = e[1];
    p.moment_arm_rms = e[2];
    p.moment_arm_max = e[3];
    p.validation_length_rms = e[4];
    p.validation_moment_arm_rms = e[5];
    need(muscle);
    expect("terms", 2);
    const int T = integer(tok[1], "terms", 1, 1000000);
    p.exponents.resize(T, n);
    p.coefficients.resize(T);
    for (int t = 0; t < T; ++t) {
      need(muscle);
      if (static_cast<Eigen::Index>(tok.size()) != n + 1)
        throw InputError(where(path, ln) + ": term of " + muscle + " has " + std::to_string(tok.size()) +
                         " fields, expected " + std::to_string(n + 1) + " (exponents then coefficient)");
      for (Eigen::Index j = 0; j < n; ++j) p.exponents(t, j) = integer(tok[j], "exponent", 0, 50);
      p.coefficients[t] = text::parse_finite(tok[n], where(path, ln), "coefficient");
    }
  };
  while (next()) {
    expect("muscle", 2);
    MtuPolynomial cur;
    cur.muscle = tok[1];
    need(cur.muscle);
    expect("coordinates", 1);
    cur.coordinates.assign(tok.begin() + 1, tok.end());
    for (size_t j = 0; j < cur.coordinates.size(); ++j)
      if (std::find(cur.coordinates.begin(), cur.coordinates.begin() + static_cast<long>(j), cur.coordinates[j]) !=
          cur.coordinates.begin() + static_cast<long>(j))
        throw InputError(where(path, ln) + ": coordinate " + text::quote_token(cur.coordinates[j]) + " is named twice for " +
                         text::quote_token(cur.muscle) + ", expected each once");
    const auto n = static_cast<Eigen::Index>(cur.coordinates.size());
    need(cur.muscle);
    if (tok[0] == "switch") {
      expect("switch", 3);
      const auto it = std::find(cur.coordinates.begin(), cur.coordinates.end(), tok[1]);
      if (it == cur.coordinates.end())
        throw InputError(where(path, ln) + ": switch on '" + tok[1] + "', which is not among the coordinates of " + cur.muscle);
      cur.switch_variable = static_cast<int>(it - cur.coordinates.begin());
      cur.switch_value = text::parse_finite(tok[2], where(path, ln), "switch value");
      for (int k = 0; k < 2; ++k) {
        need(cur.muscle);
        MtuPolynomial piece;
        piece.coordinates = cur.coordinates;
        read_piece(piece, cur.muscle, n);
        cur.pieces.push_back(std::move(piece));
      }
      cur.order = std::max(cur.pieces[0].order, cur.pieces[1].order);
    } else {
      read_piece(cur, cur.muscle, n);
    }
    need(cur.muscle);
    if (tok[0] == "segment") {
      expect("segment", 4);
      cur.segment_from = tok[1];
      cur.segment_to = tok[2];
      cur.segment_smoothing = text::parse_finite(tok[3], where(path, ln), "segment smoothing");
      if (!(cur.segment_smoothing > 0))
        throw InputError(where(path, ln) + ": segment smoothing of " + cur.muscle + " must be > 0, found " + text::format_number(cur.segment_smoothing));
      need(cur.muscle);
      MtuPolynomial seg;
      seg.coordinates = cur.coordinates;
      read_piece(seg, cur.muscle, n);
      cur.segment.push_back(std::move(seg));
      need(cur.muscle);
    }
    expect("end", 1);
    out.push_back(std::move(cur));
  }
  if (out.empty()) throw InputError(path + ": no polynomials");
  return out;
}

}  // namespace sprintsim::muscle
