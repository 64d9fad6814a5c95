#include "core/json_fields.h"

#include <algorithm>

#include "absl/strings/str_cat.h"
#include "absl/strings/str_join.h"

namespace carnet {

absl::Status JsonFields::TypeError(const std::string& key, const char* expected) const {
  return absl::InvalidArgumentError(
      absl::StrCat(Path(key), ": expected ", expected, ", got ", object_.at(key).dump()));
}

bool JsonFields::IntegersFit(const nlohmann::json& value, double lo, double hi) {
  if (value.is_array()) {
    for (const nlohmann::json& e : value) {
      if (!IntegersFit(e, lo, hi)) return false;
    }
    return true;
  }
  if (!value.is_number()) return true;  // strings, objects: nlohmann's own type error
  if (!value.is_number_integer()) return false;
  // As doubles: the bounds of any integer type up to 64 bits, rounded
  // outward only at 2^63 and 2^64, which no spec comes near.
  const double v = value.is_number_unsigned() ? static_cast<double>(value.get<uint64_t>())
                                              : static_cast<double>(value.get<int64_t>());
  return v >= lo && v <= hi;
}

absl::Status JsonFields::Check(const std::vector<std::string>& known) const {
  if (!object_.is_object()) {
    return absl::InvalidArgumentError(absl::StrCat(where_, ": expected an object, got ", object_.dump()));
  }
  for (const auto& item : object_.items()) {
    if (std::find(known.begin(), known.end(), item.key()) == known.end()) {
      return absl::InvalidArgumentError(
          absl::StrCat(Path(item.key()), ": unknown key (known: ", absl::StrJoin(known, ", "), ")"));
    }
  }
  return absl::OkStatus();
}

absl::StatusOr<std::string> JsonFields::String(const std::string& key) const {
  if (!object_.contains(key)) return absl::InvalidArgumentError(absl::StrCat(Path(key), ": missing"));
  return String(key, "");
}

absl::StatusOr<std::string> JsonFields::String(const std::string& key, const std::string& fallback) const {
  if (!object_.contains(key)) return fallback;
  if (!object_.at(key).is_string()) return TypeError(key, "a string");
  return object_.at(key).get<std::string>();
}

absl::StatusOr<int64_t> JsonFields::Int(const std::string& key, int64_t fallback) const {
  if (!object_.contains(key)) return fallback;
  if (!object_.at(key).is_number_integer()) return TypeError(key, "an integer");
  return object_.at(key).get<int64_t>();
}

absl::StatusOr<uint64_t> JsonFields::Uint(const std::string& key) const {
  if (!object_.contains(key)) return absl::InvalidArgumentError(absl::StrCat(Path(key), ": missing"));
  if (!object_.at(key).is_number_unsigned()) return TypeError(key, "a non-negative integer");
  return object_.at(key).get<uint64_t>();
}

absl::StatusOr<double> JsonFields::Double(const std::string& key) const {
  if (!object_.contains(key)) return absl::InvalidArgumentError(absl::StrCat(Path(key), ": missing"));
  if (!object_.at(key).is_number()) return TypeError(key, "a number");
  return object_.at(key).get<double>();
}

absl::StatusOr<bool> JsonFields::Bool(const std::string& key, bool fallback) const {
  if (!object_.contains(key)) return fallback;
  if (!object_.at(key).is_boolean()) return TypeError(key, "true or false");
  return object_.at(key).get<bool>();
}

absl::StatusOr<std::vector<std::string>> JsonFields::Strings(const std::string& key) const {
  std::vector<std::string> out;
  if (!object_.contains(key)) return out;
  const nlohmann::json& a = object_.at(key);
  if (!a.is_array()) return TypeError(key, "a list of strings");
  for (const nlohmann::json& s : a) {
    if (!s.is_string()) return TypeError(key, "a list of strings");
    out.push_back(s.get<std::string>());
  }
  return out;
}

absl::StatusOr<std::vector<std::pair<const nlohmann::json*, std::string>>> JsonFields::Array(
    const std::string& key) const {
  std::vector<std::pair<const nlohmann::json*, std::string>> out;
  if (!object_.contains(key)) return out;
  const nlohmann::json& a = object_.at(key);
  if (!a.is_array()) return TypeError(key, "a list");
  for (size_t i = 0; i < a.size(); ++i) out.push_back({&a[i], absl::StrCat(Path(key), "[", i, "]")});
  return out;
}

absl::StatusOr<nlohmann::json> JsonFields::Object(const std::string& key) const {
  if (!object_.contains(key)) return nlohmann::json::object();
  if (!object_.at(key).is_object()) return TypeError(key, "an object");
  return object_.at(key);
}

}  // namespace carnet
