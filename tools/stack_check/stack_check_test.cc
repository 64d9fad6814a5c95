#include "tools/stack_check/stack_check.h"

#include <stdlib.h>

#include <opencv2/imgcodecs.hpp>

#include "core/testing.h"
#include "gtest/gtest.h"

namespace carnet {
namespace {

TEST(StackCheck, RendersFiltersAndWritesPng) {
  const std::string path = TestTempDir("stack.png");
  auto result = RunStackCheck(path, 96);
  ASSERT_TRUE(result.ok()) << result.status();
  EXPECT_GT(result->render_stddev, 5.0);  // a scene, not a blank frame
  EXPECT_GT(result->edge_mean, 0.005);    // the road edges and boxes give gradients
  cv::Mat png = cv::imread(path, cv::IMREAD_COLOR);
  ASSERT_FALSE(png.empty());
  EXPECT_EQ(png.cols, 2 * 96);
  EXPECT_EQ(png.rows, 96);
}

}  // namespace
}  // namespace carnet
