#include "sprintsim/effects/builtin.hpp"

#include "sprintsim/contact/smooth_contact.hpp"
#include "sprintsim/core/error.hpp"
#include "sprintsim/core/text.hpp"
#include "sprintsim/model/station_kinematics.hpp"

namespace sprintsim::effects {

namespace {
Eigen::Matrix3d skew(const Eigen::Vector3d& w) {
  Eigen::Matrix3d S;
  S << 0, -w.z(), w.y(), w.z(), 0, -w.x(), -w.y(), w.x(), 0;
  return S;
}
int require_body(const model::ModelSpec& m, const std::string& body, const std::string& who) {
  const int b = m.find_body(body);
  if (b < 0) {
    std::vector<std::string> names;
    for (const auto& bb : m.bodies) names.push_back(bb.name);
    const std::string hint = text::nearest(body, names);
    throw InputError(who + " is on body '" + body + "', which model " + m.file + " does not have" +
                     (hint.empty() ? std::string() : " (did you mean '" + hint + "'?)"));
  }
  return b;
}
AppliedLoad sized_load(int nq, int np) {
  AppliedLoad L;
  for (auto* M : {&L.dforce_dq, &L.dforce_dv, &L.dpoint_dq, &L.dpoint_dv}) M->setZero(3, nq);
  L.dforce_dp.setZero(3, np);
  L.dpoint_dp.setZero(3, np);
  return L;
}
}  // namespace

// ---- foot contact ------------------------------------------------------------

FootContact::FootContact(const model::ModelSpec& model, contact::FootLayout layout) : layout_(std::move(layout)) {
  contact::check_foot_layout(layout_);
  static const char* axis[3] = {"_x", "_y", "_z"};
  for (const auto& s : layout_.spheres) {
    bodies_.push_back(require_body(model, s.body, (layout_.file.empty() ? "" : layout_.file + ": ") +
                                                      std::string("contact sphere '") + s.name + "'"));
    for (int k = 0; k < 3; ++k)
      parameters_.push_back({s.name + axis[k], "m", s.location[k], s.lower[k], s.upper[k], false});
  }
  parameters_.push_back({"stiffness", "N/m^2", layout_.stiffness.value, layout_.stiffness.lower, layout_.stiffness.upper, false});
  parameters_.push_back(
      {"dissipation", "s/m", layout_.dissipation.value, layout_.dissipation.lower, layout_.dissipation.upper, false});
}

contact::FootLayout FootContact::layout() const {
  contact::FootLayout L = layout_;
  for (size_t i = 0; i < L.spheres.size(); ++i)
    for (int k = 0; k < 3; ++k) L.spheres[i].location[k] = parameters_[3 * i + k].value;
  L.stiffness.value = parameters_[3 * L.spheres.size()].value;
  L.dissipation.value = parameters_[3 * L.spheres.size() + 1].value;
  return L;
}

EffectOutput FootContact::calc(const model::Multibody& model, const Eigen::VectorXd& q, const Eigen::VectorXd& v) const {
  const int nq = model.nq(), np = static_cast<int>(parameters_.size());
  EffectOutput out = empty_output(nq);
  if (!enabled_) return out;
  const int ns = static_cast<int>(layout_.spheres.size());
  const double k = parameters_[3 * ns].value, c = parameters_[3 * ns + 1].value;
  std::vector<Eigen::Vector3d> stations;
  for (int i = 0; i < ns; ++i)
    stations.emplace_back(parameters_[3 * i].value, parameters_[3 * i + 1].value, parameters_[3 * i + 2].value);
  const auto kinematics = model::calc_stations_kinematics(model, q, v, bodies_, stations);  // one set of passes
  for (int i = 0; i < ns; ++i) {
    const auto& sk = kinematics[static_cast<size_t>(i)];
    const auto r = contact::calc_smooth_contact(sk.p, sk.v, sk.w, k, c, layout_.params);
    AppliedLoad L = sized_load(nq, np);
    L.name = layout_.spheres[i].name;
    L.body = bodies_[i];
    L.force = r.force;
    L.point = r.point;
    // Chain rule through the station kinematics (theory.md eq. 38).
    const auto& J = r.jacobian;
    const Eigen::Matrix<double, 6, 3> Jp = J.middleCols<3>(0), Jv = J.middleCols<3>(3), Jw = J.middleCols<3>(6);
    const Eigen::Matrix<double, 6, Eigen::Dynamic> dq = Jp * sk.dp_dq + Jv * sk.dv_dq + Jw * sk.dw_dq;
    const Eigen::Matrix<double, 6, Eigen::Dynamic> dv = Jv * sk.dv_dv + Jw * sk.dw_dv;
    // ∂p_C/∂s = R_GB, ∂v_C/∂s = [ω]× R_GB.
    const Eigen::Matrix<double, 6, 3> ds = Jp * sk.R_GB + Jv * (skew(sk.w) * sk.R_GB);
    L.dforce_dq = dq.topRows<3>();
    L.dpoint_dq = dq.bottomRows<3>();
    L.dforce_dv = dv.topRows<3>();
    L.dpoint_dv = dv.bottomRows<3>();
    L.dforce_dp.middleCols<3>(3 * i) = ds.topRows<3>();
    L.dpoint_dp.middleCols<3>(3 * i) = ds.bottomRows<3>();
    L.dforce_dp.col(3 * ns) = J.col(9).head<3>();
    L.dpoint_dp.col(3 * ns) = J.col(9).tail<3>();
    L.dforce_dp.col(3 * ns + 1) = J.col(10).head<3>();
    L.dpoint_dp.col(3 * ns + 1) = J.col(10).tail<3>();
    out.loads.push_back(std::move(L));
  }
  return out;
}

void FootContact::calc_plane_constraint(const model::Multibody& model, Eigen::VectorXd& residual,
                                        Eigen::MatrixXd& jacobian) const {
  const int ns = static_cast<int>(layout_.spheres.size());
  const auto poses = model.calc_body_poses(Eigen::VectorXd::Zero(model.nq()));
  residual.setZero(std::max(0, ns - 1));
  jacobian.setZero(std::max(0, ns - 1), static_cast<Eigen::Index>(parameters_.size()));
  auto height = [&](int i) {
    const Eigen::Vector3d s(parameters_[3 * i].value, parameters_[3 * i + 1].value, parameters_[3 * i + 2].value);
    return (poses[bodies_[i]] * s).y();
  };
  const double y0 = height(0);
  for (int i = 1; i < ns; ++i) {
    residual[i - 1] = height(i) - y0;  // (39)
    jacobian.block<1, 3>(i - 1, 3 * i) = poses[bodies_[i]].R.row(1);
    jacobian.block<1, 3>(i - 1, 0) -= poses[bodies_[0]].R.row(1);
  }
}

// ---- aerodynamic drag --------------------------------------------------------

AerodynamicDrag::AerodynamicDrag(const model::Multibody& model, const Options& o) {
  body_ = require_body(model.spec(), o.body, "aerodynamic drag");
  const double mass = o.mass > 0 ? o.mass : model.spec().total_mass();
  const Eigen::VectorXd q0 = model.default_q();
  station_ = model.calc_body_poses(q0)[body_].inverse() * model.calc_com(q0);
  const double A = contact::frontal_area(o.height, mass), rho = contact::air_density(o.temperature, o.pressure);
  parameters_ = {{"drag_coefficient", "-", o.drag_coefficient, 0.0, 2.0, false},
                 {"frontal_area", "m^2", A, 0.05, 1.5, false},
                 {"air_density", "kg/m^3", rho, 0.5, 1.6, false},
                 {"wind_speed", "m/s", o.wind, -20.0, 20.0, false}};
  for (const auto& p : parameters_)
    if (p.value < p.lower || p.value > p.upper)
      throw InputError("aerodynamic drag: " + p.name + " = " + std::to_string(p.value) + " outside [" +
                       std::to_string(p.lower) + ", " + std::to_string(p.upper) + "]");
}

EffectOutput AerodynamicDrag::calc(const model::Multibody& model, const Eigen::VectorXd& q,
                                   const Eigen::VectorXd& v) const {
  const int nq = model.nq(), np = static_cast<int>(parameters_.size());
  EffectOutput out = empty_output(nq);
  if (!enabled_) return out;
  const auto sk = model::calc_stations_kinematics(model, q, v, {body_}, {station_}).front();
  const double Cd = parameters_[0].value, A = parameters_[1].value, rho = parameters_[2].value, w = parameters_[3].value;
  const auto d = contact::calc_drag(sk.v.x(), w, A, Cd, rho);
  AppliedLoad L = sized_load(nq, np);
  L.name = "drag";
  L.body = body_;
  L.force = Eigen::Vector3d(d.force, 0, 0);
  L.point = sk.p;
  L.dforce_dq.row(0) = d.dforce_dspeed * sk.dv_dq.row(0);
  L.dforce_dv.row(0) = d.dforce_dspeed * sk.dv_dv.row(0);
  L.dpoint_dq = sk.dp_dq;
  L.dforce_dp(0, 0) = d.dforce_dcd;
  L.dforce_dp(0, 1) = d.dforce_darea;
  L.dforce_dp(0, 2) = d.force / rho;
  L.dforce_dp(0, 3) = d.dforce_dwind;
  out.loads.push_back(std::move(L));
  return out;
}

// ---- MTP spring ---------------------------------------------------------------

MtpSpring::MtpSpring(const model::ModelSpec& model, std::vector<std::string> coordinates, double stiffness) {
  for (const auto& c : coordinates) {
    const int i = model.find_coordinate(c);
    if (i < 0) {
      const std::string hint = text::nearest(c, model.coordinate_names());
      throw InputError("MTP spring on coordinate '" + c + "', which model " + model.file + " does not have" +
                       (hint.empty() ? std::string() : " (did you mean '" + hint + "'?)"));
    }
    coordinates_.push_back(i);
  }
  parameters_ = {{"stiffness", "N m/rad", stiffness, 0.0, 1000.0, false}};
  if (stiffness < 0 || stiffness > 1000) throw InputError("MTP spring stiffness " + std::to_string(stiffness) + ", expected 0..1000 N m/rad");
}

EffectOutput MtpSpring::calc(const model::Multibody& model, const Eigen::VectorXd& q, const Eigen::VectorXd&) const {
  EffectOutput out = empty_output(model.nq());
  if (!enabled_) return out;
  const double k = parameters_[0].value;
  for (int c : coordinates_) {
    const auto s = contact::calc_rotational_spring(q[c], k);
    out.tau[c] = s.tau;
    out.dtau_dq(c, c) = s.dtau_dq;
    out.dtau_dp(c, 0) = s.dtau_dk;
  }
  return out;
}

}  // namespace sprintsim::effects
