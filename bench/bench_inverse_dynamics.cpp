// Time per call of inverse dynamics and of its full derivative block for a
// model (default: the 37-DOF JA1 model in ../shared/data), against a
// central-difference Jacobian in the same run, and its Hessian against the
// hyper-dual reference. Ratios are what to read: the
// machine is shared and noisy.
//   build/bench/bench_inverse_dynamics [MODEL.osim] [repeats]
#include "bench_util.hpp"
#include <cstdio>
#include <random>
#include <string>

#include "sprintsim/model/multibody.hpp"
#include "sprintsim/model/simbody_system.hpp"

using namespace sprintsim;
using Eigen::VectorXd;

using bench::time_us;

int main(int argc, char** argv) {
  const std::string path = argc > 1 ? argv[1] : std::string(SPRINTSIM_BENCH_DEFAULT_MODEL);
  const int repeats = argc > 2 ? std::stoi(argv[2]) : 200;
  const auto spec = model::read_osim(path);
  model::Multibody mb(spec);
  model::SimbodySystem sb(spec);
  const int n = mb.nq();
  std::mt19937 rng(1);
  std::uniform_real_distribution<double> U(-1, 1);
  VectorXd q = mb.default_q(), v(n), a(n);
  for (int i = 0; i < n; ++i) {
    q[i] += 0.3 * U(rng);
    v[i] = U(rng);
    a[i] = 10 * U(rng);
  }
  const int foot = std::max(0, spec.find_body("calcn_r"));
  const std::vector<model::ExternalLoad> L{{foot, {0.2, 0, 0.1}, {300, 2000, 20}, {0, 2, 0}}};
  volatile double sink = 0;
  const double t_id = time_us([&] { sink = sink + mb.calc_inverse_dynamics(q, v, a, L)[0]; }, repeats);
  const double t_id_simbody = time_us([&] { sink = sink + sb.calc_inverse_dynamics(q, v, a, L)[0]; }, repeats);
  sink = sink + mb.calc_inverse_dynamics_derivatives(q, v, a, L).dtau_dq(0, 0);  // the thread's tape allocated once
  const double t_deriv = time_us([&] { sink = sink + mb.calc_inverse_dynamics_derivatives(q, v, a, L).dtau_dq(0, 0); },
                                 std::max(1, repeats / 10), 5);
  const double t_mass = time_us([&] { sink = sink + mb.calc_mass_matrix(q)(0, 0); }, std::max(1, repeats / 10));
  const Eigen::VectorXd wts = Eigen::VectorXd::LinSpaced(n, -1.0, 1.0);
  const double t_grad = time_us([&] { sink = sink + mb.calc_inverse_dynamics_gradient(q, v, a, wts, L).dtau_dq(0, 0); },
                                repeats);
  sink = sink + mb.calc_inverse_dynamics_hessian(q, v, a, wts, L)(0, 0);  // the thread's tape allocated once
  const double t_hess = time_us([&] { sink = sink + mb.calc_inverse_dynamics_hessian(q, v, a, wts, L)(0, 0); },
                                std::max(1, repeats / 10), 5);
  const double t_hess_ref = time_us(
      [&] { sink = sink + mb.calc_inverse_dynamics_hessian_reference(q, v, a, wts, L)(0, 0); },
      std::max(1, repeats / 50));
  const Eigen::MatrixXd H = mb.calc_inverse_dynamics_hessian(q, v, a, wts, L);
  const Eigen::MatrixXd H_ref = mb.calc_inverse_dynamics_hessian_reference(q, v, a, wts, L);
  const double hess_error = (H - H_ref).cwiseAbs().maxCoeff() / H_ref.cwiseAbs().maxCoeff();
  // Central differences of Simbody's ID over q, v and a (3n columns, 2 calls each).
  const auto fd = [&] {
    const double h = 6e-6;
    for (int blk = 0; blk < 3; ++blk)
      for (int i = 0; i < n; ++i) {
        VectorXd qp = q, vp = v, ap = a, qm = q, vm = v, am = a;
        VectorXd& xp = blk == 0 ? qp : (blk == 1 ? vp : ap);
        VectorXd& xm = blk == 0 ? qm : (blk == 1 ? vm : am);
        xp[i] += h;
        xm[i] -= h;
        sink = sink + (sb.calc_inverse_dynamics(qp, vp, ap, L)[0] - sb.calc_inverse_dynamics(qm, vm, am, L)[0]) / (2 * h);
      }
  };
  const double t_fd = time_us(fd, std::max(1, repeats / 50));
  std::printf("model %s: %d coordinates, %d bodies\n", path.c_str(), n, mb.num_bodies());
  std::printf("%-52s %10.1f us\n", "ID (sprintsim recursive pass)", t_id);
  std::printf("%-52s %10.1f us\n", "ID (Simbody, set state + realize + residual)", t_id_simbody);
  std::printf("%-52s %10.1f us\n", "mass matrix (sprintsim)", t_mass);
  std::printf("%-52s %10.1f us\n", "full derivative block dtau/d(q,v,a,loads) (sprintsim)", t_deriv);
  std::printf("%-52s %10.1f us\n", "gradient of w'tau over (q,v,a,loads) (reverse mode)", t_grad);
  std::printf("ratio full derivative block / reverse gradient: %.1f\n", t_deriv / t_grad);
  std::printf("%-52s %10.1f us\n", "central differences of Simbody ID over (q,v,a)", t_fd);
  std::printf("%-52s %10.1f us\n", "Hessian of w'tau over (q,v,a) (second-order adjoints)", t_hess);
  std::printf("%-52s %10.1f us\n", "Hessian of w'tau over (q,v,a) (hyper-dual reference)", t_hess_ref);
  std::printf("ratio hyper-dual / second-order adjoint Hessian: %.1f (max relative difference %.1e)\n",
              t_hess_ref / t_hess, hess_error);
  std::printf("ratio central differences / exact derivative block: %.1f\n", t_fd / t_deriv);
  return sink == 12345.0;
}
