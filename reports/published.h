// The paper's published numbers (reports/published/published.json): the tables the
// replication sits beside, the claims it checks, the reference parameter counts.
#ifndef CARNET_REPORTS_PUBLISHED_H_
#define CARNET_REPORTS_PUBLISHED_H_

#include <cstdint>
#include <map>
#include <string>
#include <vector>

#include "absl/status/statusor.h"

namespace carnet::reports {

// Where binaries find published.json in their runfiles (data dep //reports/published).
inline constexpr char kDefaultPublishedPath[] = "reports/published/published.json";

struct PublishedRow {
  std::string model;
  double mean = 0;
  double std = 0;
};

struct PublishedTable {
  std::string caption;
  std::string paper_table;  // the paper's table number, e.g. "VIII" ("" = not given)
  std::string metric;
  std::vector<PublishedRow> rows;
  // The row named `model`, or nullptr.
  const PublishedRow* Find(const std::string& model) const;
};

struct Published {
  std::string source;
  std::map<std::string, PublishedTable> tables;  // by key, e.g. "imitation_carla"
  std::vector<std::string> claims;
  std::map<std::string, int64_t> parameter_counts;  // parameter_counts_reference_code
  std::string parameter_counts_source;              // where those counts come from
  // Table `key` or NotFound listing the keys there are.
  absl::StatusOr<const PublishedTable*> Table(const std::string& key) const;
  bool HasClaim(const std::string& claim) const;
};

// Strict: unknown keys at any level and values of the wrong type are errors
// naming `what` and the key path (core/json_fields.h).
absl::StatusOr<Published> ParsePublished(const std::string& json_text, const std::string& what);
absl::StatusOr<Published> LoadPublished(const std::string& path);

}  // namespace carnet::reports

#endif  // CARNET_REPORTS_PUBLISHED_H_
