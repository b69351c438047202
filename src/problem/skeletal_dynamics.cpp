#include "sprintsim/problem/skeletal_dynamics.hpp"

#include <string>

#include "sprintsim/core/error.hpp"

namespace sprintsim::problem {

SkeletalResidual calc_skeletal_residual(const SkeletalModel& m, const NodeVariables& x) {
  if (!m.model) throw std::logic_error("SkeletalModel without a model");
  const auto& mb = *m.model;
  const int n = mb.nq();
  const auto nm = m.muscles ? static_cast<Eigen::Index>(m.muscles->names.size()) : 0;
  const auto na = static_cast<Eigen::Index>(m.actuated.size());
  // Contact points (and their partials) from the contact model; forces from u_GRF.
  effects::EffectOutput contact;
  std::vector<model::ExternalLoad> loads;
  Eigen::Index np_contact = 0;
  if (m.contact) {
    contact = m.contact->calc(mb, x.q, x.v);
    np_contact = static_cast<Eigen::Index>(m.contact->parameters().size());
    if (x.u_grf.size() != 3 * static_cast<Eigen::Index>(contact.loads.size()))
      throw InputError("u_GRF has " + std::to_string(x.u_grf.size()) + " entries, expected 3 per contact sphere (" +
                       std::to_string(3 * contact.loads.size()) + ")");
    for (size_t i = 0; i < contact.loads.size(); ++i)
      loads.push_back({contact.loads[i].body, contact.loads[i].point, x.u_grf.segment<3>(3 * static_cast<Eigen::Index>(i)),
                       Eigen::Vector3d::Zero()});
  }
  const auto id = mb.calc_inverse_dynamics_derivatives(x.q, x.v, x.a, loads);
  SkeletalResidual r;
  r.value = id.tau;
  r.d_q = id.dtau_dq;
  r.d_v = id.dtau_dv;
  r.d_a = id.dtau_da;
  r.d_ugrf = Eigen::MatrixXd::Zero(n, 3 * static_cast<Eigen::Index>(loads.size()));
  r.d_contact_parameters = Eigen::MatrixXd::Zero(n, np_contact);
  for (size_t i = 0; i < loads.size(); ++i) {
    const auto ii = static_cast<Eigen::Index>(i);
    r.d_ugrf.middleCols<3>(3 * ii) = id.dtau_dloads.middleCols<3>(6 * ii);
    // The points move with q, q̇ and the sphere parameters (eq. 95).
    const Eigen::MatrixXd dP = id.dtau_dpoints.middleCols<3>(3 * ii);
    r.d_q += dP * contact.loads[i].dpoint_dq;
    r.d_v += dP * contact.loads[i].dpoint_dv;
    r.d_contact_parameters += dP * contact.loads[i].dpoint_dp;
  }
  r.d_F = Eigen::MatrixXd::Zero(n, nm);
  if (m.muscles) {
    const Eigen::VectorXd zeros = Eigen::VectorXd::Zero(nm);
    const auto e = muscle::evaluate_muscles(*m.muscles, x.q, x.v, zeros.array() + 0.5, x.F, zeros);
    r.value -= e.tau;
    r.d_q -= e.dtau_dq;
    r.d_F = -e.dtau_dF;
  }
  r.d_actuators = Eigen::MatrixXd::Zero(n, na);
  if (x.actuators.size() != na)
    throw InputError("actuator controls: " + std::to_string(x.actuators.size()) + " values, expected " + std::to_string(na));
  for (Eigen::Index k = 0; k < na; ++k) {
    r.value[m.actuated[static_cast<size_t>(k)]] -= x.actuators[k];
    r.d_actuators(m.actuated[static_cast<size_t>(k)], k) = -1.0;
  }
  r.d_spring_parameters = Eigen::MatrixXd::Zero(n, m.spring ? 1 : 0);
  if (m.spring) {
    const auto s = m.spring->calc(mb, x.q, x.v);
    r.value -= s.tau;
    r.d_q -= s.dtau_dq;
    r.d_spring_parameters = -s.dtau_dp;
  }
  return r;
}

}  // namespace sprintsim::problem
