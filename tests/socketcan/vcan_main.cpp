// main() of fj_socketcan_test. Exit 77 (ctest SKIP_RETURN_CODE) when nothing failed but some
// test could not run here, so ctest shows "Skipped" rather than a silent pass; the reasons are
// in the gtest output.
#include <gtest/gtest.h>

#include <cstdio>

int main(int argc, char** argv) {
  ::testing::InitGoogleTest(&argc, argv);
  const int rc = RUN_ALL_TESTS();
  const auto* unit = ::testing::UnitTest::GetInstance();
  if (rc == 0 && unit->skipped_test_count() > 0) {
    std::printf("SKIPPED: %d of %d tests could not run here (reasons above)\n",
                unit->skipped_test_count(), unit->test_to_run_count());
    return 77;
  }
  return rc;
}
