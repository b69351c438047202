// Simbody's SmoothSphereHalfSpaceForce as a reference (compiled with NDEBUG
// undefined, like every file that includes Simbody).
#include "sprintsim/model/simbody_contact_reference.hpp"

#include <Simbody.h>

namespace sprintsim::model {

namespace st = SimTK;

SimbodyContactResult calc_simbody_smooth_contact(const SimbodyContactCase& c) {
  st::MultibodySystem system;
  st::SimbodyMatterSubsystem matter(system);
  st::GeneralForceSubsystem forces(system);
  st::Body::Rigid body(st::MassProperties(1.0, st::Vec3(0), st::UnitInertia(1.0)));
  st::MobilizedBody::Free mobod(matter.updGround(), st::Transform(), body, st::Transform());
  st::SmoothSphereHalfSpaceForce contact(forces);
  contact.setParameters(c.stiffness, c.dissipation, c.static_friction, c.dynamic_friction, c.viscous_friction,
                        c.transition_velocity, 1e-5, 300, 50);
  contact.setContactSphereBody(mobod);
  contact.setContactSphereLocationInBody(st::Vec3(c.sphere_B[0], c.sphere_B[1], c.sphere_B[2]));
  contact.setContactSphereRadius(c.radius);
  contact.setContactHalfSpaceBody(matter.updGround());
  contact.setContactHalfSpaceFrame(st::Transform(st::Rotation(-st::Pi / 2, st::ZAxis), st::Vec3(0)));
  st::State s = system.realizeTopology();
  st::Mat33 R;
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) R(i, j) = c.R_GB(i, j);
  mobod.setQToFitTransform(s, st::Transform(st::Rotation(R, true), st::Vec3(c.p_GB[0], c.p_GB[1], c.p_GB[2])));
  mobod.setUToFitVelocity(s, st::SpatialVec(st::Vec3(c.w_B_G[0], c.w_B_G[1], c.w_B_G[2]),
                                            st::Vec3(c.v_B_G[0], c.v_B_G[1], c.v_B_G[2])));
  system.realize(s, st::Stage::Velocity);
  st::Vector_<st::SpatialVec> body_forces(matter.getNumBodies());
  body_forces.setToZero();
  st::Vector_<st::Vec3> particle_forces(0);
  st::Vector mobility_forces(s.getNU(), 0.0);
  contact.calcForceContribution(s, body_forces, particle_forces, mobility_forces);
  const st::SpatialVec& F = body_forces[mobod.getMobilizedBodyIndex()];
  const st::Vec3 center = mobod.findStationLocationInGround(s, st::Vec3(c.sphere_B[0], c.sphere_B[1], c.sphere_B[2]));
  const st::Vec3 vcenter = mobod.findStationVelocityInGround(s, st::Vec3(c.sphere_B[0], c.sphere_B[1], c.sphere_B[2]));
  SimbodyContactResult r;
  for (int k = 0; k < 3; ++k) {
    r.moment_about_origin[k] = F[0][k];
    r.force_on_body[k] = F[1][k];
    r.sphere_center[k] = center[k];
    r.sphere_center_velocity[k] = vcenter[k];
  }
  return r;
}

}  // namespace sprintsim::model
