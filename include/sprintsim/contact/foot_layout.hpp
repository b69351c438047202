#pragma once
/// The contact sphere layout of the seed paper: four spheres on the rearfoot
/// (calcn) and two on the forefoot (toes) of one foot, each with a box of
/// allowed centre positions in its segment frame, one stiffness and one
/// dissipation shared by all. Read from and written to a small XML file
/// (format in docs/theory.md section 6).
#include <Eigen/Core>
#include <string>
#include <vector>

#include "sprintsim/contact/smooth_contact.hpp"

namespace sprintsim::contact {

struct ContactSphereSpec {
  std::string name;
  std::string body;                                    ///< segment name, e.g. "calcn_r"
  Eigen::Vector3d location = Eigen::Vector3d::Zero();  ///< centre in the segment frame [m]
  Eigen::Vector3d lower = Eigen::Vector3d::Zero(), upper = Eigen::Vector3d::Zero();  ///< bounds [m]
};

struct BoundedValue {
  double value = 0, lower = 0, upper = 0;
};

struct FootLayout {
  std::vector<ContactSphereSpec> spheres;
  BoundedValue stiffness{1e6, 1e5, 1e7};   ///< [N/m²], paper's initial guess 1e6
  BoundedValue dissipation{0.5, 0.01, 2.0};  ///< [s/m], initial guess 0.5
  SmoothContactParameters params;          ///< radius 0.02 m, friction 0.95/0.3/0.3, v_t 0.001
  std::string file;                        ///< where it was read from, for messages
};

/// The default layout for side "r" or "l": spheres covering a plausible
/// sprint contact region of a Hamner-type foot, in disjoint boxes so that no
/// two centres can meet (z is mirrored for the left foot).
FootLayout default_foot_layout(const std::string& side = "r");

/// Throws InputError naming the sphere and coordinate when a value lies
/// outside its bounds, a box is empty or two boxes overlap.
void check_foot_layout(const FootLayout& layout);

FootLayout read_foot_layout(const std::string& path);
void write_foot_layout(const std::string& path, const FootLayout& layout);

}  // namespace sprintsim::contact
