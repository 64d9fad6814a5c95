#include "reports/figures.h"

#include <algorithm>
#include <cstdlib>

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "core/atomic_file.h"
#include "core/testing.h"
#include "gtest/gtest.h"

namespace carnet::reports {
namespace {

std::string OutDir() {
  // Undeclared outputs survive the test, so the PNGs can be looked at.
  const char* dir = std::getenv("TEST_UNDECLARED_OUTPUTS_DIR");
  return dir != nullptr ? dir : TestTempDir("figures");
}

EpochRow Row(const std::string& stage, int epoch, double train, double val) {
  EpochRow r;
  r.stage = stage;
  r.epoch = epoch;
  r.train_loss = train;
  r.val_loss = val;
  return r;
}

// Pixels of exactly this BGR colour.
int CountColor(const cv::Mat& image, cv::Vec3b bgr) {
  int n = 0;
  for (int y = 0; y < image.rows; ++y) {
    for (int x = 0; x < image.cols; ++x) n += image.at<cv::Vec3b>(y, x) == bgr;
  }
  return n;
}

// Pixels within `tolerance` of `bgr` in every channel (antialiasing and
// rounding of a blended fill).
int CountNear(const cv::Mat& image, cv::Vec3b bgr, int tolerance) {
  int n = 0;
  for (int y = 0; y < image.rows; ++y) {
    for (int x = 0; x < image.cols; ++x) {
      const cv::Vec3b p = image.at<cv::Vec3b>(y, x);
      bool near = true;
      for (int c = 0; c < 3; ++c) near = near && std::abs(p[c] - bgr[c]) <= tolerance;
      n += near;
    }
  }
  return n;
}

TEST(FiguresTest, AggregateCurveAveragesSeedsPerEpoch) {
  // Seed 2 stopped early (no epoch 3); the other stage is ignored.
  const std::vector<std::vector<EpochRow>> runs = {
      {Row("joint", 1, 0.9, 1.0), Row("joint", 2, 0.7, 0.8), Row("joint", 3, 0.5, 0.7), Row("imitation", 1, 2, 2)},
      {Row("joint", 2, 0.6, 0.6), Row("joint", 1, 0.8, 0.8)}};
  auto curve = AggregateCurve("CARNet", runs, "joint", "val_loss");
  ASSERT_TRUE(curve.ok()) << curve.status();
  EXPECT_EQ(curve->epoch, (std::vector<double>{1, 2, 3}));
  EXPECT_EQ(curve->n, (std::vector<int>{2, 2, 1}));
  EXPECT_NEAR(curve->mean[0], 0.9, 1e-12);
  EXPECT_NEAR(curve->mean[1], 0.7, 1e-12);
  EXPECT_NEAR(curve->mean[2], 0.7, 1e-12);
  // Two values 1.0 and 0.8: sample std 0.1414.
  EXPECT_NEAR(curve->low[0], 0.9 - std::sqrt(0.02), 1e-12);
  EXPECT_NEAR(curve->high[0], 0.9 + std::sqrt(0.02), 1e-12);
  EXPECT_EQ(curve->low[2], curve->high[2]);  // one seed: no band
  EXPECT_FALSE(AggregateCurve("x", runs, "dqn", "val_loss").ok());
  EXPECT_FALSE(AggregateCurve("x", runs, "joint", "no_such_column").ok());
  // The over-fitting gap per epoch: val - train (1.0-0.9 and 0.8-0.8; 0.8-0.7 and 0.6-0.6; 0.7-0.5).
  auto gap = AggregateCurve("CARNet", runs, "joint", "val_loss-train_loss");
  ASSERT_TRUE(gap.ok()) << gap.status();
  EXPECT_EQ(gap->n, (std::vector<int>{2, 2, 1}));
  EXPECT_NEAR(gap->mean[0], 0.05, 1e-12);
  EXPECT_NEAR(gap->mean[1], 0.05, 1e-12);
  EXPECT_NEAR(gap->mean[2], 0.2, 1e-12);
  EXPECT_NEAR(gap->high[0] - gap->low[0], 2 * std::sqrt(0.005), 1e-12);  // values 0.1 and 0: std 0.0707
}

TEST(FiguresTest, CurveDataIsOneBlockPerSeries) {
  CurvePlot plot;
  plot.series = {{"A", {1, 2}, {0.5, 0.25}, {0.4, 0.2}, {0.6, 0.3}, {2, 2}}, {"B", {1}, {1}, {1}, {1}, {1}}};
  EXPECT_EQ(CurveData(plot),
            "# A: epoch mean low high n\n1 0.5 0.4 0.6 2\n2 0.25 0.2 0.3 2\n\n\n# B: epoch mean low high n\n1 1 1 1 1\n");
}

TEST(FiguresTest, PlotsCurvesWithBandsThroughGnuplot) {
  std::vector<std::vector<EpochRow>> wm, carnet;
  for (int seed = 0; seed < 3; ++seed) {
    wm.emplace_back();
    carnet.emplace_back();
    for (int e = 1; e <= 20; ++e) {
      const double noise = 0.02 * (seed - 1);
      wm.back().push_back(Row("imitation", e, 1.0 / e + noise, 1.2 / e + 0.3 + noise));
      carnet.back().push_back(Row("imitation", e, 0.8 / e + noise, 1.0 / e + 0.2 + 2 * noise));
    }
  }
  CurvePlot plot;
  plot.title = "Imitation: validation loss (mean +- std over 3 seeds)";
  plot.y_label = "validation loss";
  plot.series = {*AggregateCurve("World Models", wm, "imitation", "val_loss"),
                 *AggregateCurve("CARNet-128", carnet, "imitation", "val_loss")};
  const std::string png = OutDir() + "/curves.png";
  ASSERT_TRUE(PlotCurves(plot, png).ok()) << PlotCurves(plot, png);
  cv::Mat image = cv::imread(png, cv::IMREAD_COLOR);
  ASSERT_FALSE(image.empty());
  EXPECT_EQ(image.cols, 800);
  EXPECT_EQ(image.rows, 500);
  // Both series' line colours are drawn (#0072B2 and #D55E00, as BGR).
  EXPECT_GT(CountColor(image, {178, 114, 0}), 200);
  EXPECT_GT(CountColor(image, {0, 94, 213}), 200);
  EXPECT_TRUE(ReadFile(OutDir() + "/curves.gp").ok());
  EXPECT_FALSE(ReadFile(png + ".tmp").ok());
}

// Reference levels are dashed grey lines with their names in the key.
TEST(FiguresTest, PlotsReferenceLevelsBesideTheCurves) {
  std::vector<std::vector<EpochRow>> runs(2);
  for (int seed = 0; seed < 2; ++seed) {
    for (int step = 0; step <= 4; ++step) runs[seed].push_back(Row("dqn", step * 25000, 0, 100.0 * step + seed));
  }
  CurvePlot plot;
  plot.title = "DQN";
  plot.x_label = "agent steps";
  plot.series = {*AggregateCurve("CARNet", runs, "dqn", "val_loss")};
  plot.levels = {{"autopilot", 1200}, {"random (n=2)", 150}};
  const std::string png = OutDir() + "/levels.png";
  ASSERT_TRUE(PlotCurves(plot, png).ok()) << PlotCurves(plot, png);
  const std::string gp = ReadFile(OutDir() + "/levels.gp").value();
  EXPECT_NE(gp.find("  1200 with lines dt 2 lw 1.5 lc rgb '#404040' title \"autopilot\", \\\n"
                    "  150 with lines dt 3 lw 1.5 lc rgb '#808080' title \"random (n=2)\"\n"),
            std::string::npos)
      << gp;
  EXPECT_FALSE(cv::imread(png, cv::IMREAD_COLOR).empty());
}

// A gap curve that starts far below the rest: the y axis fits its points
// from epoch 3 on (bands included, 5% of their span added each side).
TEST(FiguresTest, TheYAxisFitsThePointsFromAnEpochOn) {
  CurvePlot plot;
  plot.title = "gap";
  plot.series = {{"A", {1, 2, 3, 4}, {-4, -0.5, 0.1, 0.12}, {-4.5, -0.6, 0.08, 0.1}, {-3.5, -0.4, 0.12, 0.14},
                  {2, 2, 2, 2}},
                 {"B", {1, 2, 3}, {-3, -0.2, 0.05}, {-3, -0.2, 0.05}, {-3, -0.2, 0.05}, {1, 1, 1}}};
  plot.y_fit_from = 3;
  const std::string png = OutDir() + "/gap.png";
  ASSERT_TRUE(PlotCurves(plot, png).ok()) << PlotCurves(plot, png);
  auto script = ReadFile(OutDir() + "/gap.gp");
  ASSERT_TRUE(script.ok());
  EXPECT_NE(script->find("set yrange [0.0455:0.1445]\n"), std::string::npos) << *script;  // [0.05, 0.14] +- 0.0045
  plot.y_fit_from = 10;  // no point that far: autoscale
  ASSERT_TRUE(PlotCurves(plot, png).ok());
  EXPECT_EQ(ReadFile(OutDir() + "/gap.gp")->find("set yrange"), std::string::npos);
  plot.y_fit_from.reset();
  ASSERT_TRUE(PlotCurves(plot, png).ok());
  EXPECT_EQ(ReadFile(OutDir() + "/gap.gp")->find("set yrange"), std::string::npos);
}

TEST(FiguresTest, PlotsGroupedBars) {
  BarChart chart;
  chart.title = "Action classes per split";
  chart.y_label = "fraction of windows";
  chart.categories = {"brake/left", "brake/straight", "brake/right", "coast/left", "coast/straight",
                      "coast/right", "accel/left", "accel/straight", "accel/right"};
  chart.groups = {"train", "val", "test"};
  chart.values = {{0.05, 0.2, 0.05, 0.05, 0.3, 0.05, 0.05, 0.2, 0.05},
                  {0.04, 0.22, 0.04, 0.06, 0.28, 0.06, 0.05, 0.2, 0.05},
                  {0.06, 0.18, 0.06, 0.05, 0.3, 0.05, 0.04, 0.22, 0.04}};
  const std::string png = OutDir() + "/classes.png";
  ASSERT_TRUE(PlotBars(chart, png).ok()) << PlotBars(chart, png);
  cv::Mat image = cv::imread(png, cv::IMREAD_COLOR);
  ASSERT_FALSE(image.empty());
  // Each group's bars are filled with its colour at 80% over white:
  // 0.8 c + 0.2 x 255 per channel. #0072B2 -> BGR (193, 142, 51), #D55E00 ->
  // (51, 126, 221), #009E73 -> (143, 177, 51). Outside the bars only the
  // legend's key boxes have these tints (about 260 pixels each), so an empty
  // chart (every value 0) has a few hundred and this one thousands more.
  BarChart empty = chart;
  for (auto& group : empty.values) std::fill(group.begin(), group.end(), 0.0);
  const std::string empty_png = OutDir() + "/classes_empty.png";
  ASSERT_TRUE(PlotBars(empty, empty_png).ok());
  cv::Mat blank = cv::imread(empty_png, cv::IMREAD_COLOR);
  ASSERT_FALSE(blank.empty());
  const cv::Vec3b tints[] = {{193, 142, 51}, {51, 126, 221}, {143, 177, 51}};
  for (const cv::Vec3b& tint : tints) {
    const int legend_only = CountNear(blank, tint, 4);
    EXPECT_LT(legend_only, 500) << tint;
    EXPECT_GT(CountNear(image, tint, 4), legend_only + 2000) << tint;
  }
  chart.values[1].pop_back();
  EXPECT_FALSE(PlotBars(chart, png).ok());
}

TEST(FiguresTest, IntervalDataClampsToTheRangeTopRowFirst) {
  IntervalPlot plot;
  plot.groups = {"a", "b"};
  plot.x_min = -3;
  plot.x_max = 3;
  plot.rows = {{"claim \"1\"", 1.25, 0.5, 2.0, 0}, {"far", 2.5, -10, 40, 1}};
  EXPECT_EQ(IntervalData(plot),
            "# row label estimate low high group\n1 \"claim \\\"1\\\"\" 1.25 0.5 2 0\n2 \"far\" 2.5 -3 3 1\n");
}

TEST(FiguresTest, PlotsIntervalsColouredByGroup) {
  IntervalPlot plot;
  plot.title = "Claims";
  plot.x_label = "effect / the paper's";
  plot.groups = {"reproduced", "inconclusive"};
  plot.colors = {"#009E73", "#D55E00"};
  plot.lines = {{"none", 0}, {"paper", 1}};
  plot.x_min = -2;
  plot.x_max = 3;
  plot.rows = {{"1", 1.2, 0.9, 1.5, 0}, {"2", 0.4, -1.5, 2.3, 1}, {"3", 0.1, -0.6, 0.8, 1}};
  const std::string png = OutDir() + "/intervals.png";
  ASSERT_TRUE(PlotIntervals(plot, png).ok()) << PlotIntervals(plot, png);
  cv::Mat image = cv::imread(png, cv::IMREAD_COLOR);
  ASSERT_FALSE(image.empty());
  EXPECT_GE(image.rows, 160 + 28 * 3);
  // The same rows all in the first group: the second colour is left to its key entry.
  IntervalPlot one = plot;
  for (IntervalRow& r : one.rows) r.group = 0;
  const std::string one_png = OutDir() + "/intervals_one_group.png";
  ASSERT_TRUE(PlotIntervals(one, one_png).ok());
  cv::Mat single = cv::imread(one_png, cv::IMREAD_COLOR);
  ASSERT_FALSE(single.empty());
  const cv::Vec3b vermillion(0, 0x5E, 0xD5), green(0x73, 0x9E, 0);  // BGR
  EXPECT_GT(CountColor(image, vermillion), CountColor(single, vermillion) + 200);
  EXPECT_GT(CountColor(single, green), CountColor(image, green) + 200);
  plot.rows[0].group = 2;
  EXPECT_EQ(PlotIntervals(plot, png).code(), absl::StatusCode::kInvalidArgument);
  plot.rows[0].group = 0;
  plot.colors.pop_back();
  EXPECT_EQ(PlotIntervals(plot, png).code(), absl::StatusCode::kInvalidArgument);
}

TEST(FiguresTest, MissingGnuplotIsAClearError) {
  GnuplotOptions options;
  options.gnuplot = "gnuplot-that-is-not-installed";
  absl::Status s = CheckGnuplot(options);
  EXPECT_EQ(s.code(), absl::StatusCode::kFailedPrecondition);
  EXPECT_NE(s.message().find("install the Debian package gnuplot-nox"), std::string::npos) << s;
  CurvePlot plot;
  plot.series = {{"A", {1}, {1}, {1}, {1}, {1}}};
  EXPECT_EQ(PlotCurves(plot, OutDir() + "/none.png", options).code(), absl::StatusCode::kFailedPrecondition);
}

TEST(FiguresTest, LoadStripRowReadsPngsForAFigureStrip) {
  cv::Mat gray(32, 32, CV_8UC1, cv::Scalar(128));
  ASSERT_TRUE(WriteStrip({{"input", {gray}}}, OutDir() + "/strip.png", LabelledStripStyle(64)).ok());
  auto row = LoadStripRow("again", {OutDir() + "/strip.png"});
  ASSERT_TRUE(row.ok()) << row.status();
  EXPECT_EQ(row->label, "again");
  EXPECT_EQ(row->images[0].cols, 150 + 68);
  EXPECT_EQ(row->images[0].channels(), 3);
  EXPECT_FALSE(LoadStripRow("x", {OutDir() + "/missing.png"}).ok());
}

}  // namespace
}  // namespace carnet::reports
