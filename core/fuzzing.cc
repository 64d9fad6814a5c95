#include "core/fuzzing.h"

#include <fcntl.h>
#include <signal.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <exception>
#include <filesystem>
#include <fstream>
#include <functional>
#include <set>
#include <thread>

#include "absl/flags/flag.h"
#include "absl/flags/parse.h"
#include "absl/strings/cord.h"
#include "absl/strings/str_cat.h"
#include "absl/strings/str_format.h"
#include "core/atomic_file.h"
#include "core/flag_checks.h"
#include "core/progress.h"
#include "core/user_path.h"
#include "nlohmann/json.hpp"

ABSL_FLAG(int64_t, iterations, 10000, "mutated inputs to run (after the seeds and the corpus)");
ABSL_FLAG(double, seconds, 0, "stop after this many seconds even if --iterations are not done; 0: no limit");
ABSL_FLAG(uint64_t, seed, 1, "the mutation stream's seed");
ABSL_FLAG(std::string, corpus, "", "a directory of bundles (regression inputs) run first and added to the pool");
ABSL_FLAG(std::string, findings, "",
          "where an input that crashes, hangs or throws is written; default $TEST_UNDECLARED_OUTPUTS_DIR, "
          "else ./fuzz_findings");
ABSL_FLAG(double, timeout_s, 0, "an input running longer than this is a hang; 0: the target's (Target::timeout_s)");
ABSL_FLAG(int64_t, max_bytes, 1 << 20, "mutations never grow a member past this size");
ABSL_FLAG(std::string, unpack, "", "write the members of this bundle file under --to, and exit");
ABSL_FLAG(std::string, pack, "", "encode this directory as one bundle file --to, and exit");
ABSL_FLAG(std::string, to, "", "the output of --unpack / --pack");

// Present only when a sanitizer runtime is linked in (--config=asan).
extern "C" void __sanitizer_set_death_callback(void (*callback)(void)) __attribute__((weak));

namespace carnet::fuzz {
namespace {

namespace fs = std::filesystem;

constexpr char kBundleMagic[8] = {'C', 'B', 'U', 'N', 'D', 'L', 'E', '1'};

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

// --- What a crash handler needs, prepared before each input runs. ---
// Signal handlers may only call async-signal-safe functions: the input is
// encoded and the path formatted before the reader runs.
// Never destroyed: LeakSanitizer's report runs the death callback after
// static destructors, and the callback still reads it.
std::string& g_current_encoded = *new std::string;
char g_crash_path[4096];
char g_hang_path[4096];

void DumpTo(const char* path) {
  const int fd = ::open(path, O_CREAT | O_WRONLY | O_TRUNC, 0644);
  if (fd < 0) return;
  const char* p = g_current_encoded.data();
  size_t left = g_current_encoded.size();
  while (left > 0) {
    const ssize_t n = ::write(fd, p, left);
    if (n <= 0) break;
    p += n;
    left -= static_cast<size_t>(n);
  }
  ::close(fd);
  const char msg[] = "\nfuzz: the input that crashed is written to ";
  (void)!::write(2, msg, sizeof(msg) - 1);
  (void)!::write(2, path, std::strlen(path));
  (void)!::write(2, "\n", 1);
}

pid_t g_main_pid = 0;

// Only the fuzzer's own process keeps a crash: a reader that isolates a
// third-party parser in a child (data/udacity_bag.cc) handles the child's.
void DumpCrash() {
  if (::getpid() == g_main_pid) DumpTo(g_crash_path);
}

void OnFatalSignal(int sig) {
  DumpCrash();
  ::signal(sig, SIG_DFL);
  ::raise(sig);
}

void InstallCrashHandlers() {
  g_main_pid = ::getpid();
  if (__sanitizer_set_death_callback != nullptr) {
    // The sanitizer handles SEGV and friends, prints its report, then calls
    // this; installing our own SEGV handler would hide its report.
    __sanitizer_set_death_callback(&DumpCrash);
  } else {
    for (int sig : {SIGSEGV, SIGBUS, SIGFPE, SIGILL}) ::signal(sig, &OnFatalSignal);
  }
  ::signal(SIGABRT, &OnFatalSignal);  // std::terminate, failed CHECKs
}

// Fails the process when one input runs past the timeout.
class Watchdog {
 public:
  explicit Watchdog(double timeout_s)
      : timeout_ns_(static_cast<int64_t>(timeout_s * 1e9)), thread_([this] { Loop(); }) {}
  ~Watchdog() {
    stop_ = true;
    thread_.join();
  }
  void Start() { start_ns_ = Now(); }
  void Stop() { start_ns_ = 0; }

 private:
  static int64_t Now() {
    return std::chrono::duration_cast<std::chrono::nanoseconds>(std::chrono::steady_clock::now().time_since_epoch())
        .count();
  }
  void Loop() {
    while (!stop_) {
      std::this_thread::sleep_for(std::chrono::milliseconds(50));
      const int64_t start = start_ns_;
      if (start != 0 && Now() - start > timeout_ns_) {
        std::fprintf(stderr, "fuzz: an input ran for more than %.1f s (a hang)\n", timeout_ns_ / 1e9);
        DumpTo(g_hang_path);
        std::_Exit(3);
      }
    }
  }
  const int64_t timeout_ns_;
  std::atomic<int64_t> start_ns_{0};
  std::atomic<bool> stop_{false};
  std::thread thread_;
};

std::string BundleName(const std::string& encoded) {
  // FNV-1a: a stable file name for a finding.
  uint64_t h = 1469598103934665603ull;
  for (char c : encoded) h = (h ^ static_cast<uint8_t>(c)) * 1099511628211ull;
  return absl::StrFormat("%016x.bundle", h);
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
  if (bytes.size() < sizeof(kBundleMagic) || bytes.substr(0, sizeof(kBundleMagic)) !=
                                                  std::string_view(kBundleMagic, sizeof(kBundleMagic))) {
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

Mutator::Mutator(uint64_t seed, std::vector<std::string> text_members, std::vector<std::string> dictionary)
    : rng_(seed), text_members_(std::move(text_members)), dictionary_(std::move(dictionary)) {}

size_t Mutator::Below(size_t n) { return n == 0 ? 0 : static_cast<size_t>(rng_() % n); }

void Mutator::MutateBytes(std::string& b, bool text, const std::vector<Bundle>& pool) {
  static const uint64_t kInteresting[] = {0,          1,          2,          0x7f,       0x80,       0xff,
                                          0x100,      0x7fff,     0x8000,     0xffff,     0x10000,    0x7fffffff,
                                          0x80000000, 0xffffffff, 0x100000000, 0x7fffffffffffffff,
                                          0x8000000000000000, 0xffffffffffffffff, 64,      256};
  static const char* kExtremeNumbers[] = {"-1", "0", "-0", "1e309", "-1e309", "nan", "NaN", "inf", "-inf",
                                          "18446744073709551616", "9223372036854775808", "2147483648",
                                          "-2147483649", "4294967296", "1e-320", "0.5", "65536", "1e18"};
  static const char kDelimiters[] = {',', '\n', '"', '{', '}', '[', ']', ':', ' ', '\r', '\0', '.', '-', 'e'};
  const int op = static_cast<int>(Below(text ? 13 : 10));
  switch (op) {
    case 0:  // flip one bit
      if (!b.empty()) b[Below(b.size())] ^= static_cast<char>(1u << Below(8));
      break;
    case 1:  // one random byte
      if (!b.empty()) b[Below(b.size())] = static_cast<char>(rng_());
      break;
    case 2: {  // an interesting integer over 1, 2, 4 or 8 bytes (length fields)
      const int width = 1 << Below(4);
      if (b.size() < static_cast<size_t>(width)) break;
      uint64_t v = kInteresting[Below(std::size(kInteresting))];
      if (Below(4) == 0) v = ~v + 1;  // negated
      const size_t at = Below(b.size() - width + 1);
      for (int i = 0; i < width; ++i) b[at + i] = static_cast<char>((v >> (8 * i)) & 0xff);
      break;
    }
    case 3: {  // insert random bytes
      const size_t n = 1 + Below(16);
      std::string ins(n, '\0');
      for (char& c : ins) c = static_cast<char>(rng_());
      b.insert(Below(b.size() + 1), ins);
      break;
    }
    case 4: {  // delete a range
      if (b.empty()) break;
      const size_t at = Below(b.size());
      b.erase(at, 1 + Below(std::min<size_t>(b.size() - at, Below(2) ? 8 : 4096)));
      break;
    }
    case 5: {  // duplicate a range elsewhere
      if (b.empty()) break;
      const size_t at = Below(b.size());
      const std::string piece = b.substr(at, 1 + Below(std::min<size_t>(b.size() - at, 256)));
      b.insert(Below(b.size() + 1), piece);
      break;
    }
    case 6:  // truncate
      b.resize(Below(b.size() + 1));
      break;
    case 7: {  // splice a range of another input's member over this one
      const Bundle& other = pool[Below(pool.size())];
      if (other.empty()) break;
      auto it = other.begin();
      std::advance(it, Below(other.size()));
      const std::string& src = it->second;
      if (src.empty()) break;
      const size_t from = Below(src.size());
      const std::string piece = src.substr(from, 1 + Below(std::min<size_t>(src.size() - from, 512)));
      const size_t at = Below(b.size() + 1);
      if (Below(2)) {
        b.insert(at, piece);
      } else {
        b.replace(at, std::min(piece.size(), b.size() - at), piece);
      }
      break;
    }
    case 8: {  // small arithmetic on one byte
      if (b.empty()) break;
      const size_t at = Below(b.size());
      b[at] = static_cast<char>(static_cast<uint8_t>(b[at]) + static_cast<int>(Below(33)) - 16);
      break;
    }
    case 9: {  // a run of bytes set to one value (zeroed or 0xff blocks)
      if (b.empty()) break;
      const size_t at = Below(b.size());
      const size_t n = 1 + Below(std::min<size_t>(b.size() - at, 64));
      std::fill_n(b.begin() + at, n, Below(2) ? '\0' : '\xff');
      break;
    }
    case 10: {  // text: a dictionary token
      if (dictionary_.empty()) break;
      b.insert(Below(b.size() + 1), dictionary_[Below(dictionary_.size())]);
      break;
    }
    case 11: {  // text: a number replaced by an extreme one
      std::vector<size_t> starts;
      for (size_t i = 0; i < b.size(); ++i) {
        const bool digit = (b[i] >= '0' && b[i] <= '9');
        if (digit && (i == 0 || !(b[i - 1] >= '0' && b[i - 1] <= '9') )) starts.push_back(i);
      }
      if (starts.empty()) break;
      const size_t at = starts[Below(starts.size())];
      size_t end = at;
      while (end < b.size() && ((b[end] >= '0' && b[end] <= '9') || b[end] == '.' || b[end] == 'e' ||
                                b[end] == 'E' || b[end] == '-' || b[end] == '+')) {
        ++end;
      }
      b.replace(at, end - at, kExtremeNumbers[Below(std::size(kExtremeNumbers))]);
      break;
    }
    case 12: {  // text: a delimiter replaced or inserted
      const char d = kDelimiters[Below(std::size(kDelimiters))];
      if (!b.empty() && Below(2)) {
        b[Below(b.size())] = d;
      } else {
        b.insert(b.begin() + static_cast<std::ptrdiff_t>(Below(b.size() + 1)), d);
      }
      break;
    }
  }
}

bool Mutator::MutateJson(std::string& text) {
  using nlohmann::json;
  json doc = json::parse(text, nullptr, /*allow_exceptions=*/false);
  if (doc.is_discarded()) return false;
  // Every node, by JSON pointer, in document order.
  std::vector<json::json_pointer> nodes;
  std::function<void(const json&, const json::json_pointer&)> collect = [&](const json& j,
                                                                            const json::json_pointer& at) {
    nodes.push_back(at);
    if (j.is_object()) {
      for (auto it = j.begin(); it != j.end(); ++it) collect(it.value(), at / it.key());
    } else if (j.is_array()) {
      for (size_t i = 0; i < j.size(); ++i) collect(j[i], at / i);
    }
  };
  collect(doc, json::json_pointer());
  const json::json_pointer at = nodes[Below(nodes.size())];
  json& node = doc[at];
  const json replacements[] = {nullptr, true, false, -1, 0, 1, 1e300, -1e300, 4294967296.0, 9223372036854775807LL,
                               -9223372036854775807LL - 1, 0.5, "", "x", "../x", json::array(), json::object(),
                               json::array({1, 2})};
  switch (Below(6)) {
    case 0:
    case 1:  // another value, often of another type
      node = replacements[Below(std::size(replacements))];
      break;
    case 2: {  // removed from its object or array
      if (at.empty()) break;
      json& parent = doc[at.parent_pointer()];
      if (parent.is_object()) {
        parent.erase(at.back());
      } else if (parent.is_array()) {
        parent.erase(parent.begin() + static_cast<std::ptrdiff_t>(std::stoul(at.back())));
      }
      break;
    }
    case 3:  // an unknown key, or an array grown by a copy of its element
      if (node.is_object()) {
        node["unknown_key"] = replacements[Below(std::size(replacements))];
      } else if (node.is_array() && !node.empty()) {
        node.push_back(node[Below(node.size())]);
      } else {
        node = json::array({node});
      }
      break;
    case 4:  // a copy of another node (a section where a number was, ...)
      node = json(doc[nodes[Below(nodes.size())]]);
      break;
    case 5:  // a number nudged, a string turned into a number and back
      if (node.is_number_integer()) {
        // In uint64 arithmetic: wraps at the int64 limits instead of overflowing.
        node = static_cast<int64_t>(static_cast<uint64_t>(node.get<int64_t>()) + Below(5) - 2);
      } else if (node.is_number()) {
        node = node.get<double>() * (Below(2) ? -1.0 : 1e6);
      } else if (node.is_string()) {
        node = node.get<std::string>().size();
      } else {
        node = node.dump();
      }
      break;
  }
  text = Below(2) ? doc.dump() : doc.dump(2);
  return true;
}

Bundle Mutator::Mutate(const Bundle& base, const std::vector<Bundle>& pool) {
  Bundle out = base;
  if (out.empty()) return out;
  if (out.size() > 1 && Below(32) == 0) {  // a member missing
    auto it = out.begin();
    std::advance(it, Below(out.size()));
    out.erase(it);
    return out;
  }
  const int rounds = 1 + static_cast<int>(Below(4));
  // Half the inputs change JSON members only as trees (they stay valid
  // JSON and reach the field checks); the other half mix in byte changes.
  const bool trees_only = Below(2) == 0;
  for (int r = 0; r < rounds; ++r) {
    auto it = out.begin();
    std::advance(it, Below(out.size()));
    const bool text =
        std::find(text_members_.begin(), text_members_.end(), it->first) != text_members_.end();
    // Byte mutations mostly break JSON's syntax; tree mutations reach the
    // checks behind the parser (types, ranges, unknown keys).
    if (text && (trees_only || Below(2) == 0) && MutateJson(it->second)) continue;
    MutateBytes(it->second, text, pool);
  }
  return out;
}

constexpr char kInvariantPayload[] = "carnet.fuzz/invariant";

absl::Status InvariantViolation(std::string_view what) {
  absl::Status st = absl::InternalError(absl::StrCat("fuzz invariant violated: ", std::string(what)));
  st.SetPayload(kInvariantPayload, absl::Cord("1"));
  return st;
}

bool IsInvariantViolation(const absl::Status& status) { return status.GetPayload(kInvariantPayload).has_value(); }

std::string ErrorSignature(const absl::Status& status) {
  // The message's template: its plain lower-case words. Names, paths,
  // numbers and quoted values vary with every input and are dropped, so one
  // check that refuses many inputs counts once.
  std::string out(absl::StatusCodeToString(status.code()));
  const std::string message(status.message());
  bool quoted = false;
  std::string word;
  auto flush = [&] {
    bool plain = word.size() >= 2;
    for (char c : word) plain = plain && c >= 'a' && c <= 'z';
    if (plain) absl::StrAppend(&out, " ", word);
    word.clear();
  };
  for (char c : message) {
    if (c == '"') {
      quoted = !quoted;
      word.clear();
      continue;
    }
    if (quoted) continue;
    if (c == ' ' || c == ':' || c == ',' || c == ';' || c == '(' || c == ')' || c == '\n') {
      flush();
    } else {
      word.push_back(c);
    }
  }
  flush();
  return out;
}

int FuzzMain(int argc, char** argv, const Target& target) {
  absl::ParseCommandLine(argc, argv);
  const std::string program = absl::StrCat(target.name, "_fuzz");
  ExitOnFlagErrors(program.c_str(), {FlagAtLeast("iterations", absl::GetFlag(FLAGS_iterations), 0),
                                     FlagFiniteInRange("seconds", absl::GetFlag(FLAGS_seconds), 0, 1e7),
                                     FlagFiniteInRange("timeout_s", absl::GetFlag(FLAGS_timeout_s), 0, 1e5),
                                     FlagAtLeast("max_bytes", absl::GetFlag(FLAGS_max_bytes), 1)});

  if (!absl::GetFlag(FLAGS_unpack).empty() || !absl::GetFlag(FLAGS_pack).empty()) {
    const std::string to = FromCallerDirectory(absl::GetFlag(FLAGS_to));
    if (absl::Status st = FlagNonEmpty("to", to); !st.ok()) {
      std::fprintf(stderr, "%s: %s\n", program.c_str(), std::string(st.message()).c_str());
      return 2;
    }
    absl::Status st;
    if (!absl::GetFlag(FLAGS_unpack).empty()) {
      const std::string from = FromCallerDirectory(absl::GetFlag(FLAGS_unpack));
      absl::StatusOr<std::string> bytes = ReadFile(from);
      absl::StatusOr<Bundle> bundle = bytes.ok() ? DecodeBundle(*bytes, from) : absl::StatusOr<Bundle>(bytes.status());
      st = bundle.ok() ? WriteBundle(*bundle, to) : bundle.status();
    } else {
      absl::StatusOr<Bundle> bundle = ReadBundleDir(FromCallerDirectory(absl::GetFlag(FLAGS_pack)));
      st = bundle.ok() ? WriteFileAtomically(to, EncodeBundle(*bundle)) : bundle.status();
    }
    if (!st.ok()) {
      std::fprintf(stderr, "%s: %s\n", program.c_str(), std::string(st.message()).c_str());
      return 1;
    }
    return 0;
  }

  std::string findings = absl::GetFlag(FLAGS_findings);
  if (findings.empty()) {
    const char* outputs = std::getenv("TEST_UNDECLARED_OUTPUTS_DIR");
    findings = outputs != nullptr ? outputs : "fuzz_findings";
  }
  findings = FromCallerDirectory(findings);
  const char* tmp = std::getenv("TEST_TMPDIR");
  std::string scratch_root = absl::StrCat(tmp != nullptr ? tmp : "/tmp", "/", program, "_XXXXXX");
  if (::mkdtemp(scratch_root.data()) == nullptr) {
    std::fprintf(stderr, "%s: cannot create a scratch directory %s\n", program.c_str(), scratch_root.c_str());
    return 1;
  }
  const std::string scratch = scratch_root + "/scratch";
  auto reset_scratch = [&] {
    // Most inputs leave it empty; an rmdir and mkdir per input cost more
    // than many readers do.
    std::error_code ec;
    if (fs::is_directory(scratch, ec) && fs::is_empty(scratch, ec) && !ec) return;
    fs::remove_all(scratch, ec);
    fs::create_directories(scratch, ec);
  };
  std::error_code ec;
  fs::create_directories(findings, ec);
  std::snprintf(g_crash_path, sizeof(g_crash_path), "%s/crash-%s.bundle", findings.c_str(), target.name.c_str());
  std::snprintf(g_hang_path, sizeof(g_hang_path), "%s/hang-%s.bundle", findings.c_str(), target.name.c_str());
  InstallCrashHandlers();
  Watchdog watchdog(absl::GetFlag(FLAGS_timeout_s) > 0 ? absl::GetFlag(FLAGS_timeout_s) : target.timeout_s);

  int64_t findings_count = 0;
  int64_t accepted = 0, refused = 0;
  std::map<std::string, std::pair<int64_t, std::string>> signatures;  // -> count, first message
  // A finding is kept once per kind and error shape: the first input that
  // found it is written (synced, so thousands of repeats of one bug would
  // cost minutes of fsync), the repeats are counted.
  std::map<std::string, int64_t> finding_repeats;
  auto keep_finding = [&](const std::string& why, const absl::Status& error) {
    ++findings_count;
    const std::string key = absl::StrCat(why, " / ", ErrorSignature(error));
    if (finding_repeats[key]++ > 0) return;
    const std::string path = absl::StrCat(findings, "/", why, "-", target.name, "-", BundleName(g_current_encoded));
    (void)WriteFileAtomically(path, g_current_encoded);
    std::fprintf(stderr, "fuzz %s: FINDING (%s): %s; input written to %s (repeats are counted, not kept)\n",
                 target.name.c_str(), why.c_str(), std::string(error.message()).c_str(), path.c_str());
  };
  // Runs one input; true if it was accepted, the error in *error otherwise.
  auto run_one = [&](const Bundle& input, absl::Status* error) {
    g_current_encoded = EncodeBundle(input);
    reset_scratch();
    absl::Status st;
    watchdog.Start();
    try {
      st = target.run(input, scratch);
    } catch (const std::exception& e) {
      watchdog.Stop();
      st = absl::InternalError(absl::StrCat("an exception escaped the reader: ", e.what()));
      keep_finding("exception", st);
    } catch (...) {
      watchdog.Stop();
      st = absl::InternalError("an exception escaped the reader: not a std::exception");
      keep_finding("exception", st);
    }
    watchdog.Stop();
    if (!st.ok() && st.message().empty()) keep_finding("empty-error", st);
    if (IsInvariantViolation(st)) keep_finding("invariant", st);
    *error = st;
    return st.ok();
  };

  // The pool: the target's valid seeds, then the corpus (sorted by name).
  std::vector<Bundle> pool;
  reset_scratch();
  absl::StatusOr<std::vector<Bundle>> seeds = target.seeds(scratch_root + "/seeds");
  if (!seeds.ok() || seeds->empty()) {
    std::fprintf(stderr, "%s: cannot build the seed inputs: %s\n", program.c_str(),
                 seeds.ok() ? "none" : std::string(seeds.status().message()).c_str());
    return 1;
  }
  for (size_t i = 0; i < seeds->size(); ++i) {
    absl::Status st;
    if (!run_one((*seeds)[i], &st)) {
      // A valid input refused means the seed or the reader is broken.
      std::fprintf(stderr, "%s: seed %zu is refused: %s\n", program.c_str(), i, std::string(st.message()).c_str());
      return 1;
    }
    pool.push_back((*seeds)[i]);
  }
  int64_t corpus_inputs = 0;
  if (const std::string corpus = absl::GetFlag(FLAGS_corpus); !corpus.empty()) {
    std::vector<std::string> files;
    for (auto it = fs::directory_iterator(FromCallerDirectory(corpus), ec); !ec && it != fs::directory_iterator();
         it.increment(ec)) {
      if (it->is_regular_file()) files.push_back(it->path().string());
    }
    if (ec) {
      std::fprintf(stderr, "%s: cannot list --corpus=%s: %s\n", program.c_str(), corpus.c_str(), ec.message().c_str());
      return 1;
    }
    std::sort(files.begin(), files.end());
    for (const std::string& file : files) {
      absl::StatusOr<std::string> bytes = ReadFile(file);
      absl::StatusOr<Bundle> bundle = bytes.ok() ? DecodeBundle(*bytes, file) : absl::StatusOr<Bundle>(bytes.status());
      if (!bundle.ok()) {
        std::fprintf(stderr, "%s: %s\n", program.c_str(), std::string(bundle.status().message()).c_str());
        return 1;
      }
      absl::Status st;
      run_one(*bundle, &st);
      pool.push_back(*std::move(bundle));
      ++corpus_inputs;
    }
  }

  const int64_t iterations = absl::GetFlag(FLAGS_iterations);
  const double seconds = absl::GetFlag(FLAGS_seconds);
  const int64_t max_bytes = absl::GetFlag(FLAGS_max_bytes);
  constexpr size_t kMaxPool = 2000;
  Mutator mutator(absl::GetFlag(FLAGS_seed), target.text_members, target.dictionary);
  Progress progress(absl::StrCat("fuzz ", target.name), iterations, "inputs", 30.0);
  const auto start = std::chrono::steady_clock::now();
  int64_t done = 0;
  for (; done < iterations; ++done) {
    if (seconds > 0 &&
        std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count() >= seconds) {
      break;
    }
    Bundle input = mutator.Mutate(pool[mutator.Pick(pool.size())], pool);
    for (auto& [name, bytes] : input) {
      if (static_cast<int64_t>(bytes.size()) > max_bytes) bytes.resize(static_cast<size_t>(max_bytes));
    }
    absl::Status st;
    if (run_one(input, &st)) {
      ++accepted;
      if (pool.size() < kMaxPool) pool.push_back(std::move(input));
    } else {
      ++refused;
      auto [it, is_new] = signatures.try_emplace(ErrorSignature(st), 0, std::string(st.message()).substr(0, 200));
      ++it->second.first;
      if (is_new && pool.size() < kMaxPool) pool.push_back(std::move(input));
    }
    progress.Update(done + 1, absl::StrCat("accepted ", accepted, ", refused ", refused, " (", signatures.size(),
                                           " kinds of error), pool ", pool.size()));
  }
  progress.Finish(absl::StrCat("accepted ", accepted, ", refused ", refused));
  const double elapsed = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  std::printf(
      "fuzz %s: %zu seeds, %lld corpus inputs, %lld mutated inputs in %.1f s (%.0f/s): %lld accepted, %lld refused "
      "with %zu kinds of error, %lld findings (%zu distinct)\n",
      target.name.c_str(), seeds->size(), static_cast<long long>(corpus_inputs), static_cast<long long>(done), elapsed,
      done / std::max(elapsed, 1e-9), static_cast<long long>(accepted), static_cast<long long>(refused),
      signatures.size(), static_cast<long long>(findings_count), finding_repeats.size());
  for (const auto& [key, count] : finding_repeats) {
    std::printf("  finding %8lld x %s\n", static_cast<long long>(count), key.c_str());
  }
  // Where the inputs stopped: the most frequent errors, one example each.
  std::vector<std::pair<int64_t, std::string>> top;
  for (const auto& [signature, entry] : signatures) top.push_back(entry);
  std::sort(top.begin(), top.end(), [](const auto& a, const auto& b) { return a.first > b.first; });
  for (size_t i = 0; i < std::min<size_t>(top.size(), 8); ++i) {
    std::printf("  %8lld x %s\n", static_cast<long long>(top[i].first), top[i].second.c_str());
  }
  fs::remove_all(scratch_root, ec);
  return findings_count == 0 ? 0 : 1;
}

}  // namespace carnet::fuzz
