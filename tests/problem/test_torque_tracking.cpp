#include <catch2/catch.hpp>

#include <sys/stat.h>

#include <cmath>
#include <random>

#include "sprintsim/nlp/sparse_nlp.hpp"
#include "sprintsim/problem/torque_tracking.hpp"
#include "sprintsim/synth/demo_trial.hpp"
#include "sprintsim/preprocess/trial_builder.hpp"
#include "support/support.hpp"

using namespace sprintsim;

namespace {
// Tracking data from the demo trial: every `stride`-th motion-capture sample of the window.
problem::TrackingData demo_data(const model::Multibody& mb, int stride, int max_points) {
  mkdir("demo_tracking", 0755);
  const auto files = synth::make_demo_trial(mb, "demo_tracking");
  const auto T = preprocess::make_trial(mb, files.truth_mot, files.grf_xml);
  problem::TrackingData d;
  std::vector<Eigen::Index> rows;
  for (Eigen::Index k = 0; k < T.time.size() && static_cast<int>(rows.size()) < max_points; k += stride) rows.push_back(k);
  const auto n = static_cast<Eigen::Index>(rows.size());
  d.time.resize(n);
  d.q.resize(n, mb.nq());
  d.v.resize(n, mb.nq());
  d.a.resize(n, mb.nq());
  for (Eigen::Index k = 0; k < n; ++k) {
    d.time[k] = T.time[rows[k]];
    d.q.row(k) = T.q.row(rows[k]);
    d.v.row(k) = T.v.row(rows[k]);
    d.a.row(k) = T.a.row(rows[k]);
    std::vector<model::ExternalLoad> L;
    for (const auto& g : T.grf)
      L.push_back({mb.spec().find_body(g.body), g.cop.row(rows[k]).transpose(), g.force.row(rows[k]).transpose(),
                   g.moment.row(rows[k]).transpose()});
    d.loads.push_back(L);
  }
  return d;
}
}  // namespace

TEST_CASE("torque-driven tracking: the whole NLP's derivatives and structure", "[derivative]") {
  model::Multibody mb(model::read_osim(test::source_path("data/models/sprintsim_demo.osim")));
  problem::TorqueTrackingProblem p(mb, demo_data(mb, 4, 4));
  const Eigen::VectorXd x = p.initial_guess();
  const Eigen::VectorXd lambda = Eigen::VectorXd::LinSpaced(p.num_constraints(), -1, 1);
  const auto r = nlp::check_derivatives(p, x, 1.0, lambda);
  INFO(r.worst);
  CHECK(r.gradient_error < 1e-6);
  CHECK(r.jacobian_error < 1e-6);
  CHECK(r.structure_violations == 0);
  CHECK(p.layout().variable_name(p.layout().variable("tau", "trial0", 2, "knee_angle_r")) == "tau[knee_angle_r]@trial0.node2");
}

namespace {
// Makes the data dynamically consistent: the pelvis residual of the known motion is supplied
// as a wrench on the pelvis (applied at the ground origin), so the unperturbed motion satisfies
// every constraint with zero residual.
void make_consistent(const model::Multibody& mb, problem::TrackingData& d) {
  const int pelvis = mb.spec().find_body("pelvis");
  const auto& root = mb.spec().joints.front().coordinates;
  // The transcription holds v̇ constant over each mesh interval: use the interval-mean acceleration.
  for (Eigen::Index k = 0; k + 1 < d.time.size(); ++k)
    d.a.row(k) = (d.v.row(k + 1) - d.v.row(k)) / (d.time[k + 1] - d.time[k]);
  for (Eigen::Index k = 0; k < d.time.size(); ++k) {
    const Eigen::VectorXd q = d.q.row(k).transpose(), v = d.v.row(k).transpose(), a = d.a.row(k).transpose();
    const Eigen::VectorXd tau = mb.calc_inverse_dynamics(q, v, a);
    const auto X = mb.calc_body_poses(q)[pelvis];
    const Eigen::Vector3d origin_in_pelvis = X.R.transpose() * (-X.p);
    const Eigen::MatrixXd Jv = mb.calc_station_jacobian(q, pelvis, origin_in_pelvis), Jw = mb.calc_angular_jacobian(q, pelvis);
    Eigen::Matrix<double, 6, 6> S;
    Eigen::Matrix<double, 6, 1> t;
    for (int c = 0; c < 6; ++c) {
      S.col(c) << Jw.col(root[c]), Jv.col(root[c]);
      t[c] = tau[root[c]];
    }
    const Eigen::Matrix<double, 6, 1> W = S.transpose().fullPivLu().solve(t);  // [M; F] about the origin
    d.loads[static_cast<size_t>(k)] = {{pelvis, Eigen::Vector3d::Zero(), W.tail<3>(), W.head<3>()}};
  }
}
}  // namespace

TEST_CASE("torque-driven tracking: dynamically consistent data are reproduced", "[unit][slow]") {
  model::Multibody mb(model::read_osim(test::source_path("data/models/sprintsim_demo.osim")));
  auto data = demo_data(mb, 4, 100);
  make_consistent(mb, data);
  const double weight = mb.spec().total_mass() * 9.80665;
  nlp::SolverOptions o;
  o.hessian = "limited-memory";
  o.max_iterations = 500;
  {
    problem::TorqueTrackingProblem p(mb, data);
    CHECK(p.max_root_residual(p.initial_guess()) < 1e-6 * weight);  // consistent by construction
    const auto r = nlp::solve(p, o);
    INFO(r.status << " after " << r.iterations << " iterations");
    CHECK(r.converged);
    CHECK((p.mesh_q(r.x) - data.q).cwiseAbs().maxCoeff() < 5e-3);
  }
  // Measurement errors as soft-tissue artefacts are: slow, here 1° (5 mm on translations) sines with
  // a seeded phase per coordinate. With the exact Hessian the perturbed data are made consistent.
  auto noisy = data;
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> U(0, 2 * M_PI);
  const double T = data.time[data.time.size() - 1] - data.time[0];
  for (int c = 0; c < mb.nq(); ++c) {
    const double amp = mb.spec().coordinates[c].motion == model::MotionType::Translational ? 0.005 : M_PI / 180.0;
    const double phase = U(rng);
    for (Eigen::Index k = 0; k < noisy.q.rows(); ++k)
      noisy.q(k, c) += amp * std::sin(2 * M_PI * (data.time[k] - data.time[0]) / T + phase);
  }
  problem::TorqueTrackingProblem p(mb, noisy);
  nlp::SolverOptions exact;
  exact.max_iterations = 200;
  const auto r = nlp::solve(p, exact);
  INFO(r.status << " after " << r.iterations << " iterations, J = " << r.objective);
  REQUIRE(r.converged);
  CHECK(p.max_root_residual(r.x) < 1e-3 * weight);
  const Eigen::MatrixXd q = p.mesh_q(r.x);
  for (int c = 0; c < mb.nq(); ++c) {
    // Within the perturbation of the truth (RMS of a 1° sine is 0.7°).
    const double tol = mb.spec().coordinates[c].motion == model::MotionType::Translational ? 0.01 : 2.0 * M_PI / 180.0;
    const double rms = std::sqrt((q.col(c) - data.q.col(c)).squaredNorm() / static_cast<double>(q.rows()));
    INFO(mb.spec().coordinates[c].name);
    CHECK(rms < tol);
  }
}

TEST_CASE("torque-driven tracking of the raw demo trial: exact Hessian converges, limited memory does not", "[unit][slow]") {
  model::Multibody mb(model::read_osim(test::source_path("data/models/sprintsim_demo.osim")));
  problem::TorqueTrackingProblem p(mb, demo_data(mb, 4, 100));
  const double weight = mb.spec().total_mass() * 9.80665;
  const double residual0 = p.max_root_residual(p.initial_guess());
  nlp::SolverOptions o;
  o.max_iterations = 100;
  const auto r = nlp::solve(p, o);
  INFO(r.status << " after " << r.iterations << " iterations, J = " << r.objective);
  REQUIRE(r.converged);
  CHECK(r.iterations < 60);
  CHECK(residual0 > 0.05 * weight);                // the demo data are not dynamically consistent…
  CHECK(p.max_root_residual(r.x) < 1e-4 * weight);  // …the simulation is
  o.hessian = "limited-memory";
  CHECK_FALSE(nlp::solve(p, o).converged);          // the measured reason for the exact Hessian
}
