// The foot contact of one node on a full model (default: the 37-DOF JA1 model in ../shared/data,
// the default right-foot layout, 6 spheres): the station kinematics of all spheres in one set of
// dual passes seeded on their paths (what FootContact::calc does) against one call of
// Multibody::calc_station_kinematics per sphere (every coordinate seeded, the former way), and
// the whole FootContact::calc. Ratios are what to read: the machine is shared and noisy.
//   build/bench/bench_contact [MODEL.osim] [repeats]
#include <cstdio>
#include <random>
#include <string>

#include "bench_util.hpp"
#include "sprintsim/contact/foot_layout.hpp"
#include "sprintsim/effects/builtin.hpp"
#include "sprintsim/model/multibody.hpp"
#include "sprintsim/model/station_kinematics.hpp"

using namespace sprintsim;
using Eigen::VectorXd;

int main(int argc, char** argv) {
  const std::string path = argc > 1 ? argv[1] : std::string(SPRINTSIM_BENCH_DEFAULT_MODEL);
  const int repeats = argc > 2 ? std::stoi(argv[2]) : 200;
  const auto spec = model::read_osim(path);
  model::Multibody mb(spec);
  const auto layout = contact::default_foot_layout("r");
  effects::FootContact fc(spec, layout);
  std::vector<int> bodies;
  std::vector<Eigen::Vector3d> points;
  for (const auto& s : layout.spheres) {
    bodies.push_back(spec.find_body(s.body));
    points.push_back(s.location);
  }
  const int n = mb.nq();
  std::mt19937 rng(1);
  std::uniform_real_distribution<double> U(-1, 1);
  VectorXd q = mb.default_q(), v(n);
  for (int i = 0; i < n; ++i) {
    q[i] += 0.3 * U(rng);
    v[i] = U(rng);
  }
  volatile double sink = 0;
  const double t_each = bench::time_us(
      [&] {
        for (size_t i = 0; i < bodies.size(); ++i) sink = sink + mb.calc_station_kinematics(q, v, bodies[i], points[i]).dv_dq(0, 0);
      },
      repeats, 5);
  const double t_all = bench::time_us(
      [&] { sink = sink + model::calc_stations_kinematics(mb, q, v, bodies, points).front().dv_dq(0, 0); }, repeats, 5);
  const double t_contact = bench::time_us([&] { sink = sink + fc.calc(mb, q, v).loads.front().force.y(); }, repeats, 5);
  std::printf("model %s: %d coordinates, %zu spheres, %zu path coordinates of the first\n", path.c_str(), n, bodies.size(),
              model::path_coordinates(spec, bodies.front()).size());
  std::printf("%-60s %10.1f us\n", "station kinematics, one call per sphere (all seeds)", t_each);
  std::printf("%-60s %10.1f us\n", "station kinematics, all spheres, path seeds (calc_stations)", t_all);
  std::printf("%-60s %10.2f x\n", "ratio", t_each / t_all);
  std::printf("%-60s %10.1f us\n", "FootContact::calc (kinematics, forces, partials)", t_contact);
  return 0;
}
