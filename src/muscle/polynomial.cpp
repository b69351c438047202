#include "sprintsim/muscle/polynomial.hpp"

#include <Eigen/Dense>
#include <functional>
#include <algorithm>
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
      throw InputError(where(path, ln) + ": found '" + text::trim(line) + "', expected '" + key + " ...'");
  };
  auto need = [&](const std::string& muscle) {
    if (!next()) throw InputError(path + ": ends inside the block of " + muscle + ", expected 'end'");
  };
  auto read_piece = [&](MtuPolynomial& p, const std::string& muscle, Eigen::Index n) {
    expect("order", 2);
    p.muscle = muscle;
    p.order = static_cast<int>(text::parse_double(tok[1], where(path, ln), "order"));
    need(muscle);
    expect("samples", 2);
    p.samples = static_cast<int>(text::parse_double(tok[1], where(path, ln), "samples"));
    need(muscle);
    expect("errors", 7);
    const auto e = text::parse_doubles(line.substr(line.find("errors") + 6), where(path, ln), "errors", 6);
    p.length_rms = e[0];
    p.length_max = e[1];
    p.moment_arm_rms = e[2];
    p.moment_arm_max = e[3];
    p.validation_length_rms = e[4];
    p.validation_moment_arm_rms = e[5];
    need(muscle);
    expect("terms", 2);
    const int T = static_cast<int>(text::parse_double(tok[1], where(path, ln), "terms"));
    p.exponents.resize(T, n);
    p.coefficients.resize(T);
    for (int t = 0; t < T; ++t) {
      need(muscle);
      if (static_cast<Eigen::Index>(tok.size()) != n + 1)
        throw InputError(where(path, ln) + ": term of " + muscle + " has " + std::to_string(tok.size()) +
                         " fields, expected " + std::to_string(n + 1) + " (exponents then coefficient)");
      for (Eigen::Index j = 0; j < n; ++j) p.exponents(t, j) = static_cast<int>(text::parse_double(tok[j], where(path, ln), "exponent"));
      p.coefficients[t] = text::parse_double(tok[n], where(path, ln), "coefficient");
    }
  };
  while (next()) {
    expect("muscle", 2);
    MtuPolynomial cur;
    cur.muscle = tok[1];
    need(cur.muscle);
    expect("coordinates", 1);
    cur.coordinates.assign(tok.begin() + 1, tok.end());
    const auto n = static_cast<Eigen::Index>(cur.coordinates.size());
    need(cur.muscle);
    if (tok[0] == "switch") {
      expect("switch", 3);
      const auto it = std::find(cur.coordinates.begin(), cur.coordinates.end(), tok[1]);
      if (it == cur.coordinates.end())
        throw InputError(where(path, ln) + ": switch on '" + tok[1] + "', which is not among the coordinates of " + cur.muscle);
      cur.switch_variable = static_cast<int>(it - cur.coordinates.begin());
      cur.switch_value = text::parse_double(tok[2], where(path, ln), "switch value");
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
      cur.segment_smoothing = text::parse_double(tok[3], where(path, ln), "segment smoothing");
      if (!(cur.segment_smoothing > 0))
        throw InputError(where(path, ln) + ": segment smoothing of " + cur.muscle + " must be > 0, found " + tok[3]);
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
