#include "reports/published.h"

#include <algorithm>

#include "absl/strings/str_cat.h"
#include "absl/strings/str_join.h"
#include "core/atomic_file.h"
#include "core/status_macros.h"
#include "nlohmann/json.hpp"

namespace carnet::reports {
namespace {

using nlohmann::json;

absl::Status FieldError(const std::string& what, const std::string& field, const std::string& problem) {
  return absl::InvalidArgumentError(absl::StrCat(what, ": field '", field, "' ", problem));
}

}  // namespace

const PublishedRow* PublishedTable::Find(const std::string& model) const {
  for (const PublishedRow& row : rows) {
    if (row.model == model) return &row;
  }
  return nullptr;
}

absl::StatusOr<const PublishedTable*> Published::Table(const std::string& key) const {
  auto it = tables.find(key);
  if (it == tables.end()) {
    std::vector<std::string> keys;
    for (const auto& [k, unused] : tables) keys.push_back(k);
    return absl::NotFoundError(
        absl::StrCat("published table '", key, "' not found; there are: ", absl::StrJoin(keys, ", ")));
  }
  return &it->second;
}

bool Published::HasClaim(const std::string& claim) const {
  return std::find(claims.begin(), claims.end(), claim) != claims.end();
}

absl::StatusOr<Published> ParsePublished(const std::string& json_text, const std::string& what) {
  json root = json::parse(json_text, nullptr, /*allow_exceptions=*/false);
  if (root.is_discarded() || !root.is_object()) {
    return absl::InvalidArgumentError(absl::StrCat(what, ": not a JSON object"));
  }
  Published out;
  if (root.contains("source") && root["source"].is_string()) out.source = root["source"];
  if (!root.contains("tables") || !root["tables"].is_object()) return FieldError(what, "tables", "missing or not an object");
  for (const auto& [key, table] : root["tables"].items()) {
    const std::string field = absl::StrCat("tables.", key);
    if (!table.is_object() || !table.contains("rows") || !table["rows"].is_array()) {
      return FieldError(what, field + ".rows", "missing or not an array");
    }
    PublishedTable t;
    t.caption = table.value("caption", "");
    t.paper_table = table.value("paper_table", "");
    t.metric = table.value("metric", "");
    for (size_t i = 0; i < table["rows"].size(); ++i) {
      const json& row = table["rows"][i];
      const std::string row_field = absl::StrCat(field, ".rows[", i, "]");
      if (!row.is_object() || !row.contains("model") || !row["model"].is_string() || !row.contains("mean") ||
          !row["mean"].is_number() || !row.contains("std") || !row["std"].is_number()) {
        return FieldError(what, row_field, "needs string 'model' and numbers 'mean', 'std'");
      }
      t.rows.push_back({row["model"].get<std::string>(), row["mean"].get<double>(), row["std"].get<double>()});
    }
    out.tables[key] = std::move(t);
  }
  if (root.contains("claims")) {
    if (!root["claims"].is_array()) return FieldError(what, "claims", "is not an array");
    for (const json& c : root["claims"]) {
      if (!c.is_string()) return FieldError(what, "claims", "holds a non-string");
      out.claims.push_back(c.get<std::string>());
    }
  }
  if (root.contains("parameter_counts_reference_code")) {
    for (const auto& [name, count] : root["parameter_counts_reference_code"].items()) {
      if (!count.is_number_integer()) {
        return FieldError(what, "parameter_counts_reference_code." + name, "is not an integer");
      }
      out.parameter_counts[name] = count.get<int64_t>();
    }
  }
  return out;
}

absl::StatusOr<Published> LoadPublished(const std::string& path) {
  ASSIGN_OR_RETURN(std::string text, ReadFile(path));
  return ParsePublished(text, path);
}

}  // namespace carnet::reports
