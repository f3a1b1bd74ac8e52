#include "aben/nn/checkpoint.hpp"

#include <bit>
#include <cerrno>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <limits>
#include <unordered_set>

#include "aben/util/atomic_file.hpp"
#include "aben/util/hash.hpp"

namespace aben::nn {

static_assert(std::endian::native == std::endian::little, "checkpoints are written little-endian");

namespace {

constexpr char kMagic[8] = {'A', 'B', 'E', 'N', 'C', 'K', 'P', 'T'};
constexpr std::size_t kHeaderSize = 8 + 4 + 4 + 8 + 8;
constexpr std::uint32_t kFlagOptimizer = 1;

class Writer {
 public:
  void bytes(const void* p, std::size_t n) {
    if (n == 0) return;
    // resize + memcpy, not insert(): GCC 12 warns falsely on vector<char>::insert (PR 106199).
    const std::size_t at = buf_.size();
    buf_.resize(at + n);
    std::memcpy(buf_.data() + at, p, n);
  }
  template <typename U>
  void pod(U v) {
    bytes(&v, sizeof v);
  }
  void str(const std::string& s) {
    pod<std::uint64_t>(s.size());
    bytes(s.data(), s.size());
  }
  void floats(const std::vector<float>& v) { bytes(v.data(), v.size() * sizeof(float)); }
  std::vector<char>& buffer() { return buf_; }

 private:
  std::vector<char> buf_;
};

// Reads from a byte range; every read is checked against what is left.
class Reader {
 public:
  // `where` starts every error message: "checkpoint '<path>'".
  Reader(const char* p, std::size_t n, std::string where) : p_(p), end_(p + n), where_(std::move(where)) {}
  std::size_t left() const { return static_cast<std::size_t>(end_ - p_); }
  [[noreturn]] void fail(const std::string& what) const { throw CheckpointError(where_ + ": " + what); }
  void need(std::uint64_t n, const std::string& what) const {
    if (n > left())
      fail(what + " needs " + std::to_string(n) + " bytes but only " + std::to_string(left()) + " remain");
  }
  template <typename U>
  U pod(const std::string& what) {
    need(sizeof(U), what);
    U v;
    std::memcpy(&v, p_, sizeof v);
    p_ += sizeof v;
    return v;
  }
  std::string str(const std::string& what) {
    const auto n = pod<std::uint64_t>(what + " length");
    need(n, what);
    std::string s(p_, static_cast<std::size_t>(n));
    p_ += n;
    return s;
  }
  std::vector<float> floats(std::uint64_t count, const std::string& what) {
    if (count > left() / sizeof(float))
      fail(what + " needs " + std::to_string(count) + " floats but only " + std::to_string(left()) +
           " bytes remain");
    std::vector<float> v(static_cast<std::size_t>(count));
    // An empty vector's data() may be null, and memcpy from or to null is undefined even for 0 bytes.
    if (count != 0) std::memcpy(v.data(), p_, static_cast<std::size_t>(count) * sizeof(float));
    p_ += count * sizeof(float);
    return v;
  }

 private:
  const char* p_;
  const char* end_;
  std::string where_;
};

std::string where_of(std::string_view kind, const std::string& path) {
  return std::string(kind) + " '" + path + "'";
}

struct Header {
  std::uint32_t flags = 0;
  std::uint64_t payload_size = 0, checksum = 0;
};

// Checks the fixed header of a file of `file_size` bytes whose first bytes are `data` (at
// least kHeaderSize of them when the file has that many).
Header parse_header(const char* data, std::size_t file_size, const std::string& where) {
  Reader hdr(data, file_size, where);
  if (file_size < kHeaderSize)
    hdr.fail("file is truncated: " + std::to_string(file_size) + " bytes, the header alone needs " +
             std::to_string(kHeaderSize));
  if (std::memcmp(data, kMagic, sizeof kMagic) != 0) hdr.fail("not an aben checkpoint (wrong magic bytes)");
  Reader h(data + 8, kHeaderSize - 8, where);
  const auto version = h.pod<std::uint32_t>("version");
  Header out;
  out.flags = h.pod<std::uint32_t>("flags");
  out.payload_size = h.pod<std::uint64_t>("payload size");
  out.checksum = h.pod<std::uint64_t>("checksum");
  if (version != kCheckpointVersion)
    hdr.fail("unsupported format version " + std::to_string(version) + " (this build reads version " +
             std::to_string(kCheckpointVersion) + ")");
  if ((out.flags & ~kFlagOptimizer) != 0) hdr.fail("unknown flags " + std::to_string(out.flags));
  const std::size_t present = file_size - kHeaderSize;
  if (out.payload_size > present)
    hdr.fail("file is truncated: the header announces a " + std::to_string(out.payload_size) +
             "-byte payload but only " + std::to_string(present) + " bytes follow");
  if (out.payload_size < present)
    hdr.fail("file has " + std::to_string(present - out.payload_size) + " unexpected trailing bytes");
  return out;
}

std::ifstream open_for_reading(const std::string& path, const std::string& where) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw CheckpointError(where + ": cannot open: " + std::strerror(errno));
  return in;
}

}  // namespace

const CheckpointTensor* Checkpoint::find(const std::string& name) const {
  for (const auto& t : tensors)
    if (t.name == name) return &t;
  return nullptr;
}

void write_checkpoint(const std::string& path, const Checkpoint& ck, std::string_view kind) {
  const std::string where = where_of(kind, path);
  Writer payload;
  payload.str(ck.config);
  payload.pod<std::uint64_t>(ck.vocab.size());
  for (const auto& w : ck.vocab) payload.str(w);
  payload.pod<std::uint64_t>(ck.tensors.size());
  for (const auto& t : ck.tensors) {
    const auto n = static_cast<std::size_t>(t.rows * t.cols);
    if (t.rows < 0 || t.cols < 0 || t.value.size() != n)
      throw CheckpointError(where + ": tensor '" + t.name + "' has " + std::to_string(t.value.size()) +
                            " values for shape (" + std::to_string(t.rows) + ", " + std::to_string(t.cols) +
                            ")");
    payload.str(t.name);
    payload.pod<std::uint8_t>(t.trainable ? 1 : 0);
    payload.pod<std::uint64_t>(static_cast<std::uint64_t>(t.rows));
    payload.pod<std::uint64_t>(static_cast<std::uint64_t>(t.cols));
    payload.floats(t.value);
    if (ck.has_optimizer && t.trainable) {
      if (t.adam_m.size() != n || t.adam_v.size() != n)
        throw CheckpointError(where + ": tensor '" + t.name + "' lacks its optimiser state");
      payload.floats(t.adam_m);
      payload.floats(t.adam_v);
    }
  }
  if (ck.has_optimizer) payload.pod<std::int64_t>(ck.adam_steps);
  const std::vector<char>& body = payload.buffer();

  Writer header;
  header.bytes(kMagic, sizeof kMagic);
  header.pod<std::uint32_t>(kCheckpointVersion);
  header.pod<std::uint32_t>(ck.has_optimizer ? kFlagOptimizer : 0);
  header.pod<std::uint64_t>(body.size());
  header.pod<std::uint64_t>(util::fnv1a64(body.data(), body.size()));

  try {
    util::write_file_atomically(path, {std::string_view(header.buffer().data(), header.buffer().size()),
                                       std::string_view(body.data(), body.size())});
  } catch (const std::runtime_error& e) {
    throw CheckpointError(std::string(kind) + " " + e.what());
  }
}

bool has_checkpoint_magic(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  char magic[sizeof kMagic] = {};
  return in.read(magic, sizeof magic) && std::memcmp(magic, kMagic, sizeof kMagic) == 0;
}

std::string read_checkpoint_config(const std::string& path, std::string_view kind) {
  const std::string where = where_of(kind, path);
  std::ifstream in = open_for_reading(path, where);
  std::error_code ec;
  const auto size = static_cast<std::size_t>(std::filesystem::file_size(path, ec));
  if (ec) throw CheckpointError(where + ": cannot determine the file size");
  std::vector<char> head(std::min(size, kHeaderSize + 8));
  if (!in.read(head.data(), static_cast<std::streamsize>(head.size())))
    throw CheckpointError(where + ": read failed");
  const Header h = parse_header(head.data(), size, where);
  Reader r(head.data() + kHeaderSize, head.size() - kHeaderSize, where);
  const auto length = r.pod<std::uint64_t>("configuration length");
  if (h.payload_size < 8 || length > h.payload_size - 8)
    r.fail("configuration needs " + std::to_string(length) + " bytes but only " +
           std::to_string(h.payload_size < 8 ? 0 : h.payload_size - 8) + " remain");
  std::string config(static_cast<std::size_t>(length), '\0');
  if (!in.read(config.data(), static_cast<std::streamsize>(length)))
    throw CheckpointError(where + ": read failed");
  return config;
}

Checkpoint read_checkpoint(const std::string& path, std::string_view kind) {
  const std::string where = where_of(kind, path);
  std::ifstream in = open_for_reading(path, where);
  in.seekg(0, std::ios::end);
  const std::streamoff size = in.tellg();
  in.seekg(0, std::ios::beg);
  if (size < 0) throw CheckpointError(where + ": cannot determine the file size");
  std::vector<char> data(static_cast<std::size_t>(size));
  if (size > 0 && !in.read(data.data(), size)) throw CheckpointError(where + ": read failed");

  const Header h = parse_header(data.data(), data.size(), where);
  const char* body = data.data() + kHeaderSize;
  if (util::fnv1a64(body, static_cast<std::size_t>(h.payload_size)) != h.checksum)
    throw CheckpointError(where + ": checksum mismatch: the file is corrupted");

  Checkpoint ck;
  ck.source = path;
  ck.has_optimizer = (h.flags & kFlagOptimizer) != 0;
  Reader r(body, static_cast<std::size_t>(h.payload_size), where);
  ck.config = r.str("configuration");
  const auto n_vocab = r.pod<std::uint64_t>("vocabulary size");
  if (n_vocab > r.left() / 8)
    r.fail("vocabulary claims " + std::to_string(n_vocab) + " entries but only " + std::to_string(r.left()) +
           " bytes remain");
  ck.vocab.reserve(static_cast<std::size_t>(n_vocab));
  for (std::uint64_t i = 0; i < n_vocab; ++i)
    ck.vocab.push_back(r.str("vocabulary entry " + std::to_string(i)));
  const auto n_tensors = r.pod<std::uint64_t>("tensor count");
  if (n_tensors > r.left() / 25)
    r.fail("tensor count " + std::to_string(n_tensors) + " cannot fit in the " + std::to_string(r.left()) +
           " bytes that remain");
  ck.tensors.reserve(static_cast<std::size_t>(n_tensors));
  std::unordered_set<std::string> names;
  for (std::uint64_t i = 0; i < n_tensors; ++i) {
    CheckpointTensor t;
    t.name = r.str("name of tensor " + std::to_string(i));
    if (!names.insert(t.name).second) r.fail("tensor '" + t.name + "' appears twice");
    t.trainable = r.pod<std::uint8_t>("tensor '" + t.name + "' flags") != 0;
    const auto rows = r.pod<std::uint64_t>("tensor '" + t.name + "' rows");
    const auto cols = r.pod<std::uint64_t>("tensor '" + t.name + "' cols");
    const std::uint64_t floats_left = r.left() / sizeof(float);
    // Only the product is bounded by the bytes left: a (3, 0) tensor holds no values.
    constexpr auto kMaxSide = static_cast<std::uint64_t>(std::numeric_limits<Index>::max());
    if (rows > kMaxSide || cols > kMaxSide || (rows != 0 && cols > floats_left / rows))
      r.fail("tensor '" + t.name + "' claims shape (" + std::to_string(rows) + ", " + std::to_string(cols) +
             ") but only " + std::to_string(r.left()) + " bytes remain");
    t.rows = static_cast<Index>(rows);
    t.cols = static_cast<Index>(cols);
    const std::uint64_t n = rows * cols;
    t.value = r.floats(n, "values of tensor '" + t.name + "'");
    if (ck.has_optimizer && t.trainable) {
      t.adam_m = r.floats(n, "Adam m of tensor '" + t.name + "'");
      t.adam_v = r.floats(n, "Adam v of tensor '" + t.name + "'");
    }
    ck.tensors.push_back(std::move(t));
  }
  if (ck.has_optimizer) ck.adam_steps = r.pod<std::int64_t>("Adam step count");
  if (r.left() != 0) r.fail(std::to_string(r.left()) + " unparsed bytes at the end of the payload");
  return ck;
}

template <typename T>
Checkpoint checkpoint_from_store(const ParamStore<T>& store, std::string config,
                                 std::vector<std::string> vocab, const Adam<T>* adam) {
  Checkpoint ck;
  ck.config = std::move(config);
  ck.vocab = std::move(vocab);
  ck.has_optimizer = adam != nullptr;
  ck.adam_steps = adam ? adam->steps() : 0;
  for (Index id = 0; id < static_cast<Index>(store.entries().size()); ++id) {
    const auto& e = store.entry(id);
    CheckpointTensor t;
    t.name = e.name;
    t.rows = e.rows;
    t.cols = e.cols;
    t.trainable = e.trainable;
    auto to_floats = [](const auto& m) {
      std::vector<float> v(static_cast<std::size_t>(m.size()));
      for (Index i = 0; i < m.size(); ++i) v[static_cast<std::size_t>(i)] = static_cast<float>(m.data()[i]);
      return v;
    };
    t.value = to_floats(store.value(id));
    if (adam && e.trainable) {
      t.adam_m = to_floats(store.adam_m(id));
      t.adam_v = to_floats(store.adam_v(id));
    }
    ck.tensors.push_back(std::move(t));
  }
  return ck;
}

template <typename T>
void load_store_from_checkpoint(const Checkpoint& ck, ParamStore<T>& store, Adam<T>* adam, bool allow_extra) {
  const std::string where =
      "checkpoint '" + (ck.source.empty() ? std::string("<memory>") : ck.source) + "': ";
  if (adam && !ck.has_optimizer) throw CheckpointError(where + "has no optimiser state to restore");
  std::unordered_set<std::string> used;
  for (Index id = 0; id < static_cast<Index>(store.entries().size()); ++id) {
    const auto& e = store.entry(id);
    const CheckpointTensor* t = ck.find(e.name);
    if (!t) throw CheckpointError(where + "has no tensor '" + e.name + "'");
    if (t->rows != e.rows || t->cols != e.cols)
      throw CheckpointError(where + "tensor '" + e.name + "' has shape (" + std::to_string(t->rows) + ", " +
                            std::to_string(t->cols) + "), the model expects (" + std::to_string(e.rows) +
                            ", " + std::to_string(e.cols) + ")");
    used.insert(e.name);
    auto dst = store.value(id);
    for (Index i = 0; i < dst.size(); ++i)
      dst.data()[i] = static_cast<T>(t->value[static_cast<std::size_t>(i)]);
    if (adam && e.trainable) {
      if (t->adam_m.size() != t->value.size())
        throw CheckpointError(where + "tensor '" + e.name + "' has no optimiser state");
      auto m = store.adam_m(id);
      auto v = store.adam_v(id);
      for (Index i = 0; i < m.size(); ++i) {
        m.data()[i] = static_cast<T>(t->adam_m[static_cast<std::size_t>(i)]);
        v.data()[i] = static_cast<T>(t->adam_v[static_cast<std::size_t>(i)]);
      }
    }
  }
  if (!allow_extra && used.size() != ck.tensors.size()) {
    for (const auto& t : ck.tensors)
      if (!used.count(t.name))
        throw CheckpointError(where + "tensor '" + t.name + "' is not part of the model");
  }
  if (adam) adam->set_steps(ck.adam_steps);
}

template Checkpoint checkpoint_from_store<float>(const ParamStore<float>&, std::string,
                                                 std::vector<std::string>, const Adam<float>*);
template Checkpoint checkpoint_from_store<double>(const ParamStore<double>&, std::string,
                                                  std::vector<std::string>, const Adam<double>*);
template void load_store_from_checkpoint<float>(const Checkpoint&, ParamStore<float>&, Adam<float>*, bool);
template void load_store_from_checkpoint<double>(const Checkpoint&, ParamStore<double>&, Adam<double>*, bool);

}  // namespace aben::nn
