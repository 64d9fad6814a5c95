#include "reports/published.h"

#include <algorithm>

#include "absl/strings/str_cat.h"
#include "absl/strings/str_join.h"
#include "core/atomic_file.h"
#include "core/json_fields.h"
#include "core/status_macros.h"
#include "nlohmann/json.hpp"

namespace carnet::reports {
namespace {

using nlohmann::json;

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
  const json root = json::parse(json_text, nullptr, /*allow_exceptions=*/false);
  if (root.is_discarded() || !root.is_object()) {
    return absl::InvalidArgumentError(absl::StrCat(what, ": not a JSON object"));
  }
  // Strict at every level (core/json_fields.h): a misspelt key is an error
  // naming its path, not a field silently left at its default.
  const JsonFields top(root, what);
  RETURN_IF_ERROR(top.Check(
      {"source", "tables", "claims", "parameter_counts_source", "parameter_counts_reference_code"}));
  Published out;
  ASSIGN_OR_RETURN(out.source, top.String("source", ""));
  if (!root.contains("tables")) return absl::InvalidArgumentError(absl::StrCat(what, ".tables: missing"));
  ASSIGN_OR_RETURN(const json tables, top.Object("tables"));
  for (const auto& [key, table] : tables.items()) {
    const JsonFields t(table, absl::StrCat(what, ".tables.", key));
    RETURN_IF_ERROR(t.Check({"caption", "paper_table", "metric", "rows"}));
    PublishedTable parsed;
    ASSIGN_OR_RETURN(parsed.caption, t.String("caption", ""));
    ASSIGN_OR_RETURN(parsed.paper_table, t.String("paper_table", ""));
    ASSIGN_OR_RETURN(parsed.metric, t.String("metric", ""));
    if (!table.contains("rows")) return absl::InvalidArgumentError(absl::StrCat(what, ".tables.", key, ".rows: missing"));
    ASSIGN_OR_RETURN(auto rows, t.Array("rows"));
    for (const auto& [row, where] : rows) {
      const JsonFields r(*row, where);
      RETURN_IF_ERROR(r.Check({"model", "mean", "std"}));
      PublishedRow parsed_row;
      ASSIGN_OR_RETURN(parsed_row.model, r.String("model"));
      ASSIGN_OR_RETURN(parsed_row.mean, r.Double("mean"));
      ASSIGN_OR_RETURN(parsed_row.std, r.Double("std"));
      parsed.rows.push_back(std::move(parsed_row));
    }
    out.tables[key] = std::move(parsed);
  }
  ASSIGN_OR_RETURN(out.claims, top.Strings("claims"));
  ASSIGN_OR_RETURN(out.parameter_counts_source, top.String("parameter_counts_source", ""));
  ASSIGN_OR_RETURN(const json counts, top.Object("parameter_counts_reference_code"));
  for (const auto& [name, count] : counts.items()) {
    if (!count.is_number_integer()) {
      return absl::InvalidArgumentError(
          absl::StrCat(what, ".parameter_counts_reference_code.", name, ": ", count.dump(), " is not an integer"));
    }
    out.parameter_counts[name] = count.get<int64_t>();
  }
  return out;
}

absl::StatusOr<Published> LoadPublished(const std::string& path) {
  ASSIGN_OR_RETURN(std::string text, ReadFile(path));
  return ParsePublished(text, path);
}

}  // namespace carnet::reports
