#pragma once
/// Where a solver's point is infeasible or held: the largest scaled violation per constraint
/// group and the variables on a bound, named by the problem's layout.
#include <Eigen/Core>

#include <string>
#include <vector>

#include "sprintsim/nlp/sparse_nlp.hpp"
#include "sprintsim/problem/tracking_problem.hpp"

namespace sprintsim::analysis {

/// The largest violation of each constraint group (the layout's name up to '[') of `nlp`, a
/// scaled view of `problem`, at its point y — the quantity Ipopt's inf_pr is the maximum of —
/// and the row where it sits (docs/theory.md eq. 112). Groups in name order.
struct GroupViolation {
  std::string group;
  double violation = 0;
  std::string at;  ///< the row's full name
};
std::vector<GroupViolation> constraint_violations(const problem::TrackingProblem& problem, const nlp::SparseNlp& nlp,
                                                  const Eigen::VectorXd& y);

/// The variables of `nlp` (a scaled view of `problem`, y in [-1, 1]) that sit on a bound at y:
/// within `tolerance` of ±1, i.e. of the bound, in units of the variable's half-range. One entry
/// per series (the layout's name up to ".node": one variable over the mesh) and side, with the
/// nodes it is on that bound at. Fixed variables (lower = upper bound) are left out. An active
/// bound on q, v or v̇ holds the solution off the data wherever it sits (docs/theory.md eq. 108).
struct ActiveBound {
  std::string series;  ///< e.g. "q[hip_flexion_l]@sprint_stance1"
  bool upper = false;
  std::vector<int> nodes;  ///< mesh nodes (or collocation points) on the bound; empty for a parameter
};
std::vector<ActiveBound> active_bounds(const problem::TrackingProblem& problem, const nlp::SparseNlp& nlp,
                                       const Eigen::VectorXd& y, double tolerance = 1e-4);

}  // namespace sprintsim::analysis
