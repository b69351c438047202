#pragma once
/// The whole-NLP derivative check of a study (`track_sprint check-derivatives`): the study's
/// tracking problem as a run builds it, seen through the scaling the solver sees
/// (nlp/scaled_nlp.hpp), with its gradient, constraint Jacobian and Lagrangian Hessian compared at
/// the initial guess with central differences (nlp::check_derivatives, entry by entry, or
/// nlp::check_derivatives_directional), the constraint multipliers seeded uniform in [−1, 1].
#include <cstddef>
#include <ostream>
#include <string>
#include <vector>

#include "sprintsim/analysis/solver_diagnostics.hpp"
#include "sprintsim/study/study.hpp"

namespace sprintsim::study {

/// `passed` needs the relative gradient and Jacobian errors at most kFirstDerivativeTolerance and
/// the Hessian's at most kHessianTolerance (second derivatives difference a difference).
constexpr double kFirstDerivativeTolerance = 1e-5, kHessianTolerance = 1e-3;
/// The entry-by-entry check forms dense Jacobians: more variables than this is an InputError.
constexpr int kMaxEntryCheckVariables = 20000;

struct CheckOptions {
  std::string output;      ///< IK results and fitted polynomials; "" : the study's output + "_check"
  bool entries = false;    ///< entry by entry (small meshes), else along random directions
  int directions = 3;      ///< number of random directions, ≥ 1
  std::ostream* progress = nullptr;  ///< the study's preparation messages
};

struct CheckResult {
  std::string output;  ///< the folder used
  int variables = 0, constraints = 0;
  std::size_t jacobian_entries = 0, hessian_entries = 0;
  /// At the initial guess: the largest scaled violation per constraint group.
  std::vector<analysis::GroupViolation> violations;
  bool entries = false;
  int directions = 0;
  double gradient_error = 0, jacobian_error = 0, hessian_error = 0;  ///< relative, as nlp:: defines them
  int structure_violations = 0;  ///< entries: non-zero differences outside the declared patterns
  /// entries: where the largest error sits ("jacobian(row,col)", "hessian(i,j)", "gradient[i]")
  /// and its row's and column's names from the layout ("constraint / variable").
  std::string worst, worst_name;
  /// directions: the layout's names of the rows with the largest Jacobian and Hessian errors, "-" if none.
  std::string worst_jacobian_row = "-", worst_hessian_row = "-";
  bool passed = false;  ///< within the tolerances above and, entry by entry, no entry outside the patterns
};

/// Builds the study's problem (Calibrate mode for several trials, else Track) and checks it.
/// Throws InputError for an uncreatable output folder or, entry by entry, too many variables.
CheckResult check_study_derivatives(const Study& study, const CheckOptions& options);

}  // namespace sprintsim::study
