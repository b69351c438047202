// All MTUs of a model at one collocation node: polynomial paths (value, first
// and second derivatives), the Hill-equilibrium residual (first and second
// derivatives) and the muscle moments with their derivatives.
//   build/bench/bench_muscles [MODEL.osim] [repeats] [strength_scale]
// Each time is the median over 21 batches of the mean over `repeats` calls.
#include "bench_util.hpp"
#include <cstdio>
#include <random>
#include <string>
#include <vector>

#include "sprintsim/muscle/muscle_set.hpp"
#include "sprintsim/preprocess/muscle_polynomials.hpp"

using namespace sprintsim;

using bench::time_us;

int main(int argc, char** argv) {
  const std::string path = argc > 1 ? argv[1] : std::string(SPRINTSIM_BENCH_DEFAULT_MODEL);
  const int repeats = argc > 2 ? std::stoi(argv[2]) : 200;
  constexpr int batches = 21;  // each timing: the median of 21 means of `repeats` calls
  const double scale = argc > 3 ? std::stod(argv[3]) : 2.0 / 3.0;  // JA1 forces are 3× generic; the paper uses 2×
  const auto spec = model::read_osim(path);
  model::Multibody mb(spec);
  const auto fit = preprocess::fit_muscle_polynomials(mb);
  const auto set = preprocess::make_muscle_set(spec, fit.polynomials, scale);
  const auto nm = static_cast<Eigen::Index>(set.names.size());
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> U(-0.3, 0.3), P(0.1, 0.9);
  Eigen::VectorXd q = Eigen::VectorXd::Zero(mb.nq()), v(mb.nq()), a(nm), F(nm), dF(nm);
  for (int i = 0; i < mb.nq(); ++i) {
    q[i] = U(rng);
    v[i] = 5 * U(rng);
  }
  for (Eigen::Index i = 0; i < nm; ++i) {
    a[i] = P(rng);
    F[i] = P(rng);
    dF[i] = 10 * U(rng);
  }
  volatile double sink = 0;
  const double t_all = time_us([&] { sink = sink + muscle::evaluate_muscles(set, q, v, a, F, dF).tau[0]; }, repeats, batches);
  // Polynomials: the kernels the evaluation uses, and the term-by-term form as the baseline.
  muscle::PathGeometry g;
  const double t_poly = time_us(
      [&] {
        muscle::calc_path_geometry(set, q, g, true);
        sink = sink + g.length[0] + g.hessian[0];
      },
      repeats, batches);
  const double t_poly_ref = time_us(
      [&] {
        for (const auto& p : set.paths) {
          Eigen::VectorXd xl(static_cast<Eigen::Index>(p.coordinate_index.size()));
          for (size_t j = 0; j < p.coordinate_index.size(); ++j) xl[static_cast<Eigen::Index>(j)] = q[p.coordinate_index[j]];
          sink = sink + muscle::calc_polynomial(p, xl, true).length;
        }
      },
      repeats, batches);
  // All MTUs' equilibrium residuals by one of the two implementations, with or without Hessian.
  const auto time_equilibrium = [&](auto equilibrium, bool hessian) {
    return time_us(
        [&] {
          for (Eigen::Index i = 0; i < nm; ++i)
            sink = sink + equilibrium(set.parameters[i], a[i], F[i], dF[i], 0.3, 0.1, hessian).residual;
        },
        repeats, batches);
  };
  // The batch form the evaluation uses (four MTUs at a time on AVX2 + FMA CPUs).
  Eigen::VectorXd lengths = Eigen::VectorXd::Constant(nm, 0.3), speeds = Eigen::VectorXd::Constant(nm, 0.1);
  std::vector<double> eqs(static_cast<size_t>(nm) * muscle::kEquilibriumValues);
  const auto time_batch = [&](bool hessian) {
    return time_us(
        [&] {
          muscle::calc_equilibria(set.equilibria, a.data(), F.data(), dF.data(), lengths.data(), speeds.data(), hessian,
                                  eqs.data());
          sink = sink + eqs[0];
        },
        repeats, batches);
  };
  const double t_eq1 = time_batch(false), t_eq2 = time_batch(true);
  const double t_one2 = time_equilibrium(muscle::calc_equilibrium, true);
  const double t_ref1 = time_equilibrium(muscle::calc_equilibrium_reference, false);
  const double t_ref2 = time_equilibrium(muscle::calc_equilibrium_reference, true);
  int terms = 0;
  for (const auto& p : set.paths) {
    terms += static_cast<int>(p.coefficients.size());
    for (const auto& piece : p.pieces) terms += static_cast<int>(piece.coefficients.size());
    for (const auto& seg : p.segment) terms += static_cast<int>(seg.coefficients.size());
  }
  std::printf("model %s: %ld MTUs, %d polynomial terms in all\n", path.c_str(), static_cast<long>(nm), terms);
  std::printf("%-62s %9.1f us\n", "polynomials: value, gradient, Hessian (all MTUs)", t_poly);
  std::printf("%-62s %9.1f us\n", "  baseline: term by term (calc_polynomial)", t_poly_ref);
  std::printf("%-62s %9.1f us\n", "equilibrium residual + gradient (all MTUs)", t_eq1);
  std::printf("%-62s %9.1f us\n", "equilibrium residual + gradient + Hessian (all MTUs)", t_eq2);
  std::printf("%-62s %9.1f us\n", "  one MTU at a time (calc_equilibrium), + Hessian", t_one2);
  std::printf("%-62s %9.1f us\n", "  baseline: all-input dual numbers, residual + gradient", t_ref1);
  std::printf("%-62s %9.1f us\n", "  baseline: all-input nested dual numbers, + Hessian", t_ref2);
  // The node's whole second-order muscle work: kernels with Hessians, equilibrium with Hessian.
  const double t_node = time_us(
      [&] {
        muscle::calc_path_geometry(set, q, g, true);
        for (size_t m = 0; m < set.paths.size(); ++m) {
          const auto& idx = set.paths[m].coordinate_index;
          double speed = 0;
          for (size_t j = 0; j < idx.size(); ++j) speed += g.dlength(m)[j] * v[idx[j]];
          speeds[static_cast<Eigen::Index>(m)] = speed;
        }
        muscle::calc_equilibria(set.equilibria, a.data(), F.data(), dF.data(), g.length.data(), speeds.data(), true,
                                eqs.data());
        sink = sink + eqs[0];
      },
      repeats, batches);
  std::printf("%-62s %9.1f us\n", "one node: evaluate_muscles (residuals, moments, 1st derivatives)", t_all);
  std::printf("per-node total with second derivatives (poly Hessian + eq Hessian): %.1f us (target 20 us)\n", t_node);
  std::printf("  baseline (term-by-term polynomials + all-input nested duals): %.1f us; speed-up %.1fx\n",
              t_poly_ref + t_ref2, (t_poly_ref + t_ref2) / t_node);
  std::printf("speed-ups over the baselines: polynomials %.1fx, equilibrium Hessian %.1fx, gradient %.1fx\n",
              t_poly_ref / t_poly, t_ref2 / t_eq2, t_ref1 / t_eq1);
  return sink == 12345.0;
}
