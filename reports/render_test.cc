#include "reports/render.h"

#include <cstdlib>
#include <filesystem>
#include <map>

#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>

#include "absl/strings/str_cat.h"
#include "absl/strings/match.h"
#include "absl/strings/str_split.h"
#include "core/atomic_file.h"
#include "core/testing.h"
#include "gtest/gtest.h"
#include "nlohmann/json.hpp"

namespace carnet::reports {
namespace {

using nlohmann::json;

void Write(const std::string& path, const std::string& text) {
  const std::string dir = path.substr(0, path.rfind('/'));
  ASSERT_TRUE(MakeDirs(dir).ok());
  ASSERT_TRUE(WriteFileAtomically(path, text).ok());
}

// A finished training run as the engine leaves it, under <out>/<planned>/.
void MakeRun(const std::string& out, const std::string& planned, uint64_t seed, double accuracy, bool with_samples) {
  const std::string run = absl::StrCat(planned, "/run-", seed);
  Write(absl::StrCat(out, "/", planned, "/outcome.json"), json{{"run_dir", run}}.dump());
  Write(absl::StrCat(out, "/", run, "/result.json"),
        json{{"run", "run"}, {"spec_hash", "00"}, {"seed", seed}, {"status", "finished"},
             {"stages", json::array()}, {"metrics", {{"val_accuracy", accuracy}, {"test_accuracy", accuracy - 1}}}}
            .dump());
  std::string csv = "stage,epoch,train_loss,val_loss,val_metric,lr,epoch_seconds\n";
  for (int e = 1; e <= 4; ++e) {
    absl::StrAppend(&csv, "imitation,", e, ",", 1.0 / e, ",", 1.2 / e + 0.01 * (seed % 3), ",", accuracy - 4 + e,
                    ",0.001,1\n");
  }
  Write(absl::StrCat(out, "/", run, "/metrics.csv"), csv);
  Write(absl::StrCat(out, "/", run, "/splits.json"),
        json{{"train", {{"window_action_classes", {1, 8, 1, 2, 20, 2, 1, 6, 1}}}},
             {"val", {{"window_action_classes", {0, 2, 0, 1, 4, 1, 0, 2, 0}}}},
             {"test", {{"window_action_classes", {0, 2, 1, 0, 5, 0, 0, 1, 1}}}}}
            .dump());
  if (with_samples) {
    for (int i = 0; i < 3; ++i) {
      cv::Mat m(16, 16, CV_8UC1, cv::Scalar(40 * i + 40));
      ASSERT_TRUE(MakeDirs(absl::StrCat(out, "/", run, "/samples/reconstructions")).ok());
      ASSERT_TRUE(cv::imwrite(absl::StrCat(out, "/", run, "/samples/reconstructions/", i, ".png"), m));
    }
  }
}

json Record(const std::string& profile = "cpu") {
  json j = json::parse(R"json({
    "experiment": "imitation_sim", "title": "Imitation learning, simulated", "profile": "cpu",
    "context": "Data: simulator, 64x64.",
    "variants": [{"id": "wm", "model": "World Models", "paper_model": "World Models"},
                 {"id": "carnet128", "model": "CARNet (latent size = 128)", "paper_model": "CARNet (latent size = 128)"}],
    "runs": [{"variant": "wm", "seed": 11, "dir": "runs/wm/s0"}, {"variant": "wm", "seed": 12, "dir": "runs/wm/s1"},
             {"variant": "wm", "seed": 13, "dir": "runs/wm/s2"},
             {"variant": "carnet128", "seed": 11, "dir": "runs/carnet128/s0"},
             {"variant": "carnet128", "seed": 12, "dir": "runs/carnet128/s1"},
             {"variant": "carnet128", "seed": 13, "dir": "runs/carnet128/s2"}],
    "tables": [{"name": "imitation_sim", "title": "Imitation (Table VI)", "metric": "metrics.val_accuracy",
                "metric_label": "Classification Accuracy %", "metric_note": "best validation accuracy",
                "unit": "points", "published_table": "imitation_carla",
                "claims": [{"claim": "CARNet-128 beats World Models on simulated imitation accuracy (about +6 points)",
                            "test": "greater", "a": "carnet128", "b": "wm"}]}],
    "figures": [{"kind": "curves", "name": "val_accuracy", "title": "Validation accuracy", "stage": "imitation",
                 "column": "val_metric", "y_label": "accuracy %"},
                {"kind": "class_histogram", "name": "classes", "title": "Action classes"},
                {"kind": "strips", "name": "reconstructions", "title": "Reconstructions", "samples": "samples/reconstructions"},
                {"kind": "strips", "name": "dreams", "title": "Dream rollouts", "samples": "samples/dreams"}]
  })json");
  j["profile"] = profile;
  return j;
}

std::string MakeExperiment(const std::string& name, const std::string& profile = "cpu") {
  const std::string out = TestTempDir(name);
  Write(out + "/experiment.json", Record(profile).dump(2));
  MakeRun(out, "runs/wm/s0", 11, 70.5, true);
  MakeRun(out, "runs/wm/s1", 12, 71.5, false);
  MakeRun(out, "runs/carnet128/s0", 11, 76.0, true);
  MakeRun(out, "runs/carnet128/s1", 12, 77.0, false);
  MakeRun(out, "runs/carnet128/s2", 13, 78.0, false);
  // runs/wm/s2 never finished: its directory has a spec but no outcome.
  Write(out + "/runs/wm/s2/run_spec.json", "{}");
  return out;
}

TEST(RenderTest, RebuildsTablesFiguresAndIndexFromRunDirectories) {
  const std::string out = MakeExperiment("exp");
  auto published = LoadPublished(kDefaultPublishedPath);
  ASSERT_TRUE(published.ok()) << published.status();
  auto summary = RenderExperiment(out, *published);
  ASSERT_TRUE(summary.ok()) << summary.status();
  EXPECT_EQ(summary->runs_planned, 6);
  EXPECT_EQ(summary->runs_finished, 5);
  EXPECT_EQ(summary->figures,
            (std::vector<std::string>{"figures/val_accuracy.png", "figures/classes.png", "figures/reconstructions.png"}));
  ASSERT_EQ(summary->skipped.size(), 1u);
  EXPECT_EQ(summary->skipped[0], "dreams: no finished run has PNGs in samples/dreams/");
  EXPECT_TRUE(summary->figure_errors.empty());

  EXPECT_EQ(*ReadFile(out + "/tables/imitation_sim.csv"),
            "variant,model,n,mean,std,ci95_low,ci95_high,paper_mean,paper_std,seeds,values,run_dirs,flags\n"
            "wm,World Models,2,71,0.707107,70.5,71.5,71.37,0.52,11;12,70.5;71.5,runs/wm/s0/run-11;runs/wm/s1/run-12,\n"
            "carnet128,CARNet (latent size = 128),3,77,1,76,78,77.08,0.51,11;12;13,76;77;78,"
            "runs/carnet128/s0/run-11;runs/carnet128/s1/run-12;runs/carnet128/s2/run-13,\n");
  const std::string md = *ReadFile(out + "/tables/imitation_sim.md");
  EXPECT_NE(md.find("Data: simulator, 64x64. Profile `cpu`."), std::string::npos) << md;
  // wm has seeds 11, 12 and carnet128 11, 12, 13: not the same seeds, so Welch.
  EXPECT_NE(md.find("- **reproduced**: CARNet-128 beats World Models on simulated imitation accuracy (about +6 points). "
                    "CARNet (latent size = 128) - World Models = +6.00 points, unpaired (n = 3 and 2, not the same "
                    "seeds)"),
            std::string::npos)
      << md;
  const std::string readme = *ReadFile(out + "/README.md");
  EXPECT_NE(readme.find("## Claims summary\n\n1 claim test in this experiment."), std::string::npos) << readme;
  // The context heads the README once; each table file keeps its own copy.
  EXPECT_EQ(readme.find("Data: simulator, 64x64."), readme.rfind("Data: simulator, 64x64.")) << readme;
  EXPECT_NE(readme.find("## Imitation (Table VI)\n\nMetric: "), std::string::npos) << readme;
  EXPECT_EQ(readme.rfind("# Imitation learning, simulated\n\nData: simulator, 64x64.\n\nExperiment `imitation_sim`, "
                         "profile `cpu`: 5 of 6 planned runs finished.",
                         0),
            0u)
      << readme;
  EXPECT_NE(readme.find("![Validation accuracy](figures/val_accuracy.png)"), std::string::npos);
  EXPECT_NE(readme.find("- Dream rollouts: not drawn: no finished run has PNGs in samples/dreams/"),
            std::string::npos);

  // The strip has one row per variant with samples: World Models and CARNet.
  cv::Mat strip = cv::imread(out + "/figures/reconstructions.png", cv::IMREAD_COLOR);
  ASSERT_FALSE(strip.empty());
  EXPECT_EQ(strip.rows, 2 * (96 + 4) + 4);
  EXPECT_EQ(strip.at<cv::Vec3b>(4 + 50, 150 + 50), cv::Vec3b(40, 40, 40));
  cv::Mat curves = cv::imread(out + "/figures/val_accuracy.png", cv::IMREAD_COLOR);
  EXPECT_EQ(curves.cols, 800);
  EXPECT_EQ(*ReadFile(out + "/figures/val_accuracy.dat"),
            "# World Models (n=2): epoch mean low high n\n"
            "1 68 67.2928932 68.7071068 2\n2 69 68.2928932 69.7071068 2\n3 70 69.2928932 70.7071068 2\n"
            "4 71 70.2928932 71.7071068 2\n\n\n"
            "# CARNet (latent size = 128) (n=3): epoch mean low high n\n"
            "1 74 73 75 3\n2 75 74 76 3\n3 76 75 77 3\n4 77 76 78 3\n");
}

TEST(RenderTest, TheSmokeProfileAssessesNoClaim) {
  const std::string out = MakeExperiment("smoke", "smoke");
  auto published = LoadPublished(kDefaultPublishedPath);
  ASSERT_TRUE(RenderExperiment(out, *published).ok());
  const std::string readme = *ReadFile(out + "/README.md");
  EXPECT_NE(readme.find("- **not assessed (smoke profile)**: CARNet-128 beats World Models"), std::string::npos)
      << readme;
  for (const char* verdict : {"reproduced", "contradicted", "inconclusive", "equivalent", "p = "}) {
    EXPECT_EQ(readme.find(verdict), std::string::npos) << verdict << "\n" << readme;
  }
  EXPECT_TRUE(ReadFile(out + "/figures/val_accuracy.png").ok());
}

TEST(RenderTest, ATreeGetsOneClaimsPageAndCountsSharedRunsOnce) {
  const std::string tree = TestTempDir("tree");
  const std::string a = MakeExperiment("tree/imitation_sim/cpu");
  const std::string b = MakeExperiment("tree/again/cpu");
  auto published = LoadPublished(kDefaultPublishedPath);
  auto summary = RenderTree(tree, *published);
  ASSERT_TRUE(summary.ok()) << summary.status();
  EXPECT_EQ(summary->experiments, (std::vector<std::string>{"again/cpu", "imitation_sim/cpu"}));
  const std::string claims = *ReadFile(tree + "/CLAIMS.md");
  EXPECT_NE(claims.find("- [again/cpu](again/cpu/README.md): 5 of 6 planned runs finished"), std::string::npos) << claims;
  // The two experiments hold the same runs' values: one test, once in Holm's family.
  EXPECT_NE(claims.find("Holm's adjustment is over the 1 distinct assessed test of this tree"), std::string::npos)
      << claims;
  EXPECT_NE(claims.find("is listed by 2 experiments (again/cpu, imitation_sim/cpu) on the same runs: one test, counted "
                        "once in the Holm family, and nothing to pool."),
            std::string::npos)
      << claims;
  // It opens with one line per claim of published.json.
  EXPECT_NE(claims.find("## The paper's claims"), std::string::npos) << claims;
  EXPECT_NE(claims.find("| 1 | CARNet-128 beats World Models on simulated imitation accuracy (about +6 points) | "
                        "[again/cpu / "),
            std::string::npos)
      << claims;
  EXPECT_NE(claims.find("| 9 | GRU overfits less than LSTM"), std::string::npos) << claims;
  EXPECT_TRUE(ReadFile(a + "/README.md").ok());
  EXPECT_FALSE(RenderTree(tree + "/nowhere", *published).ok());
}

TEST(RenderTest, ATreeLeavesAnExperimentWithoutRunsOfAVariantWaiting) {
  const std::string tree = TestTempDir("tree_waiting");
  MakeExperiment("tree_waiting/done/cpu");
  const std::string training = MakeExperiment("tree_waiting/training/cpu");
  // World Models still training: none of its runs has an outcome yet.
  for (const char* run : {"runs/wm/s0", "runs/wm/s1"}) {
    ASSERT_TRUE(std::filesystem::remove(absl::StrCat(training, "/", run, "/outcome.json"))) << run;
  }
  auto published = LoadPublished(kDefaultPublishedPath);
  auto summary = RenderTree(tree, *published);
  ASSERT_TRUE(summary.ok()) << summary.status();
  EXPECT_EQ(summary->experiments, (std::vector<std::string>{"done/cpu"}));
  EXPECT_EQ(summary->waiting, (std::vector<std::string>{"training/cpu"}));
  EXPECT_FALSE(ReadFile(training + "/README.md").ok());
  const std::string claims = *ReadFile(tree + "/CLAIMS.md");
  EXPECT_NE(claims.find("- training/cpu: not rendered yet, variant 'wm' has no finished run"), std::string::npos)
      << claims;
  EXPECT_NE(claims.find("- [done/cpu](done/cpu/README.md): "), std::string::npos) << claims;
}

TEST(RenderTest, RenderingTwiceGivesTheSameBytes) {
  const std::string a = MakeExperiment("twice_a");
  const std::string b = MakeExperiment("twice_b");
  auto published = LoadPublished(kDefaultPublishedPath);
  ASSERT_TRUE(RenderExperiment(a, *published).ok());
  ASSERT_TRUE(RenderExperiment(b, *published).ok());
  ASSERT_TRUE(RenderExperiment(b, *published).ok());
  for (const char* file : {"README.md", "tables/imitation_sim.md", "tables/imitation_sim.tex", "tables/imitation_sim.csv",
                           "tables/imitation_sim_claims.csv", "figures/val_accuracy.png", "figures/classes.png",
                           "figures/reconstructions.png"}) {
    EXPECT_EQ(*ReadFile(absl::StrCat(a, "/", file)), *ReadFile(absl::StrCat(b, "/", file))) << file;
  }
}

TEST(RenderTest, MissingGnuplotStillWritesTablesAndNamesThePackage) {
  const std::string out = MakeExperiment("no_gnuplot");
  auto published = LoadPublished(kDefaultPublishedPath);
  GnuplotOptions gnuplot;
  gnuplot.gnuplot = "no-such-gnuplot";
  auto summary = RenderExperiment(out, *published, gnuplot);
  ASSERT_TRUE(summary.ok()) << summary.status();
  EXPECT_TRUE(ReadFile(out + "/tables/imitation_sim.tex").ok());
  ASSERT_EQ(summary->figure_errors.size(), 2u);  // curves and histogram; the strip is OpenCV
  EXPECT_NE(summary->figure_errors[0].find("gnuplot-nox"), std::string::npos);
}

TEST(RenderTest, ATableBesideNoPublishedTableListsNoPaperValueAndCurvesTakeAnXLabel) {
  const std::string out = MakeExperiment("unpublished");
  json record = Record();
  json extra = record["tables"][0];
  extra["name"] = "unpublished";
  extra.erase("published_table");
  extra.erase("claims");
  record["tables"].push_back(extra);
  record["figures"][0]["x_label"] = "agent steps";
  Write(out + "/experiment.json", record.dump(2));
  auto published = LoadPublished(kDefaultPublishedPath);
  auto summary = RenderExperiment(out, *published);
  ASSERT_TRUE(summary.ok()) << summary.status();
  const std::string csv = *ReadFile(out + "/tables/unpublished.csv");
  EXPECT_NE(csv.find("wm,World Models,2,71,0.707107,70.5,71.5,,,"), std::string::npos) << csv;
  EXPECT_NE(ReadFile(out + "/figures/val_accuracy.gp")->find("set xlabel \"agent steps\""), std::string::npos);
}

// Gives a finished training run an autoencoder stage of 3 epochs (1 - MS-SSIM
// 0.5, 0.4, 0.3) that stopped on its patience, or reached its cap.
void AddAeStage(const std::string& run, bool capped) {
  json result = json::parse(*ReadFile(run + "/result.json"));
  result["stages"] = json::array({{{"name", "ae"}, {"kind", "ae_pretrain"}, {"epochs_run", 3}, {"best_epoch", 3},
                                   {"stopped_early", !capped}}});
  Write(run + "/result.json", result.dump());
  Write(run + "/spec.json", json{{"stages", {{{"name", "ae"}, {"epochs", 3}, {"patience_es", 2}}}}}.dump());
  std::string csv = *ReadFile(run + "/metrics.csv");
  csv.replace(csv.find('\n'), 1, ",val_ms_ssim\n");
  std::string rows;
  for (absl::string_view line : absl::StrSplit(csv, '\n', absl::SkipEmpty())) {
    absl::StrAppend(&rows, line, absl::StartsWith(line, "imitation") ? ",\n" : "\n");
  }
  absl::StrAppend(&rows, "ae,1,0.5,0.5,0.5,0.001,1,0.5\nae,2,0.4,0.4,0.4,0.001,1,0.6\nae,3,0.3,0.3,0.3,0.001,1,0.7\n");
  Write(run + "/metrics.csv", rows);
}

// The finished runs of MakeExperiment's record: (planned dir, run dir).
std::vector<std::pair<std::string, std::string>> FinishedRuns(const std::string& out) {
  std::vector<std::pair<std::string, std::string>> finished;
  const json record = Record();
  for (const json& planned : record["runs"]) {
    const std::string dir = planned["dir"].get<std::string>();
    auto outcome = ReadFile(absl::StrCat(out, "/", dir, "/outcome.json"));
    if (!outcome.ok()) continue;  // the unfinished run
    finished.emplace_back(dir, absl::StrCat(out, "/", json::parse(*outcome)["run_dir"].get<std::string>()));
  }
  return finished;
}

// An autoencoder stage under each run: the README gets the plateau-or-cap
// table and the stage's 1 - MS-SSIM curve, and links a READING.md beside it.
TEST(RenderTest, RepresentationStagesGetTheirTableAndCurveAndAReadingIsLinked) {
  const std::string out = MakeExperiment("stages");
  for (const auto& [planned, run] : FinishedRuns(out)) AddAeStage(run, planned == "runs/carnet128/s2");
  Write(out + "/READING.md", "# Reading\n");
  auto published = LoadPublished(kDefaultPublishedPath);
  auto summary = RenderExperiment(out, *published);
  ASSERT_TRUE(summary.ok()) << summary.status();
  const std::string readme = *ReadFile(out + "/README.md");
  EXPECT_NE(readme.find("read by a person: [READING.md](READING.md)"), std::string::npos) << readme;
  // The capped one fell from 0.5 to 0.3 over its last patience_es (2) epochs.
  EXPECT_NE(readme.find("4 of 5 representation stages stopped on their patience; 1 reached their epoch cap, their best "
                        "validation loss still falling by 40.00% to 40.00%"),
            std::string::npos)
      << readme;
  EXPECT_NE(readme.find("| CARNet (latent size = 128) | s2 | ae | 3 / 3 | **cap** | 3 | 0.3000 | 40.00% in 2 | 0.001 |"),
            std::string::npos)
      << readme;
  EXPECT_NE(readme.find("![Stage ae (ae_pretrain): validation 1 - MS-SSIM](figures/stage_ae.png)"), std::string::npos)
      << readme;
  // 1 - val_ms_ssim: 0.5, 0.4, 0.3 for every run.
  EXPECT_NE(ReadFile(out + "/figures/stage_ae.dat")->find("# World Models (n=2): epoch mean low high n\n1 0.5 0.5 0.5 2\n"),
            std::string::npos);
  EXPECT_EQ(ReadFile(out + "/READING.md").value(), "# Reading\n");  // never rewritten
}

// A DQN run trains no representation stage of its own: the table, curves and
// strips take its backbone's, from the training run its outcome names.
TEST(RenderTest, ADqnRunShowsTheStagesAndSamplesOfItsBackbonesTrainingRun) {
  const std::string out = MakeExperiment("dqn");
  for (const auto& [planned, run] : FinishedRuns(out)) {
    AddAeStage(run, false);
    const std::string dqn = absl::StrCat(planned, "/dqn");
    json result = json::parse(*ReadFile(run + "/result.json"));
    result.erase("stages");
    Write(absl::StrCat(out, "/", dqn, "/result.json"), result.dump());
    Write(absl::StrCat(out, "/", dqn, "/metrics.csv"),
          "stage,epoch,train_loss,val_loss,val_metric,lr,epoch_seconds\ndqn,2500,1,1,10,0.005,1\n");
    Write(absl::StrCat(out, "/", planned, "/outcome.json"),
          json{{"run_dir", dqn}, {"train_run_dir", run.substr(out.size() + 1)}}.dump());
  }
  auto published = LoadPublished(kDefaultPublishedPath);
  auto summary = RenderExperiment(out, *published);
  ASSERT_TRUE(summary.ok()) << summary.status();
  const std::string readme = *ReadFile(out + "/README.md");
  EXPECT_NE(readme.find("All 5 representation stages stopped on their patience."), std::string::npos) << readme;
  EXPECT_NE(readme.find("![Stage ae (ae_pretrain): validation 1 - MS-SSIM](figures/stage_ae.png)"), std::string::npos)
      << readme;
  EXPECT_NE(ReadFile(out + "/figures/stage_ae.dat")->find("# World Models (n=2): epoch mean low high n\n1 0.5 0.5 0.5 2\n"),
            std::string::npos);
  // The tables read the DQN runs; the strip the training runs' samples.
  EXPECT_NE(ReadFile(out + "/tables/imitation_sim.csv")->find("runs/wm/s0/dqn;runs/wm/s1/dqn"), std::string::npos);
  cv::Mat strip = cv::imread(out + "/figures/reconstructions.png", cv::IMREAD_COLOR);
  ASSERT_FALSE(strip.empty());
  EXPECT_EQ(strip.rows, 2 * (96 + 4) + 4);
}

// Reference rows: read from each finished run's file, one value per driver
// and distinct seed (the unseeded autopilot once), after the variants' rows
// and as dashed levels in a curve figure; a run without the file adds none.
TEST(RenderTest, ReferenceRowsComeFromTheRunsFilesOncePerDriverAndSeed) {
  const std::string out = MakeExperiment("references");
  json record = Record();
  record["tables"][0]["reference_rows"] = "reference_policies.json";
  record["figures"][0]["reference_rows"] = "reference_policies.json";
  record["figures"][0]["reference_metric"] = "metrics.val_accuracy";
  Write(out + "/experiment.json", record.dump(2));
  const std::map<std::string, uint64_t> seeds = {
      {"runs/wm/s0", 11}, {"runs/wm/s1", 12}, {"runs/carnet128/s0", 11}, {"runs/carnet128/s2", 13}};
  for (const auto& [planned, run] : FinishedRuns(out)) {
    if (planned == "runs/carnet128/s1") continue;  // a run from before the file existed
    const uint64_t seed = seeds.at(planned);
    const json rows = {
        {"rows",
         {{{"id", "autopilot"}, {"model", "Reference: autopilot"}, {"metrics", {{"val_accuracy", 90.0}}}},
          {{"id", "random"}, {"model", "Reference: random"}, {"seed", seed},
           {"metrics", {{"val_accuracy", 10.0 + seed % 3}}}, {"evaluation", {{"episodes", json::array()}}}}}}};
    Write(run + "/reference_policies.json", rows.dump());
  }
  auto published = LoadPublished(kDefaultPublishedPath);
  auto summary = RenderExperiment(out, *published);
  ASSERT_TRUE(summary.ok()) << summary.status();
  const std::string readme = *ReadFile(out + "/README.md");
  // random: seeds 11, 12, 13 -> 12, 10, 11.
  EXPECT_NE(readme.find("| *Reference: autopilot* | 90.00 | 1 | - (n < 5) | - |\n"
                        "| *Reference: random* | 11.00 ± 1.00 | 3 | - (n < 5) | - |\n"),
            std::string::npos)
      << readme;
  EXPECT_NE(readme.find("| *Reference: random* | 13 | 11.0000 | `runs/carnet128/s2/run-13/reference_policies.json` |"),
            std::string::npos)
      << readme;
  const std::string gp = *ReadFile(out + "/figures/val_accuracy.gp");
  EXPECT_NE(gp.find("90 with lines dt 2 lw 1.5 lc rgb '#404040' title \"Reference: autopilot\""), std::string::npos)
      << gp;
  EXPECT_NE(gp.find("11 with lines dt 3 lw 1.5 lc rgb '#808080' title \"Reference: random (n=3)\""), std::string::npos)
      << gp;

  // A damaged file is an error naming it, not a silent row less.
  const std::string damaged = out + "/runs/wm/s1/run-12/reference_policies.json";
  Write(damaged, R"({"rows": [{"id": "random", "model": "R", "metrics": {}, "colour": 1}]})");
  auto again = RenderExperiment(out, *published);
  ASSERT_FALSE(again.ok());
  EXPECT_NE(again.status().message().find(damaged), std::string::npos) << again.status();
  EXPECT_NE(again.status().message().find("colour: unknown key"), std::string::npos) << again.status();
}

TEST(RenderTest, ATableWithoutFinishedRunsIsAnError) {
  const std::string out = TestTempDir("empty");
  Write(out + "/experiment.json", Record().dump());
  auto published = LoadPublished(kDefaultPublishedPath);
  auto summary = RenderExperiment(out, *published);
  ASSERT_FALSE(summary.ok());
  EXPECT_NE(summary.status().message().find("variant 'wm' has no finished runs"), std::string::npos)
      << summary.status();
  EXPECT_FALSE(RenderExperiment(out + "/nowhere", *published).ok());
}

}  // namespace
}  // namespace carnet::reports
