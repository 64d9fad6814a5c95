#include "experiments/planner.h"

#include <filesystem>
#include <fstream>
#include <set>

#include "absl/strings/str_cat.h"
#include "core/seeding.h"
#include "gtest/gtest.h"
#include "reports/published.h"
#include "train/spec.h"

namespace carnet::experiments {
namespace {

namespace fs = std::filesystem;

std::vector<std::string> ShippedSpecs() {
  auto names = ExperimentNamesIn("experiments/specs");
  EXPECT_TRUE(names.ok()) << names.status();
  std::vector<std::string> specs;
  for (const std::string& name : names.value_or(std::vector<std::string>{})) {
    specs.push_back("experiments/specs/" + name + ".json");
  }
  return specs;
}

PlanOptions Options(const std::string& profile, int seeds = 0) {
  PlanOptions o;
  o.profile = profile;
  o.seeds = seeds;
  o.data_root = "/data";
  return o;
}

const PlannedRun& Find(const Plan& plan, const std::string& variant, int repeat) {
  for (const PlannedRun& r : plan.runs) {
    if (r.variant == variant && r.repeat == repeat) return r;
  }
  ADD_FAILURE() << "no run " << variant << " " << repeat;
  return plan.runs.front();
}

TEST(PlannerTest, EveryShippedSpecPlansInEveryProfileAgainstThePaper) {
  auto published = reports::LoadPublished(reports::kDefaultPublishedPath);
  ASSERT_TRUE(published.ok()) << published.status();
  const std::vector<std::string> specs = ShippedSpecs();
  EXPECT_EQ(specs.size(), 7u);  // params has no training runs and no spec here
  for (const std::string& path : specs) {
    for (const char* profile : {"smoke", "cpu", "paper"}) {
      auto plan = MakePlanFromFile(path, Options(profile));
      ASSERT_TRUE(plan.ok()) << path << " " << profile << ": " << plan.status();
      const std::map<std::string, size_t> seeds = {{"smoke", 2}, {"cpu", 5}, {"paper", 5}};
      EXPECT_EQ(plan->runs.size(), plan->record.variants.size() * seeds.at(profile)) << path;
      EXPECT_FALSE(plan->record.tables.empty()) << path;
      for (const auto& table : plan->record.tables) {
        for (const auto& claim : table.layout.claims) {
          EXPECT_TRUE(published->HasClaim(claim.claim)) << path << ": " << claim.claim;
        }
        if (table.layout.published_table.empty()) continue;
        auto paper = published->Table(table.layout.published_table);
        ASSERT_TRUE(paper.ok()) << path << ": " << paper.status();
        for (const auto& v : plan->record.variants) {
          if (!v.paper_model.empty()) {
            EXPECT_NE((*paper)->Find(v.paper_model), nullptr) << path << ": " << v.paper_model;
          }
        }
      }
      for (const PlannedRun& run : plan->runs) {
        EXPECT_EQ(run.document.dump().find("\"$"), std::string::npos) << path << ": unresolved dataset in " << run.dir;
        // Everything but the stages must be keys the training engine knows
        // (the stages are checked by the engine against its stage kinds).
        Json rest = run.document;
        rest.erase("stages");
        auto resolved = train::ResolveAgainst(rest, train::RunDefaults(), path);
        EXPECT_TRUE(resolved.ok()) << profile << ": " << resolved.status();
      }
    }
  }
}

TEST(PlannerTest, TheExperimentsAreTheSpecFilesOfTheDirectory) {
  const fs::path dir = fs::path(testing::TempDir()) / "specs_listing";
  fs::remove_all(dir);
  fs::create_directories(dir / "nested.json");  // a directory, not a spec
  for (const char* file : {"_common.json", "rl_b.json", "a_first.json", "notes.txt", "z.json.bak"}) {
    std::ofstream(dir / file) << "{}";
  }
  auto names = ExperimentNamesIn(dir.string());
  ASSERT_TRUE(names.ok()) << names.status();
  EXPECT_EQ(*names, (std::vector<std::string>{"a_first", "rl_b"}));

  auto missing = ExperimentNamesIn((dir / "absent").string());
  ASSERT_FALSE(missing.ok());
  EXPECT_NE(missing.status().message().find("absent"), std::string::npos) << missing.status();
  const fs::path only_includes = dir / "only_includes";
  fs::create_directories(only_includes);
  std::ofstream(only_includes / "_common.json") << "{}";
  EXPECT_FALSE(ExperimentNamesIn(only_includes.string()).ok());
}

// The paper's protocol: one split of each recording for every run (the data
// seed is the suite's), the run seeds varying the rest; --resplit gives each
// run seed its own split again, and the context says which.
TEST(PlannerTest, EveryRunSharesOneSplitUnlessResplit) {
  auto plan = MakePlanFromFile("experiments/specs/imitation_sim.json", Options("cpu"));
  ASSERT_TRUE(plan.ok()) << plan.status();
  ASSERT_EQ(plan->runs.size(), 25u);  // 5 variants x 5 seeds
  for (const PlannedRun& run : plan->runs) {
    EXPECT_EQ(run.document["data"]["split_seed"].get<uint64_t>(), SplitSeed(6001)) << run.dir;
  }
  EXPECT_EQ(SplitSeed(6001), DeriveSeed(6001, "data/split"));
  EXPECT_NE(plan->runs[0].seed, plan->runs[1].seed);
  EXPECT_NE(plan->record.context.find(absl::StrCat("each recording split once by episode (70/15/15, data seed ",
                                                   SplitSeed(6001), "), the same for every run")),
            std::string::npos)
      << plan->record.context;
  // wm_ms_ssim's VAE stops on 1e-5 of its floored total (imitation_sim.json).
  const PlannedRun& ms_ssim = Find(*plan, "wm_ms_ssim", 0);
  EXPECT_EQ(ms_ssim.document["stages"][0]["kind"], "wm_vae");
  EXPECT_EQ(ms_ssim.document["stages"][0]["min_improvement"].get<double>(), 1e-5) << ms_ssim.document.dump();
  EXPECT_EQ(Find(*plan, "wm", 0).document["stages"][0]["min_improvement"].get<double>(), 0.002);
  PlanOptions resplit = Options("cpu");
  resplit.resplit = true;
  auto own = MakePlanFromFile("experiments/specs/imitation_sim.json", resplit);
  ASSERT_TRUE(own.ok()) << own.status();
  EXPECT_FALSE(own->runs[0].document["data"].contains("split_seed"));
  EXPECT_NE(own->record.context.find("Splits (--resplit)"), std::string::npos) << own->record.context;
  EXPECT_NE(own->runs[0].hash, plan->runs[0].hash);
}

TEST(PlannerTest, ExpandsVariantsTimesSeedsWithProfilePatches) {
  auto plan = MakePlanFromFile("experiments/specs/imitation_sim.json", Options("smoke"));
  ASSERT_TRUE(plan.ok()) << plan.status();
  ASSERT_EQ(plan->runs.size(), 10u);  // 5 variants x 2 smoke seeds
  EXPECT_EQ(plan->runs[0].variant, "wm");
  EXPECT_EQ(plan->runs[1].variant, "wm");
  EXPECT_EQ(plan->runs[2].variant, "wm_ms_ssim");
  EXPECT_EQ(plan->runs[2].document["model"]["wm_reconstruction"], "ms_ssim");
  EXPECT_EQ(plan->runs[4].variant, "carnet128");
  const PlannedRun& run = Find(*plan, "carnet256", 1);
  EXPECT_EQ(run.seed, DeriveSeed(6001, "repeat1"));
  EXPECT_EQ(run.seed, RepeatSeed(6001, 1));
  const Json& doc = run.document;
  EXPECT_EQ(doc["seed"], run.seed);
  EXPECT_EQ(doc["name"], "imitation_sim-carnet256-s1");
  EXPECT_EQ(doc["model"]["architecture"], "ae_64_256");  // the smoke profile's patch for this variant
  EXPECT_EQ(doc["model"]["ms_ssim_levels"], 3);          // the smoke profile's run patch
  EXPECT_EQ(doc["threads"], 1);
  ASSERT_EQ(doc["stages"].size(), 3u);
  EXPECT_EQ(doc["stages"][1], Json::parse(R"({"name": "joint", "kind": "carnet_joint", "init_from": "ae",
                                             "epochs": 2, "max_train_batches": 4, "max_eval_batches": 2,
                                             "batch_size": 16})"));
  ASSERT_EQ(plan->datasets.size(), 1u);
  const DatasetPlan& sim = plan->datasets[0];
  EXPECT_EQ(sim.dir, "/data/simulator-" + sim.hash);
  EXPECT_EQ(sim.args["steps"], 960);
  EXPECT_EQ(sim.args["size"], 64);
  EXPECT_EQ(sim.args["cameras"].size(), 4u);
  EXPECT_EQ(doc["data"]["dataset"], sim.dir);
  EXPECT_EQ(run.dir, "runs/carnet256/s1-" + run.hash.substr(0, 8));
  // The paper profile keeps the 256x256 architectures and the engine's stage defaults.
  auto paper = MakePlanFromFile("experiments/specs/imitation_sim.json", Options("paper"));
  ASSERT_TRUE(paper.ok());
  const Json& paper_doc = Find(*paper, "carnet256", 0).document;
  EXPECT_EQ(paper_doc["model"]["architecture"], "ae_256_256");
  EXPECT_EQ(paper_doc["device"], "cuda");
  EXPECT_EQ(paper_doc["stages"][0], Json::parse(R"({"name": "ae", "kind": "ae_pretrain"})"));
  EXPECT_EQ(paper->datasets[0].args["steps"], 300000);
}

TEST(PlannerTest, ADqnStepIsPatchedByProfileAndSeededByRepeat) {
  auto plan = MakePlanFromFile("experiments/specs/rl_reward.json", Options("smoke"));
  ASSERT_TRUE(plan.ok()) << plan.status();
  ASSERT_EQ(plan->runs.size(), 4u);  // wm, carnet x 2 smoke seeds
  for (const PlannedRun& run : plan->runs) {
    ASSERT_FALSE(run.dqn.is_null()) << run.dir;
    EXPECT_EQ(run.dqn["stage"], "imitation");
    EXPECT_EQ(run.dqn["config"]["seed"], run.seed);
    EXPECT_EQ(run.dqn["config"]["total_steps"], 200);  // the smoke profile's patch
    EXPECT_EQ(run.hash, JsonHash({{"run", run.document}, {"dqn", run.dqn}}));
  }
  EXPECT_EQ(Find(*plan, "carnet", 0).document["model"]["sensors"], true);
  EXPECT_EQ(Find(*plan, "wm", 1).document["model"]["actions"], true);
  auto paper = MakePlanFromFile("experiments/specs/rl_reward.json", Options("paper"));
  ASSERT_TRUE(paper.ok());
  EXPECT_EQ(Find(*paper, "wm", 0).dqn["config"], Json({{"seed", Find(*paper, "wm", 0).seed}}));  // SPEC 4 defaults
  // Specs without a DQN step plan as before.
  auto imitation = MakePlanFromFile("experiments/specs/imitation_sim.json", Options("smoke"));
  ASSERT_TRUE(imitation.ok());
  EXPECT_TRUE(imitation->runs[0].dqn.is_null());
  EXPECT_EQ(imitation->runs[0].hash, JsonHash(imitation->runs[0].document));
  // A DQN stage the pipeline lacks is an error naming the variant.
  Json spec = *LoadSpec("experiments/specs/rl_reward.json");
  spec["variants"][0]["dqn"] = {{"stage", "nope"}};
  auto bad = MakePlan(spec, "rl.json", Options("smoke"));
  ASSERT_FALSE(bad.ok());
  EXPECT_NE(bad.status().message().find("dqn.stage: pipeline 'world_models' has no stage named 'nope'"),
            std::string::npos)
      << bad.status();
}

// The DQN's evaluation episodes are one list of env seeds and one env for
// every variant and seed of rl_reward (what makes rewards compare, and what
// the reference drivers in each run evaluate): the planned DQN configs
// differ in their run seed alone. The cpu profile runs the paper's budget
// (Table VII's values are the config's defaults: the profile overrides none)
// with 20 evaluation episodes every 25,000 steps.
TEST(PlannerTest, TheDqnEvaluationEpisodesAreTheSameForEveryVariantAndSeed) {
  for (const char* profile : {"smoke", "cpu", "paper"}) {
    auto plan = MakePlanFromFile("experiments/specs/rl_reward.json", Options(profile, 5));
    ASSERT_TRUE(plan.ok()) << plan.status();
    ASSERT_EQ(plan->runs.size(), 10u) << profile;
    std::set<uint64_t> seeds;
    for (const PlannedRun& run : plan->runs) {
      Json config = run.dqn.at("config");
      EXPECT_EQ(config.at("seed"), run.seed);
      seeds.insert(run.seed);
      config.erase("seed");
      Json first = plan->runs.front().dqn.at("config");
      first.erase("seed");
      EXPECT_EQ(config, first) << profile << " " << run.dir;
    }
    EXPECT_EQ(seeds.size(), 5u) << profile;  // the 2 variants share each repeat's seed
  }
  auto cpu = MakePlanFromFile("experiments/specs/rl_reward.json", Options("cpu"));
  ASSERT_TRUE(cpu.ok()) << cpu.status();
  const Json& config = cpu->runs.front().dqn.at("config");
  std::vector<uint64_t> eval_seeds;
  for (uint64_t s = 9001; s <= 9020; ++s) eval_seeds.push_back(s);
  EXPECT_EQ(config.at("eval").at("seeds"), Json(eval_seeds));
  EXPECT_EQ(config.at("eval").at("period"), 25000);
  EXPECT_EQ(config.at("total_steps"), 500000);
  std::set<std::string> keys;
  for (const auto& item : config.items()) keys.insert(item.key());
  EXPECT_EQ(keys, (std::set<std::string>{"checkpoint_period", "env", "eval", "seed", "total_steps"}));
  EXPECT_EQ(config.at("env"), Json({{"max_steps", 400}}));
}

TEST(PlannerTest, HashesAreStableAndMoreSeedsKeepTheFirstRuns) {
  auto a = MakePlanFromFile("experiments/specs/ablation_latent.json", Options("cpu", 3));
  auto b = MakePlanFromFile("experiments/specs/ablation_latent.json", Options("cpu", 5));
  auto smoke = MakePlanFromFile("experiments/specs/ablation_latent.json", Options("smoke", 3));
  ASSERT_TRUE(a.ok() && b.ok() && smoke.ok());
  ASSERT_EQ(a->runs.size(), 9u);
  ASSERT_EQ(b->runs.size(), 15u);
  for (const PlannedRun& run : a->runs) {
    const PlannedRun& same = Find(*b, run.variant, run.repeat);
    EXPECT_EQ(run.hash, same.hash);
    EXPECT_EQ(run.dir, same.dir);
    EXPECT_NE(run.hash, Find(*smoke, run.variant, run.repeat).hash);  // another profile, another run
  }
  EXPECT_NE(a->datasets[0].hash, smoke->datasets[0].hash);
  // Seeds differ between repeats, and two experiments share a dataset recipe.
  EXPECT_NE(Find(*a, "carnet128", 0).seed, Find(*a, "carnet128", 1).seed);
  auto imitation = MakePlanFromFile("experiments/specs/imitation_sim.json", Options("cpu"));
  ASSERT_TRUE(imitation.ok());
  EXPECT_EQ(imitation->datasets[0].dir, a->datasets[0].dir);
  EXPECT_EQ(JsonHash(Json::parse(R"({"b": 1, "a": [1, 2]})")), JsonHash(Json::parse(R"({"a": [1, 2], "b": 1})")));
  EXPECT_EQ(JsonHash(Json::parse("{}")).size(), 16u);
}

TEST(PlannerTest, TheSamePipelineInTwoExperimentsIsTheSameRun) {
  for (const char* profile : {"smoke", "cpu"}) {
    auto sim = MakePlanFromFile("experiments/specs/imitation_sim.json", Options(profile));
    auto latent = MakePlanFromFile("experiments/specs/ablation_latent.json", Options(profile));
    auto rnn = MakePlanFromFile("experiments/specs/ablation_rnn.json", Options(profile));
    ASSERT_TRUE(sim.ok() && latent.ok() && rnn.ok());
    for (int repeat = 0; repeat < 2; ++repeat) {
      const PlannedRun& a = Find(*sim, "carnet128", repeat);
      const PlannedRun& b = Find(*latent, "carnet128", repeat);
      EXPECT_EQ(a.seed, b.seed);
      EXPECT_EQ(a.seed, RepeatSeed(6001, repeat));  // specs/_common.json's suite seed
      EXPECT_EQ(a.stage_ids, b.stage_ids) << profile;
      EXPECT_EQ(a.stage_ids.size(), 3u);
      // Another seed, another architecture: other stages.
      EXPECT_NE(a.stage_ids[0], Find(*sim, "carnet128", 1 - repeat).stage_ids[0]);
      EXPECT_NE(a.stage_ids[0], Find(*latent, "carnet256", repeat).stage_ids[0]);
      // Both ablation_rnn variants share the autoencoder (it does not read the
      // recurrent cell: train/stage_store.h ModelFieldsRead), not the joint
      // stage: that one runs the ablation's fixed schedule.
      for (const char* cell : {"gru", "lstm"}) {
        EXPECT_EQ(Find(*rnn, cell, repeat).stage_ids[0], a.stage_ids[0]) << cell;
        EXPECT_NE(Find(*rnn, cell, repeat).stage_ids[1], a.stage_ids[1]) << cell;
      }
    }
  }
}

// The paper's LSTM-vs-GRU figure compares cells "trained under the same set
// of hyperparameters": in every profile both joint stages run all their epochs
// at one constant LR (no early stopping, no plateau decay, either of which
// reacts to the validation loss being compared), and differ only in the cell.
TEST(PlannerTest, AblationRnnJointStagesRunOneFixedScheduleForBothCells) {
  for (const char* profile : {"smoke", "cpu", "paper"}) {
    auto rnn = MakePlanFromFile("experiments/specs/ablation_rnn.json", Options(profile));
    ASSERT_TRUE(rnn.ok()) << rnn.status();
    for (int repeat = 0; repeat < 2; ++repeat) {
      Json gru = Find(*rnn, "gru", repeat).document, lstm = Find(*rnn, "lstm", repeat).document;
      const Json& joint = gru["stages"][1];
      ASSERT_EQ(joint["kind"], "carnet_joint");
      ASSERT_TRUE(joint.contains("epochs") || std::string(profile) == "paper") << profile;
      const int epochs = joint.value("epochs", 100);  // the paper profile keeps the kind's default
      EXPECT_GT(joint["patience_es"].get<int>(), epochs) << profile;
      EXPECT_GT(joint["patience_lr"].get<int>(), epochs) << profile;
      EXPECT_EQ(joint["min_improvement"], 0) << profile;
      if (std::string(profile) == "cpu") EXPECT_EQ(epochs, 80);
      EXPECT_EQ(lstm["model"]["rnn"], "lstm");
      gru["model"].erase("rnn");
      lstm["model"].erase("rnn");
      EXPECT_EQ(gru["stages"], lstm["stages"]) << profile;
      EXPECT_EQ(gru["model"], lstm["model"]) << profile;
    }
  }
}

TEST(PlannerTest, ExternalDatasetReplacesTheRecipeAndTheContextSaysSo) {
  auto stand_in = MakePlanFromFile("experiments/specs/imitation_real.json", Options("smoke"));
  ASSERT_TRUE(stand_in.ok()) << stand_in.status();
  EXPECT_NE(stand_in->record.context.find("real = no --dataset given: the simulator with its shifted appearance"),
            std::string::npos)
      << stand_in->record.context;
  PlanOptions o = Options("smoke");
  o.external_dataset = "/udacity/el_camino";
  auto real = MakePlanFromFile("experiments/specs/imitation_real.json", o);
  ASSERT_TRUE(real.ok()) << real.status();
  const DatasetPlan* d = nullptr;
  for (const DatasetPlan& p : real->datasets) {
    if (p.name == "real") d = &p;
  }
  ASSERT_NE(d, nullptr);
  EXPECT_TRUE(d->external);
  EXPECT_EQ(d->dir, "/udacity/el_camino");
  EXPECT_EQ(Find(*real, "carnet128", 0).document["data"]["dataset"], "/udacity/el_camino");
  EXPECT_NE(real->record.context.find("real = the dataset given by --dataset (/udacity/el_camino)"), std::string::npos);
  auto refused = MakePlanFromFile("experiments/specs/ablation_rnn.json", o);
  ASSERT_FALSE(refused.ok());
  EXPECT_NE(refused.status().message().find("takes no --dataset"), std::string::npos);
}

Json Tiny() {
  return Json::parse(R"({"experiment": "t", "title": "T", "seed": 3,
    "datasets": {"d": {"tool": "synthetic", "args": {"logs": 3}}},
    "base": {"data": {"dataset": "$d"}},
    "pipelines": {"p": [{"name": "s", "kind": "toy_regression"}]},
    "variants": [{"id": "a", "model": "A", "pipeline": "p", "stages": {"toy_regression": {"epochs": 9}}}],
    "profiles": {"smoke": {"description": "D.", "stages": {"*": {"epochs": 2, "max_train_batches": 1}}}},
    "tables": [{"name": "t", "title": "T", "metric": "metrics.val_loss", "metric_label": "L"}]})");
}

TEST(PlannerTest, ProfileStagePatchesWinOverVariantStagePatches) {
  auto plan = MakePlan(Tiny(), "tiny.json", Options("smoke"));
  ASSERT_TRUE(plan.ok()) << plan.status();
  ASSERT_EQ(plan->runs.size(), 5u);
  EXPECT_EQ(plan->runs[0].document["stages"][0]["epochs"], 2);
  EXPECT_EQ(plan->runs[0].document["stages"][0]["max_train_batches"], 1);
  EXPECT_EQ(plan->record.context,
            absl::StrCat("D. Data: d = synthetic (recipe ", plan->datasets[0].hash,
                         "). Splits: each recording split once by episode (70/15/15, data seed ", SplitSeed(3),
                         "), the same for every run; the run seeds vary initialisation, batch order and noise only. "
                         "5 seeds derived from seed 3."));
}

TEST(PlannerTest, SpecErrorsNameTheFileAndKey) {
  auto expect_error = [](const Json& spec, const std::string& profile, const std::string& message) {
    auto plan = MakePlan(spec, "tiny.json", Options(profile));
    ASSERT_FALSE(plan.ok()) << message;
    EXPECT_NE(plan.status().message().find(message), std::string::npos) << plan.status();
  };
  Json j = Tiny();
  j["colour"] = 1;
  expect_error(j, "smoke", "tiny.json.colour: unknown key");
  expect_error(Tiny(), "gpu", "tiny.json: no profile 'gpu' (profiles: smoke)");
  j = Tiny();
  j["variants"][0]["pipeline"] = "q";
  expect_error(j, "smoke", "tiny.json.variants[0].pipeline: no pipeline 'q'");
  j = Tiny();
  j["base"]["data"]["dataset"] = "$nope";
  expect_error(j, "smoke", "unknown dataset '$nope'");
  j = Tiny();
  j["datasets"]["d"]["tool"] = "camera";
  expect_error(j, "smoke", "tiny.json.datasets.d.tool: 'camera' is not one of");
  j = Tiny();
  j["profiles"]["smoke"]["stages"]["dqn"] = Json::object();
  expect_error(j, "smoke", "tiny.json.profiles.smoke.stages.dqn: no pipeline has this stage kind");
  j = Tiny();
  j["variants"][0]["stages"] = Json::parse(R"({"imitation": {}})");
  expect_error(j, "smoke", "tiny.json.variants[0].stages.imitation: pipeline 'p' has no stage of this kind");
  j = Tiny();
  j["base"]["seed"] = 1;
  expect_error(j, "smoke", "must not set \"stages\" or \"seed\"");
  j = Tiny();
  j["tables"][0]["variants"] = Json::parse(R"(["z"])");
  expect_error(j, "smoke", "unknown variant 'z'");
}

}  // namespace
}  // namespace carnet::experiments
