// Golden-image comparison for the rendering tests: compares with a per-channel tolerance and a cap on
// differing pixels; on failure writes the actual and diff images next to the test output (build tree)
// and says where. HWM_UPDATE_GOLDEN=1 rewrites the golden file instead.
#pragma once

#include <gtest/gtest.h>

#include <cstdlib>
#include <filesystem>
#include <string>

#include "engine/image.h"

namespace hwm::test {

inline void expect_matches_golden(const engine::Image& actual, const std::string& name, int tolerance = 8,
                                  double max_differing_fraction = 0.005) {
  const std::string golden = std::string(HWM_SOURCE_DIR) + "/tests/golden/" + name + ".png";
  const std::string out_dir = std::string(HWM_BINARY_DIR) + "/tests/golden_out";
  std::filesystem::create_directories(out_dir);
  if (const char* u = std::getenv("HWM_UPDATE_GOLDEN"); u && std::string(u) == "1") {
    engine::write_png(actual, golden);
    GTEST_SKIP() << "golden image rewritten: " << golden;
  }
  ASSERT_TRUE(std::filesystem::exists(golden)) << golden << " is missing (run with HWM_UPDATE_GOLDEN=1 to create it)";
  const engine::Image expected = engine::read_png(golden);
  const engine::ImageDiff d = engine::compare_images(expected, actual, tolerance);
  const double cap = max_differing_fraction * expected.width * expected.height;
  if (d.differing > cap) {
    engine::write_png(actual, out_dir + "/" + name + "_actual.png");
    engine::write_png(d.diff, out_dir + "/" + name + "_diff.png");
  }
  EXPECT_LE(d.differing, cap) << name << ": " << d.differing << " pixels differ by more than " << tolerance
                              << " (max channel difference " << d.max_channel_diff << "); actual and diff written to "
                              << out_dir;
}

}  // namespace hwm::test
