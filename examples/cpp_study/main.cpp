// Runs a study file with the sprintsim library, as `track_sprint track` does, and prints the
// result: the smallest complete C++ use of the library (README, "C++").
#include <iostream>

#include "sprintsim/core/error.hpp"
#include "sprintsim/study/study.hpp"

int main(int argc, char** argv) {
  if (argc < 3) {
    std::cerr << "usage: run_study STUDY.toml OUTPUT_DIR [KEY=VALUE]...\n";
    return 2;
  }
  try {
    std::vector<std::string> overrides(argv + 3, argv + argc);
    const auto study = sprintsim::study::read_study(argv[1], overrides);
    sprintsim::study::RunOptions options;
    options.output = argv[2];
    options.force = true;
    const auto result = sprintsim::study::run_study(study, sprintsim::study::StudyMode::Track, options);
    std::cout << result.summary_table;
    return result.converged ? 0 : 1;
  } catch (const sprintsim::InputError& e) {
    std::cerr << "run_study: " << e.what() << "\n";
    return 2;
  }
}
