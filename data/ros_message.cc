#include "data/ros_message.h"

#include <cstring>
#include <functional>

#include "absl/strings/ascii.h"
#include "absl/strings/numbers.h"
#include "absl/strings/str_cat.h"
#include "absl/strings/str_split.h"
#include "core/status_macros.h"

namespace carnet::data {
namespace {

// Size in bytes of a fixed-size primitive; 0 for string; -1 for a non-primitive.
int PrimitiveSize(const std::string& t) {
  static const std::map<std::string, int> sizes = {
      {"bool", 1},   {"int8", 1},    {"uint8", 1},   {"byte", 1},    {"char", 1},    {"int16", 2},
      {"uint16", 2}, {"int32", 4},   {"uint32", 4},  {"int64", 8},   {"uint64", 8},  {"float32", 4},
      {"float64", 8}, {"time", 8},   {"duration", 8}, {"string", 0}};
  auto it = sizes.find(t);
  return it == sizes.end() ? -1 : it->second;
}

template <typename T>
T Load(const uint8_t* p) {
  T v;
  std::memcpy(&v, p, sizeof(T));  // ROS1 serialization is little-endian, as is this machine
  return v;
}

double Number(const std::string& t, const uint8_t* p) {
  if (t == "bool" || t == "uint8" || t == "byte" || t == "char") return Load<uint8_t>(p);
  if (t == "int8") return Load<int8_t>(p);
  if (t == "int16") return Load<int16_t>(p);
  if (t == "uint16") return Load<uint16_t>(p);
  if (t == "int32") return Load<int32_t>(p);
  if (t == "uint32") return Load<uint32_t>(p);
  if (t == "int64") return static_cast<double>(Load<int64_t>(p));
  if (t == "uint64") return static_cast<double>(Load<uint64_t>(p));
  if (t == "float32") return Load<float>(p);
  return Load<double>(p);  // float64
}

}  // namespace

absl::StatusOr<RosMessageDecoder> RosMessageDecoder::Create(const std::string& datatype,
                                                            const std::string& definition) {
  auto types = std::make_shared<Types>();
  if (datatype.empty()) return absl::InvalidArgumentError("message definition: the datatype is empty");
  std::vector<std::pair<std::string, std::vector<Field>>> sections;
  sections.push_back({datatype, {}});
  int line_number = 0;
  for (absl::string_view raw : absl::StrSplit(definition, '\n')) {
    ++line_number;
    absl::string_view line = raw;
    if (const size_t hash = line.find('#'); hash != absl::string_view::npos) line = line.substr(0, hash);
    line = absl::StripAsciiWhitespace(line);
    if (line.empty()) continue;
    if (absl::StartsWith(line, "===")) {
      sections.push_back({"", {}});
      continue;
    }
    if (absl::StartsWith(line, "MSG:")) {
      // Names the section that "===" opened; the main type has no MSG: line.
      const std::string name(absl::StripAsciiWhitespace(line.substr(4)));
      if (sections.size() == 1 || !sections.back().first.empty() || !sections.back().second.empty() ||
          name.empty()) {
        return absl::InvalidArgumentError(absl::StrCat("message definition of ", datatype, " line ", line_number,
                                                       ": \"MSG: pkg/Type\" must follow a \"===\" line"));
      }
      sections.back().first = name;
      continue;
    }
    if (sections.back().first.empty()) {
      return absl::InvalidArgumentError(absl::StrCat("message definition of ", datatype, " line ", line_number,
                                                     ": a section after \"===\" must start with \"MSG: pkg/Type\""));
    }
    if (line.find('=') != absl::string_view::npos) continue;  // a constant
    std::vector<std::string> parts = absl::StrSplit(line, absl::ByAnyChar(" \t"), absl::SkipEmpty());
    if (parts.size() != 2) {
      return absl::InvalidArgumentError(absl::StrCat("message definition of ", datatype, " line ", line_number,
                                                     ": expected \"type name\", got \"", std::string(line), "\""));
    }
    Field f;
    f.name = parts[1];
    std::string type = parts[0];
    if (const size_t bracket = type.find('['); bracket != std::string::npos) {
      f.array = true;
      const bool closed = type.back() == ']' && type.find('[', bracket + 1) == std::string::npos;
      const std::string len = closed ? type.substr(bracket + 1, type.size() - bracket - 2) : std::string();
      if (!closed || bracket == 0 || (!len.empty() && (!absl::SimpleAtoi(len, &f.fixed_length) || f.fixed_length < 0))) {
        return absl::InvalidArgumentError(
            absl::StrCat("message definition of ", datatype, " line ", line_number, ": bad array type ", type));
      }
      type = type.substr(0, bracket);
    }
    f.type = type;
    sections.back().second.push_back(f);
  }
  // Resolve non-primitive type names: "Header" is std_msgs/Header; a bare
  // name is in the section's package; failing that, any section whose name
  // ends in "/<name>".
  for (auto& [name, fields] : sections) {
    if (!types->emplace(name, fields).second) {
      return absl::InvalidArgumentError(
          absl::StrCat("message definition of ", datatype, ": type ", name, " is defined twice"));
    }
  }
  for (auto& [name, fields] : *types) {
    const std::string package = name.substr(0, name.find('/'));
    for (Field& f : fields) {
      if (PrimitiveSize(f.type) >= 0) continue;
      std::string resolved = f.type == "Header" ? "std_msgs/Header"
                             : f.type.find('/') != std::string::npos ? f.type
                                                                     : absl::StrCat(package, "/", f.type);
      if (types->count(resolved) == 0) {
        const std::string base = resolved.substr(resolved.find('/') + 1);
        for (const auto& [other, unused] : *types) {
          if (other.size() > base.size() && absl::EndsWith(other, absl::StrCat("/", base))) resolved = other;
        }
      }
      if (types->count(resolved) == 0) {
        return absl::InvalidArgumentError(absl::StrCat("message definition of ", datatype, ": field ", f.name,
                                                       " has type ", f.type, ", which the definition does not define"));
      }
      f.type = resolved;
    }
  }
  // ROS types cannot contain themselves; a cycle would recurse without end.
  std::map<std::string, int> state;  // 1: on the current path, 2: done
  std::function<absl::Status(const std::string&)> visit = [&](const std::string& type) -> absl::Status {
    state[type] = 1;
    for (const Field& f : types->at(type)) {
      if (PrimitiveSize(f.type) >= 0 || state[f.type] == 2) continue;
      if (state[f.type] == 1) {
        return absl::InvalidArgumentError(absl::StrCat("message definition of ", datatype, ": field ", f.name, " of ",
                                                       type, " leads back to ", f.type,
                                                       " (a type cannot contain itself)"));
      }
      RETURN_IF_ERROR(visit(f.type));
    }
    state[type] = 2;
    return absl::OkStatus();
  };
  RETURN_IF_ERROR(visit(datatype));
  RosMessageDecoder d;
  d.datatype_ = datatype;
  d.types_ = std::move(types);
  return d;
}

absl::Status RosMessageDecoder::DecodeType(const std::string& type, const std::string& prefix, const uint8_t*& p,
                                           const uint8_t* end, RosFields* out, bool keep) const {
  auto need = [&](size_t n, const std::string& field) -> absl::Status {
    if (static_cast<size_t>(end - p) < n) {
      return absl::DataLossError(absl::StrCat(datatype_, ": field ", field, " needs ", n, " bytes, only ", end - p,
                                              " left"));
    }
    return absl::OkStatus();
  };
  for (const Field& f : types_->at(type)) {
    const std::string path = prefix + f.name;
    const int size = PrimitiveSize(f.type);
    if (f.array) {
      uint32_t n = static_cast<uint32_t>(f.fixed_length);
      if (f.fixed_length < 0) {
        RETURN_IF_ERROR(need(4, path));
        n = Load<uint32_t>(p);
        p += 4;
      }
      if (size == 1 && f.type != "bool") {
        RETURN_IF_ERROR(need(n, path));
        if (keep) {
          RosValue v;
          v.kind = RosValue::kBytes;
          v.bytes = p;
          v.size = n;
          (*out)[path] = v;
        }
        p += n;
      } else if (size > 0) {
        RETURN_IF_ERROR(need(static_cast<size_t>(n) * size, path));
        p += static_cast<size_t>(n) * size;
      } else {
        for (uint32_t i = 0; i < n; ++i) {
          if (size == 0) {
            RETURN_IF_ERROR(need(4, path));
            const uint32_t len = Load<uint32_t>(p);
            p += 4;
            RETURN_IF_ERROR(need(len, path));
            p += len;
          } else {
            const uint8_t* before = p;
            RETURN_IF_ERROR(DecodeType(f.type, path + ".", p, end, out, /*keep=*/false));
            // A type that took no bytes holds only empty fixed arrays: every
            // element takes none, so 4 billion of them need no loop.
            if (p == before) break;
          }
        }
      }
      continue;
    }
    if (size < 0) {
      RETURN_IF_ERROR(DecodeType(f.type, path + ".", p, end, out, keep));
      continue;
    }
    RosValue v;
    if (size == 0) {
      RETURN_IF_ERROR(need(4, path));
      const uint32_t len = Load<uint32_t>(p);
      p += 4;
      RETURN_IF_ERROR(need(len, path));
      v.kind = RosValue::kString;
      v.text.assign(reinterpret_cast<const char*>(p), len);
      p += len;
    } else {
      RETURN_IF_ERROR(need(size, path));
      if (f.type == "time" || f.type == "duration") {
        v.kind = RosValue::kTime;
        const int64_t sec = f.type == "time" ? int64_t{Load<uint32_t>(p)} : int64_t{Load<int32_t>(p)};
        const int64_t nsec = f.type == "time" ? int64_t{Load<uint32_t>(p + 4)} : int64_t{Load<int32_t>(p + 4)};
        v.time_ns = sec * 1000000000 + nsec;
      } else {
        v.number = Number(f.type, p);
      }
      p += size;
    }
    if (keep) (*out)[path] = std::move(v);
  }
  return absl::OkStatus();
}

absl::StatusOr<RosFields> RosMessageDecoder::Decode(const uint8_t* data, size_t size) const {
  RosFields out;
  const uint8_t* p = data;
  RETURN_IF_ERROR(DecodeType(datatype_, "", p, data + size, &out, /*keep=*/true));
  if (p != data + size) {
    return absl::DataLossError(absl::StrCat(datatype_, ": ", (data + size) - p, " bytes left over after the last field"));
  }
  return out;
}

}  // namespace carnet::data
