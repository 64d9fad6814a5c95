// Strict reading of JSON configuration objects: every key must be known, every
// value of the expected type, and errors name the file and the key path
// (e.g. "imitation_sim.json: tables[0].unit: expected a string, got 3").
// Experiment specs and records (experiments/, reports/) and the town and
// appearance specs (envs/) are read through it.
#ifndef CARNET_CORE_JSON_FIELDS_H_
#define CARNET_CORE_JSON_FIELDS_H_

#include <string>
#include <vector>

#include "absl/status/statusor.h"
#include "nlohmann/json.hpp"

namespace carnet {

class JsonFields {
 public:
  // `where` is the path printed in errors, e.g. "x.json: tables[0]".
  JsonFields(const nlohmann::json& object, std::string where) : object_(object), where_(std::move(where)) {}

  // Not an object, or keys outside `known`.
  absl::Status Check(const std::vector<std::string>& known) const;

  absl::StatusOr<std::string> String(const std::string& key) const;  // required
  absl::StatusOr<std::string> String(const std::string& key, const std::string& fallback) const;
  absl::StatusOr<int64_t> Int(const std::string& key, int64_t fallback) const;
  absl::StatusOr<uint64_t> Uint(const std::string& key) const;  // required
  absl::StatusOr<double> Double(const std::string& key) const;  // required; any JSON number
  absl::StatusOr<bool> Bool(const std::string& key, bool fallback) const;
  absl::StatusOr<std::vector<std::string>> Strings(const std::string& key) const;  // absent = empty
  // The array at `key` (absent = empty), each element with its path.
  absl::StatusOr<std::vector<std::pair<const nlohmann::json*, std::string>>> Array(const std::string& key) const;
  // The object at `key`; absent gives an empty object.
  absl::StatusOr<nlohmann::json> Object(const std::string& key) const;

  std::string Path(const std::string& key) const { return where_ + "." + key; }
  const std::string& where() const { return where_; }

 private:
  absl::Status TypeError(const std::string& key, const char* expected) const;
  const nlohmann::json& object_;
  std::string where_;
};

}  // namespace carnet

#endif  // CARNET_CORE_JSON_FIELDS_H_
