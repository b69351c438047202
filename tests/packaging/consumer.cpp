#include <cstdio>

#include "sprintsim/model/multibody.hpp"

int main(int argc, char** argv) {
  if (argc < 2) return 2;
  sprintsim::model::Multibody mb(sprintsim::model::read_osim(argv[1]));
  const auto tau = mb.calc_inverse_dynamics(mb.default_q(), Eigen::VectorXd::Zero(mb.nq()), Eigen::VectorXd::Zero(mb.nq()));
  std::printf("consumer: %d coordinates, static pelvis_ty force %.1f N\n", mb.nq(), tau[4]);
  return mb.nq() == 18 && tau[4] > 0 ? 0 : 1;
}
