// The data tests exit 77 (ctest: skipped) when ../shared/data is absent.
#define SPRINTSIM_NEEDS_DATA 1
#include "test_main.cpp"
