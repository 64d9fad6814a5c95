#include "reports/experiment_record.h"

#include <dirent.h>
#include <unistd.h>

#include <algorithm>
#include <set>

#include "absl/strings/str_cat.h"
#include "core/status_macros.h"
#include "core/json_fields.h"
#include "reports/run_dir.h"

namespace carnet::reports {
namespace {

using nlohmann::json;

// Variant lists of tables and figures must name declared variants.
absl::Status CheckVariants(const std::vector<std::string>& listed, const std::set<std::string>& known,
                           const std::string& where) {
  for (const std::string& v : listed) {
    if (known.count(v) == 0) return absl::InvalidArgumentError(absl::StrCat(where, ": unknown variant '", v, "'"));
  }
  return absl::OkStatus();
}

}  // namespace

absl::StatusOr<TableSpec> ParseTableSpec(const json& j, const std::string& where) {
  JsonFields f(j, where);
  RETURN_IF_ERROR(f.Check({"name", "title", "metric", "metric_label", "metric_note", "unit", "published_table",
                           "decimals", "note", "variants", "claims", "reference_rows"}));
  TableSpec t;
  ASSIGN_OR_RETURN(t.layout.name, f.String("name"));
  ASSIGN_OR_RETURN(t.layout.title, f.String("title"));
  ASSIGN_OR_RETURN(t.metric, f.String("metric"));
  ASSIGN_OR_RETURN(t.layout.metric_label, f.String("metric_label"));
  ASSIGN_OR_RETURN(t.layout.metric_note, f.String("metric_note", ""));
  ASSIGN_OR_RETURN(t.layout.unit, f.String("unit", ""));
  ASSIGN_OR_RETURN(t.layout.published_table, f.String("published_table", ""));
  ASSIGN_OR_RETURN(t.layout.note, f.String("note", ""));
  ASSIGN_OR_RETURN(t.reference_rows, f.String("reference_rows", ""));
  ASSIGN_OR_RETURN(int64_t decimals, f.Int("decimals", 2));
  t.layout.decimals = static_cast<int>(decimals);
  ASSIGN_OR_RETURN(t.variants, f.Strings("variants"));
  ASSIGN_OR_RETURN(auto claims, f.Array("claims"));
  for (const auto& [c, path] : claims) {
    JsonFields cf(*c, path);
    RETURN_IF_ERROR(cf.Check({"claim", "part", "test", "a", "b", "relative", "margin", "margin_why"}));
    ClaimTest test;
    ASSIGN_OR_RETURN(test.claim, cf.String("claim"));
    ASSIGN_OR_RETURN(test.part, cf.String("part", ""));
    ASSIGN_OR_RETURN(std::string kind, cf.String("test"));
    auto parsed = ParseClaimKind(kind);
    if (!parsed.ok()) return absl::InvalidArgumentError(absl::StrCat(cf.Path("test"), ": ", parsed.status().message()));
    test.kind = *parsed;
    ASSIGN_OR_RETURN(test.a, cf.String("a"));
    ASSIGN_OR_RETURN(test.b, cf.String("b"));
    ASSIGN_OR_RETURN(test.relative, cf.Bool("relative", false));
    // An equivalence claim needs its margin and the reason for it; the other
    // kinds test against 0 and take none.
    if (test.kind == ClaimKind::kNoGain) {
      ASSIGN_OR_RETURN(test.margin, cf.Double("margin"));
      if (!(test.margin > 0)) {
        return absl::InvalidArgumentError(absl::StrCat(cf.Path("margin"), ": ", test.margin, " is not > 0"));
      }
      ASSIGN_OR_RETURN(test.margin_why, cf.String("margin_why"));
    } else if (c->contains("margin") || c->contains("margin_why")) {
      return absl::InvalidArgumentError(
          absl::StrCat(cf.Path("margin"), ": only no_gain claims (equivalence tests) take a margin"));
    }
    t.layout.claims.push_back(test);
  }
  return t;
}

absl::StatusOr<FigureSpec> ParseFigureSpec(const json& j, const std::string& where) {
  JsonFields f(j, where);
  FigureSpec s;
  ASSIGN_OR_RETURN(s.kind, f.String("kind"));
  if (s.kind == "curves") {
    RETURN_IF_ERROR(f.Check({"kind", "name", "title", "stage", "column", "y_label", "x_label", "log_y", "y_fit_from",
                             "variants", "reference_rows", "reference_metric"}));
    ASSIGN_OR_RETURN(s.stage, f.String("stage"));
    ASSIGN_OR_RETURN(s.column, f.String("column"));
    ASSIGN_OR_RETURN(s.y_label, f.String("y_label", s.column));
    ASSIGN_OR_RETURN(s.x_label, f.String("x_label", s.x_label));
    ASSIGN_OR_RETURN(s.log_y, f.Bool("log_y", false));
    ASSIGN_OR_RETURN(s.reference_rows, f.String("reference_rows", ""));
    ASSIGN_OR_RETURN(s.reference_metric, f.String("reference_metric", ""));
    if (s.reference_rows.empty() != s.reference_metric.empty()) {
      return absl::InvalidArgumentError(
          absl::StrCat(f.Path("reference_rows"), ": reference_rows and reference_metric go together"));
    }
    if (j.contains("y_fit_from")) {
      ASSIGN_OR_RETURN(const double from, f.Double("y_fit_from"));
      s.y_fit_from = from;
    }
  } else if (s.kind == "class_histogram") {
    RETURN_IF_ERROR(f.Check({"kind", "name", "title", "file"}));
    ASSIGN_OR_RETURN(s.file, f.String("file", s.file));
  } else if (s.kind == "strips") {
    RETURN_IF_ERROR(f.Check({"kind", "name", "title", "samples", "max_images", "variants"}));
    ASSIGN_OR_RETURN(s.samples, f.String("samples"));
    ASSIGN_OR_RETURN(int64_t max_images, f.Int("max_images", s.max_images));
    s.max_images = static_cast<int>(max_images);
  } else {
    return absl::InvalidArgumentError(
        absl::StrCat(f.Path("kind"), ": '", s.kind, "' is not one of: curves, class_histogram, strips"));
  }
  ASSIGN_OR_RETURN(s.name, f.String("name"));
  ASSIGN_OR_RETURN(s.title, f.String("title"));
  ASSIGN_OR_RETURN(s.variants, f.Strings("variants"));
  return s;
}

absl::StatusOr<ExperimentRecord> ParseExperimentRecord(const json& j, const std::string& where) {
  JsonFields f(j, where);
  RETURN_IF_ERROR(f.Check({"experiment", "title", "profile", "context", "variants", "runs", "tables", "figures"}));
  ExperimentRecord r;
  ASSIGN_OR_RETURN(r.experiment, f.String("experiment"));
  ASSIGN_OR_RETURN(r.title, f.String("title"));
  ASSIGN_OR_RETURN(r.profile, f.String("profile"));
  ASSIGN_OR_RETURN(r.context, f.String("context", ""));
  std::set<std::string> ids;
  ASSIGN_OR_RETURN(auto variants, f.Array("variants"));
  for (const auto& [v, path] : variants) {
    JsonFields vf(*v, path);
    RETURN_IF_ERROR(vf.Check({"id", "model", "paper_model"}));
    VariantInfo info;
    ASSIGN_OR_RETURN(info.id, vf.String("id"));
    ASSIGN_OR_RETURN(info.model, vf.String("model"));
    ASSIGN_OR_RETURN(info.paper_model, vf.String("paper_model", ""));
    if (!ids.insert(info.id).second) {
      return absl::InvalidArgumentError(absl::StrCat(path, ".id: duplicate variant '", info.id, "'"));
    }
    r.variants.push_back(info);
  }
  ASSIGN_OR_RETURN(auto runs, f.Array("runs"));
  for (const auto& [run, path] : runs) {
    JsonFields rf(*run, path);
    RETURN_IF_ERROR(rf.Check({"variant", "seed", "dir"}));
    PlannedRunRecord p;
    ASSIGN_OR_RETURN(p.variant, rf.String("variant"));
    ASSIGN_OR_RETURN(p.seed, rf.Uint("seed"));
    ASSIGN_OR_RETURN(p.dir, rf.String("dir"));
    RETURN_IF_ERROR(CheckVariants({p.variant}, ids, path));
    r.runs.push_back(p);
  }
  ASSIGN_OR_RETURN(auto tables, f.Array("tables"));
  for (const auto& [t, path] : tables) {
    ASSIGN_OR_RETURN(TableSpec spec, ParseTableSpec(*t, path));
    RETURN_IF_ERROR(CheckVariants(spec.variants, ids, path + ".variants"));
    for (const ClaimTest& c : spec.layout.claims) RETURN_IF_ERROR(CheckVariants({c.a, c.b}, ids, path + ".claims"));
    r.tables.push_back(std::move(spec));
  }
  ASSIGN_OR_RETURN(auto figures, f.Array("figures"));
  for (const auto& [fig, path] : figures) {
    ASSIGN_OR_RETURN(FigureSpec spec, ParseFigureSpec(*fig, path));
    RETURN_IF_ERROR(CheckVariants(spec.variants, ids, path + ".variants"));
    r.figures.push_back(std::move(spec));
  }
  return r;
}

absl::StatusOr<ExperimentRecord> LoadExperimentRecord(const std::string& out_dir) {
  const std::string path = absl::StrCat(out_dir, "/", kExperimentRecordFile);
  ASSIGN_OR_RETURN(json j, ReadJsonFile(path));
  return ParseExperimentRecord(j, path);
}

json ExperimentRecordJson(const ExperimentRecord& record, const json& tables, const json& figures) {
  json variants = json::array();
  for (const VariantInfo& v : record.variants) {
    json e = {{"id", v.id}, {"model", v.model}};
    if (!v.paper_model.empty()) e["paper_model"] = v.paper_model;
    variants.push_back(e);
  }
  json runs = json::array();
  for (const PlannedRunRecord& r : record.runs) runs.push_back({{"variant", r.variant}, {"seed", r.seed}, {"dir", r.dir}});
  return {{"experiment", record.experiment}, {"title", record.title}, {"profile", record.profile},
          {"context", record.context}, {"variants", variants}, {"runs", runs}, {"tables", tables},
          {"figures", figures}};
}

namespace {

void FindExperiments(const std::string& root, const std::string& rel, std::vector<std::string>* out) {
  const std::string dir = rel.empty() ? root : absl::StrCat(root, "/", rel);
  if (access(absl::StrCat(dir, "/", kExperimentRecordFile).c_str(), F_OK) == 0) {
    out->push_back(rel.empty() ? "." : rel);
    return;
  }
  DIR* d = opendir(dir.c_str());
  if (d == nullptr) return;
  std::vector<std::string> children;
  while (dirent* e = readdir(d)) {
    const std::string name = e->d_name;
    if (name == "." || name == ".." || e->d_type != DT_DIR) continue;
    children.push_back(name);
  }
  closedir(d);
  std::sort(children.begin(), children.end());
  for (const std::string& c : children) FindExperiments(root, rel.empty() ? c : absl::StrCat(rel, "/", c), out);
}

}  // namespace

std::vector<std::string> ExperimentDirsBelow(const std::string& root) {
  std::vector<std::string> out;
  FindExperiments(root, "", &out);
  return out;
}

}  // namespace carnet::reports
