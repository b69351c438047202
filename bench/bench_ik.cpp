// The study's inverse kinematics (preprocess::run_inverse_kinematics, every frame of a .trc) alone and
// beside a busy neighbour: an OpenMP team of K threads running short parallel loops back to back,
// as a solve's node loops do — a machine shared with another solve. Eigen's OpenMP-parallel products
// used to fork a thread team for every small JᵀJ and wait for descheduled threads there
// (docs/benchmarks.md, "Eigen's threads on a busy machine"). Usage:
//   build/bench/bench_ik [MODEL.osim TRIAL.trc] [--busy K]
// Default: JA1_SCALED.osim and the Dorn sprint.trc with the Dorn studies' IK locks; K = 2.
#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <string>
#include <thread>
#include <vector>

#include "sprintsim/model/model.hpp"
#include "sprintsim/preprocess/ik_tool.hpp"
#include "sprintsim/trial/trc.hpp"

using namespace sprintsim;

namespace {
double seconds_of(const model::Multibody& mb, const trial::MarkerData& data, const preprocess::IkToolOptions& o,
                  int* frames_not_converged) {
  const auto t0 = std::chrono::steady_clock::now();
  const auto r = preprocess::run_inverse_kinematics(mb, data, o);
  *frames_not_converged = r.frames_not_converged;
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}
}  // namespace

int main(int argc, char** argv) {
  std::string model_path = SPRINTSIM_BENCH_DEFAULT_DATA "/model/JA1_SCALED.osim";
  std::string trc = SPRINTSIM_BENCH_DEFAULT_DATA "/sprint/sprint.trc";
  int busy = 2;
  std::vector<std::string> positional;
  for (int i = 1; i < argc; ++i) {
    if (!std::strcmp(argv[i], "--busy") && i + 1 < argc) busy = std::atoi(argv[++i]);
    else positional.emplace_back(argv[i]);
  }
  if (positional.size() == 2) {
    model_path = positional[0];
    trc = positional[1];
  } else if (!positional.empty()) {
    std::fprintf(stderr, "usage: bench_ik [MODEL.osim TRIAL.trc] [--busy K]\n");
    return 2;
  }
  model::Multibody mb(model::read_osim(model_path));
  const auto data = trial::read_trc(trc);
  preprocess::IkToolOptions o;
  for (const char* c : {"mtp_angle_r", "mtp_angle_l", "wrist_flex_r", "wrist_flex_l", "wrist_dev_r", "wrist_dev_l"})
    if (mb.spec().find_coordinate(c) >= 0) o.locks[c] = 0.0;
  for (const char* c : {"pro_sup_r", "pro_sup_l"})
    if (mb.spec().find_coordinate(c) >= 0) o.locks[c] = 60.0 * M_PI / 180.0;

  int nc_alone = 0, nc_busy = 0;
  const double alone = seconds_of(mb, data, o, &nc_alone);
  std::atomic<bool> stop{false};
  std::thread neighbour([&stop, busy] {
    std::vector<double> x(4096, 1.0);
    while (!stop.load(std::memory_order_relaxed)) {
#pragma omp parallel for num_threads(busy) schedule(dynamic)
      for (int i = 0; i < 4096; ++i) x[static_cast<size_t>(i)] = std::sqrt(x[static_cast<size_t>(i)] + 1e-9);
    }
  });
  const double shared = seconds_of(mb, data, o, &nc_busy);
  stop = true;
  neighbour.join();
  std::printf("%s: %zu frames (%d not converged); neighbour: an OpenMP team of %d\n", trc.c_str(), data.frames.size(),
              nc_alone, busy);
  std::printf("IK alone %.2f s, beside the neighbour %.2f s: ratio %.2f\n", alone, shared, shared / alone);
  return nc_alone == nc_busy ? 0 : 1;
}
