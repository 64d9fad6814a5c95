#include "core/fuzz_target.h"

#include <fcntl.h>
#include <pthread.h>
#include <unistd.h>

#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <exception>
#include <filesystem>
#include <fstream>
#include <functional>
#include <utility>

#include "absl/strings/cord.h"
#include "absl/strings/match.h"
#include "absl/strings/str_cat.h"
#include "absl/strings/str_replace.h"
#include "core/atomic_file.h"
#include "nlohmann/json.hpp"

// libFuzzer's own mutation of a byte buffer: present only in a libFuzzer
// build (--config=fuzz); elsewhere (unit tests, the replay driver) a byte
// flip stands in.
extern "C" size_t LLVMFuzzerMutate(uint8_t* data, size_t size, size_t max_size) __attribute__((weak));
// Present only under a sanitizer (sanitizer/common_interface_defs.h).
extern "C" void __sanitizer_set_death_callback(void (*callback)(void)) __attribute__((weak));
extern "C" void __sanitizer_set_report_fd(void* fd) __attribute__((weak));

namespace carnet::fuzz {
namespace {

namespace fs = std::filesystem;
using Json = nlohmann::json;

constexpr char kBundleMagic[8] = {'C', 'B', 'U', 'N', 'D', 'L', 'E', '1'};
constexpr char kInvariantPayload[] = "carnet.fuzz/invariant";

void PutLe(std::string& out, uint64_t v, int bytes) {
  for (int i = 0; i < bytes; ++i) out.push_back(static_cast<char>((v >> (8 * i)) & 0xff));
}

uint64_t GetLe(std::string_view in, size_t at, int bytes) {
  uint64_t v = 0;
  for (int i = 0; i < bytes; ++i) v |= static_cast<uint64_t>(static_cast<uint8_t>(in[at + i])) << (8 * i);
  return v;
}

absl::Status CheckMemberName(const std::string& name) {
  if (name.empty() || name.front() == '/' || name.find('\0') != std::string::npos) {
    return absl::InvalidArgumentError(absl::StrCat("bundle member name \"", name, "\" is not a relative path"));
  }
  for (const fs::path& part : fs::path(name)) {
    if (part == ".." || part == ".") {
      return absl::InvalidArgumentError(absl::StrCat("bundle member name \"", name, "\" contains ", part.string()));
    }
  }
  return absl::OkStatus();
}

size_t Mutate(uint8_t* data, size_t size, size_t max_size, std::minstd_rand& rng) {
  if (LLVMFuzzerMutate != nullptr) return LLVMFuzzerMutate(data, size, max_size);
  if (size > 0) data[rng() % size] ^= static_cast<uint8_t>(1u << (rng() % 8));
  return size;
}

// ---- the running target ------------------------------------------------------

struct State {
  Target target;
  std::string scratch;
  pid_t pid = 0;  // the fuzzer's: a reader's child that exits leaves the scratch alone
  int64_t inputs = 0, accepted = 0;
  // Hash of the error's template -> (count, first message). Hashed: string
  // keys would be compared with memcmp while the input runs, and libFuzzer
  // would take their bytes for dictionary tokens.
  std::map<size_t, std::pair<int64_t, std::string>> errors;
};
State* g_state = nullptr;  // never destroyed: read by the exit summary

void PrintSummary() {
  if (g_state == nullptr || ::getpid() != g_state->pid) return;
  std::error_code ec;
  fs::remove_all(g_state->scratch, ec);
  if (g_state->inputs == 0) return;
  std::vector<std::pair<int64_t, std::string>> top;
  for (const auto& [signature, entry] : g_state->errors) top.push_back(entry);
  std::sort(top.begin(), top.end(), [](const auto& a, const auto& b) { return a.first > b.first; });
  std::fprintf(stderr, "fuzz: %lld inputs, %lld accepted%s\n", static_cast<long long>(g_state->inputs),
               static_cast<long long>(g_state->accepted),
               top.empty() ? "" : "; where the others stopped (most frequent first):");
  for (size_t i = 0; i < std::min<size_t>(top.size(), 8); ++i) {
    // Paths in the scratch directory, shortened to the bundle member's name.
    const std::string message = absl::StrReplaceAll(top[i].second, {{g_state->scratch + "/", ""}});
    std::fprintf(stderr, "  %8lld x %s\n", static_cast<long long>(top[i].first), message.c_str());
  }
}

[[noreturn]] void Finding(const std::string& what) {
  std::fprintf(stderr, "fuzz: FINDING: %s\n", what.c_str());
  std::abort();  // libFuzzer's SIGABRT handler writes the input (crash-<sha1>)
}

// A reader that isolates a third-party parser in a child process
// (data/udacity_bag.cc) handles the child's crash itself: in a child, a
// sanitizer's report goes nowhere and its death is a plain exit, not
// libFuzzer's finding (it would keep the input as crash-*).
void ChildDied() { ::_exit(86); }
void InForkedChild() {
  if (__sanitizer_set_death_callback != nullptr) __sanitizer_set_death_callback(&ChildDied);
  if (__sanitizer_set_report_fd != nullptr) {
    const intptr_t fd = ::open("/dev/null", O_WRONLY | O_CLOEXEC);
    if (fd >= 0) __sanitizer_set_report_fd(reinterpret_cast<void*>(fd));
  }
}

absl::Status EmptyScratch(const std::string& dir) {
  std::error_code ec;
  if (fs::is_directory(dir, ec) && fs::is_empty(dir, ec)) return absl::OkStatus();
  fs::remove_all(dir, ec);
  fs::create_directories(dir, ec);
  if (ec) return absl::InternalError(absl::StrCat("cannot empty the scratch directory ", dir, ": ", ec.message()));
  return absl::OkStatus();
}

// The value of `--name=VALUE` among the arguments, or "".
std::string Flag(int argc, char** argv, const std::string& name) {
  const std::string prefix = "--" + name + "=";
  for (int i = 1; i < argc; ++i) {
    if (absl::StartsWith(argv[i], prefix)) return std::string(argv[i] + prefix.size());
  }
  return "";
}

[[noreturn]] void ExitWith(const absl::Status& status) {
  if (!status.ok()) std::fprintf(stderr, "%s\n", status.ToString().c_str());
  std::exit(status.ok() ? 0 : 1);
}

absl::Status WriteSeeds(const std::string& dir) {
  absl::StatusOr<std::vector<Bundle>> seeds = g_state->target.seeds(g_state->scratch + "/seeds");
  if (!seeds.ok()) return seeds.status();
  if (absl::Status st = MakeDirs(dir); !st.ok()) return st;
  for (size_t i = 0; i < seeds->size(); ++i) {
    char name[32];
    std::snprintf(name, sizeof(name), "/seed_%03zu", i);
    if (absl::Status st = WriteFileAtomically(dir + name, EncodeBundle((*seeds)[i])); !st.ok()) return st;
  }
  std::fprintf(stderr, "fuzz: %zu seeds written to %s\n", seeds->size(), dir.c_str());
  return absl::OkStatus();
}

absl::Status Unpack(const std::string& file, const std::string& to) {
  absl::StatusOr<std::string> bytes = ReadFile(file);
  if (!bytes.ok()) return bytes.status();
  absl::StatusOr<Bundle> bundle = DecodeBundle(*bytes, file);
  if (!bundle.ok()) return bundle.status();
  for (const auto& [name, member] : *bundle) std::printf("%s: %zu bytes\n", name.c_str(), member.size());
  return WriteBundle(*bundle, to);
}

absl::Status Pack(const std::string& dir, const std::string& to) {
  absl::StatusOr<Bundle> bundle = ReadBundleDir(dir);
  if (!bundle.ok()) return bundle.status();
  return WriteFileAtomically(to, EncodeBundle(*bundle));
}

// Every node of a JSON tree, with where it hangs.
struct Slot {
  Json* node;
  Json* parent;  // null for the root
  std::string key;
  size_t index;
};

// Deeper nodes are left out: a mutated input may nest thousands of levels.
void Collect(Json& node, Json* parent, const std::string& key, size_t index, int depth, std::vector<Slot>& out) {
  out.push_back({&node, parent, key, index});
  if (depth >= 64) return;
  if (node.is_object()) {
    for (auto it = node.begin(); it != node.end(); ++it) Collect(it.value(), &node, it.key(), 0, depth + 1, out);
  } else if (node.is_array()) {
    for (size_t i = 0; i < node.size(); ++i) Collect(node[i], &node, "", i, depth + 1, out);
  }
}

}  // namespace

std::string EncodeBundle(const Bundle& bundle) {
  std::string out(kBundleMagic, sizeof(kBundleMagic));
  for (const auto& [name, bytes] : bundle) {
    PutLe(out, name.size(), 4);
    out += name;
    PutLe(out, bytes.size(), 8);
    out += bytes;
  }
  return out;
}

absl::StatusOr<Bundle> DecodeBundle(std::string_view bytes, const std::string& what) {
  if (bytes.size() < sizeof(kBundleMagic) ||
      bytes.substr(0, sizeof(kBundleMagic)) != std::string_view(kBundleMagic, sizeof(kBundleMagic))) {
    return absl::InvalidArgumentError(absl::StrCat(what, ": not a fuzz bundle (no CBUNDLE1 magic)"));
  }
  Bundle out;
  size_t at = sizeof(kBundleMagic);
  while (at < bytes.size()) {
    if (bytes.size() - at < 4) return absl::InvalidArgumentError(absl::StrCat(what, ": truncated at byte ", at));
    const uint64_t name_size = GetLe(bytes, at, 4);
    at += 4;
    if (bytes.size() - at < name_size + 8) {
      return absl::InvalidArgumentError(absl::StrCat(what, ": member name at byte ", at, " runs past the end"));
    }
    std::string name(bytes.substr(at, name_size));
    at += name_size;
    const uint64_t size = GetLe(bytes, at, 8);
    at += 8;
    if (bytes.size() - at < size) {
      return absl::InvalidArgumentError(
          absl::StrCat(what, ": member \"", name, "\" claims ", size, " bytes, ", bytes.size() - at, " remain"));
    }
    if (absl::Status st = CheckMemberName(name); !st.ok()) {
      return absl::InvalidArgumentError(absl::StrCat(what, ": ", st.message()));
    }
    out[name] = std::string(bytes.substr(at, size));
    at += size;
  }
  return out;
}

absl::Status WriteBundle(const Bundle& bundle, const std::string& dir) {
  std::error_code ec;
  fs::create_directories(dir, ec);
  if (ec) return absl::InternalError(absl::StrCat("cannot create ", dir, ": ", ec.message()));
  for (const auto& [name, bytes] : bundle) {
    if (absl::Status st = CheckMemberName(name); !st.ok()) return st;
    const fs::path path = fs::path(dir) / name;
    fs::create_directories(path.parent_path(), ec);
    if (ec) return absl::InternalError(absl::StrCat("cannot create ", path.parent_path().string(), ": ", ec.message()));
    // Plain writes, not atomic ones: a scratch copy, written thousands of times a second.
    std::ofstream out(path, std::ios::binary | std::ios::trunc);
    out.write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
    if (!out) return absl::InternalError(absl::StrCat("cannot write ", path.string()));
  }
  return absl::OkStatus();
}

absl::StatusOr<Bundle> ReadBundleDir(const std::string& dir) {
  std::error_code ec;
  if (!fs::is_directory(dir, ec)) return absl::NotFoundError(absl::StrCat(dir, " is not a directory"));
  Bundle out;
  for (auto it = fs::recursive_directory_iterator(dir, ec); !ec && it != fs::recursive_directory_iterator();
       it.increment(ec)) {
    if (!it->is_regular_file()) continue;
    absl::StatusOr<std::string> bytes = ReadFile(it->path().string());
    if (!bytes.ok()) return bytes.status();
    out[fs::relative(it->path(), dir).string()] = *std::move(bytes);
  }
  if (ec) return absl::InternalError(absl::StrCat("cannot list ", dir, ": ", ec.message()));
  return out;
}

absl::Status InvariantViolation(std::string_view what) {
  absl::Status st = absl::InternalError(absl::StrCat("invariant violated: ", std::string(what)));
  st.SetPayload(kInvariantPayload, absl::Cord("1"));
  return st;
}

std::string ErrorSignature(const absl::Status& status) {
  // Names, paths, numbers and quoted values vary with every input and are
  // dropped, so one check that refuses many inputs counts once.
  std::string out(absl::StatusCodeToString(status.code()));
  bool quoted = false;
  std::string word;
  auto flush = [&] {
    bool plain = word.size() >= 2;
    for (char c : word) plain = plain && c >= 'a' && c <= 'z';
    if (plain) absl::StrAppend(&out, " ", word);
    word.clear();
  };
  for (char c : status.message()) {
    if (c == '"') {
      quoted = !quoted;
      word.clear();
    } else if (quoted) {
      continue;
    } else if (c == ' ' || c == ':' || c == ',' || c == ';' || c == '(' || c == ')' || c == '\n') {
      flush();
    } else {
      word.push_back(c);
    }
  }
  flush();
  return out;
}

bool MutateJsonTree(std::string& text, std::minstd_rand& rng) {
  Json doc = Json::parse(text, nullptr, /*allow_exceptions=*/false);
  if (doc.is_discarded()) return false;
  std::vector<Slot> slots;
  Collect(doc, nullptr, "", 0, 0, slots);
  const Slot& s = slots[rng() % slots.size()];
  static const Json kValues[] = {nullptr, true, false, -1, 0, 4294967296LL, -9223372036854775807LL - 1, 1e300,
                                 -1e300, 0.5, "", "x", "../escape", Json::array(), Json::object()};
  switch (rng() % 5) {
    case 0:  // another type, or an extreme value
      *s.node = kValues[rng() % std::size(kValues)];
      break;
    case 1:  // removed from where it hangs
      if (s.parent == nullptr) return false;
      if (s.parent->is_object()) {
        s.parent->erase(s.key);
      } else {
        s.parent->erase(s.index);
      }
      break;
    case 2:  // an unknown key, or an element repeated
      if (s.node->is_object()) {
        (*s.node)["carnet_unknown_key"] = 1;
      } else if (s.node->is_array() && !s.node->empty()) {
        s.node->push_back(Json((*s.node)[rng() % s.node->size()]));
      } else {
        return false;
      }
      break;
    case 3:  // emptied
      if (!s.node->is_structured()) return false;
      s.node->clear();
      break;
    default:  // a number moved far, or a string cut
      if (s.node->is_number()) {
        *s.node = s.node->get<double>() * (rng() % 2 ? -1e6 : 1e6) + 1;
      } else if (s.node->is_string()) {
        const std::string v = s.node->get<std::string>();
        *s.node = v.substr(0, v.empty() ? 0 : rng() % v.size());
      } else {
        return false;
      }
  }
  text = doc.dump(rng() % 2 ? -1 : 2, ' ', false, Json::error_handler_t::replace);
  return true;
}

size_t MutateBundle(uint8_t* data, size_t size, size_t max_size, unsigned int seed) {
  absl::StatusOr<Bundle> bundle = DecodeBundle(std::string_view(reinterpret_cast<char*>(data), size), "input");
  std::minstd_rand rng(seed);
  if (!bundle.ok() || bundle->empty()) return Mutate(data, size, max_size, rng);
  const size_t encoded_size = EncodeBundle(*bundle).size();
  if (encoded_size > max_size) return size;
  auto member = std::next(bundle->begin(), static_cast<long>(rng() % bundle->size()));
  std::string& bytes = member->second;
  const unsigned op = rng() % 32;
  bool done = false;
  if (op == 0 && bundle->size() > 1) {
    bundle->erase(member);  // a missing file
    done = true;
  } else if (op < 8 && absl::EndsWith(member->first, ".json")) {
    done = MutateJsonTree(bytes, rng);
  }
  if (!done) {
    const size_t room = bytes.size() + (max_size - encoded_size);
    std::string buffer = bytes;
    buffer.resize(std::max<size_t>(room, 1));
    const size_t n = Mutate(reinterpret_cast<uint8_t*>(buffer.data()), bytes.size(), room, rng);
    buffer.resize(std::min(n, room));
    bytes = std::move(buffer);
  }
  const std::string out = EncodeBundle(*bundle);
  if (out.size() > max_size) return size;  // a JSON tree that grew too much: unchanged
  std::memcpy(data, out.data(), out.size());
  return out.size();
}

size_t CrossOverBundles(const uint8_t* a, size_t a_size, const uint8_t* b, size_t b_size, uint8_t* out,
                        size_t max_out_size, unsigned int seed) {
  absl::StatusOr<Bundle> x = DecodeBundle(std::string_view(reinterpret_cast<const char*>(a), a_size), "a");
  absl::StatusOr<Bundle> y = DecodeBundle(std::string_view(reinterpret_cast<const char*>(b), b_size), "b");
  if (!x.ok() || !y.ok() || y->empty()) return 0;
  std::minstd_rand rng(seed);
  const auto& [name, theirs] = *std::next(y->begin(), static_cast<long>(rng() % y->size()));
  std::string& ours = (*x)[name];
  if (rng() % 2 == 0) {
    ours = theirs;
  } else {  // our head, their tail
    const size_t cut = ours.empty() ? 0 : rng() % ours.size();
    const size_t from = theirs.empty() ? 0 : rng() % theirs.size();
    ours = ours.substr(0, cut) + theirs.substr(from);
  }
  const std::string encoded = EncodeBundle(*x);
  if (encoded.size() > max_out_size) return 0;
  std::memcpy(out, encoded.data(), encoded.size());
  return encoded.size();
}

namespace internal {

int Initialize(int* argc, char*** argv, Target target) {
  g_state = new State;
  g_state->target = std::move(target);
  const char* tmp = std::getenv("TEST_TMPDIR");
  if (tmp == nullptr) tmp = std::getenv("TMPDIR");
  g_state->pid = ::getpid();
  g_state->scratch = absl::StrCat(tmp != nullptr ? tmp : "/tmp", "/carnet_fuzz.", g_state->pid);
  std::atexit(&PrintSummary);
  ::pthread_atfork(nullptr, nullptr, &InForkedChild);
  if (absl::Status st = EmptyScratch(g_state->scratch); !st.ok()) ExitWith(st);
  if (const std::string dir = Flag(*argc, *argv, "write_seeds"); !dir.empty()) ExitWith(WriteSeeds(dir));
  const std::string to = Flag(*argc, *argv, "to");
  if (const std::string file = Flag(*argc, *argv, "unpack"); !file.empty()) ExitWith(Unpack(file, to));
  if (const std::string dir = Flag(*argc, *argv, "pack"); !dir.empty()) ExitWith(Pack(dir, to));
  return 0;
}

int TestOneInput(const uint8_t* data, size_t size) {
  absl::StatusOr<Bundle> bundle = DecodeBundle(std::string_view(reinterpret_cast<const char*>(data), size), "input");
  if (!bundle.ok()) return -1;  // not a bundle: kept out of the corpus
  if (absl::Status st = EmptyScratch(g_state->scratch); !st.ok()) Finding(st.ToString());
  absl::Status status;
  try {
    status = g_state->target.run(*bundle, g_state->scratch);
  } catch (const std::exception& e) {
    Finding(absl::StrCat("an exception escaped the reader: ", e.what()));
  } catch (...) {
    Finding("an exception (not a std::exception) escaped the reader");
  }
  ++g_state->inputs;
  if (status.ok()) {
    ++g_state->accepted;
    return 0;
  }
  if (status.message().empty()) Finding(absl::StrCat("an error without a message: ", status.ToString()));
  if (status.GetPayload(kInvariantPayload).has_value()) Finding(status.ToString());
  const size_t signature = std::hash<std::string>()(ErrorSignature(status));
  if (g_state->errors.size() < 10000 || g_state->errors.count(signature) > 0) {
    auto& entry = g_state->errors[signature];
    if (entry.first++ == 0) entry.second = status.ToString();
  }
  return 0;
}

}  // namespace internal
}  // namespace carnet::fuzz
