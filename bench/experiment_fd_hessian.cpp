// Experiment: does a (near-)exact Hessian of the Lagrangian make the torque-driven tracking
// problem converge where the limited-memory Hessian stalls? The Hessian here is a
// finite-difference stand-in (central differences of the analytic gradient and Jacobian,
// coloured by node so that 2·3·nq Jacobian evaluations give it all) — a stepping stone to
// measure the benefit, not the exact Hessian the tracking issue asks for.
//   build/bench/experiment_fd_hessian [stride] [max_iter]
#include <sys/stat.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <random>
#include <string>

#include "sprintsim/nlp/sparse_nlp.hpp"
#include "sprintsim/problem/torque_tracking.hpp"
#include "sprintsim/synth/demo_trial.hpp"
#include "sprintsim/preprocess/trial_builder.hpp"

using namespace sprintsim;

namespace {
class FdHessian : public nlp::SparseNlp {
public:
  FdHessian(const problem::TorqueTrackingProblem& p, int intervals, int nq) : p_(p), N_(intervals), n_(nq) {
    const auto& L = p.layout();
    const auto names = [&] {
      std::vector<std::string> v;
      for (int c = 0; c < nq; ++c) v.push_back(L.variable_name(L.variable_offset(0) + c).substr(2));
      return v;
    }();
    // Node groups: q and v at point 3i and a_i (3 nq variables); colour = local index.
    groups_.resize(static_cast<size_t>(N_));
    for (int i = 0; i < N_; ++i)
      for (int blk = 0; blk < 3; ++blk)
        for (int c = 0; c < n_; ++c) {
          const int off = L.variable_offset(blk);
          groups_[i].push_back(blk < 2 ? off + 3 * i * n_ + c : off + i * n_ + c);
        }
    const int nv = p.num_variables();
    std::vector<std::vector<bool>> seen(static_cast<size_t>(nv));
    auto add = [&](int r, int c) {
      if (r < c) std::swap(r, c);
      pat_.rows.push_back(r);
      pat_.cols.push_back(c);
    };
    std::vector<char> in_group(static_cast<size_t>(nv), 0);
    for (const auto& g : groups_)
      for (size_t a = 0; a < g.size(); ++a) {
        in_group[static_cast<size_t>(g[a])] = 1;
        for (size_t b = 0; b <= a; ++b) add(g[a], g[b]);
      }
    for (int k = 0; k < nv; ++k)
      if (!in_group[static_cast<size_t>(k)]) add(k, k);  // the objective's diagonal elsewhere
  }
  int num_variables() const override { return p_.num_variables(); }
  int num_constraints() const override { return p_.num_constraints(); }
  void bounds(Eigen::VectorXd& a, Eigen::VectorXd& b, Eigen::VectorXd& c, Eigen::VectorXd& d) const override { p_.bounds(a, b, c, d); }
  Eigen::VectorXd initial_guess() const override { return p_.initial_guess(); }
  double objective(const Eigen::VectorXd& x) const override { return p_.objective(x); }
  void gradient(const Eigen::VectorXd& x, Eigen::VectorXd& g) const override { p_.gradient(x, g); }
  void constraints(const Eigen::VectorXd& x, Eigen::VectorXd& g) const override { p_.constraints(x, g); }
  nlp::SparsityPattern jacobian_pattern() const override { return p_.jacobian_pattern(); }
  void jacobian_values(const Eigen::VectorXd& x, Eigen::VectorXd& v) const override { p_.jacobian_values(x, v); }
  bool has_hessian() const override { return true; }
  nlp::SparsityPattern hessian_pattern() const override { return pat_; }
  void hessian_values(const Eigen::VectorXd& x, double sigma, const Eigen::VectorXd& lambda, Eigen::VectorXd& out) const override {
    const auto jp = p_.jacobian_pattern();
    auto lag_grad = [&](const Eigen::VectorXd& xx) {
      Eigen::VectorXd g, jv;
      p_.gradient(xx, g);
      p_.jacobian_values(xx, jv);
      Eigen::VectorXd r = sigma * g;
      for (size_t k = 0; k < jp.size(); ++k) r[jp.cols[k]] += jv[static_cast<Eigen::Index>(k)] * lambda[jp.rows[k]];
      return r;
    };
    const int nv = p_.num_variables();
    Eigen::MatrixXd Hcols = Eigen::MatrixXd::Zero(nv, 3 * n_);  // column per colour
    std::vector<int> colour(static_cast<size_t>(nv), -1);
    for (const auto& g : groups_)
      for (size_t a = 0; a < g.size(); ++a) colour[static_cast<size_t>(g[a])] = static_cast<int>(a);
    for (int c = 0; c < 3 * n_; ++c) {
      Eigen::VectorXd xp = x, xm = x;
      const double h = 1e-5;
      for (const auto& g : groups_) {
        xp[g[static_cast<size_t>(c)]] += h;
        xm[g[static_cast<size_t>(c)]] -= h;
      }
      Hcols.col(c) = (lag_grad(xp) - lag_grad(xm)) / (2 * h);
    }
    // The objective's diagonal outside the groups: central differences one variable at a time is
    // exact for a quadratic objective; its second derivative is constant, take it from the gradient.
    out.resize(static_cast<Eigen::Index>(pat_.size()));
    for (size_t k = 0; k < pat_.size(); ++k) {
      const int r = pat_.rows[k], c = pat_.cols[k];
      if (colour[static_cast<size_t>(c)] >= 0) out[static_cast<Eigen::Index>(k)] = Hcols(r, colour[static_cast<size_t>(c)]);
      else {
        Eigen::VectorXd xp = x, gp, gm;
        xp[c] += 1.0;
        p_.gradient(xp, gp);
        p_.gradient(x, gm);
        out[static_cast<Eigen::Index>(k)] = sigma * (gp[c] - gm[c]);
      }
    }
  }

private:
  const problem::TorqueTrackingProblem& p_;
  int N_, n_;
  std::vector<std::vector<int>> groups_;
  nlp::SparsityPattern pat_;
};
}  // namespace

int main(int argc, char** argv) {
  const int stride = argc > 1 ? std::stoi(argv[1]) : 4;
  const int max_iter = argc > 2 ? std::stoi(argv[2]) : 500;
  model::Multibody mb(model::read_osim(std::string(SPRINTSIM_SOURCE_DIR) + "/data/models/sprintsim_demo.osim"));
  mkdir("experiment_fd_hessian", 0755);
  const auto files = synth::make_demo_trial(mb, "experiment_fd_hessian");
  const auto T = preprocess::make_trial(mb, files.truth_mot, files.grf_xml);
  problem::TrackingData d;
  std::vector<Eigen::Index> rows;
  for (Eigen::Index k = 0; k < T.time.size(); k += stride) rows.push_back(k);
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
  problem::TorqueTrackingProblem p(mb, d);
  FdHessian fd(p, static_cast<int>(n) - 1, mb.nq());
  for (const std::string mode : {"limited-memory", "finite-difference Hessian", "exact Hessian"}) {
    nlp::SolverOptions o;
    o.max_iterations = max_iter;
    o.hessian = mode == "limited-memory" ? "limited-memory" : "exact";
    const auto t0 = std::chrono::steady_clock::now();
    const auto r = mode == "finite-difference Hessian" ? nlp::solve(fd, o) : nlp::solve(p, o);
    const double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    std::printf("%-26s %-32s %4d iterations  J %.5g  max pelvis residual %.3g N  %.1f s\n", mode.c_str(), r.status.c_str(),
                r.iterations, r.objective, p.max_root_residual(r.x), s);
  }
  return 0;
}
