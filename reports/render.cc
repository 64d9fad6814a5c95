#include "reports/render.h"

#include <dirent.h>
#include <unistd.h>

#include <algorithm>
#include <map>
#include <optional>
#include <set>

#include "absl/strings/str_cat.h"
#include "absl/strings/str_format.h"
#include "absl/strings/str_join.h"
#include "core/atomic_file.h"
#include "core/json_fields.h"
#include "core/status_macros.h"
#include "reports/claims_figure.h"
#include "reports/claims_index.h"
#include "reports/experiment_record.h"
#include "reports/power_plan.h"
#include "reports/provenance.h"
#include "reports/run_dir.h"
#include "reports/stage_ends.h"
#include "reports/stats.h"
#include "reports/table_writer.h"

namespace carnet::reports {
namespace {

using nlohmann::json;

struct FinishedRun {
  uint64_t seed;
  int repeat;           // index among the variant's planned runs (s0, s1, ...)
  std::string rel_dir;  // relative to the output directory
  RunRecord record;     // the run the tables read
  // A DQN run's backbone training run (outcome.json "train_run_dir"), which
  // trained the representation stages; a training run trained its own.
  std::optional<RunRecord> backbone;
};

// The run that trained `run`'s representation stages.
const RunRecord& TrainingRun(const FinishedRun& run) { return run.backbone ? *run.backbone : run.record; }

// The rows of `stage` live in the run's own metrics, or else in its
// backbone's (a DQN run's representation stages).
const std::vector<EpochRow>& MetricsWithStage(const FinishedRun& run, const std::string& stage) {
  const auto& own = run.record.metrics;
  const bool has = std::any_of(own.begin(), own.end(), [&](const EpochRow& r) { return r.stage == stage; });
  return has ? own : TrainingRun(run).metrics;
}

using RunsByVariant = std::map<std::string, std::vector<FinishedRun>>;

// Where a planned run's outcome points, relative to the output directory:
// the run the tables read ("" until it has finished) and the run that trained
// its representation stages (the same, except for a DQN run).
struct OutcomeDirs {
  std::string run;
  std::string training;
};
OutcomeDirs FinishedRunDirs(const std::string& out_dir, const PlannedRunRecord& planned) {
  auto outcome = ReadJsonFile(absl::StrCat(out_dir, "/", planned.dir, "/", kOutcomeFile));
  if (!outcome.ok() || !outcome->is_object() || !(*outcome)["run_dir"].is_string()) return {};
  const std::string rel = (*outcome)["run_dir"].get<std::string>();
  if (!RunFinished(absl::StrCat(out_dir, "/", rel))) return {};
  const auto training = outcome->find("train_run_dir");
  return {rel, training != outcome->end() && training->is_string() ? training->get<std::string>() : rel};
}

// The first variant with planned runs of which none has finished ("" when
// every variant has one): its tables cannot be rendered yet.
std::string VariantWithoutFinishedRun(const std::string& out_dir, const ExperimentRecord& record) {
  std::map<std::string, int> finished;
  for (const PlannedRunRecord& planned : record.runs) {
    finished[planned.variant] += FinishedRunDirs(out_dir, planned).run.empty() ? 0 : 1;
  }
  for (const auto& [variant, n] : finished) {
    if (n == 0) return variant;
  }
  return "";
}

std::vector<const VariantInfo*> Selected(const ExperimentRecord& record, const std::vector<std::string>& subset) {
  std::vector<const VariantInfo*> out;
  if (subset.empty()) {
    for (const VariantInfo& v : record.variants) out.push_back(&v);
    return out;
  }
  for (const std::string& id : subset) {
    for (const VariantInfo& v : record.variants) {
      if (v.id == id) out.push_back(&v);
    }
  }
  return out;
}

std::vector<std::string> SortedPngs(const std::string& dir) {
  std::vector<std::string> files;
  DIR* d = opendir(dir.c_str());
  if (d == nullptr) return files;
  while (dirent* e = readdir(d)) {
    const std::string name = e->d_name;
    if (name.size() > 4 && name.substr(name.size() - 4) == ".png") files.push_back(dir + "/" + name);
  }
  closedir(d);
  std::sort(files.begin(), files.end());
  return files;
}

// The reference rows of `file` in every finished run of `variants`, their
// value of `metric` (CONTRACTS.md "Reference rows"): one value per driver and
// distinct seed (rows repeated by several runs, e.g. an unseeded driver in
// every run, count once), drivers in first-seen order. A run without the
// file adds nothing; a damaged file is an error naming it.
absl::StatusOr<std::vector<ReferenceResult>> CollectReferences(const std::string& out_dir, const std::string& file,
                                                               const std::string& metric,
                                                               const std::vector<const VariantInfo*>& variants,
                                                               const RunsByVariant& runs) {
  std::vector<ReferenceResult> refs;
  std::set<std::pair<std::string, std::string>> seen;  // (id, seed or "")
  for (const VariantInfo* v : variants) {
    auto it = runs.find(v->id);
    if (it == runs.end()) continue;
    for (const FinishedRun& run : it->second) {
      const std::string rel = absl::StrCat(run.rel_dir, "/", file);
      const std::string path = absl::StrCat(out_dir, "/", rel);
      if (access(path.c_str(), F_OK) != 0) continue;
      ASSIGN_OR_RETURN(const json doc, ReadJsonFile(path));
      JsonFields f(doc, path);
      RETURN_IF_ERROR(f.Check({"rows"}));
      ASSIGN_OR_RETURN(auto rows, f.Array("rows"));
      for (const auto& [row, where] : rows) {
        JsonFields rf(*row, where);
        RETURN_IF_ERROR(rf.Check({"id", "model", "seed", "metrics", "evaluation"}));
        ASSIGN_OR_RETURN(const std::string id, rf.String("id"));
        ASSIGN_OR_RETURN(const std::string model, rf.String("model"));
        const bool seeded = row->contains("seed");
        uint64_t seed = 0;
        if (seeded) {
          ASSIGN_OR_RETURN(seed, rf.Uint("seed"));
        }
        ASSIGN_OR_RETURN(const json metrics, rf.Object("metrics"));
        if (!seen.insert({id, seeded ? absl::StrCat(seed) : ""}).second) continue;
        ASSIGN_OR_RETURN(const double value, ExtractMetric(RunRecord{where, json{{"metrics", metrics}}, {}}, metric));
        auto ref = std::find_if(refs.begin(), refs.end(), [&](const ReferenceResult& r) { return r.id == id; });
        if (ref == refs.end()) ref = refs.insert(refs.end(), ReferenceResult{id, model, seeded, {}});
        ref->runs.push_back({seed, value, rel, ""});
      }
    }
  }
  return refs;
}

absl::StatusOr<RenderedTable> MakeTable(const std::string& out_dir, const ExperimentRecord& record,
                                        const TableSpec& spec, const RunsByVariant& runs,
                                        const Published& published) {
  TableInput in = spec.layout;
  in.context = absl::StrCat(record.context, record.context.empty() ? "" : " ", "Profile `", record.profile, "`.");
  if (record.profile == kUnassessedProfile) in.not_assessed = absl::StrCat(record.profile, " profile");
  for (const VariantInfo* v : Selected(record, spec.variants)) {
    // The paper's value only where the table sits beside a published one.
    VariantResult row{v->id, v->model, spec.layout.published_table.empty() ? "" : v->paper_model, {}};
    auto it = runs.find(v->id);
    if (it != runs.end()) {
      for (const FinishedRun& run : it->second) {
        ASSIGN_OR_RETURN(double value, ExtractMetric(run.record, spec.metric));
        row.runs.push_back({run.seed, value, run.rel_dir, FailedHealthChecks(TrainingRun(run).result)});
      }
    }
    in.rows.push_back(std::move(row));
  }
  if (!spec.reference_rows.empty()) {
    ASSIGN_OR_RETURN(in.references, CollectReferences(out_dir, spec.reference_rows, spec.metric,
                                                      Selected(record, spec.variants), runs));
  }
  return RenderTable(in, published);
}

// Returns the figure's path, "" when its inputs are absent (reason in *skip).
absl::StatusOr<std::string> MakeFigure(const std::string& out_dir, const ExperimentRecord& record,
                                       const FigureSpec& spec, const RunsByVariant& runs,
                                       const GnuplotOptions& gnuplot, std::string* skip) {
  const std::string rel = absl::StrCat("figures/", spec.name, ".png");
  const std::string png = absl::StrCat(out_dir, "/", rel);
  if (spec.kind == "curves") {
    CurvePlot plot;
    plot.title = spec.title;
    plot.y_label = spec.y_label;
    plot.x_label = spec.x_label;
    plot.log_y = spec.log_y;
    plot.y_fit_from = spec.y_fit_from;
    for (const VariantInfo* v : Selected(record, spec.variants)) {
      auto it = runs.find(v->id);
      if (it == runs.end()) continue;
      std::vector<std::vector<EpochRow>> metrics;
      for (const FinishedRun& run : it->second) metrics.push_back(MetricsWithStage(run, spec.stage));
      auto series = AggregateCurve(absl::StrCat(v->model, " (n=", metrics.size(), ")"), metrics, spec.stage,
                                   spec.column);
      if (series.ok()) {
        plot.series.push_back(std::move(*series));
      } else if (!absl::IsNotFound(series.status())) {
        return series.status();
      }
    }
    if (plot.series.empty()) {
      *skip = absl::StrCat("no finished run has stage '", spec.stage, "' with column '", spec.column, "'");
      return std::string();
    }
    if (!spec.reference_rows.empty()) {
      ASSIGN_OR_RETURN(const std::vector<ReferenceResult> refs,
                       CollectReferences(out_dir, spec.reference_rows, spec.reference_metric,
                                         Selected(record, spec.variants), runs));
      for (const ReferenceResult& r : refs) {
        std::vector<double> values;
        for (const RunValue& v : r.runs) values.push_back(v.value);
        plot.levels.push_back({absl::StrCat(r.model, r.seeded ? absl::StrCat(" (n=", values.size(), ")") : ""),
                               Mean(values)});
      }
    }
    RETURN_IF_ERROR(PlotCurves(plot, png, gnuplot));
    return rel;
  }
  if (spec.kind == "class_histogram") {
    for (const VariantInfo& v : record.variants) {
      auto it = runs.find(v.id);
      if (it == runs.end() || it->second.empty()) continue;
      const std::string path = absl::StrCat(it->second.front().record.dir, "/", spec.file);
      auto splits = ReadJsonFile(path);
      if (!splits.ok()) continue;
      BarChart chart;
      chart.title = spec.title;
      chart.y_label = "fraction of windows";
      for (const char* acc : {"brake", "coast", "accel"}) {
        for (const char* steer : {"left", "straight", "right"}) chart.categories.push_back(absl::StrCat(acc, "/", steer));
      }
      for (const char* split : {"train", "val", "test"}) {
        const json& s = (*splits)[split];
        if (!s.is_object() || !s["window_action_classes"].is_array() || s["window_action_classes"].size() != 9) {
          return absl::DataLossError(absl::StrCat(path, ": ", split, ".window_action_classes is not 9 counts"));
        }
        double total = 0;
        std::vector<double> counts;
        for (const json& c : s["window_action_classes"]) counts.push_back(c.get<double>());
        for (double c : counts) total += c;
        for (double& c : counts) c = total > 0 ? c / total : 0;
        chart.groups.push_back(absl::StrCat(split, " (", static_cast<int64_t>(total), ")"));
        chart.values.push_back(counts);
      }
      RETURN_IF_ERROR(PlotBars(chart, png, gnuplot));
      return rel;
    }
    *skip = absl::StrCat("no finished run has ", spec.file);
    return std::string();
  }
  // strips
  std::vector<StripRow> rows;
  for (const VariantInfo* v : Selected(record, spec.variants)) {
    auto it = runs.find(v->id);
    if (it == runs.end() || it->second.empty()) continue;
    const FinishedRun& first = it->second.front();
    std::vector<std::string> pngs = SortedPngs(absl::StrCat(first.record.dir, "/", spec.samples));
    if (pngs.empty() && first.backbone) pngs = SortedPngs(absl::StrCat(first.backbone->dir, "/", spec.samples));
    if (pngs.empty()) continue;
    if (static_cast<int>(pngs.size()) > spec.max_images) pngs.resize(spec.max_images);
    ASSIGN_OR_RETURN(StripRow row, LoadStripRow(v->model, pngs));
    rows.push_back(std::move(row));
  }
  if (rows.empty()) {
    *skip = absl::StrCat("no finished run has PNGs in ", spec.samples, "/");
    return std::string();
  }
  RETURN_IF_ERROR(WriteStrip(rows, png, LabelledStripStyle()));
  return rel;
}

// Draws one figure into `md`: its heading and image, or a line saying why it
// was not drawn (inputs absent: summary->skipped; an error such as no
// gnuplot: summary->figure_errors; the tables are written either way).
void AppendFigure(const std::string& out_dir, const ExperimentRecord& record, const FigureSpec& spec,
                  const RunsByVariant& runs, const GnuplotOptions& gnuplot, RenderSummary* summary, std::string* md) {
  std::string skip;
  auto figure = MakeFigure(out_dir, record, spec, runs, gnuplot, &skip);
  if (!figure.ok()) {
    summary->figure_errors.push_back(absl::StrCat(spec.name, ": ", figure.status().ToString()));
    absl::StrAppend(md, "- ", spec.title, ": not drawn: ", figure.status().message(), "\n");
  } else if (figure->empty()) {
    summary->skipped.push_back(absl::StrCat(spec.name, ": ", skip));
    absl::StrAppend(md, "- ", spec.title, ": not drawn: ", skip, "\n");
  } else {
    summary->figures.push_back(*figure);
    absl::StrAppend(md, "### ", spec.title, "\n\n![", spec.title, "](", *figure, ")\n\n");
  }
}

// Every health check (train/health.h) each finished run recorded, one row per
// check, and what each check measures; "" when no run recorded any.
std::string HealthSection(const ExperimentRecord& record, const RunsByVariant& runs) {
  std::string rows;
  std::map<std::string, std::string> what;  // check -> its description
  int failed = 0;
  for (const VariantInfo& v : record.variants) {
    auto it = runs.find(v.id);
    if (it == runs.end()) continue;
    for (const FinishedRun& run : it->second) {
      for (const RecordedHealthCheck& c : HealthChecks(TrainingRun(run).result)) {
        failed += c.ok ? 0 : 1;
        what.emplace(c.name, c.what);
        absl::StrAppend(&rows, "| ", v.model, " | s", run.repeat, " | ", c.stage, " | `", c.name, "` | ",
                        absl::StrFormat("%.4g", c.value), " | ", c.at_least ? ">= " : "<= ",
                        absl::StrFormat("%.4g", c.bound), " | ", c.ok ? "ok" : "**fails** †", " |\n");
      }
    }
  }
  if (rows.empty()) return "";
  std::string md = absl::StrCat(
      "## Health checks\n\nEach stage checks its finished model for a degenerate solution; a run that fails one is "
      "marked † in the tables above and counted in each claim's line. ",
      failed == 0 ? "Every check passed." : absl::StrCat(failed, failed == 1 ? " check fails." : " checks fail."),
      "\n\n");
  for (const auto& [name, description] : what) absl::StrAppend(&md, "- `", name, "`: ", description, ".\n");
  absl::StrAppend(&md, "\n| Model | Seed | Stage | Check | Value | Healthy | |\n|:--|:--|:--|:--|--:|:--|:--|\n", rows,
                  "\n");
  return md;
}

// The representation stages of every finished run: the plateau-or-cap table
// (reports/stage_ends.h) and one validation curve per stage, over the
// variants. An autoencoder stage plots 1 - MS-SSIM, which compares across
// image losses; the others their validation loss, on which they stop.
absl::StatusOr<std::string> StageSection(const std::string& out_dir, const ExperimentRecord& record,
                                         const RunsByVariant& runs, const GnuplotOptions& gnuplot,
                                         RenderSummary* summary) {
  std::vector<LabelledStageEnds> table;
  std::vector<std::pair<std::string, std::string>> stages;  // (name, kind) in first-seen order
  for (const VariantInfo& v : record.variants) {
    auto it = runs.find(v.id);
    if (it == runs.end()) continue;
    for (const FinishedRun& run : it->second) {
      ASSIGN_OR_RETURN(std::vector<StageEnd> ends, RepresentationStageEnds(TrainingRun(run)));
      for (const StageEnd& e : ends) {
        if (std::find(stages.begin(), stages.end(), std::make_pair(e.stage, e.kind)) == stages.end()) {
          stages.emplace_back(e.stage, e.kind);
        }
      }
      table.push_back({v.model, run.repeat, std::move(ends)});
    }
  }
  std::string md = StageEndsMarkdown(table);
  if (md.empty()) return md;
  for (const auto& [stage, kind] : stages) {
    FigureSpec spec;
    spec.kind = "curves";
    spec.name = absl::StrCat("stage_", stage);
    spec.stage = stage;
    const bool image = kind == "ae_pretrain";
    spec.column = image ? "1-val_ms_ssim" : "val_loss";
    spec.y_label = image ? "validation 1 - MS-SSIM" : "validation loss";
    spec.title = absl::StrCat("Stage ", stage, " (", kind, "): ", spec.y_label);
    const bool drawn_above = std::any_of(record.figures.begin(), record.figures.end(), [&](const FigureSpec& f) {
      return f.kind == "curves" && f.stage == spec.stage && f.column == spec.column;
    });
    if (drawn_above) continue;
    AppendFigure(out_dir, record, spec, runs, gnuplot, summary, &md);
  }
  return md;
}

}  // namespace

absl::StatusOr<RenderSummary> RenderExperiment(const std::string& out_dir, const Published& published,
                                               const GnuplotOptions& gnuplot) {
  ASSIGN_OR_RETURN(ExperimentRecord record, LoadExperimentRecord(out_dir));
  RenderSummary summary;
  summary.runs_planned = static_cast<int>(record.runs.size());
  RunsByVariant runs;
  std::map<std::string, int> planned_per_variant;
  for (const PlannedRunRecord& planned : record.runs) {
    const int repeat = planned_per_variant[planned.variant]++;
    const OutcomeDirs dirs = FinishedRunDirs(out_dir, planned);
    if (dirs.run.empty()) continue;
    ASSIGN_OR_RETURN(RunRecord run, LoadRun(absl::StrCat(out_dir, "/", dirs.run)));
    std::optional<RunRecord> backbone;
    if (dirs.training != dirs.run) {
      ASSIGN_OR_RETURN(backbone, LoadRun(absl::StrCat(out_dir, "/", dirs.training)));
    }
    runs[planned.variant].push_back({planned.seed, repeat, dirs.run, std::move(run), std::move(backbone)});
    ++summary.runs_finished;
  }

  std::string readme = absl::StrCat("# ", record.title, "\n\n", record.context, record.context.empty() ? "" : "\n\n",
                                    "Experiment `", record.experiment, "`, profile `", record.profile, "`: ",
                                    summary.runs_finished, " of ", summary.runs_planned,
                                    " planned runs finished. Regenerate tables and figures without training: "
                                    "`bazel run //reports:render -- --out=<this directory>`.\n\n");
  // A reading of the results, written by a person, sits beside the README.
  if (access(absl::StrCat(out_dir, "/", kReadingFile).c_str(), F_OK) == 0) {
    absl::StrAppend(&readme, "What these results say, read by a person: [", kReadingFile, "](", kReadingFile,
                    ").\n\n");
  }
  for (const TableSpec& spec : record.tables) {
    ASSIGN_OR_RETURN(RenderedTable table, MakeTable(out_dir, record, spec, runs, published));
    RETURN_IF_ERROR(WriteTable(out_dir + "/tables", spec.layout.name, table));
    for (const char* ext : {".md", ".tex", ".csv", "_claims.csv"}) {
      summary.tables.push_back(absl::StrCat("tables/", spec.layout.name, ext));
    }
    absl::StrAppend(&readme, table.section, "\nFiles: [Markdown](tables/", spec.layout.name,
                    ".md), [LaTeX](tables/", spec.layout.name, ".tex), [CSV](tables/", spec.layout.name,
                    ".csv), [claims CSV](tables/", spec.layout.name, "_claims.csv).\n\n");
    for (const ClaimResult& c : table.claims) summary.claims.push_back({record.experiment, record.profile, spec.metric, c});
  }
  ASSIGN_OR_RETURN(std::string claims, ClaimsSummaryMarkdown(summary.claims, "this experiment"));
  if (!claims.empty()) absl::StrAppend(&readme, claims, "\n");
  absl::StrAppend(&readme, PowerPlanMarkdown(summary.claims));
  absl::StrAppend(&readme, HealthSection(record, runs));
  if (!record.figures.empty()) absl::StrAppend(&readme, "## Figures\n\n");
  for (const FigureSpec& spec : record.figures) {
    AppendFigure(out_dir, record, spec, runs, gnuplot, &summary, &readme);
  }
  ASSIGN_OR_RETURN(std::string stages, StageSection(out_dir, record, runs, gnuplot, &summary));
  absl::StrAppend(&readme, stages);
  ASSIGN_OR_RETURN(Provenance provenance, CollectProvenance(out_dir));
  if (!provenance.runs.empty()) absl::StrAppend(&readme, "\n", provenance.Markdown());
  RETURN_IF_ERROR(WriteFileAtomically(out_dir + "/README.md", readme));
  return summary;
}


absl::StatusOr<TreeSummary> RenderTree(const std::string& tree_dir, const Published& published,
                                       const GnuplotOptions& gnuplot) {
  TreeSummary tree;
  const std::vector<std::string> found = ExperimentDirsBelow(tree_dir);
  if (found.empty()) {
    return absl::NotFoundError(absl::StrCat(tree_dir, ": no experiment output directory (with ",
                                            kExperimentRecordFile, ") below it"));
  }
  std::vector<SummaryEntry> claims;
  std::string index;
  for (const std::string& rel : found) {
    const std::string dir = absl::StrCat(tree_dir, "/", rel);
    // An experiment still training (e.g. in another batch of a suite) waits,
    // named in the index, until every variant has a finished run.
    ASSIGN_OR_RETURN(ExperimentRecord record, LoadExperimentRecord(dir));
    if (const std::string variant = VariantWithoutFinishedRun(dir, record); !variant.empty()) {
      absl::StrAppend(&index, "- ", rel, ": not rendered yet, variant '", variant, "' has no finished run\n");
      tree.waiting.push_back(rel);
      continue;
    }
    tree.experiments.push_back(rel);
    ASSIGN_OR_RETURN(RenderSummary s, RenderExperiment(dir, published, gnuplot));
    for (SummaryEntry e : s.claims) {
      e.experiment = rel;  // the path names the profile too, and is where the runs are
      claims.push_back(std::move(e));
    }
    absl::StrAppend(&index, "- [", rel, "](", rel, "/README.md): ", s.runs_finished, " of ", s.runs_planned,
                    " planned runs finished\n");
    tree.rendered.push_back(std::move(s));
  }
  ASSIGN_OR_RETURN(std::string summary, ClaimsSummaryMarkdown(claims, "this tree"));
  // The parameter ratio is answered by //tools:param_count, in params/.
  ASSIGN_OR_RETURN(tree.outside, ReadParamClaims(absl::StrCat(tree_dir, "/params"), "params"));
  const std::vector<OutsideClaim>& outside = tree.outside;
  // The claims on the paper's scale, a figure under the index (none where nothing is tested, e.g. smoke).
  const ClaimsFigure figure = MakeClaimsFigure(published.claims, claims, outside);
  std::string figure_md;
  if (!figure.plot.rows.empty()) {
    const absl::Status plotted = PlotIntervals(figure.plot, absl::StrCat(tree_dir, "/", kClaimsFigure), gnuplot);
    if (plotted.ok()) {
      figure_md = ClaimsFigureMarkdown(figure);
    } else {
      tree.figure_errors.push_back(absl::StrCat(kClaimsFigure, ": ", plotted.ToString()));
    }
  }
  const std::string md =
      absl::StrCat("# Paper claims across the experiments of this tree\n\n",
                   "Written by `bazel run //reports:render -- --tree=<this directory>` from the experiments below "
                   "and their run directories alone.\n\n",
                   index, "\n", ClaimsIndexMarkdown(published.claims, claims, outside), figure_md,
                   summary.empty() ? "No table of these experiments tests a paper claim.\n" : summary, "\n",
                   PowerPlanMarkdown(claims));
  RETURN_IF_ERROR(WriteFileAtomically(absl::StrCat(tree_dir, "/CLAIMS.md"), md));
  return tree;
}

}  // namespace carnet::reports
