// Strict reading of JSON objects: every key must be known, every value of
// the expected type, and errors name the file and the key path (e.g.
// "imitation_sim.json: tables[0].unit: expected a string, got 3").
// Experiment specs and records (experiments/, reports/), the town and
// appearance specs (envs/) and dataset manifests (data/) are read through
// it; run specs are resolved against their defaults documents with
// train::ResolveAgainst, which reports errors in the same form.
#ifndef CARNET_CORE_JSON_FIELDS_H_
#define CARNET_CORE_JSON_FIELDS_H_

#include <array>
#include <cstdint>
#include <limits>
#include <string>
#include <type_traits>
#include <vector>

#include "absl/status/statusor.h"
#include "absl/strings/str_cat.h"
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

  // Reads `key` into *out with nlohmann's conversion to T (numbers, strings,
  // std::array, std::vector, ...). Absent, *out keeps its value (its
  // default) unless `required`. Where T holds integers, every number must be
  // an integer in the type's range: nlohmann would cast 2.5 to 2, and 1e300
  // to whatever an out-of-range cast gives (undefined behaviour).
  template <typename T>
  absl::Status Read(const std::string& key, T* out, bool required = false) const {
    if (!object_.is_object() || !object_.contains(key)) {
      return required ? absl::InvalidArgumentError(absl::StrCat(Path(key), ": missing")) : absl::OkStatus();
    }
    using Leaf = typename JsonLeaf<T>::type;
    if constexpr (std::is_integral_v<Leaf> && !std::is_same_v<Leaf, bool>) {
      if (!IntegersFit(object_.at(key), static_cast<double>(std::numeric_limits<Leaf>::lowest()),
                       static_cast<double>(std::numeric_limits<Leaf>::max()))) {
        return TypeError(key, "integers in range");
      }
    }
    try {
      *out = object_.at(key).get<T>();
    } catch (const nlohmann::json::exception& e) {
      return absl::InvalidArgumentError(
          absl::StrCat(Path(key), ": ", object_.at(key).dump(), " has the wrong type (", e.what(), ")"));
    }
    return absl::OkStatus();
  }

  std::string Path(const std::string& key) const { return where_ + "." + key; }
  const std::string& where() const { return where_; }

 private:
  // The element type of the containers Read converts to.
  template <typename T>
  struct JsonLeaf {
    using type = T;
  };
  template <typename U, size_t N>
  struct JsonLeaf<std::array<U, N>> {
    using type = typename JsonLeaf<U>::type;
  };
  template <typename U>
  struct JsonLeaf<std::vector<U>> {
    using type = typename JsonLeaf<U>::type;
  };
  // Every number in `value` (arrays included) is an integer in [lo, hi].
  static bool IntegersFit(const nlohmann::json& value, double lo, double hi);

  absl::Status TypeError(const std::string& key, const char* expected) const;
  const nlohmann::json& object_;
  std::string where_;
};

}  // namespace carnet

#endif  // CARNET_CORE_JSON_FIELDS_H_
