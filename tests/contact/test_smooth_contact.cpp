#include <catch2/catch.hpp>

#include <Eigen/Geometry>
#include <random>

#include "sprintsim/contact/smooth_contact.hpp"
#include "sprintsim/core/error.hpp"
#include "sprintsim/model/simbody_contact_reference.hpp"
#include "support/support.hpp"

using namespace sprintsim;
using Eigen::Vector3d;

namespace {

struct Case {
  model::SimbodyContactCase sb;
  const char* regime;
};

// Seeded random sphere states over five regimes.
Case random_case(std::mt19937& rng, int i) {
  std::uniform_real_distribution<double> U(-1, 1), P(0, 1);
  Case c;
  auto& s = c.sb;
  s.R_GB = Eigen::Quaterniond(Eigen::Vector4d(U(rng), U(rng), U(rng), U(rng)).normalized()).toRotationMatrix();
  s.sphere_B = Vector3d(0.1 * U(rng), 0.05 * U(rng), 0.05 * U(rng));
  s.stiffness = 1e5 * std::pow(10.0, 1.5 * P(rng));
  s.dissipation = 0.05 + 1.5 * P(rng);
  s.w_B_G = Vector3d(10 * U(rng), 10 * U(rng), 10 * U(rng));
  const int regime = i % 5;
  double height = 0, vt = 0;  // sphere centre height, tangential speed scale
  double vn = 0;
  switch (regime) {
    case 0: c.regime = "no contact"; height = s.radius + 0.005 + 0.1 * P(rng); vt = 5; vn = 2 * U(rng); break;
    case 1: c.regime = "light contact"; height = s.radius - 0.002 * P(rng); vt = 3; vn = 0.5 * U(rng); break;
    case 2: c.regime = "deep contact"; height = s.radius - 0.005 - 0.015 * P(rng); vt = 2; vn = 1.0 * U(rng); break;
    case 3: c.regime = "sliding"; height = s.radius - 0.01 * P(rng); vt = 4; vn = 0.2 * U(rng); break;
    default: c.regime = "sticking"; height = s.radius - 0.01 * P(rng); vt = 0.0005; vn = 0.05 * U(rng); break;
  }
  // Place the body so that the sphere centre lands at (x, height, z) with the
  // chosen centre velocity.
  const Vector3d center(2 * U(rng), height, U(rng));
  const Vector3d v_center(vt * U(rng), vn, vt * U(rng));
  s.p_GB = center - s.R_GB * s.sphere_B;
  s.v_B_G = v_center - s.w_B_G.cross(s.R_GB * s.sphere_B);
  if (regime == 4) s.w_B_G *= 1e-3;  // sticking: the contact point nearly still
  if (regime == 4) s.v_B_G = v_center - s.w_B_G.cross(s.R_GB * s.sphere_B);
  return c;
}

contact::SmoothContactParameters params_of(const model::SimbodyContactCase& s) {
  contact::SmoothContactParameters p;
  p.radius = s.radius;
  p.static_friction = s.static_friction;
  p.dynamic_friction = s.dynamic_friction;
  p.viscous_friction = s.viscous_friction;
  p.transition_velocity = s.transition_velocity;
  return p;
}

}  // namespace

TEST_CASE("contact force equals Simbody's SmoothSphereHalfSpaceForce on 1000 random states", "[unit]") {
  std::mt19937 rng(2019);
  int in_contact = 0;
  for (int i = 0; i < 1000; ++i) {
    const Case c = random_case(rng, i);
    INFO(c.regime << " case " << i);
    const auto ref = model::calc_simbody_smooth_contact(c.sb);
    const auto r = contact::calc_smooth_contact_value(ref.sphere_center, ref.sphere_center_velocity, c.sb.w_B_G,
                                                      c.sb.stiffness, c.sb.dissipation, params_of(c.sb));
    const double scale = std::max(ref.force_on_body.norm(), 1e-300);
    CHECK((r.force - ref.force_on_body).norm() <= 1e-9 * scale);
    // The point: Simbody's moment about the body origin is (point − origin) × F.
    const Vector3d M = (r.point - c.sb.p_GB).cross(r.force);
    CHECK((M - ref.moment_about_origin).norm() <= 1e-9 * std::max(ref.moment_about_origin.norm(), 1e-12 * scale) + 1e-300);
    in_contact += r.indentation > 0;
  }
  CHECK(in_contact > 500);
}

namespace {
Eigen::VectorXd pack(const Vector3d& p, const Vector3d& v, const Vector3d& w, double k, double c) {
  Eigen::VectorXd x(contact::kContactInputs);
  x << p, v, w, k, c;
  return x;
}
Eigen::VectorXd outputs(const Eigen::VectorXd& x, const contact::SmoothContactParameters& P) {
  const auto r = contact::calc_smooth_contact_value(x.segment<3>(0), x.segment<3>(3), x.segment<3>(6), x[9], x[10], P);
  Eigen::VectorXd y(6);
  y << r.force, r.point;
  return y;
}
// Central differences with steps scaled per input (stiffness is ~1e6).
Eigen::MatrixXd fd_jacobian(const std::function<Eigen::VectorXd(const Eigen::VectorXd&)>& f, const Eigen::VectorXd& x,
                            double rel) {
  const Eigen::VectorXd f0 = f(x);
  Eigen::MatrixXd J(f0.size(), x.size());
  for (Eigen::Index i = 0; i < x.size(); ++i) {
    const double h = rel * std::max(i >= 9 ? std::abs(x[i]) : 1e-3, 1e-3);
    Eigen::VectorXd xp = x, xm = x;
    xp[i] += h;
    xm[i] -= h;
    J.col(i) = (f(xp) - f(xm)) / (2 * h);
  }
  return J;
}
// The kernel's Jacobian against central differences of its value, and each output's Hessian
// against central differences of the analytic Jacobian (and symmetric), at x = (p, v, ω, k, c).
void check_kernel_derivatives(const Eigen::VectorXd& x, const contact::SmoothContactParameters& P, int label) {
  const auto r = contact::calc_smooth_contact(x.segment<3>(0), x.segment<3>(3), x.segment<3>(6), x[9], x[10], P, true);
  const auto f = [&](const Eigen::VectorXd& xx) { return outputs(xx, P); };
  const Eigen::MatrixXd Jfd = fd_jacobian(f, x, 1e-6);
  for (int row = 0; row < 6; ++row) {
    INFO("case " << label << " row " << row);
    const double s = std::max(r.jacobian.row(row).cwiseAbs().maxCoeff(), 1e-8);
    CHECK((r.jacobian.row(row) - Jfd.row(row)).cwiseAbs().maxCoeff() < 1e-5 * s);
    const auto g = [&](const Eigen::VectorXd& xx) -> Eigen::VectorXd {
      return contact::calc_smooth_contact(xx.segment<3>(0), xx.segment<3>(3), xx.segment<3>(6), xx[9], xx[10], P)
          .jacobian.row(row)
          .transpose();
    };
    const Eigen::MatrixXd Hfd = fd_jacobian(g, x, 1e-6);
    const double hs = std::max(r.hessian[row].cwiseAbs().maxCoeff(), 1e-8);
    CHECK((r.hessian[row] - Hfd).cwiseAbs().maxCoeff() < 1e-4 * hs);
    CHECK((r.hessian[row] - r.hessian[row].transpose()).cwiseAbs().maxCoeff() <= 1e-9 * hs);
  }
}
}  // namespace

TEST_CASE("contact first and second derivatives agree with central differences, near transitions too", "[derivative]") {
  contact::SmoothContactParameters P;
  std::mt19937 rng(33);
  std::uniform_real_distribution<double> U(-1, 1), Q(0, 1);
  int checked = 0;
  for (int i = 0; i < 300; ++i) {
    // Heights straddling the Hertz tanh (|δ| ≲ 10 mm), normal speeds around the
    // Hunt–Crossley switch −2/(3c), tangential speeds either side of v_t.
    const double c = 0.05 + Q(rng);
    const double delta = 0.01 * U(rng);
    const double vn = (i % 3 == 0) ? -2.0 / (3.0 * c) + 0.05 * U(rng) : 0.5 * U(rng);
    const double vt = (i % 2 == 0) ? 0.003 * Q(rng) : 2.0 * Q(rng);
    const Vector3d p(U(rng), P.radius - delta, U(rng));
    const Vector3d w(5 * U(rng), 5 * U(rng), 5 * U(rng));
    // v_C such that the contact point moves with normal speed vn and slip ~vt.
    Vector3d v(vt * U(rng), -vn, vt * U(rng));
    const double k = 3e5 + 2e6 * Q(rng);
    const Eigen::VectorXd x = pack(p, v, w, k, c);
    const auto r = contact::calc_smooth_contact(p, v, w, k, c, P, true);
    // Skip the one point where Simbody's law is not differentiable: min(v_slip/v_t, 1).
    const Vector3d vpt = v + w.cross(r.point - p);
    const Vector3d vtan = vpt - vpt.dot(Vector3d::UnitY()) * Vector3d::UnitY();
    const double vslip = std::sqrt(vtan.squaredNorm() + P.cf);
    if (std::abs(vslip / P.transition_velocity - 1.0) < 0.05) continue;
    ++checked;
    check_kernel_derivatives(x, P, i);
  }
  CHECK(checked > 200);
}

TEST_CASE("contact kernel refuses non-physical parameters", "[unit]") {
  contact::SmoothContactParameters P;
  CHECK_THROWS_WITH(contact::calc_smooth_contact_value(Vector3d::Zero(), Vector3d::Zero(), Vector3d::Zero(), -1, 0.5, P),
                    Catch::Contains("contact stiffness -1"));
  P.radius = 0;
  CHECK_THROWS_WITH(contact::calc_smooth_contact_value(Vector3d::Zero(), Vector3d::Zero(), Vector3d::Zero(), 1e6, 0.5, P),
                    Catch::Contains("radius"));
}

TEST_CASE("smoothed friction (eq. 37a): derivatives at the former kink, Simbody's law away from it", "[derivative]") {
  contact::SmoothContactParameters P, exact;
  P.transition_velocity = exact.transition_velocity = 0.1;
  P.friction_smoothing = 0.05;
  std::mt19937 rng(37);
  std::uniform_real_distribution<double> U(-1, 1), Q(0, 1);
  for (int i = 0; i < 60; ++i) {
    // Slip speeds within ±10 % of v_t, where Simbody's min(v_r, 1) has its kink.
    const double c = 0.2 + Q(rng), k = 5e5 + 2e6 * Q(rng);
    const Vector3d p(U(rng), P.radius - 0.005 - 0.003 * Q(rng), U(rng));
    const double slip = P.transition_velocity * (1 + 0.1 * U(rng)), angle = M_PI * U(rng);
    const Vector3d v(slip * std::cos(angle), 0.05 * U(rng), slip * std::sin(angle)), w = Vector3d::Zero();
    check_kernel_derivatives(pack(p, v, w, k, c), P, i);
    const auto r = contact::calc_smooth_contact_value(p, v, w, k, c, P);
    // The smooth min differs from min(v_r, 1) by at most ε/2 at v_r = 1: the friction force by
    // at most (ε/2)(μ_d + (μ_s − μ_d)) / (μ_s + μ_v v_s) of itself, under 3 % here.
    const auto e = contact::calc_smooth_contact_value(p, v, w, k, c, exact);
    const Vector3d ft = r.force - r.force.dot(Vector3d::UnitY()) * Vector3d::UnitY();
    const Vector3d et = e.force - e.force.dot(Vector3d::UnitY()) * Vector3d::UnitY();
    CHECK((ft - et).norm() <= 0.03 * et.norm());
    CHECK(r.force.y() == Approx(e.force.y()).epsilon(1e-12));  // the normal force is unchanged
  }
  // Far from v_t the two laws agree to ε²-order terms.
  const Vector3d p(0, P.radius - 0.006, 0), v(1.5, 0.0, 0.2), w(0, 0, 0);
  const auto a = contact::calc_smooth_contact_value(p, v, w, 1e6, 0.5, P), b = contact::calc_smooth_contact_value(p, v, w, 1e6, 0.5, exact);
  CHECK((a.force - b.force).norm() < 1e-4 * b.force.norm());
  P.friction_smoothing = -0.1;
  CHECK_THROWS_WITH(contact::calc_smooth_contact_value(p, v, w, 1e6, 0.5, P), Catch::Contains("friction smoothing -0.1"));
}
