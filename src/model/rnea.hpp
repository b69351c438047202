#pragma once
// The recursive multibody pass on function-based joints, templated on the
// scalar (double, Dual<N> for exact derivatives, the reverse-mode Rev<S>
// for forward-over-reverse Hessians, eq. 14b, or Rev2 for second-order
// adjoints, eq. 14e). Everything is expressed
// in ground; spatial quantities are referred to the ground origin
// (docs/theory.md eqs. 5–12).
#include <vector>

#include "../core/dual.hpp"
#include "../core/reverse.hpp"
#include "../core/second_order.hpp"
#include "sprintsim/model/model.hpp"

namespace sprintsim::model::detail {

using namespace ::sprintsim::detail;

template <class T>
struct BodyState {
  Mat3<T> R;      // R_GB
  Vec3<T> o;      // body origin in ground
  Vec3<T> w;      // angular velocity
  Vec3<T> vo;     // velocity of the body origin
  Vec3<T> alpha;  // angular acceleration
  Vec3<T> ao;     // acceleration of the body origin
};

/// One motion column: coordinate index, angular part and the linear part
/// referred to the ground origin (v_x = v_O + ω × x).
template <class T>
struct MotionColumn {
  int coordinate;
  Vec3<T> w, vO;
};

template <class T>
inline Vec3<T> to_vec(const Eigen::Vector3d& v) {
  return {T(v[0]), T(v[1]), T(v[2])};
}
template <class T>
inline Mat3<T> to_mat(const Eigen::Matrix3d& R) {
  Mat3<T> r;
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) r.m[i][j] = T(R(i, j));
  return r;
}

/// Rodrigues' formula, R = I cos θ + sin θ [a]× + (1 − cos θ) a aᵀ, |a| = 1.
template <class T>
inline Mat3<T> axis_rotation(const Eigen::Vector3d& a, const T& theta) {
  using std::cos;
  using std::sin;
  const T c = cos(theta), s = sin(theta);
  const T one_c = T(1.0) - c;
  Mat3<T> R;
  R.m[0][0] = c + one_c * a[0] * a[0];
  R.m[0][1] = one_c * a[0] * a[1] - s * a[2];
  R.m[0][2] = one_c * a[0] * a[2] + s * a[1];
  R.m[1][0] = one_c * a[1] * a[0] + s * a[2];
  R.m[1][1] = c + one_c * a[1] * a[1];
  R.m[1][2] = one_c * a[1] * a[2] - s * a[0];
  R.m[2][0] = one_c * a[2] * a[0] - s * a[1];
  R.m[2][1] = one_c * a[2] * a[1] + s * a[0];
  R.m[2][2] = c + one_c * a[2] * a[2];
  return R;
}

/// out[k] = f^(k)(x) for k < count (count ≤ 5 at double), for x a double or a
/// (nested) dual number: f^(k)(v + ε d) = f^(k)(v) + f^(k+1)(v) d ε.
inline void eval_derivatives(const Function& f, double x, int count, double* out) {
  const FunctionValue fv = f.calc(x);
  const double all[5] = {fv.f, fv.df, fv.d2f, fv.d3f, fv.d4f};
  for (int k = 0; k < count; ++k) out[k] = all[k];
}
template <int N, class S>
inline void eval_derivatives(const Function& f, const Dual<N, S>& x, int count, Dual<N, S>* out) {
  S inner[6];
  eval_derivatives(f, x.v, count + 1, inner);
  for (int k = 0; k < count; ++k) {
    out[k].v = inner[k];
    for (int i = 0; i < N; ++i) out[k].d[i] = inner[k + 1] * x.d[i];
  }
}
/// The same on the reverse-mode scalar: f^(k)(x) is a node with partial f^(k+1)(x).
template <class S>
inline void eval_derivatives(const Function& f, const Rev<S>& x, int count, Rev<S>* out) {
  S inner[6];
  eval_derivatives(f, x.v, count + 1, inner);
  for (int k = 0; k < count; ++k) out[k] = make_node<S>(inner[k], x.index, inner[k + 1]);
}
/// The same on the second-order tape: f^(k)(x) a node with partials f^(k+1)(x), f^(k+2)(x).
inline void eval_derivatives(const Function& f, const Rev2& x, int count, Rev2* out) {
  double inner[5];
  eval_derivatives(f, x.v, count + 2, inner);
  for (int k = 0; k < count; ++k) out[k] = make_node2(inner[k], x.index, inner[k + 1], inner[k + 2]);
}
/// f, f', f'' at x (the three the kinematics use).
template <class T>
inline void eval_function(const Function& f, const T& x, T& f0, T& f1, T& f2) {
  T out[3];
  eval_derivatives(f, x, 3, out);
  f0 = out[0];
  f1 = out[1];
  f2 = out[2];
}

template <class T>
struct ExternalLoadT {
  int body = 0;
  Vec3<T> point, force, moment;
};

template <class T>
struct Pass {
  std::vector<BodyState<T>> bodies;
  std::vector<std::vector<MotionColumn<T>>> columns;  // per joint
};

/// Forward kinematics: poses, velocities, accelerations and motion columns.
/// `with_motion` false skips velocities and accelerations. With `joints`, only the joints it
/// marks are visited (a set closed under parents, e.g. the paths of a few bodies to ground);
/// the other bodies keep a default state and their joints no columns.
template <class T>
Pass<T> forward_pass(const ModelSpec& spec, const std::vector<T>& q, const std::vector<T>& v,
                     const std::vector<T>& a, bool with_motion, const std::vector<char>* joints = nullptr) {
  Pass<T> out;
  const size_t nb = spec.bodies.size();
  out.bodies.resize(nb);
  out.columns.resize(spec.joints.size());
  BodyState<T> ground;
  ground.R = Mat3<T>::identity();
  for (size_t ji = 0; ji < spec.joints.size(); ++ji) {
    if (joints && !(*joints)[ji]) continue;
    const Joint& j = spec.joints[ji];
    const BodyState<T>& P = j.parent == kGround ? ground : out.bodies[j.parent];
    BodyState<T>& B = out.bodies[j.child];
    // Joint frame F in ground.
    const Mat3<T> R_GF = P.R * to_mat<T>(j.X_PF.R);
    const Vec3<T> rPF = P.R * to_vec<T>(j.X_PF.p);
    const Vec3<T> oF = P.o + rPF;
    // Mobilizer X_FM(q): body-fixed rotation sequence, then translation in F.
    Mat3<T> R_FM = Mat3<T>::identity();
    Vec3<T> p_FM, v_FM, a_FM, w_FM, al_FM;
    Vec3<T> w_prev;  // ω of the partial sequence, in F
    struct Col { int c; Vec3<T> w, v; };
    std::vector<Col> cols;
    auto add_col = [&](int c, const Vec3<T>& w, const Vec3<T>& vv) {
      for (auto& cc : cols)
        if (cc.c == c) {
          cc.w += w;
          cc.v += vv;
          return;
        }
      cols.push_back({c, w, vv});
    };
    for (int k = 0; k < 6; ++k) {
      const TransformAxis& ax = j.axes[k];
      T th, dth, d2th;
      T qc(0.0), vc(0.0), ac(0.0);
      if (ax.coordinate >= 0) {
        qc = q[ax.coordinate];
        vc = v[ax.coordinate];
        ac = a[ax.coordinate];
      }
      T f0, f1, f2;
      eval_function(ax.function, qc, f0, f1, f2);
      th = f0;
      dth = f1 * vc;                    // θ̇ = f' q̇
      d2th = f2 * vc * vc + f1 * ac;    // θ̈ = f'' q̇² + f' q̈
      if (k < 3) {
        const Vec3<T> axF = R_FM * to_vec<T>(ax.axis);  // axis in F after previous rotations
        if (with_motion) {
          al_FM += dth * cross(w_prev, axF) + d2th * axF;  // see theory.md eq. 7
          w_prev += dth * axF;
        }
        if (ax.coordinate >= 0) add_col(ax.coordinate, f1 * axF, Vec3<T>());
        if (value_of(th) != 0.0 || ax.coordinate >= 0) R_FM = R_FM * axis_rotation(ax.axis, th);
      } else {
        const Vec3<T> axF = to_vec<T>(ax.axis);
        p_FM += th * axF;
        if (with_motion) {
          v_FM += dth * axF;
          a_FM += d2th * axF;
        }
        if (ax.coordinate >= 0) add_col(ax.coordinate, Vec3<T>(), f1 * axF);
      }
    }
    w_FM = w_prev;
    // Body pose: X_GB = X_GF X_FM X_BM⁻¹.
    const Mat3<T> R_GM = R_GF * R_FM;
    const Vec3<T> rFM = R_GF * p_FM;
    const Vec3<T> oM = oF + rFM;
    const Mat3<T> R_MB = transpose(to_mat<T>(j.X_BM.R));
    B.R = R_GM * R_MB;
    B.o = oM - B.R * to_vec<T>(j.X_BM.p);
    // Motion columns referred to the ground origin: v_O = v_M − ω × o_M.
    auto& mc = out.columns[ji];
    for (const auto& c : cols) {
      const Vec3<T> wG = R_GF * c.w;
      const Vec3<T> vMG = R_GF * c.v;
      mc.push_back({c.c, wG, vMG - cross(wG, oM)});
    }
    if (!with_motion) continue;
    // Velocities (theory.md eq. 8).
    const Vec3<T> vF = P.vo + cross(P.w, oF - P.o);
    const Vec3<T> wFMG = R_GF * w_FM;
    const Vec3<T> vFMG = R_GF * v_FM;
    B.w = P.w + wFMG;
    const Vec3<T> vM = vF + cross(P.w, rFM) + vFMG;
    B.vo = vM + cross(B.w, B.o - oM);
    // Accelerations (theory.md eq. 9).
    const Vec3<T> aF = P.ao + cross(P.alpha, oF - P.o) + cross(P.w, cross(P.w, oF - P.o));
    B.alpha = P.alpha + R_GF * al_FM + cross(P.w, wFMG);
    const Vec3<T> aM = aF + cross(P.alpha, rFM) + cross(P.w, cross(P.w, rFM)) +
                       T(2.0) * cross(P.w, vFMG) + R_GF * a_FM;
    const Vec3<T> rMB = B.o - oM;
    B.ao = aM + cross(B.alpha, rMB) + cross(B.w, cross(B.w, rMB));
  }
  return out;
}

/// Inverse dynamics from a completed forward pass (theory.md eqs. 10–12).
template <class T>
std::vector<T> backward_pass(const ModelSpec& spec, const Pass<T>& fw, const Eigen::Vector3d& gravity,
                             const std::vector<ExternalLoadT<T>>& loads) {
  const size_t nb = spec.bodies.size();
  std::vector<Vec3<T>> F(nb), M(nb);  // wrench about the ground origin
  const Vec3<T> g = to_vec<T>(gravity);
  for (size_t b = 0; b < nb; ++b) {
    const Body& body = spec.bodies[b];
    const BodyState<T>& s = fw.bodies[b];
    const Vec3<T> c = s.R * to_vec<T>(body.com);
    const Vec3<T> pc = s.o + c;
    const Vec3<T> acom = s.ao + cross(s.alpha, c) + cross(s.w, cross(s.w, c));
    const T m(body.mass);
    F[b] = m * (acom - g);
    const Mat3<T> I = s.R * to_mat<T>(body.inertia) * transpose(s.R);
    const Vec3<T> Mc = I * s.alpha + cross(s.w, I * s.w);
    M[b] = Mc + cross(pc, F[b]);
  }
  for (const auto& L : loads) {
    F[L.body] -= L.force;
    M[L.body] -= cross(L.point, L.force) + L.moment;
  }
  std::vector<T> tau(spec.coordinates.size(), T(0.0));
  for (size_t jj = spec.joints.size(); jj-- > 0;) {
    const Joint& j = spec.joints[jj];
    for (const auto& col : fw.columns[jj]) tau[col.coordinate] += dot(col.w, M[j.child]) + dot(col.vO, F[j.child]);
    if (j.parent != kGround) {
      F[j.parent] += F[j.child];
      M[j.parent] += M[j.child];
    }
  }
  return tau;
}

}  // namespace sprintsim::model::detail
