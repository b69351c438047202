// Builds a Simbody MultibodySystem from a ModelSpec. This file (with NDEBUG
// undefined, see CMakeLists.txt) is the only place that includes Simbody.
#include "sprintsim/model/simbody_system.hpp"

#include <Simbody.h>

#include "sprintsim/core/error.hpp"

namespace sprintsim::model {

namespace st = SimTK;

namespace {

/// Our Function seen as a SimTK::Function of 0 or 1 argument.
class FunctionAdapter : public st::Function {
public:
  FunctionAdapter(Function f, int nargs) : f_(std::move(f)), nargs_(nargs) {}
  st::Real calcValue(const st::Vector& x) const override { return f_.calc(nargs_ ? x[0] : 0.0).f; }
  st::Real calcDerivative(const st::Array_<int>& c, const st::Vector& x) const override {
    const FunctionValue v = f_.calc(nargs_ ? x[0] : 0.0);
    switch (c.size()) {
      case 1: return v.df;
      case 2: return v.d2f;
      case 3: return v.d3f;
      default: return 0.0;
    }
  }
  int getArgumentSize() const override { return nargs_; }
  int getMaxDerivativeOrder() const override { return 3; }

private:
  Function f_;
  int nargs_;
};

st::Vec3 vec(const Eigen::Vector3d& v) { return {v[0], v[1], v[2]}; }
Eigen::Vector3d eig(const st::Vec3& v) { return {v[0], v[1], v[2]}; }
st::Transform xform(const Transform& X) {
  st::Mat33 R;
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) R(i, j) = X.R(i, j);
  return st::Transform(st::Rotation(R, true), vec(X.p));
}

/// Replace axes whose function is identically zero so that each triple is
/// linearly independent, as Simbody's FunctionBased mobilizer requires.
void make_independent(std::array<Eigen::Vector3d, 3>& ax, const std::array<bool, 3>& free_axis) {
  auto det = [&] { return std::abs((Eigen::Matrix3d() << ax[0], ax[1], ax[2]).finished().determinant()); };
  if (det() > 1e-6) return;
  for (int k = 0; k < 3; ++k) {
    if (!free_axis[k]) continue;
    const Eigen::Vector3d& a = ax[(k + 1) % 3];
    const Eigen::Vector3d& b = ax[(k + 2) % 3];
    Eigen::Vector3d c = a.cross(b);
    if (c.norm() < 1e-6) {  // a ∥ b: pick anything orthogonal to a
      c = a.unitOrthogonal();
    }
    ax[k] = c.normalized();
    if (det() > 1e-6) return;
  }
  if (det() <= 1e-6) throw InputError("joint axes are not independent and cannot be completed");
}

}  // namespace

struct SimbodySystem::Impl {
  st::MultibodySystem system;
  st::SimbodyMatterSubsystem matter{system};
  std::vector<st::MobilizedBody> mobods;   // per ModelSpec body
  std::vector<int> q_index;                // ModelSpec coordinate -> Simbody q
  st::State state;
  const ModelSpec* spec = nullptr;

  void set_state(const Eigen::VectorXd& q, const Eigen::VectorXd& v) {
    if (q.size() != static_cast<int>(q_index.size()))
      throw InputError("q has " + std::to_string(q.size()) + " entries, expected " + std::to_string(q_index.size()));
    for (size_t i = 0; i < q_index.size(); ++i) {
      state.updQ()[q_index[i]] = q[i];
      state.updU()[q_index[i]] = v.size() ? v[i] : 0.0;
    }
    system.realize(state, st::Stage::Velocity);
  }
};

SimbodySystem::SimbodySystem(const ModelSpec& spec) : impl_(std::make_unique<Impl>()) {
  Impl& m = *impl_;
  m.spec = &spec;
  m.mobods.resize(spec.bodies.size());
  std::vector<std::pair<int, int>> coord_local;  // (body, local index) per coordinate
  coord_local.resize(spec.coordinates.size(), {-1, -1});
  for (const Joint& j : spec.joints) {
    const Body& b = spec.bodies[j.child];
    st::Inertia I_com(st::Mat33(b.inertia(0, 0), b.inertia(0, 1), b.inertia(0, 2), b.inertia(1, 0),
                                b.inertia(1, 1), b.inertia(1, 2), b.inertia(2, 0), b.inertia(2, 1),
                                b.inertia(2, 2)));
    const st::Inertia I_origin = I_com.shiftFromMassCenter(vec(b.com), b.mass);
    st::Body::Rigid body(st::MassProperties(b.mass, vec(b.com), I_origin));
    st::MobilizedBody& parent = j.parent == kGround ? m.matter.updGround() : m.mobods[j.parent];
    if (j.weld || j.coordinates.empty()) {
      m.mobods[j.child] = st::MobilizedBody::Weld(parent, xform(j.X_PF), body, xform(j.X_BM));
      continue;
    }
    std::vector<const st::Function*> functions;
    std::vector<std::vector<int>> indices;
    std::array<Eigen::Vector3d, 3> rot, tra;
    std::array<bool, 3> rot_free{}, tra_free{};
    for (int k = 0; k < 6; ++k) {
      const TransformAxis& ax = j.axes[k];
      int local = -1;
      for (size_t c = 0; c < j.coordinates.size(); ++c)
        if (j.coordinates[c] == ax.coordinate) local = static_cast<int>(c);
      functions.push_back(new FunctionAdapter(ax.function, local >= 0 ? 1 : 0));
      indices.push_back(local >= 0 ? std::vector<int>{local} : std::vector<int>{});
      const bool zero = local < 0 && ax.function.is_constant() && ax.function.value(0.0) == 0.0;
      (k < 3 ? rot : tra)[k % 3] = ax.axis;
      (k < 3 ? rot_free : tra_free)[k % 3] = zero;
    }
    make_independent(rot, rot_free);
    make_independent(tra, tra_free);
    std::vector<st::Vec3> axes;
    for (int k = 0; k < 3; ++k) axes.push_back(vec(rot[k]));
    for (int k = 0; k < 3; ++k) axes.push_back(vec(tra[k]));
    m.mobods[j.child] = st::MobilizedBody::FunctionBased(
        parent, xform(j.X_PF), body, xform(j.X_BM), static_cast<int>(j.coordinates.size()), functions,
        indices, axes);
    for (size_t c = 0; c < j.coordinates.size(); ++c) coord_local[j.coordinates[c]] = {j.child, static_cast<int>(c)};
  }
  m.state = m.system.realizeTopology();
  m.q_index.resize(spec.coordinates.size());
  for (size_t c = 0; c < spec.coordinates.size(); ++c) {
    const auto [body, local] = coord_local[c];
    if (body < 0) throw InputError("coordinate '" + spec.coordinates[c].name + "' drives no mobilizer");
    m.q_index[c] = static_cast<int>(m.mobods[body].getFirstQIndex(m.state)) + local;
  }
  m.system.realizeModel(m.state);
}

SimbodySystem::~SimbodySystem() = default;

int SimbodySystem::nq() const { return static_cast<int>(impl_->q_index.size()); }

std::vector<Transform> SimbodySystem::calc_body_poses(const Eigen::VectorXd& q) {
  impl_->set_state(q, Eigen::VectorXd());
  std::vector<Transform> out;
  for (const auto& mb : impl_->mobods) {
    const st::Transform& X = mb.getBodyTransform(impl_->state);
    Transform t;
    for (int i = 0; i < 3; ++i)
      for (int j = 0; j < 3; ++j) t.R(i, j) = X.R().asMat33()(i, j);
    t.p = eig(X.p());
    out.push_back(t);
  }
  return out;
}

Eigen::VectorXd SimbodySystem::calc_inverse_dynamics(const Eigen::VectorXd& q, const Eigen::VectorXd& v,
                                                     const Eigen::VectorXd& a,
                                                     const std::vector<ExternalLoad>& loads) {
  Impl& m = *impl_;
  m.set_state(q, v);
  const ModelSpec& spec = *m.spec;
  st::Vector_<st::SpatialVec> body_forces(m.matter.getNumBodies());
  body_forces.setToZero();
  const st::Vec3 g = vec(spec.gravity);
  for (size_t b = 0; b < spec.bodies.size(); ++b) {
    const st::MobilizedBody& mb = m.mobods[b];
    const st::Vec3 com_G = mb.getBodyRotation(m.state) * vec(spec.bodies[b].com);
    const st::Vec3 F = spec.bodies[b].mass * g;
    body_forces[mb.getMobilizedBodyIndex()] += st::SpatialVec(com_G % F, F);
  }
  for (const auto& L : loads) {
    const st::MobilizedBody& mb = m.mobods[L.body];
    const st::Vec3 r = vec(L.point_G) - mb.getBodyOriginLocation(m.state);
    const st::Vec3 F = vec(L.force_G);
    body_forces[mb.getMobilizedBodyIndex()] += st::SpatialVec(r % F + vec(L.moment_G), F);
  }
  st::Vector udot(m.state.getNU());
  for (size_t i = 0; i < m.q_index.size(); ++i) udot[m.q_index[i]] = a[i];
  st::Vector mobility_forces(m.state.getNU(), 0.0), residual;
  m.matter.calcResidualForceIgnoringConstraints(m.state, mobility_forces, body_forces, udot, residual);
  Eigen::VectorXd tau(m.q_index.size());
  for (size_t i = 0; i < m.q_index.size(); ++i) tau[i] = residual[m.q_index[i]];
  return tau;
}

Eigen::MatrixXd SimbodySystem::calc_mass_matrix(const Eigen::VectorXd& q) {
  Impl& m = *impl_;
  m.set_state(q, Eigen::VectorXd());
  m.system.realize(m.state, st::Stage::Position);
  st::Matrix M;
  m.matter.calcM(m.state, M);
  const int n = nq();
  Eigen::MatrixXd out(n, n);
  for (int i = 0; i < n; ++i)
    for (int j = 0; j < n; ++j) out(i, j) = M(m.q_index[i], m.q_index[j]);
  return out;
}

Eigen::Vector3d SimbodySystem::calc_station_velocity(const Eigen::VectorXd& q, const Eigen::VectorXd& v,
                                                     int body, const Eigen::Vector3d& p_B) {
  impl_->set_state(q, v);
  return eig(impl_->mobods[body].findStationVelocityInGround(impl_->state, vec(p_B)));
}

}  // namespace sprintsim::model
