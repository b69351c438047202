#pragma once
// Forward-mode dual numbers with N tangent directions over a scalar S (double,
// or another Dual for second derivatives), and the small 3-vector and 3×3
// matrix types the recursive multibody pass and the force kernels are written
// in (so they run on double and on duals alike).
#include <array>
#include <cmath>
#include <type_traits>

namespace sprintsim::detail {

template <int N, class S = double>
struct Dual {
  S v{};
  std::array<S, N> d{};
  Dual() = default;
  Dual(double x) : v(x) {}  // NOLINT: implicit on purpose
  template <class U = S, class = std::enable_if_t<!std::is_same<U, double>::value>>
  Dual(const S& x) : v(x) {}  // NOLINT
};

template <class T> struct is_dual : std::false_type {};
template <int N, class S> struct is_dual<Dual<N, S>> : std::true_type {};

template <int N, class S> inline Dual<N, S> operator+(const Dual<N, S>& a, const Dual<N, S>& b) {
  Dual<N, S> r;
  r.v = a.v + b.v;
  for (int i = 0; i < N; ++i) r.d[i] = a.d[i] + b.d[i];
  return r;
}
template <int N, class S> inline Dual<N, S> operator-(const Dual<N, S>& a, const Dual<N, S>& b) {
  Dual<N, S> r;
  r.v = a.v - b.v;
  for (int i = 0; i < N; ++i) r.d[i] = a.d[i] - b.d[i];
  return r;
}
template <int N, class S> inline Dual<N, S> operator-(const Dual<N, S>& a) {
  Dual<N, S> r;
  r.v = -a.v;
  for (int i = 0; i < N; ++i) r.d[i] = -a.d[i];
  return r;
}
template <int N, class S> inline Dual<N, S> operator*(const Dual<N, S>& a, const Dual<N, S>& b) {
  Dual<N, S> r;
  r.v = a.v * b.v;
  for (int i = 0; i < N; ++i) r.d[i] = a.d[i] * b.v + a.v * b.d[i];
  return r;
}
template <int N, class S> inline Dual<N, S> operator*(double a, const Dual<N, S>& b) {
  Dual<N, S> r;
  r.v = a * b.v;
  for (int i = 0; i < N; ++i) r.d[i] = a * b.d[i];
  return r;
}
template <int N, class S> inline Dual<N, S> operator*(const Dual<N, S>& b, double a) { return a * b; }
template <int N, class S> inline Dual<N, S> operator+(const Dual<N, S>& a, double b) {
  Dual<N, S> r = a;
  r.v = r.v + b;
  return r;
}
template <int N, class S> inline Dual<N, S> operator+(double b, const Dual<N, S>& a) { return a + b; }
template <int N, class S> inline Dual<N, S> operator-(const Dual<N, S>& a, double b) { return a + (-b); }
template <int N, class S> inline Dual<N, S> operator-(double b, const Dual<N, S>& a) { return (-a) + b; }
template <int N, class S> inline Dual<N, S> operator/(const Dual<N, S>& a, const Dual<N, S>& b) {
  Dual<N, S> r;
  const S inv = 1.0 / b.v;
  r.v = a.v * inv;
  for (int i = 0; i < N; ++i) r.d[i] = (a.d[i] - r.v * b.d[i]) * inv;
  return r;
}
template <int N, class S> inline Dual<N, S> operator/(const Dual<N, S>& a, double b) { return a * (1.0 / b); }
template <int N, class S> inline Dual<N, S> operator/(double a, const Dual<N, S>& b) { return Dual<N, S>(a) / b; }
template <int N, class S> inline Dual<N, S>& operator+=(Dual<N, S>& a, const Dual<N, S>& b) { return a = a + b; }
template <int N, class S> inline Dual<N, S>& operator-=(Dual<N, S>& a, const Dual<N, S>& b) { return a = a - b; }

// Elementary functions: value g(v), tangent g'(v)·d.
template <int N, class S, class G, class DG>
inline Dual<N, S> apply(const Dual<N, S>& a, G g, DG dg) {
  Dual<N, S> r;
  r.v = g(a.v);
  const S slope = dg(a.v);
  for (int i = 0; i < N; ++i) r.d[i] = slope * a.d[i];
  return r;
}
template <int N, class S> inline Dual<N, S> sin(const Dual<N, S>& a) {
  using std::cos; using std::sin;
  return apply(a, [](const S& x) { return sin(x); }, [](const S& x) { return cos(x); });
}
template <int N, class S> inline Dual<N, S> cos(const Dual<N, S>& a) {
  using std::cos; using std::sin;
  return apply(a, [](const S& x) { return cos(x); }, [](const S& x) { return -sin(x); });
}
template <int N, class S> inline Dual<N, S> sqrt(const Dual<N, S>& a) {
  using std::sqrt;
  const S s = sqrt(a.v);
  return apply(a, [&](const S&) { return s; }, [&](const S&) { return 0.5 / s; });
}
template <int N, class S> inline Dual<N, S> tanh(const Dual<N, S>& a) {
  using std::tanh;
  const S t = tanh(a.v);
  return apply(a, [&](const S&) { return t; }, [&](const S&) { return 1.0 - t * t; });
}
template <int N, class S> inline Dual<N, S> exp(const Dual<N, S>& a) {
  using std::exp;
  const S e = exp(a.v);
  return apply(a, [&](const S&) { return e; }, [&](const S&) { return e; });
}
template <int N, class S> inline Dual<N, S> log(const Dual<N, S>& a) {
  using std::log;
  return apply(a, [](const S& x) { return log(x); }, [](const S& x) { return 1.0 / x; });
}
template <int N, class S> inline Dual<N, S> pow(const Dual<N, S>& a, double e) {
  using std::pow;
  return apply(a, [&](const S& x) { return pow(x, e); }, [&](const S& x) { return e * pow(x, e - 1.0); });
}

/// x[i] = x0[i] with unit tangent i (first derivatives over M inputs).
template <int M>
inline void seed_gradient(const double* x0, Dual<M>* x) {
  for (int i = 0; i < M; ++i) {
    x[i] = Dual<M>(x0[i]);
    x[i].d[i] = 1.0;
  }
}
/// Hyper-dual seeding: both levels of Dual<M, Dual<M>> carry unit tangent i,
/// so out.d[i].d[j] is ∂²out/∂x_i∂x_j and out.v.d[i] is ∂out/∂x_i.
template <int M>
inline void seed_hessian(const double* x0, Dual<M, Dual<M>>* x) {
  for (int i = 0; i < M; ++i) {
    Dual<M> inner(x0[i]);
    inner.d[i] = 1.0;
    x[i] = Dual<M, Dual<M>>(inner);
    x[i].d[i] = Dual<M>(1.0);
  }
}

inline double value_of(double x) { return x; }
template <int N, class S> inline double value_of(const Dual<N, S>& x) { return value_of(x.v); }

template <class T>
struct Vec3 {
  T x{}, y{}, z{};
  Vec3() = default;
  Vec3(T a, T b, T c) : x(a), y(b), z(c) {}
  T& operator[](int i) { return i == 0 ? x : (i == 1 ? y : z); }
  const T& operator[](int i) const { return i == 0 ? x : (i == 1 ? y : z); }
};
template <class T> inline Vec3<T> operator+(const Vec3<T>& a, const Vec3<T>& b) { return {a.x + b.x, a.y + b.y, a.z + b.z}; }
template <class T> inline Vec3<T> operator-(const Vec3<T>& a, const Vec3<T>& b) { return {a.x - b.x, a.y - b.y, a.z - b.z}; }
template <class T> inline Vec3<T> operator*(const T& s, const Vec3<T>& a) { return {s * a.x, s * a.y, s * a.z}; }
template <class T> inline Vec3<T>& operator+=(Vec3<T>& a, const Vec3<T>& b) { return a = a + b; }
template <class T> inline Vec3<T>& operator-=(Vec3<T>& a, const Vec3<T>& b) { return a = a - b; }
template <class T> inline T dot(const Vec3<T>& a, const Vec3<T>& b) { return a.x * b.x + a.y * b.y + a.z * b.z; }
template <class T> inline Vec3<T> cross(const Vec3<T>& a, const Vec3<T>& b) {
  return {a.y * b.z - a.z * b.y, a.z * b.x - a.x * b.z, a.x * b.y - a.y * b.x};
}
template <class T>
struct Mat3 {
  T m[3][3]{};
  static Mat3 identity() {
    Mat3 r;
    for (int i = 0; i < 3; ++i) r.m[i][i] = T(1.0);
    return r;
  }
};
template <class T> inline Vec3<T> operator*(const Mat3<T>& A, const Vec3<T>& v) {
  return {A.m[0][0] * v.x + A.m[0][1] * v.y + A.m[0][2] * v.z,
          A.m[1][0] * v.x + A.m[1][1] * v.y + A.m[1][2] * v.z,
          A.m[2][0] * v.x + A.m[2][1] * v.y + A.m[2][2] * v.z};
}
template <class T> inline Mat3<T> operator*(const Mat3<T>& A, const Mat3<T>& B) {
  Mat3<T> r;
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) r.m[i][j] = A.m[i][0] * B.m[0][j] + A.m[i][1] * B.m[1][j] + A.m[i][2] * B.m[2][j];
  return r;
}
template <class T> inline Mat3<T> transpose(const Mat3<T>& A) {
  Mat3<T> r;
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) r.m[i][j] = A.m[j][i];
  return r;
}

}  // namespace sprintsim::detail
