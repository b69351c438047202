#pragma once
/// Several stations' kinematics at once, with exact partials (docs/theory.md eq. 14): one set of
/// dual-number passes through the recursive kinematics, seeded only in the coordinates on the
/// stations' paths to the root (a station's position and velocity depend on no other coordinate,
/// so every other partial is zero without being computed). What the contact spheres of a foot
/// need at each node.
#include <Eigen/Core>
#include <vector>

#include "sprintsim/model/multibody.hpp"

namespace sprintsim::model {

/// The coordinates that the axes of the joints on `body`'s path to the root use, ascending.
std::vector<int> path_coordinates(const ModelSpec& spec, int body);

/// StationKinematics of the station `points[i]` (body frame) of `bodies[i]`, for each i.
std::vector<StationKinematics> calc_stations_kinematics(const Multibody& model, const Eigen::VectorXd& q,
                                                        const Eigen::VectorXd& v, const std::vector<int>& bodies,
                                                        const std::vector<Eigen::Vector3d>& points);

}  // namespace sprintsim::model
