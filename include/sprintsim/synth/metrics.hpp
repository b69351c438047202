#pragma once
/// Metrics of a synthetic trial's truth as a lab's force plate sees them: contacts are runs of
/// vertical-force samples at or above the event threshold (docs/synthetic.md §3).
#include <Eigen/Core>

namespace sprintsim::synth {

/// Contacts in a vertical force record: runs of samples at or above threshold. first and last
/// are the samples of the first run (−1 when there is none).
struct Contacts {
  int count = 0;
  Eigen::Index first = -1, last = -1;
};
Contacts find_contacts(const Eigen::Ref<const Eigen::VectorXd>& fy, double threshold);

}  // namespace sprintsim::synth
