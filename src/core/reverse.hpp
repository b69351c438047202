#pragma once
// Tape-based reverse-mode scalar Rev<S> over a value type S (docs/theory.md
// eq. 14b). Each operation on a Rev records one node on the thread's active
// tape: its (up to two) parents and the local partials ∂node/∂parent, in S.
// The reverse sweep ū_p += (∂u/∂p) ū_u from one output gives the adjoint of
// every input (Griewank & Walther, "Evaluating Derivatives", 2nd ed., ch. 3).
// With S = double that is the gradient; with S = Dual<L> whose lanes carry
// tangent directions ẋ_l of the inputs, the sweep runs in dual arithmetic and
// the adjoint of input k is ∂f/∂x_k + Σ_l (∇²f ẋ_l)_k ε_l: forward-over-reverse
// Hessian-vector products (ibid., ch. 5, second-order adjoints).
// Constants (index −1) record nothing; an operation of two constants neither.
#include <stdexcept>
#include <vector>

#include "dual.hpp"

namespace sprintsim::detail {

template <class S>
struct TapeNode {
  int parent[2];  ///< tape indices, −1 when absent
  S partial[2];   ///< ∂node/∂parent
};

/// The record of one evaluation. Activate it on the current thread with a
/// TapeScope; Rev operations then append to it.
template <class S>
class Tape {
public:
  /// The thread's active tape, or null.
  static Tape*& active() {
    static thread_local Tape* t = nullptr;
    return t;
  }
  void clear() { nodes_.clear(); }
  void reserve(size_t n) { nodes_.reserve(n); }
  int size() const { return static_cast<int>(nodes_.size()); }
  /// Appends a node; returns its index.
  int push(int p0, const S& d0, int p1, const S& d1) {
    nodes_.push_back({{p0, p1}, {d0, d1}});
    return static_cast<int>(nodes_.size()) - 1;
  }
  /// Reverse sweep from node `output` (ū_output = 1): the adjoints of nodes
  /// 0..output, in `adjoint` (resized to output + 1; empty for a constant, −1).
  void calc_adjoints(int output, std::vector<S>& adjoint) const;
  /// Forward (tangent) sweep, S = double: u̇ = Σ ∂u/∂p ṗ for every node, `lanes` directions at
  /// once, the first `inputs` nodes (the inputs) seeded by `seed` (inputs × lanes, row-major);
  /// `tangent` holds size() × lanes. One sweep gives the Jacobian of every recorded output
  /// (Griewank & Walther ch. 3, vector forward mode).
  void calc_tangents(int inputs, int lanes, const std::vector<double>& seed, std::vector<double>& tangent) const;

private:
  std::vector<TapeNode<S>> nodes_;
};

/// Sets the thread's active tape for its lifetime, restoring the previous one.
template <class S>
class TapeScope {
public:
  explicit TapeScope(Tape<S>& tape) : previous_(Tape<S>::active()) { Tape<S>::active() = &tape; }
  ~TapeScope() { Tape<S>::active() = previous_; }
  TapeScope(const TapeScope&) = delete;
  TapeScope& operator=(const TapeScope&) = delete;

private:
  Tape<S>* previous_;
};

template <class S>
struct Rev {
  S v{};
  int index = -1;  ///< tape node, −1 for a constant
  Rev() = default;
  Rev(double x) : v(x) {}  // NOLINT: implicit on purpose, like Dual
  template <class U = S, class = std::enable_if_t<!std::is_same<U, double>::value>>
  Rev(const S& x) : v(x) {}  // NOLINT
};

inline bool is_zero(double x) { return x == 0.0; }
template <int N, class S>
inline bool is_zero(const Dual<N, S>& x) {
  if (!is_zero(x.v)) return false;
  for (int i = 0; i < N; ++i)
    if (!is_zero(x.d[i])) return false;
  return true;
}

/// acc += a b, in place (the reverse sweep's one operation).
inline void add_product(double& acc, double a, double b) { acc += a * b; }
template <int N, class S>
inline void add_product(Dual<N, S>& acc, const Dual<N, S>& a, const Dual<N, S>& b) {
  add_product(acc.v, a.v, b.v);
  for (int i = 0; i < N; ++i) {
    add_product(acc.d[i], a.d[i], b.v);
    add_product(acc.d[i], a.v, b.d[i]);
  }
}

template <class S>
void Tape<S>::calc_adjoints(int output, std::vector<S>& adjoint) const {
  adjoint.assign(static_cast<size_t>(output + 1), S(0.0));
  if (output < 0) return;
  adjoint[static_cast<size_t>(output)] = S(1.0);
  for (int i = output; i >= 0; --i) {
    const S& u = adjoint[static_cast<size_t>(i)];
    if (is_zero(u)) continue;  // a node off every path to the output
    const TapeNode<S>& node = nodes_[static_cast<size_t>(i)];
    for (int k = 0; k < 2; ++k)
      if (node.parent[k] >= 0) add_product(adjoint[static_cast<size_t>(node.parent[k])], node.partial[k], u);
  }
}

// The vector forward sweep, cloned for AVX2 where the processor has it.
#if defined(__x86_64__) && defined(__GNUC__) && !defined(__clang__)
__attribute__((target_clones("avx2", "default")))
#endif
inline void tangent_sweep(const TapeNode<double>* nodes, size_t count, size_t inputs, size_t L, const double* seed,
                          double* tangent) {
  for (size_t i = 0; i < count; ++i) {
    double* t = tangent + i * L;
    if (i < inputs) {
      for (size_t l = 0; l < L; ++l) t[l] = seed[i * L + l];
      continue;
    }
    const TapeNode<double>& n = nodes[i];
    const double* t0 = tangent + static_cast<size_t>(n.parent[0]) * L;
    const double d0 = n.partial[0];
    if (n.parent[1] < 0) {
      for (size_t l = 0; l < L; ++l) t[l] = d0 * t0[l];
    } else {
      const double* t1 = tangent + static_cast<size_t>(n.parent[1]) * L;
      const double d1 = n.partial[1];
      for (size_t l = 0; l < L; ++l) t[l] = d0 * t0[l] + d1 * t1[l];
    }
  }
}

template <class S>
void Tape<S>::calc_tangents(int inputs, int lanes, const std::vector<double>& seed, std::vector<double>& tangent) const {
  static_assert(std::is_same<S, double>::value, "calc_tangents runs on a Tape<double>");
  const size_t L = static_cast<size_t>(lanes), ni = static_cast<size_t>(inputs);
  if (seed.size() != ni * L) throw std::invalid_argument("Tape::calc_tangents: seed size differs from inputs x lanes");
  if (nodes_.size() < ni) throw std::invalid_argument("Tape::calc_tangents: fewer nodes than inputs");
  tangent.resize(nodes_.size() * L);
  tangent_sweep(nodes_.data(), nodes_.size(), ni, L, seed.data(), tangent.data());
}

/// A new independent variable on the active tape.
template <class S>
inline Rev<S> make_input(const S& value) {
  Tape<S>* t = Tape<S>::active();
  if (t == nullptr) throw std::logic_error("Rev input made with no active tape");
  Rev<S> r(value);
  r.index = t->push(-1, S(0.0), -1, S(0.0));
  return r;
}

/// The node of value `value` with parents a and b and partials da, db;
/// a constant when both parents are.
template <class S>
inline Rev<S> make_node(const S& value, int a, const S& da, int b, const S& db) {
  Rev<S> r(value);
  if (a < 0 && b < 0) return r;
  Tape<S>* t = Tape<S>::active();
  if (t == nullptr) throw std::logic_error("Rev operation on a variable with no active tape");
  r.index = a < 0 ? t->push(b, db, -1, S(0.0)) : t->push(a, da, b, db);
  return r;
}
template <class S>
inline Rev<S> make_node(const S& value, int a, const S& da) {
  return make_node(value, a, da, -1, S(0.0));
}

// Sums and products with an exact constant 0 or 1 are folded (no node): the
// recursion multiplies by many zero and unit entries of constant axes and rotations.
template <class S> inline bool is_constant(const Rev<S>& a, double x) { return a.index < 0 && is_zero(a.v - x); }

template <class S> inline Rev<S> operator+(const Rev<S>& a, const Rev<S>& b) {
  if (is_constant(a, 0.0)) return b;
  if (is_constant(b, 0.0)) return a;
  return make_node<S>(a.v + b.v, a.index, S(1.0), b.index, S(1.0));
}
template <class S> inline Rev<S> operator-(const Rev<S>& a) { return make_node<S>(-a.v, a.index, S(-1.0)); }
template <class S> inline Rev<S> operator-(const Rev<S>& a, const Rev<S>& b) {
  if (is_constant(b, 0.0)) return a;
  if (is_constant(a, 0.0)) return -b;
  return make_node<S>(a.v - b.v, a.index, S(1.0), b.index, S(-1.0));
}
template <class S> inline Rev<S> operator*(const Rev<S>& a, const Rev<S>& b) {
  if (is_constant(a, 0.0) || is_constant(b, 0.0)) return Rev<S>(0.0);
  if (is_constant(a, 1.0)) return b;
  if (is_constant(b, 1.0)) return a;
  return make_node<S>(a.v * b.v, a.index, b.v, b.index, a.v);
}
template <class S> inline Rev<S> operator/(const Rev<S>& a, const Rev<S>& b) {
  const S inv = 1.0 / b.v;
  const S r = a.v * inv;
  return make_node<S>(r, a.index, inv, b.index, -r * inv);
}
template <class S> inline Rev<S> operator+(const Rev<S>& a, double b) {
  return b == 0.0 ? a : make_node<S>(a.v + b, a.index, S(1.0));
}
template <class S> inline Rev<S> operator+(double b, const Rev<S>& a) { return a + b; }
template <class S> inline Rev<S> operator-(const Rev<S>& a, double b) {
  return b == 0.0 ? a : make_node<S>(a.v - b, a.index, S(1.0));
}
template <class S> inline Rev<S> operator-(double b, const Rev<S>& a) { return make_node<S>(b - a.v, a.index, S(-1.0)); }
template <class S> inline Rev<S> operator*(const Rev<S>& a, double b) {
  if (b == 0.0) return Rev<S>(0.0);
  if (b == 1.0) return a;
  return make_node<S>(a.v * b, a.index, S(b));
}
template <class S> inline Rev<S> operator*(double b, const Rev<S>& a) { return a * b; }
template <class S> inline Rev<S> operator/(const Rev<S>& a, double b) { return a * (1.0 / b); }
template <class S> inline Rev<S> operator/(double b, const Rev<S>& a) { return Rev<S>(b) / a; }
template <class S> inline Rev<S>& operator+=(Rev<S>& a, const Rev<S>& b) { return a = a + b; }
template <class S> inline Rev<S>& operator-=(Rev<S>& a, const Rev<S>& b) { return a = a - b; }

// Elementary functions: value g(x), partial g'(x).
template <class S> inline Rev<S> sin(const Rev<S>& a) {
  using std::cos; using std::sin;
  return make_node<S>(sin(a.v), a.index, cos(a.v));
}
template <class S> inline Rev<S> cos(const Rev<S>& a) {
  using std::cos; using std::sin;
  return make_node<S>(cos(a.v), a.index, -sin(a.v));
}
template <class S> inline Rev<S> sqrt(const Rev<S>& a) {
  using std::sqrt;
  const S s = sqrt(a.v);
  return make_node<S>(s, a.index, 0.5 / s);
}
template <class S> inline Rev<S> tanh(const Rev<S>& a) {
  using std::tanh;
  const S t = tanh(a.v);
  return make_node<S>(t, a.index, 1.0 - t * t);
}
template <class S> inline Rev<S> exp(const Rev<S>& a) {
  using std::exp;
  const S e = exp(a.v);
  return make_node<S>(e, a.index, e);
}
template <class S> inline Rev<S> log(const Rev<S>& a) {
  using std::log;
  return make_node<S>(log(a.v), a.index, 1.0 / a.v);
}
template <class S> inline Rev<S> pow(const Rev<S>& a, double e) {
  using std::pow;
  return make_node<S>(pow(a.v, e), a.index, e * pow(a.v, e - 1.0));
}

template <class S> inline double value_of(const Rev<S>& x) { return value_of(x.v); }

}  // namespace sprintsim::detail
