#include "sprintsim/study/check_study.hpp"

#include <filesystem>
#include <random>

#include "run_checks.hpp"
#include "sprintsim/core/error.hpp"
#include "sprintsim/nlp/scaled_nlp.hpp"

namespace sprintsim::study {

namespace {

/// "jacobian(row,col)" / "hessian(i,j)" / "gradient[i]" → the layout's names of the indices.
std::string name_entry(const transcription::Layout& layout, const std::string& where) {
  const auto open = where.find_first_of("(["), comma = where.find(','), close = where.find_first_of(")]");
  if (open == std::string::npos || close == std::string::npos) return "";
  const int i = std::stoi(where.substr(open + 1));
  std::string name = where.rfind("jacobian", 0) == 0 ? layout.constraint_name(i) : layout.variable_name(i);
  if (comma != std::string::npos) name += " / " + layout.variable_name(std::stoi(where.substr(comma + 1)));
  return name;
}

}  // namespace

CheckResult check_study_derivatives(const Study& study, const CheckOptions& options) {
  if (options.directions < 1 || options.directions > 1000)
    throw InputError("check-derivatives: --directions " + std::to_string(options.directions) + ", expected 1 to 1000");
  CheckResult r;
  r.output = options.output.empty() ? study.output + "_check" : options.output;
  // The check writes IK results and the polynomials there: the run folder's rules hold.
  check_study_inputs(study);
  check_run_folder_inputs(study, r.output, "");
  std::error_code ec;
  std::filesystem::create_directories(r.output, ec);
  if (ec) throw InputError("check-derivatives: cannot create the folder " + r.output + ": " + ec.message());
  RunOptions ro;
  ro.progress = options.progress;
  const auto mode = study.trials.size() > 1 ? StudyMode::Calibrate : StudyMode::Track;
  const auto prepared = prepare_study(study, mode, ro, r.output);
  const auto& P = *prepared.problem;
  r.variables = P.num_variables();
  r.constraints = P.num_constraints();
  r.jacobian_entries = P.jacobian_pattern().size();
  r.hessian_entries = P.hessian_pattern().size();
  if (options.entries && r.variables > kMaxEntryCheckVariables)
    throw InputError("check-derivatives --entries: " + std::to_string(r.variables) +
                     " variables is too many for the dense check; use fewer intervals (--set trial.0.intervals=2)");
  const auto S = nlp::ScaledNlp::from_bounds(P, P.row_scale());
  const Eigen::VectorXd y = S.initial_guess();
  Eigen::VectorXd lambda(r.constraints);
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> U(-1, 1);
  for (Eigen::Index k = 0; k < lambda.size(); ++k) lambda[k] = U(rng);
  r.violations = analysis::constraint_violations(P, S, y);
  r.entries = options.entries;
  if (options.entries) {
    const auto c = nlp::check_derivatives(S, y, 1.0, lambda);
    r.gradient_error = c.gradient_error, r.jacobian_error = c.jacobian_error, r.hessian_error = c.hessian_error;
    r.structure_violations = c.structure_violations;
    r.worst = c.worst;
    r.worst_name = name_entry(P.layout(), c.worst);
  } else {
    r.directions = options.directions;
    const auto c = nlp::check_derivatives_directional(S, y, 1.0, lambda, options.directions);
    r.gradient_error = c.gradient_error, r.jacobian_error = c.jacobian_error, r.hessian_error = c.hessian_error;
    if (c.worst_jacobian_row >= 0) r.worst_jacobian_row = P.layout().constraint_name(c.worst_jacobian_row);
    if (c.worst_hessian_row >= 0) r.worst_hessian_row = P.layout().variable_name(c.worst_hessian_row);
  }
  r.passed = r.gradient_error <= kFirstDerivativeTolerance && r.jacobian_error <= kFirstDerivativeTolerance &&
             r.hessian_error <= kHessianTolerance && r.structure_violations == 0;
  return r;
}

}  // namespace sprintsim::study
