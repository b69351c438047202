#pragma once
// Tape-based second-order adjoints (docs/theory.md eq. 14e). The scalar Rev2
// records, for each operation u = φ(a, b), its parents, the first partials
// φ_a, φ_b and the second partials φ_aa, φ_ab, φ_bb, all plain doubles, once.
// Hessian-vector products of the recorded output f then need no re-recording:
// a forward tangent sweep u̇ = φ_a ȧ + φ_b ḃ over the tape for L directions at
// once, and a reverse sweep that carries the adjoint ū and its tangent ū̇,
//   ū_a += φ_a ū,   ū̇_a += φ_a ū̇ + ū (φ_aa ȧ + φ_ab ḃ)   (and the same for b),
// leave in ū̇ of input k the lane-l value (∇²f ẋ_l)_k (Griewank & Walther,
// "Evaluating Derivatives", 2nd ed., sec. 5.3, second-order adjoints).
// Constants (index −1) record nothing; sums and products with exact 0 or 1 are
// folded as for Rev.
#include <cmath>
#include <stdexcept>
#include <vector>

namespace sprintsim::detail {

struct Tape2Node {
  int parent[2];    ///< tape indices, −1 when absent
  double d[2];      ///< ∂u/∂parent
  double h[3];      ///< ∂²u/∂a², ∂²u/∂a∂b, ∂²u/∂b²
};

class Tape2 {
public:
  static Tape2*& active() {
    static thread_local Tape2* t = nullptr;
    return t;
  }
  void clear() { nodes_.clear(); }
  void reserve(size_t n) { nodes_.reserve(n); }
  int size() const { return static_cast<int>(nodes_.size()); }
  int push(int p0, double d0, int p1, double d1, double h00, double h01, double h11) {
    nodes_.push_back({{p0, p1}, {d0, d1}, {h00, h01, h11}});
    return static_cast<int>(nodes_.size()) - 1;
  }
  /// For the output node `output` and `lanes` tangent directions of the first
  /// `inputs` nodes (seed: inputs × lanes, row-major by input), the adjoints
  /// ∂f/∂x_k (gradient, size inputs) and the Hessian-vector products
  /// (∇²f ẋ_l)_k (hv: inputs × lanes, row-major by input).
  void calc_second_order_adjoints(int output, int inputs, int lanes, const std::vector<double>& seed,
                                  std::vector<double>& gradient, std::vector<double>& hv) const;

private:
  std::vector<Tape2Node> nodes_;
  mutable std::vector<double> tangent_, adjoint_, adjoint_tangent_;
  mutable std::vector<unsigned char> touched_;
};

/// Sets the thread's active second-order tape for its lifetime.
class Tape2Scope {
public:
  explicit Tape2Scope(Tape2& tape) : previous_(Tape2::active()) { Tape2::active() = &tape; }
  ~Tape2Scope() { Tape2::active() = previous_; }
  Tape2Scope(const Tape2Scope&) = delete;
  Tape2Scope& operator=(const Tape2Scope&) = delete;

private:
  Tape2* previous_;
};

struct Rev2 {
  double v = 0.0;
  int index = -1;  ///< tape node, −1 for a constant
  Rev2() = default;
  Rev2(double x) : v(x) {}  // NOLINT: implicit on purpose, like Dual
};

// The two sweeps, cloned for AVX2 where the processor has it (the lane loops vectorise).
#if defined(__x86_64__) && defined(__GNUC__) && !defined(__clang__)
__attribute__((target_clones("avx2", "default")))
#endif
inline void second_order_sweeps(const Tape2Node* nodes, size_t count, size_t inputs, size_t L, const double* seed,
                                double* tangent, double* adjoint, double* adjoint_tangent, unsigned char* touched) {
  // Forward: tangents of every node, L lanes each (every entry written, none read first).
  for (size_t i = 0; i < count; ++i) {
    double* t = tangent + i * L;
    if (i < inputs) {
      for (size_t l = 0; l < L; ++l) t[l] = seed[i * L + l];
      continue;
    }
    const Tape2Node& n = nodes[i];
    const double* t0 = tangent + static_cast<size_t>(n.parent[0]) * L;
    const double d0 = n.d[0];
    if (n.parent[1] < 0) {
      for (size_t l = 0; l < L; ++l) t[l] = d0 * t0[l];
    } else {
      const double* t1 = tangent + static_cast<size_t>(n.parent[1]) * L;
      const double d1 = n.d[1];
      for (size_t l = 0; l < L; ++l) t[l] = d0 * t0[l] + d1 * t1[l];
    }
  }
  // Reverse: adjoints ū (zero on entry, the output's ū = 1) and their tangents ū̇, each row
  // written by the first contribution it receives (`touched`) rather than cleared first.
  adjoint[count - 1] = 1.0;
  touched[count - 1] = 1;
  for (size_t l = 0; l < L; ++l) adjoint_tangent[(count - 1) * L + l] = 0.0;
  // a = b·x + c·y (+ a when `add`), lane by lane.
  const auto update = [L](double* out, bool add, double b, const double* x, double c, const double* y) {
    if (add)
      for (size_t l = 0; l < L; ++l) out[l] += b * x[l] + c * y[l];
    else
      for (size_t l = 0; l < L; ++l) out[l] = b * x[l] + c * y[l];
  };
  for (size_t i = count; i-- > inputs;) {
    if (!touched[i]) continue;  // off every path to the output
    const double u = adjoint[i];
    const double* ut = adjoint_tangent + i * L;
    const Tape2Node& n = nodes[i];
    const size_t p0 = static_cast<size_t>(n.parent[0]);
    const double* t0 = tangent + p0 * L;
    const double d0 = n.d[0];
    adjoint[p0] += d0 * u;
    if (n.parent[1] < 0) {
      update(adjoint_tangent + p0 * L, touched[p0], d0, ut, u * n.h[0], t0);
      touched[p0] = 1;
      continue;
    }
    const size_t p1 = static_cast<size_t>(n.parent[1]);
    const double* t1 = tangent + p1 * L;
    const double d1 = n.d[1];
    adjoint[p1] += d1 * u;
    const double h00 = u * n.h[0], h01 = u * n.h[1], h11 = u * n.h[2];
    // Parents may coincide (u = x·x): each update reads only ū̇_i and tangents.
    if (h00 == 0.0 && h01 == 0.0 && h11 == 0.0) {
      update(adjoint_tangent + p0 * L, touched[p0], d0, ut, 0.0, t0);
      touched[p0] = 1;
      update(adjoint_tangent + p1 * L, touched[p1], d1, ut, 0.0, t1);
      touched[p1] = 1;
    } else {
      double* a0 = adjoint_tangent + p0 * L;
      if (touched[p0])
        for (size_t l = 0; l < L; ++l) a0[l] += d0 * ut[l] + h00 * t0[l] + h01 * t1[l];
      else
        for (size_t l = 0; l < L; ++l) a0[l] = d0 * ut[l] + h00 * t0[l] + h01 * t1[l];
      touched[p0] = 1;
      double* a1 = adjoint_tangent + p1 * L;
      if (touched[p1])
        for (size_t l = 0; l < L; ++l) a1[l] += d1 * ut[l] + h01 * t0[l] + h11 * t1[l];
      else
        for (size_t l = 0; l < L; ++l) a1[l] = d1 * ut[l] + h01 * t0[l] + h11 * t1[l];
      touched[p1] = 1;
    }
  }
}

inline void Tape2::calc_second_order_adjoints(int output, int inputs, int lanes, const std::vector<double>& seed,
                                              std::vector<double>& gradient, std::vector<double>& hv) const {
  const size_t L = static_cast<size_t>(lanes), ni = static_cast<size_t>(inputs);
  gradient.assign(ni, 0.0);
  hv.assign(ni * L, 0.0);
  if (output < 0) return;
  if (seed.size() != ni * L)
    throw std::invalid_argument("Tape2::calc_second_order_adjoints: seed size differs from inputs x lanes");
  const size_t count = static_cast<size_t>(output) + 1;
  if (count <= ni) {  // the output is an input itself: ∇f = e_output, ∇²f = 0
    gradient[count - 1] = 1.0;
    return;
  }
  tangent_.resize(count * L);
  adjoint_.assign(count, 0.0);
  adjoint_tangent_.resize(count * L);
  touched_.assign(count, 0);
  second_order_sweeps(nodes_.data(), count, ni, L, seed.data(), tangent_.data(), adjoint_.data(),
                      adjoint_tangent_.data(), touched_.data());
  for (size_t k = 0; k < ni; ++k) {
    gradient[k] = adjoint_[k];
    if (touched_[k])
      for (size_t l = 0; l < L; ++l) hv[k * L + l] = adjoint_tangent_[k * L + l];
  }
}

inline Rev2 make_input2(double value) {
  Tape2* t = Tape2::active();
  if (t == nullptr) throw std::logic_error("Rev2 input made with no active tape");
  Rev2 r(value);
  r.index = t->push(-1, 0.0, -1, 0.0, 0.0, 0.0, 0.0);
  return r;
}

/// The node u = φ(a, b) of value `value`, a constant when both parents are.
inline Rev2 make_node2(double value, int a, double da, int b, double db, double haa, double hab, double hbb) {
  Rev2 r(value);
  if (a < 0 && b < 0) return r;
  Tape2* t = Tape2::active();
  if (t == nullptr) throw std::logic_error("Rev2 operation on a variable with no active tape");
  if (a < 0) r.index = t->push(b, db, -1, 0.0, hbb, 0.0, 0.0);
  else if (b < 0) r.index = t->push(a, da, -1, 0.0, haa, 0.0, 0.0);
  else r.index = t->push(a, da, b, db, haa, hab, hbb);
  return r;
}
inline Rev2 make_node2(double value, int a, double da, double haa) { return make_node2(value, a, da, -1, 0.0, haa, 0.0, 0.0); }

inline bool is_constant(const Rev2& a, double x) { return a.index < 0 && a.v == x; }

inline Rev2 operator+(const Rev2& a, const Rev2& b) {
  if (is_constant(a, 0.0)) return b;
  if (is_constant(b, 0.0)) return a;
  return make_node2(a.v + b.v, a.index, 1.0, b.index, 1.0, 0.0, 0.0, 0.0);
}
inline Rev2 operator-(const Rev2& a) { return make_node2(-a.v, a.index, -1.0, 0.0); }
inline Rev2 operator-(const Rev2& a, const Rev2& b) {
  if (is_constant(b, 0.0)) return a;
  if (is_constant(a, 0.0)) return -b;
  return make_node2(a.v - b.v, a.index, 1.0, b.index, -1.0, 0.0, 0.0, 0.0);
}
inline Rev2 operator*(const Rev2& a, const Rev2& b) {
  if (is_constant(a, 0.0) || is_constant(b, 0.0)) return Rev2(0.0);
  if (is_constant(a, 1.0)) return b;
  if (is_constant(b, 1.0)) return a;
  return make_node2(a.v * b.v, a.index, b.v, b.index, a.v, 0.0, 1.0, 0.0);
}
inline Rev2 operator/(const Rev2& a, const Rev2& b) {
  const double inv = 1.0 / b.v, r = a.v * inv;
  // u = a/b: u_a = 1/b, u_b = −a/b², u_ab = −1/b², u_bb = 2a/b³.
  return make_node2(r, a.index, inv, b.index, -r * inv, 0.0, -inv * inv, 2.0 * r * inv * inv);
}
inline Rev2 operator+(const Rev2& a, double b) { return b == 0.0 ? a : make_node2(a.v + b, a.index, 1.0, 0.0); }
inline Rev2 operator+(double b, const Rev2& a) { return a + b; }
inline Rev2 operator-(const Rev2& a, double b) { return b == 0.0 ? a : make_node2(a.v - b, a.index, 1.0, 0.0); }
inline Rev2 operator-(double b, const Rev2& a) { return make_node2(b - a.v, a.index, -1.0, 0.0); }
inline Rev2 operator*(const Rev2& a, double b) {
  if (b == 0.0) return Rev2(0.0);
  if (b == 1.0) return a;
  return make_node2(a.v * b, a.index, b, 0.0);
}
inline Rev2 operator*(double b, const Rev2& a) { return a * b; }
inline Rev2 operator/(const Rev2& a, double b) { return a * (1.0 / b); }
inline Rev2 operator/(double b, const Rev2& a) { return Rev2(b) / a; }
inline Rev2& operator+=(Rev2& a, const Rev2& b) { return a = a + b; }
inline Rev2& operator-=(Rev2& a, const Rev2& b) { return a = a - b; }

// Elementary functions: value g(x), g'(x), g''(x).
inline Rev2 sin(const Rev2& a) {
  const double s = std::sin(a.v);
  return make_node2(s, a.index, std::cos(a.v), -s);
}
inline Rev2 cos(const Rev2& a) {
  const double c = std::cos(a.v);
  return make_node2(c, a.index, -std::sin(a.v), -c);
}
inline Rev2 sqrt(const Rev2& a) {
  const double s = std::sqrt(a.v);
  return make_node2(s, a.index, 0.5 / s, -0.25 / (s * a.v));
}
inline Rev2 tanh(const Rev2& a) {
  const double t = std::tanh(a.v), d = 1.0 - t * t;
  return make_node2(t, a.index, d, -2.0 * t * d);
}
inline Rev2 exp(const Rev2& a) {
  const double e = std::exp(a.v);
  return make_node2(e, a.index, e, e);
}
inline Rev2 log(const Rev2& a) { return make_node2(std::log(a.v), a.index, 1.0 / a.v, -1.0 / (a.v * a.v)); }
inline Rev2 pow(const Rev2& a, double e) {
  if (e == 0.0) return Rev2(1.0);
  if (e == 1.0) return a;  // (no 0 · pow(0, −1) in the second partial at a = 0)
  return make_node2(std::pow(a.v, e), a.index, e * std::pow(a.v, e - 1.0), e * (e - 1.0) * std::pow(a.v, e - 2.0));
}

inline double value_of(const Rev2& x) { return x.v; }

}  // namespace sprintsim::detail
