#define CATCH_CONFIG_RUNNER
#include <catch2/catch.hpp>

#include <cstdio>
#include <cstdlib>
#include <string>

#include "support/support.hpp"

int main(int argc, char* argv[]) {
#ifdef SPRINTSIM_NEEDS_DATA
  if (!sprintsim::test::have_data()) {
    std::printf("SKIPPED: real data not found (looked in $SPRINTSIM_DATA, then %s); these regression tests did not run\n",
                SPRINTSIM_TEST_DATA_DEFAULT);
    return 77;
  }
#endif
  return Catch::Session().run(argc, argv);
}
