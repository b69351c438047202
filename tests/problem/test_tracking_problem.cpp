#include <catch2/catch.hpp>

#include <sys/stat.h>

#include <Eigen/Eigenvalues>
#include <fstream>
#include <iomanip>
#include <map>
#include <random>


#include "sprintsim/muscle/muscle_set.hpp"
#include "sprintsim/nlp/scaled_nlp.hpp"
#include "sprintsim/problem/tracking_problem.hpp"
#include "sprintsim/synth/demo_trial.hpp"
#include "sprintsim/preprocess/muscle_polynomials.hpp"
#include "sprintsim/preprocess/tracked_trial.hpp"
#include "support/support.hpp"
#include "support/tracking_fixture.hpp"

using namespace sprintsim;
using Eigen::VectorXd;

namespace {

using test::TrackingFixture;
using Fixture = TrackingFixture;

/// A point with real contact and activity: the initial guess perturbed by 1e-3 (relative, seeded)
/// and the four spheres' vertical GRF controls set to 300 + 50 i N at the two interval starts.
Eigen::VectorXd contact_point(const problem::TrackingProblem& p, unsigned seed) {
  Eigen::VectorXd x = p.initial_guess();
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> U(-1, 1);
  for (Eigen::Index k = 0; k < x.size(); ++k) x[k] += 1e-3 * U(rng) * std::max(1.0, std::abs(x[k]));
  for (int i = 0; i < 2; ++i)
    for (const char* g : {"s3_y", "s4_y", "s5_y", "s6_y"}) x[p.layout().variable("grf", "demo", i, g)] = 300 + 50 * i;
  return x;
}
/// Gradient, Jacobian and Hessian of the whole NLP against finite differences at x.
void check_exact_derivatives(const nlp::SparseNlp& p, const Eigen::VectorXd& x, const Eigen::VectorXd& lambda) {
  const auto r = nlp::check_derivatives(p, x, 1.0, lambda);
  INFO(r.worst);
  CHECK(r.gradient_error < 1e-6);
  CHECK(r.jacobian_error < 1e-6);
  CHECK(r.hessian_error < 1e-3);  // the Hessian is itself a forward difference of exact gradients (check-derivatives uses the same bound)
  CHECK(r.structure_violations == 0);
}
/// The quadratic form dᵀ (H − H₀) d of two Hessians' values on one lower-triangle pattern.
double quadratic_form(const nlp::SparsityPattern& pat, const VectorXd& h, const VectorXd& h0, const VectorXd& d) {
  double quad = 0;
  for (size_t k = 0; k < pat.size(); ++k)
    quad += (pat.rows[k] == pat.cols[k] ? 1.0 : 2.0) * (h[static_cast<Eigen::Index>(k)] - h0[static_cast<Eigen::Index>(k)]) * d[pat.rows[k]] * d[pat.cols[k]];
  return quad;
}
/// The second central difference of f along d: (f(x + εd) + f(x − εd) − 2 f(x)) / ε².
template <class F>
double second_difference(const F& f, const VectorXd& x, const VectorXd& d, double eps) {
  return (f(x + eps * d) + f(x - eps * d) - 2 * f(x)) / (eps * eps);
}
/// The problem refuses these options with a message containing `message`.
void check_rejected(const Fixture& f, const problem::TrackingOptions& bad, const std::string& message) {
  CHECK_THROWS_WITH(problem::TrackingProblem(f.mb, &f.muscles, f.contact(true), {}, {f.trial}, bad), Catch::Contains(message));
}
}  // namespace

TEST_CASE("muscle-driven tracking: the whole NLP's Jacobian and gradient equal central differences", "[derivative]") {
  Fixture f(2);
  problem::TrackingProblem p(f.mb, &f.muscles, f.contact(true), f.calibrated_effects(), {f.trial});
  REQUIRE(p.parameter_names().size() == 4 * 3 + 2 + 2);
  CHECK(p.reserve_coordinates().size() >= 2);
  const VectorXd x = contact_point(p, 5);
  const VectorXd lambda = VectorXd::LinSpaced(p.num_constraints(), -1, 1);
  check_exact_derivatives(p, x, lambda);
  // The same through the [−1, 1] scaling the solver sees.
  const auto s = nlp::ScaledNlp::from_bounds(p, p.row_scale());
  const auto rs = nlp::check_derivatives(s, s.to_outer(x), 1.0, lambda);
  INFO(rs.worst);
  CHECK(rs.gradient_error < 1e-6);
  CHECK(rs.jacobian_error < 1e-6);
  CHECK(rs.hessian_error < 1e-3);
  CHECK(rs.structure_violations == 0);
  CHECK(p.layout().variable_name(p.layout().variable("activation", "demo", 4, "ham_r")) == "activation[ham_r]@demo.node4");
}

namespace {
// The problem with its Jacobian values perturbed: the directional check must notice.
class WrongJacobian : public nlp::ScaledNlp {
public:
  using nlp::ScaledNlp::ScaledNlp;
  void jacobian_values(const Eigen::VectorXd& y, Eigen::VectorXd& v) const override {
    nlp::ScaledNlp::jacobian_values(y, v);
    Eigen::Index k = 0;
    v.cwiseAbs().maxCoeff(&k);
    v[k] *= 1.01;
  }
};
}  // namespace

TEST_CASE("tracking structure: τ rows reach coupled coordinates only, contact rows their sphere's path, and the check sees every column", "[derivative]") {
  Fixture f(2);
  problem::TrackingProblem p(f.mb, &f.muscles, f.contact(true), f.calibrated_effects(), {f.trial});
  const auto& L = p.layout();
  const auto jac = p.jacobian_pattern();
  auto has = [&](const nlp::SparsityPattern& pat, int r, int c) {
    for (size_t k = 0; k < pat.size(); ++k)
      if (pat.rows[k] == r && pat.cols[k] == c) return true;
    return false;
  };
  const int knee_l_row = L.constraint("dynamics", "demo", 1, "knee_angle_l");
  // The left knee's moment does not see the right leg; it sees the pelvis and its own leg.
  CHECK_FALSE(has(jac, knee_l_row, L.variable("q", "demo", 3, "knee_angle_r")));
  CHECK_FALSE(has(jac, knee_l_row, L.variable("vdot", "demo", 1, "hip_flexion_r")));
  CHECK(has(jac, knee_l_row, L.variable("q", "demo", 3, "pelvis_tilt")));
  CHECK(has(jac, knee_l_row, L.variable("vdot", "demo", 1, "hip_flexion_l")));
  // The pelvis rows see everything; the right foot's spheres act on the right leg's rows only.
  const int tilt_row = L.constraint("dynamics", "demo", 1, "pelvis_tilt");
  CHECK(has(jac, tilt_row, L.variable("vdot", "demo", 1, "lumbar_bending")));
  CHECK(has(jac, tilt_row, L.variable("grf", "demo", 1, "s3_y")));
  CHECK_FALSE(has(jac, knee_l_row, L.variable("grf", "demo", 1, "s3_y")));
  const int contact_row = L.constraint("contact", "demo", 1, "s3_y");
  CHECK_FALSE(has(jac, contact_row, L.variable("q", "demo", 3, "lumbar_extension")));
  CHECK(has(jac, contact_row, L.variable("q", "demo", 3, "ankle_angle_r")));
  // The Hessian: no left-leg–right-leg pairs.
  const auto hes = p.hessian_pattern();
  const int qa = L.variable("q", "demo", 3, "knee_angle_l"), qb = L.variable("q", "demo", 3, "knee_angle_r");
  CHECK_FALSE(has(hes, std::max(qa, qb), std::min(qa, qb)));
  // The derivative check differences whole columns: an entry outside the pattern is a violation.
  const VectorXd x = contact_point(p, 5);
  const auto r = nlp::check_derivatives(p, x, 1.0, VectorXd::LinSpaced(p.num_constraints(), -1, 1));
  CHECK(r.structure_violations == 0);
}

TEST_CASE("tracking weights per coordinate and on the GRF: exact derivatives, each part scaled by its multiplier", "[derivative]") {
  Fixture f(2);
  problem::TrackingOptions o;
  o.grf_weight = 3.0;
  o.coordinate_weights = {{"hip_flexion_r", 4.0}, {"knee_angle_l", 0.0}};
  problem::TrackingProblem p(f.mb, &f.muscles, f.contact(true), f.calibrated_effects(), {f.trial}, o);
  const VectorXd x = contact_point(p, 7);
  const VectorXd lambda = VectorXd::LinSpaced(p.num_constraints(), -1, 1);
  check_exact_derivatives(p, x, lambda);
  // The objective is linear in each multiplier: J(2) − J(1) = J(1) − J(0) > 0.
  auto J = [&](double grf, const std::map<std::string, double>& coords) {
    problem::TrackingOptions oo;
    oo.grf_weight = grf;
    oo.coordinate_weights = coords;
    return problem::TrackingProblem(f.mb, &f.muscles, f.contact(true), f.calibrated_effects(), {f.trial}, oo).objective(x);
  };
  const double j1 = J(1.0, {}), g0 = J(0.0, {}), g2 = J(2.0, {});
  CHECK(j1 - g0 > 1e-6 * j1);
  CHECK(g2 - j1 == Approx(j1 - g0).epsilon(1e-9).margin(1e-12 * j1));
  const double h0 = J(1.0, {{"hip_flexion_r", 0.0}}), h2 = J(1.0, {{"hip_flexion_r", 2.0}});
  CHECK(j1 - h0 > 0);
  CHECK(h2 - j1 == Approx(j1 - h0).epsilon(1e-9).margin(1e-12 * j1));
  CHECK(p.objective(x) == Approx(J(3.0, {}) + 3 * (j1 - h0) - (j1 - J(1.0, {{"knee_angle_l", 0.0}}))).epsilon(1e-12).margin(1e-12 * j1));
  // Unknown names and negative multipliers are errors naming them.
  problem::TrackingOptions bad;
  bad.coordinate_weights = {{"hip_flex_r", 1.0}};
  check_rejected(f, bad, "coordinate weight names 'hip_flex_r'");
  bad.coordinate_weights = {{"hip_flexion_r", -1.0}};
  check_rejected(f, bad, "'hip_flexion_r' must be >= 0");
}

TEST_CASE("free-wrench probe: the pelvis residuals as penalised reserves, exact derivatives, reported as the root's wrench", "[derivative]") {
  Fixture f(2);
  problem::TrackingOptions o;
  o.pelvis_wrench = 0.5;
  problem::TrackingProblem p(f.mb, &f.muscles, f.contact(true), f.calibrated_effects(), {f.trial}, o);
  const problem::TrackingProblem p0(f.mb, &f.muscles, f.contact(true), f.calibrated_effects(), {f.trial});
  const auto& spec = f.mb.spec();
  const auto& root = spec.joints.front().coordinates;
  REQUIRE(p.reserve_coordinates().size() == p0.reserve_coordinates().size() + root.size());
  VectorXd x = contact_point(p, 11);
  const VectorXd lambda = VectorXd::LinSpaced(p.num_constraints(), -1, 1);
  check_exact_derivatives(p, x, lambda);
  // Bounds: ±0.5 BW on the translations, ±0.5 BW × height on the rotations.
  VectorXd xl, xu, gl, gu;
  p.bounds(xl, xu, gl, gu);
  const double BW = spec.total_mass() * spec.gravity.norm();
  for (int c : root) {
    const auto& name = spec.coordinates[static_cast<size_t>(c)].name;
    const int j = p.layout().variable("reserve", "demo", 1, name);
    const bool force = spec.coordinates[static_cast<size_t>(c)].motion == model::MotionType::Translational;
    CHECK(xu[j] == Approx(0.5 * BW * (force ? 1.0 : o.height)));
    CHECK(xl[j] == -xu[j]);
  }
  // A pelvis reserve u costs as a GRF error of the same size (eq. 108a): quadratic in u, scaled by
  // w₁ and not by the reserves' w₄; the reported residual (the root's wrench need) does not change
  // with it while the constraint row does.
  const auto& ty = spec.coordinates[static_cast<size_t>(root.back())];
  const int j = p.layout().variable("reserve", "demo", 0, ty.name);
  auto cost = [&](const problem::TrackingOptions& oo, double u) {
    const problem::TrackingProblem q(f.mb, &f.muscles, f.contact(true), f.calibrated_effects(), {f.trial}, oo);
    VectorXd y = x;
    y[j] = 0;
    const double J0 = q.objective(y);
    y[j] = u;
    return q.objective(y) - J0;
  };
  const double u = 0.1 * xu[j], c1 = cost(o, u);
  CHECK(c1 > 0);
  CHECK(cost(o, 2 * u) == Approx(4 * c1).epsilon(1e-6));
  problem::TrackingOptions o2 = o;
  o2.weights.w[0] *= 2;
  CHECK(cost(o2, u) == Approx(2 * c1).epsilon(1e-6));
  o2 = o;
  o2.weights.w[3] *= 2;
  CHECK(cost(o2, u) == Approx(c1).epsilon(1e-6));
  x[j] = 0;
  const auto s0 = p.solution(x, 0);
  VectorXd g0(p.num_constraints()), g1(p.num_constraints());
  p.constraints(x, g0);
  x[j] = u;
  const auto s1 = p.solution(x, 0);
  p.constraints(x, g1);
  const auto k = static_cast<Eigen::Index>(root.size() - 1);
  CHECK(s1.pelvis_residuals(0, k) == Approx(s0.pelvis_residuals(0, k)).epsilon(1e-12).margin(1e-9 * BW));
  CHECK((g1 - g0).cwiseAbs().maxCoeff() == Approx(0.1 * xu[j]).epsilon(1e-9));
  // Without the probe the residuals are the violated pelvis rows.
  problem::TrackingOptions bad;
  bad.pelvis_wrench = 3;
  check_rejected(f, bad, "bounds.pelvis_wrench) must be in [0, 2]");
}

TEST_CASE("centre-of-mass tracking: exact derivatives, zero on the data's own q, linear in its multiplier", "[derivative]") {
  Fixture f(2);
  problem::TrackingOptions o;
  o.com_weight = 5.0;
  problem::TrackingProblem p(f.mb, &f.muscles, f.contact(true), f.calibrated_effects(), {f.trial}, o);
  const VectorXd x = contact_point(p, 11);
  const VectorXd lambda = VectorXd::LinSpaced(p.num_constraints(), -1, 1);
  check_exact_derivatives(p, x, lambda);
  o.hessian = "gauss-newton";  // the Gauss-Newton Hessian carries the COM's JᵀJ terms too
  problem::TrackingProblem gn(f.mb, &f.muscles, f.contact(true), f.calibrated_effects(), {f.trial}, o);
  REQUIRE(gn.hessian_pattern().size() == p.hessian_pattern().size());
  auto J = [&](double com) {
    problem::TrackingOptions oo;
    oo.com_weight = com;
    return problem::TrackingProblem(f.mb, &f.muscles, f.contact(true), f.calibrated_effects(), {f.trial}, oo);
  };
  // The initial guess holds the data's q at the mesh points: the COM term adds nothing there.
  const VectorXd x0 = p.initial_guess();
  CHECK(J(5.0).objective(x0) == Approx(J(0.0).objective(x0)).epsilon(1e-12));
  // Away from it the term is positive and linear in the multiplier.
  const double j0 = J(0.0).objective(x), j1 = J(1.0).objective(x), j5 = p.objective(x);
  CHECK(j1 - j0 > 1e-9 * j0);
  CHECK(j5 - j0 == Approx(5 * (j1 - j0)).epsilon(1e-9));
  // The Gauss-Newton Hessian's COM part (with and without the term) at the data's q, where the
  // COM residual is zero and Gauss-Newton is exact: its quadratic form along a direction d equals
  // the second difference of the COM term there.
  problem::TrackingOptions g0o;
  g0o.hessian = "gauss-newton";
  problem::TrackingProblem gn0(f.mb, &f.muscles, f.contact(true), f.calibrated_effects(), {f.trial}, g0o);
  VectorXd h5, h0;
  gn.hessian_values(x0, 1.0, VectorXd::Zero(p.num_constraints()), h5);
  gn0.hessian_values(x0, 1.0, VectorXd::Zero(p.num_constraints()), h0);
  // (The COM term's pairs couple every q: the two patterns differ, each form on its own.)
  std::mt19937 rng(4);
  std::uniform_real_distribution<double> U(-1, 1);
  VectorXd d(x0.size());
  for (Eigen::Index k = 0; k < d.size(); ++k) d[k] = U(rng) * std::max(1e-2, std::abs(x0[k]));
  const double quad = quadratic_form(gn.hessian_pattern(), h5, VectorXd::Zero(h5.size()), d) -
                      quadratic_form(gn0.hessian_pattern(), h0, VectorXd::Zero(h0.size()), d);
  const double eps = 1e-4;
  auto com_term = [&](const VectorXd& y) { return J(5.0).objective(y) - J(0.0).objective(y); };
  const double second = second_difference(com_term, x0, d, eps);
  CHECK(quad > 0);
  CHECK(quad == Approx(second).epsilon(1e-4));
  problem::TrackingOptions bad;
  bad.com_weight = -1;
  check_rejected(f, bad, "COM weight multiplier must be >= 0");
}

TEST_CASE("stance floor: zero above the fraction of the tracked vertical GRF, exact derivatives below it, linear in its multiplier", "[derivative]") {
  Fixture f(2);
  problem::TrackingOptions o;
  o.grf_floor_weight = 20.0;
  o.grf_floor_fraction = 1.0;
  problem::TrackingProblem p(f.mb, &f.muscles, f.contact(true), f.calibrated_effects(), {f.trial}, o);
  auto J = [&](double weight, double fraction, const std::string& hessian = "differenced") {
    problem::TrackingOptions oo;
    oo.grf_floor_weight = weight;
    oo.grf_floor_fraction = fraction;
    oo.hessian = hessian;
    return problem::TrackingProblem(f.mb, &f.muscles, f.contact(true), f.calibrated_effects(), {f.trial}, oo);
  };
  const VectorXd x = contact_point(p, 17);
  // The four spheres carry 1200 N and 1400 N at the two interval starts: below the data's force at one.
  const auto sol = p.solution(x, 0);
  int active = -1;
  for (int i = 0; i < 2; ++i)
    if (sol.grf_force(i, 1) < sol.grf_force_exp(i, 1)) active = i;
  REQUIRE(active >= 0);
  const VectorXd lambda = VectorXd::LinSpaced(p.num_constraints(), -1, 1);
  check_exact_derivatives(p, x, lambda);
  // Positive where active and linear in the multiplier; nothing with the fraction 0 (the floor is 0 N
  // and the forces here are positive).
  const double j0 = J(0.0, 1.0).objective(x), j1 = J(1.0, 1.0).objective(x), j20 = p.objective(x);
  CHECK(j1 - j0 > 1e-9 * j0);
  CHECK(j20 - j0 == Approx(20 * (j1 - j0)).epsilon(1e-9));
  CHECK(J(20.0, 0.0).objective(x) == Approx(j0).epsilon(1e-14));
  // Forces well above the data's: the floor adds nothing.
  VectorXd up = x;
  for (int i = 0; i < 2; ++i)
    for (const char* g : {"s3_y", "s4_y", "s5_y", "s6_y"}) up[p.layout().variable("grf", "demo", i, g)] = 5000.0;
  CHECK(J(20.0, 1.0).objective(up) == Approx(J(0.0, 1.0).objective(up)).epsilon(1e-14));
  // The Gauss–Newton Hessian carries the floor's (exact, constant) curvature: its quadratic form
  // along a direction in the active node's vertical controls equals the second difference of the term.
  const auto gn = J(20.0, 1.0, "gauss-newton"), gn0 = J(0.0, 1.0, "gauss-newton");
  VectorXd h, h0;
  gn.hessian_values(x, 1.0, VectorXd::Zero(p.num_constraints()), h);
  gn0.hessian_values(x, 1.0, VectorXd::Zero(p.num_constraints()), h0);
  VectorXd d = VectorXd::Zero(x.size());
  double k = 1;
  for (const char* g : {"s3_y", "s4_y", "s5_y", "s6_y"}) d[p.layout().variable("grf", "demo", active, g)] = k++;
  const auto pat = gn.hessian_pattern();
  const double quad = quadratic_form(pat, h, h0, d);
  const double eps = 0.5;  // [N] per unit of d (staying below the floor): the term is quadratic in u while active
  auto term = [&](const VectorXd& y) { return gn.objective(y) - gn0.objective(y); };
  const double second = second_difference(term, x, d, eps);
  CHECK(quad > 0);
  CHECK(quad == Approx(second).epsilon(1e-6));
  problem::TrackingOptions bad;
  bad.grf_floor_weight = -1;
  check_rejected(f, bad, "GRF floor weight multiplier must be >= 0, found -1");
  bad.grf_floor_weight = 1;
  bad.grf_floor_fraction = 1.5;
  check_rejected(f, bad, "GRF floor fraction must be in [0, 1], found 1.5");
}

TEST_CASE("GRF step: exact derivatives coupling neighbouring mesh points, zero on a flat force, linear in its multiplier", "[derivative]") {
  Fixture f(2);
  auto P = [&](double weight, const std::string& hessian = "differenced") {
    problem::TrackingOptions o;
    o.grf_step_weight = weight;
    o.hessian = hessian;
    return problem::TrackingProblem(f.mb, &f.muscles, f.contact(true), f.calibrated_effects(), {f.trial}, o);
  };
  const auto p = P(20.0);
  const VectorXd x = contact_point(p, 23);  // 1200 N at the first interval start, 1400 N at the second
  const VectorXd lambda = VectorXd::LinSpaced(p.num_constraints(), -1, 1);
  check_exact_derivatives(p, x, lambda);
  // The pattern couples the two nodes' controls (off the per-node blocks).
  const auto& lay = p.layout();
  const int a = lay.variable("grf", "demo", 0, "s3_y"), b = lay.variable("grf", "demo", 1, "s6_y");
  const auto pat = p.hessian_pattern();
  bool coupled = false;
  for (size_t k = 0; k < pat.size(); ++k) coupled |= pat.rows[k] == std::max(a, b) && pat.cols[k] == std::min(a, b);
  CHECK(coupled);
  CHECK_FALSE(P(0.0).hessian_pattern().size() == pat.size());
  // Positive on a step, linear in the multiplier; zero where both nodes carry the same force.
  const double j0 = P(0.0).objective(x), j1 = P(1.0).objective(x), j20 = p.objective(x);
  CHECK(j1 - j0 > 1e-9 * j0);
  CHECK(j20 - j0 == Approx(20 * (j1 - j0)).epsilon(1e-9));
  VectorXd flat = x;
  for (const char* sphere : {"s3", "s4", "s5", "s6"})  // the demo foot's spheres (no toes)
    for (const char* axis : {"_x", "_y", "_z"}) {
      const std::string g = std::string(sphere) + axis;
      flat[lay.variable("grf", "demo", 1, g)] = flat[lay.variable("grf", "demo", 0, g)];
    }
  CHECK(P(20.0).objective(flat) == Approx(P(0.0).objective(flat)).epsilon(1e-14));
  // Its curvature is constant and in both Hessian modes: the quadratic form along a direction in
  // both nodes' controls equals the second difference of the term (exact: the term is quadratic).
  for (const char* mode : {"gauss-newton", "differenced"}) {
    INFO(mode);
    const auto q = P(20.0, mode), q0 = P(0.0, mode);
    VectorXd h, h0;
    q.hessian_values(x, 1.0, VectorXd::Zero(q.num_constraints()), h);
    q0.hessian_values(x, 1.0, VectorXd::Zero(q.num_constraints()), h0);
    // h0 on q's pattern: the same values where q0 has them, zero on the coupling entries.
    const auto pq = q.hessian_pattern(), p0 = q0.hessian_pattern();
    std::map<std::pair<int, int>, double> v0;
    for (size_t k = 0; k < p0.size(); ++k) v0[{p0.rows[k], p0.cols[k]}] += h0[static_cast<Eigen::Index>(k)];
    VectorXd h0q = VectorXd::Zero(h.size());
    for (size_t k = 0; k < pq.size(); ++k) {
      const auto it = v0.find({pq.rows[k], pq.cols[k]});
      if (it != v0.end()) h0q[static_cast<Eigen::Index>(k)] = it->second;
    }
    VectorXd d = VectorXd::Zero(x.size());
    double k = 1;
    for (int i = 0; i < 2; ++i)
      for (const char* g : {"s3_x", "s3_y", "s5_y", "s6_z"}) d[lay.variable("grf", "demo", i, g)] = (i == 0 ? -1 : 2) * k++;
    const double eps = 0.5;  // [N] per unit of d
    auto term = [&](const VectorXd& y) { return q.objective(y) - q0.objective(y); };
    const double second = second_difference(term, x, d, eps);
    const double quad = quadratic_form(pq, h, h0q, d);
    CHECK(quad > 0);
    CHECK(quad == Approx(second).epsilon(1e-6));
  }
  problem::TrackingOptions bad;
  bad.grf_step_weight = -2;
  check_rejected(f, bad, "GRF step weight multiplier must be >= 0, found -2");
}

TEST_CASE("directional derivative check: agrees on the tracking NLP and catches a wrong entry", "[derivative]") {
  Fixture f(2);
  problem::TrackingProblem p(f.mb, &f.muscles, f.contact(true), {}, {f.trial});
  const auto s = nlp::ScaledNlp::from_bounds(p, p.row_scale());
  const VectorXd y = s.initial_guess();
  const VectorXd lambda = VectorXd::LinSpaced(p.num_constraints(), -1, 1);
  const auto r = nlp::check_derivatives_directional(s, y, 1.0, lambda, 2);
  CHECK(r.gradient_error < 1e-6);
  CHECK(r.jacobian_error < 1e-6);
  CHECK(r.hessian_error < 1e-3);
  const VectorXd center = s.to_inner(VectorXd::Zero(y.size()));
  WrongJacobian w(p, center, s.to_inner(VectorXd::Ones(y.size())) - center, p.row_scale());
  const auto rw = nlp::check_derivatives_directional(w, y, 1.0, lambda, 2);
  CHECK(rw.jacobian_error > 1e-5);
}

TEST_CASE("muscle-driven tracking: the Gauss-Newton Hessian is the objective's, positive semidefinite and free of multipliers", "[derivative]") {
  Fixture f(2);
  problem::TrackingOptions o;
  o.hessian = "gauss-newton";
  problem::TrackingProblem gn(f.mb, &f.muscles, f.contact(true), {}, {f.trial}, o);
  problem::TrackingProblem full(f.mb, &f.muscles, f.contact(true), {}, {f.trial});
  VectorXd x = gn.initial_guess();
  for (int i = 0; i < 2; ++i)
    for (const char* g : {"s3_y", "s4_y", "s5_y", "s6_y"}) x[gn.layout().variable("grf", "demo", i, g)] = 300 + 50 * i;
  const auto pattern = gn.hessian_pattern();
  REQUIRE(pattern.size() == full.hessian_pattern().size());
  auto dense = [&](const VectorXd& v) {
    Eigen::MatrixXd H = Eigen::MatrixXd::Zero(gn.num_variables(), gn.num_variables());
    for (size_t k = 0; k < pattern.size(); ++k) {
      const int i = pattern.rows[k], j = pattern.cols[k];
      H(i, j) += v[static_cast<Eigen::Index>(k)];
      if (i != j) H(j, i) += v[static_cast<Eigen::Index>(k)];
    }
    return H;
  };
  const VectorXd lambda = VectorXd::LinSpaced(gn.num_constraints(), -5, 5);
  VectorXd h1, h0, hf;
  gn.hessian_values(x, 1.0, lambda, h1);
  gn.hessian_values(x, 1.0, VectorXd::Zero(gn.num_constraints()), h0);
  CHECK((h1 - h0).cwiseAbs().maxCoeff() == 0.0);  // no constraint curvature
  const Eigen::MatrixXd H = dense(h1);
  const double lmin = Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd>(H).eigenvalues().minCoeff();
  CHECK(lmin > -1e-9 * H.cwiseAbs().maxCoeff());
  // The differenced Hessian with the constraint multipliers set to zero is the objective's
  // exact Hessian; Gauss–Newton leaves out only the residual-weighted second derivatives of the
  // tracked GRF and moments, so the two agree on every entry the objective's squares give.
  full.hessian_values(x, 1.0, VectorXd::Zero(full.num_constraints()), hf);
  const Eigen::MatrixXd Hf = dense(hf);
  CHECK((Hf - H).norm() < 0.5 * Hf.norm());
  CHECK(H.diagonal().maxCoeff() > 0);
  // σ scales it.
  VectorXd h2;
  gn.hessian_values(x, 2.0, lambda, h2);
  CHECK((h2 - 2 * h1).cwiseAbs().maxCoeff() < 1e-12 * h1.cwiseAbs().maxCoeff());
}

TEST_CASE("differenced Hessian: grouped directions give the one-column-at-a-time values", "[derivative]") {
  Fixture f(2);
  problem::TrackingOptions one;
  one.hessian_column_groups = false;
  const auto effects = f.calibrated_effects();
  problem::TrackingProblem grouped(f.mb, &f.muscles, f.contact(true), effects, {f.trial});
  problem::TrackingProblem single(f.mb, &f.muscles, f.contact(true), effects, {f.trial}, one);
  // 18 coordinates, 4 spheres × 3 + 2 contact + 2 effect parameters. One at a time: 36 q/v,
  // 16 parameters, 3 muscle groups, the base point. Grouped: the pelvis's 6 q and 6 v alone, the
  // two legs' and the lumbar's q in 5 groups and their v in 5, the pelvis's 6 v̇, the spheres'
  // x, y, z in 3 and the other 4 parameters alone, 3 muscle groups, the base point.
  CHECK(single.hessian_directions() == 2 * 18 + 16 + 3 + 1);
  CHECK(grouped.hessian_directions() == 12 + 5 + 5 + 6 + 3 + 4 + 3 + 1);
  const VectorXd x = contact_point(grouped, 9);
  std::mt19937 rng(9);
  std::uniform_real_distribution<double> U(-1, 1);
  VectorXd lambda(grouped.num_constraints());
  for (Eigen::Index k = 0; k < lambda.size(); ++k) lambda[k] = U(rng);
  VectorXd hg, hs;
  grouped.hessian_values(x, 1.0, lambda, hg);
  single.hessian_values(x, 1.0, lambda, hs);
  REQUIRE(hg.size() == hs.size());
  // The same forward differences of the same gradients (rounding apart), except the v̇ pairs of
  // the pelvis, differenced along v̇ instead of along q: every entry to 1e-8 of the largest
  // plus 1e-6 of its own size.
  const double scale = hs.cwiseAbs().maxCoeff();
  int off = 0;
  Eigen::Index worst = -1;
  for (Eigen::Index k = 0; k < hs.size(); ++k)
    if (std::abs(hg[k] - hs[k]) > 1e-8 * scale + 1e-6 * std::abs(hs[k])) {
      ++off;
      if (worst < 0 || std::abs(hg[k] - hs[k]) > std::abs(hg[worst] - hs[worst])) worst = k;
    }
  if (worst >= 0) INFO("worst slot " << worst << ": grouped " << hg[worst] << ", one at a time " << hs[worst]);
  CHECK(off == 0);
  CHECK(scale > 0);
}

TEST_CASE("differenced Hessian: node gradients by the reverse sweep equal those from the full ID block", "[derivative]") {
  Fixture f(2);
  problem::TrackingOptions full;
  full.hessian_reverse_gradient = false;
  const auto effects = f.calibrated_effects();
  problem::TrackingProblem reverse(f.mb, &f.muscles, f.contact(true), effects, {f.trial});
  problem::TrackingProblem reference(f.mb, &f.muscles, f.contact(true), effects, {f.trial}, full);
  const VectorXd x = contact_point(reverse, 5);
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> U(-1, 1);
  VectorXd lambda(reverse.num_constraints());
  for (Eigen::Index k = 0; k < lambda.size(); ++k) lambda[k] = U(rng);
  VectorXd hr, hf;
  reverse.hessian_values(x, 1.0, lambda, hr);
  reference.hessian_values(x, 1.0, lambda, hf);
  REQUIRE(hr.size() == hf.size());
  // The same differences of the same gradient computed two ways: rounding of the gradients
  // (1e-16 relative) divided by the steps (1e-7).
  const double scale = hf.cwiseAbs().maxCoeff();
  CHECK(scale > 0);
  CHECK((hr - hf).cwiseAbs().maxCoeff() < 1e-6 * scale);
  // And the check of the whole NLP passes with it (the default).
  check_exact_derivatives(reverse, x, lambda);
}

TEST_CASE("tracking bounds: within the model's ranges and the coordinate limits given, the data always inside", "[unit]") {
  Fixture f(2);
  problem::TrackingProblem free(f.mb, &f.muscles, f.contact(false), {}, {f.trial});
  VectorXd xl0, xu0, gl, gu;
  free.bounds(xl0, xu0, gl, gu);
  const int k0 = free.layout().variable("q", "demo", 3, "knee_angle_r");
  // The data's knee range on the grid, from the default guess (q = data at every point).
  const VectorXd x = free.initial_guess();
  double mn = 1e9, mx = -1e9;
  for (int p = 0; p <= 6; ++p) {
    const double v = x[free.layout().variable("q", "demo", p, "knee_angle_r")];
    mn = std::min(mn, v), mx = std::max(mx, v);
  }
  const auto& cs = f.mb.spec().coordinates[static_cast<size_t>(f.mb.spec().find_coordinate("knee_angle_r"))];
  CHECK(xl0[k0] >= cs.range_min);
  CHECK(xu0[k0] <= cs.range_max);
  problem::TrackingOptions o;
  const double mid = 0.5 * (mn + mx);
  o.coordinate_limits["knee_angle_r"] = {mid - 0.01, mid + 0.01};  // narrower than the data
  o.coordinate_limits["hip_flexion_r"] = {-0.01, 0.01};
  problem::TrackingProblem lim(f.mb, &f.muscles, f.contact(false), {}, {f.trial}, o);
  VectorXd xl, xu;
  lim.bounds(xl, xu, gl, gu);
  CHECK(xl[k0] == Approx(mn));  // the data stay feasible
  CHECK(xu[k0] == Approx(mx));
  CHECK(xl[k0] > xl0[k0]);
  const int h = lim.layout().variable("q", "demo", 0, "ankle_angle_r");
  CHECK(xl[h] == xl0[h]);  // coordinates without limits are unchanged
}

TEST_CASE("static-optimization guess: the muscles' moments at the start closer to the data's, inside the bounds", "[unit]") {
  Fixture f(4);
  problem::TrackingOptions consistent, so;
  consistent.initial_guess = "consistent";
  so.initial_guess = "static-optimization";
  const problem::TrackingProblem pc(f.mb, &f.muscles, f.contact(false), {}, {f.trial}, consistent);
  const problem::TrackingProblem ps(f.mb, &f.muscles, f.contact(false), {}, {f.trial}, so);
  const VectorXd xc = pc.initial_guess(), xs = ps.initial_guess();
  VectorXd xl, xu, gl, gu;
  ps.bounds(xl, xu, gl, gu);
  CHECK(((xs - xl).minCoeff() >= -1e-12 && (xu - xs).minCoeff() >= -1e-12));
  std::vector<int> spanned;  // the coordinates the MTUs span (none of the pelvis's), once each
  for (const auto& path : f.muscles.paths)
    for (const auto& c : path.coordinates)
      if (c.rfind("pelvis_", 0) != 0) spanned.push_back(f.mb.spec().find_coordinate(c));
  std::sort(spanned.begin(), spanned.end());
  spanned.erase(std::unique(spanned.begin(), spanned.end()), spanned.end());
  REQUIRE(!spanned.empty());
  // The simulated moments at the start are the muscles' (reserves and torques start at zero).
  auto moment_error = [&](const problem::TrackingProblem& p, const VectorXd& x) {
    const auto s = p.solution(x, 0);
    double e = 0;
    for (int c : spanned) e += (s.joint_moments.col(c) - s.joint_moments_exp.col(c)).squaredNorm();
    return std::sqrt(e);
  };
  const double ec = moment_error(pc, xc), es = moment_error(ps, xs);
  INFO("consistent " << ec << " N m, static optimisation " << es << " N m");
  CHECK(es < ec);  // two small MTUs cannot make the demo's moments: the error only shrinks
  // At every mesh point the static optimisation's objective (eq. 115b) is below the consistent
  // guess's and no small step of one activation lowers it.
  const auto sc0 = pc.solution(xc, 0), ss0 = ps.solution(xs, 0);
  const int nm = static_cast<int>(f.muscles.names.size());
  for (Eigen::Index p = 0; p < ss0.time.size(); ++p) {  // the solution's rows are the mesh points
    const VectorXd q = ss0.q.row(p).transpose(), zero = VectorXd::Zero(f.mb.nq());
    const VectorXd F0 = muscle::calc_isometric_tendon_force(f.muscles, q, 0.0);
    const VectorXd F1 = muscle::calc_isometric_tendon_force(f.muscles, q, 1.0);
    const auto m = muscle::evaluate_muscles(f.muscles, q, zero, VectorXd::Constant(nm, 0.1), F0, VectorXd::Zero(nm));
    auto J = [&](const VectorXd& a) {
      double r = a.squaredNorm();
      for (int c : spanned) {
        const double d = m.dtau_dF.row(c).dot(F0 + a.cwiseProduct(F1 - F0)) - ss0.joint_moments_exp(p, c);
        r += 10.0 * d * d;
      }
      return r;
    };
    const VectorXd a_so = ss0.activation.row(p).transpose(), a_c = sc0.activation.row(p).transpose();
    CHECK(J(a_so) <= J(a_c) * (1 + 1e-12));
    for (int k = 0; k < nm; ++k)
      for (double step : {-1e-3, 1e-3}) {
        VectorXd a = a_so;
        a[k] = std::clamp(a[k] + step, so.activation_lower, so.activation_upper);
        CHECK(J(a) >= J(a_so) - 1e-9 * std::max(1.0, J(a_so)));
      }
  }
  // Only the muscle states differ; the kinematics and the GRF controls are the consistent guess's.
  const auto sc = pc.solution(xc, 0), ss = ps.solution(xs, 0);
  CHECK((sc.q - ss.q).norm() == 0.0);
  CHECK((sc.grf_force - ss.grf_force).norm() == 0.0);
  CHECK((sc.activation - ss.activation).norm() > 0.0);
}
