#include <catch2/catch.hpp>

#include <random>

#include "sprintsim/model/multibody.hpp"
#include "sprintsim/model/simbody_system.hpp"
#include "support/support.hpp"

using namespace sprintsim;
using Eigen::VectorXd;

namespace {
struct State {
  VectorXd q, v, a;
  std::vector<model::ExternalLoad> loads;
};
State random_state(const model::Multibody& mb, std::mt19937& rng) {
  std::uniform_real_distribution<double> U(-1, 1);
  const auto r = test::random_state(mb.default_q(), rng, 0.5, 3, 20);
  State s{r.q, r.v, r.a, {}};
  const int foot = mb.spec().find_body("calcn_r");
  s.loads.push_back({foot, Eigen::Vector3d(0.3 * U(rng), 0.01, 0.1 * U(rng)),
                     Eigen::Vector3d(300 * U(rng), 1500 + 500 * U(rng), 50 * U(rng)), Eigen::Vector3d(0, 5 * U(rng), 0)});
  return s;
}
const model::ModelSpec& demo_spec() {
  static const auto s = model::read_osim(test::source_path("data/models/sprintsim_demo.osim"));
  return s;
}
}  // namespace

TEST_CASE("kinematics and inverse dynamics equal Simbody's on the bundled model", "[unit]") {
  model::Multibody mb(demo_spec());
  model::SimbodySystem sb(demo_spec());
  std::mt19937 rng(11);
  for (int k = 0; k < 20; ++k) {
    const State s = random_state(mb, rng);
    const auto P = mb.calc_body_poses(s.q), Q = sb.calc_body_poses(s.q);
    for (size_t b = 0; b < P.size(); ++b) {
      CHECK((P[b].p - Q[b].p).norm() < 1e-12);
      CHECK((P[b].R - Q[b].R).norm() < 1e-12);
    }
    const VectorXd t1 = mb.calc_inverse_dynamics(s.q, s.v, s.a, s.loads);
    const VectorXd t2 = sb.calc_inverse_dynamics(s.q, s.v, s.a, s.loads);
    CHECK(test::relative_error(t1, t2) < 1e-10);
    CHECK(test::relative_error(mb.calc_mass_matrix(s.q), sb.calc_mass_matrix(s.q)) < 1e-10);
    const Eigen::Vector3d p(0.05, -0.1, 0.02);
    CHECK((mb.calc_station_velocity(s.q, s.v, 2, p) - sb.calc_station_velocity(s.q, s.v, 2, p)).norm() < 1e-10);
  }
}

TEST_CASE("station Jacobian and acceleration agree with differences", "[derivative]") {
  model::Multibody mb(demo_spec());
  std::mt19937 rng(3);
  const State s = random_state(mb, rng);
  const int body = mb.spec().find_body("calcn_l");
  const Eigen::Vector3d p(0.1, 0.02, -0.03);
  const auto pos = [&](const VectorXd& q) -> VectorXd { return mb.calc_station_position(q, body, p); };
  CHECK(test::relative_error(mb.calc_station_jacobian(s.q, body, p), test::central_difference(pos, s.q)) < 1e-7);
  // d/dt of the station velocity along q(t) = q + v t + a t²/2.
  const auto vel_at = [&](const VectorXd& tt) -> VectorXd {
    const double t = tt[0];
    return mb.calc_station_velocity(s.q + s.v * t + 0.5 * s.a * t * t, s.v + s.a * t, body, p);
  };
  const Eigen::MatrixXd dv = test::central_difference(vel_at, VectorXd::Zero(1));
  CHECK(test::relative_error(mb.calc_station_acceleration(s.q, s.v, s.a, body, p), dv) < 1e-6);
  // COM velocity is the time derivative of the COM.
  const auto com_at = [&](const VectorXd& tt) -> VectorXd { return mb.calc_com(s.q + s.v * tt[0]); };
  CHECK(test::relative_error(mb.calc_com_velocity(s.q, s.v), test::central_difference(com_at, VectorXd::Zero(1))) < 1e-7);
  // The COM's Jacobian: central differences of the COM, its position the plain call's, and J v its velocity.
  Eigen::MatrixXd Jc;
  const Eigen::Vector3d c = mb.calc_com(s.q, Jc);
  CHECK((c - mb.calc_com(s.q)).norm() < 1e-14);
  const auto com = [&](const VectorXd& q) -> VectorXd { return mb.calc_com(q); };
  CHECK(test::relative_error(Jc, test::central_difference(com, s.q)) < 1e-7);
  CHECK((Jc * s.v - mb.calc_com_velocity(s.q, s.v)).norm() < 1e-12 * (1 + s.v.norm()));
}

TEST_CASE("inverse dynamics partials equal central differences of Simbody's ID (bundled model)", "[derivative]") {
  model::Multibody mb(demo_spec());
  model::SimbodySystem sb(demo_spec());
  std::mt19937 rng(5);
  for (int k = 0; k < 5; ++k) {
    const State s = random_state(mb, rng);
    const auto d = mb.calc_inverse_dynamics_derivatives(s.q, s.v, s.a, s.loads);
    const auto fq = [&](const VectorXd& q) -> VectorXd { return sb.calc_inverse_dynamics(q, s.v, s.a, s.loads); };
    const auto fv = [&](const VectorXd& v) -> VectorXd { return sb.calc_inverse_dynamics(s.q, v, s.a, s.loads); };
    const auto fa = [&](const VectorXd& a) -> VectorXd { return sb.calc_inverse_dynamics(s.q, s.v, a, s.loads); };
    const auto fl = [&](const VectorXd& F) -> VectorXd {
      auto L = s.loads;
      L[0].force_G = F.head<3>();
      L[0].moment_G = F.tail<3>();
      return sb.calc_inverse_dynamics(s.q, s.v, s.a, L);
    };
    VectorXd F0(6);
    F0 << s.loads[0].force_G, s.loads[0].moment_G;
    CHECK(test::relative_error(d.dtau_dq, test::central_difference(fq, s.q)) < 1e-6);
    CHECK(test::relative_error(d.dtau_dv, test::central_difference(fv, s.v)) < 1e-6);
    CHECK(test::relative_error(d.dtau_da, test::central_difference(fa, s.a)) < 1e-6);
    CHECK(test::relative_error(d.dtau_dloads, test::central_difference(fl, F0)) < 1e-6);
    const auto fp = [&](const VectorXd& P) -> VectorXd {
      auto L = s.loads;
      L[0].point_G = P;
      return sb.calc_inverse_dynamics(s.q, s.v, s.a, L);
    };
    CHECK(test::relative_error(d.dtau_dpoints, test::central_difference(fp, s.loads[0].point_G)) < 1e-6);
    CHECK(test::relative_error(d.tau, sb.calc_inverse_dynamics(s.q, s.v, s.a, s.loads)) < 1e-10);
  }
}

namespace {
// The forward-over-reverse Hessian against the hyper-dual reference and against
// central differences of the exact gradient (wᵀ∂τ/∂q, wᵀ∂τ/∂v, wᵀ∂τ/∂a).
void check_hessian(const model::Multibody& mb, const State& s) {
  const int n = mb.nq();
  VectorXd w(n);
  for (int i = 0; i < n; ++i) w[i] = std::sin(1.0 + i);
  const Eigen::MatrixXd H = mb.calc_inverse_dynamics_hessian(s.q, s.v, s.a, w, s.loads);
  const Eigen::MatrixXd H_ref = mb.calc_inverse_dynamics_hessian_reference(s.q, s.v, s.a, w, s.loads);
  CHECK(test::relative_error(H, H_ref) < 1e-9);
  VectorXd z(3 * n);
  z << s.q, s.v, s.a;
  const auto grad = [&](const VectorXd& zz) -> VectorXd {
    const auto d = mb.calc_inverse_dynamics_derivatives(zz.head(n), zz.segment(n, n), zz.tail(n), s.loads);
    VectorXd g(3 * n);
    g << d.dtau_dq.transpose() * w, d.dtau_dv.transpose() * w, d.dtau_da.transpose() * w;
    return g;
  };
  CHECK(test::relative_error(H, test::central_difference(grad, z)) < 1e-6);
  CHECK((H - H.transpose()).cwiseAbs().maxCoeff() < 1e-9 * H.cwiseAbs().maxCoeff());
  // τ is linear in a: the (a, a) and (a, v) blocks vanish.
  CHECK(H.bottomRightCorner(n, n).cwiseAbs().maxCoeff() < 1e-12);
  CHECK(H.block(2 * n, n, n, n).cwiseAbs().maxCoeff() < 1e-12);
}
}  // namespace

TEST_CASE("inverse dynamics Hessian equals differences of the exact Jacobian", "[derivative]") {
  model::Multibody mb(demo_spec());
  std::mt19937 rng(17);
  for (int k = 0; k < 3; ++k) check_hessian(mb, random_state(mb, rng));
}

TEST_CASE("inverse dynamics Hessian on the 37-coordinate JA1 model", "[derivative]") {
  if (!test::have_data()) {
    WARN("../shared/data absent: the JA1 Hessian check is skipped");
    return;
  }
  model::Multibody mb(model::read_osim(test::data_path("dorn2012_sprint/model/JA1_SCALED.osim")));
  REQUIRE(mb.nq() == 37);
  std::mt19937 rng(23);
  check_hessian(mb, random_state(mb, rng));
}

namespace {
// The reverse-mode gradient wᵀ∂τ/∂· against wᵀ times the forward-mode first-order block, and
// its ∂/∂q against central differences of wᵀτ.
void check_gradient(const model::Multibody& mb, const State& s) {
  const int n = mb.nq();
  VectorXd w(n);
  for (int i = 0; i < n; ++i) w[i] = std::cos(0.5 + 2 * i);
  const auto g = mb.calc_inverse_dynamics_gradient(s.q, s.v, s.a, w, s.loads);
  const auto d = mb.calc_inverse_dynamics_derivatives(s.q, s.v, s.a, s.loads);
  CHECK(test::relative_error(g.tau, d.tau) < 1e-14);
  REQUIRE(g.dtau_dq.rows() == 1);
  CHECK(test::relative_error(g.dtau_dq, w.transpose() * d.dtau_dq) < 1e-12);
  CHECK(test::relative_error(g.dtau_dv, w.transpose() * d.dtau_dv) < 1e-12);
  CHECK(test::relative_error(g.dtau_da, w.transpose() * d.dtau_da) < 1e-12);
  CHECK(test::relative_error(g.dtau_dloads, w.transpose() * d.dtau_dloads) < 1e-12);
  CHECK(test::relative_error(g.dtau_dpoints, w.transpose() * d.dtau_dpoints) < 1e-12);
  const auto phi = [&](const VectorXd& q) -> VectorXd {
    return VectorXd::Constant(1, w.dot(mb.calc_inverse_dynamics(q, s.v, s.a, s.loads)));
  };
  CHECK(test::relative_error(g.dtau_dq, test::central_difference(phi, s.q)) < 1e-6);
}
}  // namespace

TEST_CASE("inverse dynamics gradient by reverse mode equals the first-order block", "[derivative]") {
  model::Multibody mb(demo_spec());
  std::mt19937 rng(31);
  for (int k = 0; k < 3; ++k) check_gradient(mb, random_state(mb, rng));
  if (!test::have_data()) {
    WARN("../shared/data absent: the JA1 gradient check is skipped");
    return;
  }
  model::Multibody ja1(model::read_osim(test::data_path("dorn2012_sprint/model/JA1_SCALED.osim")));
  check_gradient(ja1, random_state(ja1, rng));
}
