#include "core/pt_file.h"

#include <caffe2/serialize/inline_container.h>
#include <caffe2/serialize/read_adapter_interface.h>
#include <torch/csrc/jit/serialization/import_read.h>
#include <torch/serialize.h>
#include <torch/torch.h>

#include <algorithm>
#include <cstring>
#include <limits>
#include <memory>
#include <string>
#include <vector>

#include "absl/strings/str_cat.h"
#include "core/atomic_file.h"
#include "core/status_macros.h"

namespace carnet {
namespace {

// The file's bytes for LibTorch's zip reader. torch::pickle_load reads from
// a VectorReader that copies whatever range miniz asks for, so a corrupt
// central directory reads past the buffer (found by //core:pt_file_fuzz);
// this reader answers such a request with a short read, which miniz reports
// as a corrupt archive.
class BoundedReader : public caffe2::serialize::ReadAdapterInterface {
 public:
  explicit BoundedReader(const std::string& bytes) : bytes_(bytes) {}
  size_t size() const override { return bytes_.size(); }
  size_t read(uint64_t pos, void* buf, size_t n, const char* what) const override {
    if (pos >= bytes_.size()) return 0;
    n = std::min<size_t>(n, bytes_.size() - pos);
    std::memcpy(buf, bytes_.data() + pos, n);
    return n;
  }

 private:
  const std::string& bytes_;
};

// LibTorch's unpickler trusts the pickle (found by //core:pt_file_fuzz):
// it allocates whatever a length-prefixed opcode claims before reading it,
// grows its memo to any index a put names, and pops its stack without
// looking (a TUPLE2 over one item frees a wild pointer). So the pickle is
// first walked here, opcode by opcode (the protocol-2 set LibTorch reads,
// plus the protocol-4 framing): every argument must fit in the pickle, every
// pop must find its items above the innermost MARK (as Python's unpickler
// requires, and every pickler writes), and every get must name a memo entry
// put before it.
absl::Status CheckPickle(const uint8_t* p, size_t size, const std::string& what) {
  size_t at = 0;
  auto corrupt = [&](size_t op_at, const std::string& why) {
    return absl::DataLossError(absl::StrCat(what, ": corrupt pickle: the opcode at byte ", op_at, " ", why));
  };
  auto fail = [&](size_t op_at, uint64_t claim) {
    return corrupt(op_at, absl::StrCat("claims ", claim, " bytes, ", size - std::min(at, size), " remain"));
  };
  auto le = [&](int bytes) {
    uint64_t v = 0;
    for (int i = 0; i < bytes; ++i) v |= static_cast<uint64_t>(p[at + i]) << (8 * i);
    return v;
  };
  // The stack as item counts: `depth` items above the innermost MARK, and
  // the counts below each enclosing MARK.
  uint64_t depth = 0;
  std::vector<uint64_t> marks;
  std::vector<bool> memo;  // memo[i]: entry i was put
  while (at < size) {
    const size_t op_at = at;
    const uint8_t op = p[at++];
    int fixed = 0;       // bytes of fixed-size argument
    int length = 0;      // bytes of a length prefix, followed by that many bytes
    bool lines = false;  // newline-terminated argument(s)
    int pops = 0;        // items taken from above the innermost MARK
    int pushes = 0;      // items left
    bool to_mark = false;  // takes every item above the innermost MARK, and the MARK
    switch (op) {
      case 0x80: fixed = 1; break;  // PROTO
      case 0x95: fixed = 8; break;  // FRAME (its length frames what follows)
      case '(': break;              // MARK, handled below
      case '.': pops = 1; break;    // STOP
      case '0': pops = 1; break;    // POP
      case '1': to_mark = true; break;  // POP_MARK
      case '2': pops = 1, pushes = 2; break;  // DUP
      case 'N': case 0x88: case 0x89: case ')': case ']': case '}': case 0x8f: case 0x97: pushes = 1; break;
      case 'K': case 'h': fixed = 1, pushes = 1; break;  // BININT1, BINGET
      case 'M': case 0x82: fixed = (op == 'M' ? 2 : 1), pushes = 1; break;  // BININT2, EXT1
      case 0x83: fixed = 2, pushes = 1; break;  // EXT2
      case 'J': case 'j': case 0x84: fixed = 4, pushes = 1; break;  // BININT, LONG_BINGET, EXT4
      case 'G': fixed = 8, pushes = 1; break;  // BINFLOAT
      case 'U': case 0x8c: case 'C': case 0x8a: length = 1, pushes = 1; break;
      case 'X': case 'B': case 'T': case 0x8b: length = 4, pushes = 1; break;
      case 0x8d: case 0x8e: case 0x96: length = 8, pushes = 1; break;
      case 'I': case 'L': case 'S': case 'V': case 'F': case 'P': lines = true, pushes = 1; break;
      case 'c': lines = true, pushes = 1; break;  // GLOBAL
      case 'g': lines = true, pushes = 1; break;  // GET
      case 'i': lines = true, to_mark = true, pushes = 1; break;  // INST
      case 'p': lines = true, pops = 1, pushes = 1; break;  // PUT
      case 'q': fixed = 1, pops = 1, pushes = 1; break;  // BINPUT
      case 'r': fixed = 4, pops = 1, pushes = 1; break;  // LONG_BINPUT
      case 0x94: pops = 1, pushes = 1; break;  // MEMOIZE
      case 0x98: case 'Q': pops = 1, pushes = 1; break;  // READONLY_BUFFER, BINPERSID
      case 't': case 'l': case 'd': case 0x91: case 'o': to_mark = true, pushes = 1; break;
      case 0x85: pops = 1, pushes = 1; break;  // TUPLE1
      case 0x86: case 'R': case 0x81: case 0x93: pops = 2, pushes = 1; break;  // TUPLE2, REDUCE, NEWOBJ, STACK_GLOBAL
      case 0x87: case 0x92: pops = 3, pushes = 1; break;  // TUPLE3, NEWOBJ_EX
      case 'a': case 'b': pops = 2, pushes = 1; break;  // APPEND, BUILD: onto the item below
      case 's': pops = 3, pushes = 1; break;  // SETITEM
      case 'e': case 'u': case 0x90: to_mark = true; break;  // APPENDS, SETITEMS, ADDITEMS: onto the item below the MARK
      default:
        return absl::DataLossError(absl::StrCat(what, ": corrupt pickle: unknown opcode ", static_cast<int>(op),
                                                " at byte ", op_at));
    }
    std::string line;  // the (last) newline-terminated argument
    if (lines) {
      const int count = (op == 'c' || op == 'i') ? 2 : 1;  // GLOBAL, INST: module and name
      for (int k = 0; k < count; ++k) {
        const void* nl = std::memchr(p + at, '\n', size - at);
        if (nl == nullptr) return fail(op_at, size - at + 1);
        const size_t next = static_cast<const uint8_t*>(nl) - p + 1;
        line.assign(reinterpret_cast<const char*>(p + at), next - at - 1);
        at = next;
      }
    } else {
      const int prefix = fixed + length;
      if (size - at < static_cast<size_t>(prefix)) return fail(op_at, prefix);
      const uint64_t n = length > 0 ? le(length) : 0;
      uint64_t index = 0;  // of a memo get or put
      const bool memo_op = op == 'h' || op == 'j' || op == 'q' || op == 'r';
      if (memo_op) index = le(fixed);
      at += prefix;
      if (n > size - at) return fail(op_at, n);
      at += n;
      // A pickle of `size` bytes holds fewer than `size` memo entries; the
      // unpickler would grow its memo to the index.
      if (memo_op && index >= size) {
        return corrupt(op_at, absl::StrCat("names memo entry ", index, " in a pickle of ", size, " bytes"));
      }
      if ((op == 'h' || op == 'j') && (index >= memo.size() || !memo[index])) {
        return corrupt(op_at, absl::StrCat("gets memo entry ", index, ", which was never put"));
      }
      if (op == 'q' || op == 'r') {
        if (index >= memo.size()) memo.resize(index + 1, false);
        memo[index] = true;
      }
    }
    if (op == 'g' || op == 'p') {
      auto digit = [](char c) { return c >= '0' && c <= '9'; };
      if (line.empty() || line.size() > 18 || !std::all_of(line.begin(), line.end(), digit)) {
        return corrupt(op_at, "has a memo index that is not a number");
      }
      const uint64_t index = std::stoull(line);
      if (index >= size) {
        return corrupt(op_at, absl::StrCat("names memo entry ", index, " in a pickle of ", size, " bytes"));
      }
      if (op == 'g' && (index >= memo.size() || !memo[index])) {
        return corrupt(op_at, absl::StrCat("gets memo entry ", index, ", which was never put"));
      }
      if (op == 'p') {
        if (index >= memo.size()) memo.resize(index + 1, false);
        memo[index] = true;
      }
    }
    if (op == 0x94) memo.push_back(true);
    if (op == '(') {
      marks.push_back(depth);
      depth = 0;
      continue;
    }
    if (to_mark) {
      if (marks.empty()) return corrupt(op_at, "needs a MARK, and there is none");
      depth = marks.back();
      marks.pop_back();
      // APPENDS, SETITEMS, ADDITEMS add to the item below the MARK.
      if ((op == 'e' || op == 'u' || op == 0x90) && depth == 0) {
        return corrupt(op_at, "has no container below its MARK");
      }
    }
    if (depth < static_cast<uint64_t>(pops)) {
      return corrupt(op_at, absl::StrCat("pops ", pops, " items, ", depth, " are above the MARK"));
    }
    depth = depth - pops + pushes;
    if (op == '.') break;  // STOP
  }
  return absl::OkStatus();
}

// A file's tensor is a view of its storage (offset, sizes, strides from the
// pickle); corrupt metadata would make every read of it go past the storage
// (found by //core:pt_file_fuzz).
absl::Status CheckWithinStorage(const at::Tensor& t, const std::string& key, const std::string& path) {
  if (!t.defined() || t.numel() == 0) return absl::OkStatus();
  if (!t.has_storage() || t.storage().data() == nullptr || t.storage_offset() < 0) {
    return absl::DataLossError(absl::StrCat(path, ": tensor '", key, "' has no storage data or a negative offset"));
  }
  // The last element's index + 1, in elements, with overflow refused.
  uint64_t extent = static_cast<uint64_t>(t.storage_offset()) + 1;
  for (int64_t d = 0; d < t.dim(); ++d) {
    const int64_t size = t.size(d), stride = t.stride(d);
    if (size <= 0 || stride < 0) {
      return absl::DataLossError(absl::StrCat(path, ": tensor '", key, "' has size ", size, " and stride ", stride,
                                              " in dimension ", d));
    }
    const uint64_t reach = static_cast<uint64_t>(size - 1) * static_cast<uint64_t>(stride);
    if (stride != 0 && (size - 1) > static_cast<int64_t>(std::numeric_limits<int64_t>::max() / stride)) {
      return absl::DataLossError(absl::StrCat(path, ": tensor '", key, "' has an impossible shape"));
    }
    extent += reach;
  }
  const uint64_t needed = extent * static_cast<uint64_t>(t.element_size());
  if (extent > (uint64_t{1} << 62) || needed > t.storage().nbytes()) {
    return absl::DataLossError(absl::StrCat(path, ": tensor '", key, "' needs ", needed, " bytes of storage, has ",
                                            t.storage().nbytes()));
  }
  return absl::OkStatus();
}

}  // namespace

absl::StatusOr<TensorDict> LoadTensorDict(const std::string& path) {
  ASSIGN_OR_RETURN(std::string bytes, ReadFile(path));
  c10::IValue value;
  try {
    // What torch::pickle_load does, through the bounded reader.
    caffe2::serialize::PyTorchStreamReader reader(std::make_unique<BoundedReader>(bytes));
    if (reader.hasRecord("data.pkl")) {
      auto [data, size] = reader.getRecord("data.pkl");
      RETURN_IF_ERROR(CheckPickle(static_cast<const uint8_t*>(data.get()), size, path));
    }
    value = torch::jit::readArchiveAndTensors("data", /*pickle_prefix=*/"", /*tensor_prefix=*/"",
                                              /*type_resolver=*/c10::nullopt, /*obj_loader=*/c10::nullopt,
                                              /*device=*/c10::nullopt, reader);
  } catch (const std::exception& e) {
    return absl::DataLossError(
        absl::StrCat(path, ": not a readable torch.save file: ", e.what()));
  }
  if (!value.isGenericDict()) {
    return absl::InvalidArgumentError(
        absl::StrCat(path, ": expected a dict at the top level, found ", value.tagKind()));
  }
  TensorDict out;
  for (const auto& entry : value.toGenericDict()) {
    if (!entry.key().isString()) {
      return absl::InvalidArgumentError(absl::StrCat(path, ": a key is not a string"));
    }
    const std::string key = entry.key().toStringRef();
    const c10::IValue& v = entry.value();
    if (v.isTensor()) {
      RETURN_IF_ERROR(CheckWithinStorage(v.toTensor(), key, path));
      out[key] = v.toTensor();
    } else if (v.isInt()) {
      out[key] = torch::tensor(v.toInt(), torch::kInt64);
    } else if (v.isDouble()) {
      out[key] = torch::tensor(v.toDouble(), torch::kFloat64);
    } else if (v.isBool()) {
      out[key] = torch::tensor(v.toBool(), torch::kBool);
    } else {
      return absl::InvalidArgumentError(
          absl::StrCat(path, ": key '", key, "' holds a ", v.tagKind(), ", not a tensor or number"));
    }
  }
  return out;
}

absl::Status SaveTensorDict(const std::string& path, const TensorDict& dict) {
  c10::impl::GenericDict generic(c10::StringType::get(), c10::TensorType::get());
  for (const auto& [key, tensor] : dict) generic.insert(key, tensor);
  std::vector<char> bytes;
  try {
    bytes = torch::pickle_save(c10::IValue(generic));
  } catch (const std::exception& e) {
    return absl::InternalError(absl::StrCat(path, ": cannot serialise: ", e.what()));
  }
  return WriteFileAtomically(path, std::string_view(bytes.data(), bytes.size()));
}

absl::StatusOr<at::Tensor> GetTensor(const TensorDict& dict, const std::string& key,
                                     const std::string& what) {
  auto it = dict.find(key);
  if (it == dict.end()) return absl::NotFoundError(absl::StrCat(what, ": no key '", key, "'"));
  return it->second;
}

}  // namespace carnet
