#include "aben/text/embedding_io.hpp"

#include <algorithm>
#include <bit>
#include <charconv>
#include <cmath>
#include <cstring>
#include <fstream>
#include <random>
#include <sstream>
#include <stdexcept>
#include <unordered_map>

#include "aben/util/log.hpp"

namespace aben::text {
namespace {

[[noreturn]] void fail(const std::string& path, const std::string& what) {
  throw std::runtime_error("embedding file '" + path + "': " + what);
}

std::string read_all(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) fail(path, "cannot be opened");
  std::ostringstream buf;
  buf << in.rdbuf();
  if (in.bad()) fail(path, "cannot be read");
  return buf.str();
}

// A tiny reader for the Python dict literal of a .npy header.
class HeaderParser {
 public:
  HeaderParser(std::string_view text, const std::string& path) : s_(text), path_(path) {}

  void parse(std::string& descr, bool& fortran_order, std::vector<std::int64_t>& shape) {
    bool have_descr = false, have_order = false, have_shape = false;
    expect('{');
    while (true) {
      skip_ws();
      if (peek() == '}') break;
      const std::string key = parse_string();
      expect(':');
      if (key == "descr") {
        descr = parse_string();
        have_descr = true;
      } else if (key == "fortran_order") {
        fortran_order = parse_bool();
        have_order = true;
      } else if (key == "shape") {
        shape = parse_tuple();
        have_shape = true;
      } else {
        bad("unexpected key '" + key + "'");
      }
      skip_ws();
      if (peek() == ',') {
        ++pos_;
        continue;
      }
      if (peek() == '}') break;
      bad("expected ',' or '}'");
    }
    if (!have_descr || !have_order || !have_shape)
      bad("the header lacks one of 'descr', 'fortran_order', 'shape'");
  }

 private:
  [[noreturn]] void bad(const std::string& what) const {
    fail(path_, "malformed .npy header at character " + std::to_string(pos_) + ": " + what +
                    " (header: " + std::string(s_) + ")");
  }
  void skip_ws() {
    while (pos_ < s_.size() && (s_[pos_] == ' ' || s_[pos_] == '\t' || s_[pos_] == '\n')) ++pos_;
  }
  char peek() {
    skip_ws();
    return pos_ < s_.size() ? s_[pos_] : '\0';
  }
  void expect(char c) {
    if (peek() != c) bad(std::string("expected '") + c + "'");
    ++pos_;
  }
  std::string parse_string() {
    const char q = peek();
    if (q != '\'' && q != '"') bad("expected a quoted string");
    const std::size_t end = s_.find(q, pos_ + 1);
    if (end == std::string_view::npos) bad("unterminated string");
    std::string out(s_.substr(pos_ + 1, end - pos_ - 1));
    pos_ = end + 1;
    return out;
  }
  bool parse_bool() {
    skip_ws();
    if (s_.substr(pos_, 4) == "True") {
      pos_ += 4;
      return true;
    }
    if (s_.substr(pos_, 5) == "False") {
      pos_ += 5;
      return false;
    }
    bad("expected True or False");
  }
  std::vector<std::int64_t> parse_tuple() {
    expect('(');
    std::vector<std::int64_t> out;
    while (true) {
      if (peek() == ')') {
        ++pos_;
        return out;
      }
      std::int64_t v = 0;
      const char* b = s_.data() + pos_;
      const auto [p, ec] = std::from_chars(b, s_.data() + s_.size(), v);
      if (ec != std::errc() || v < 0) bad("expected a non-negative integer dimension");
      pos_ += static_cast<std::size_t>(p - b);
      out.push_back(v);
      if (peek() == ',')
        ++pos_;
      else if (peek() != ')')
        bad("expected ',' or ')' in the shape");
    }
  }

  std::string_view s_;
  const std::string& path_;
  std::size_t pos_ = 0;
};

template <typename T>
T byteswap_value(T v) {
  unsigned char b[sizeof(T)];
  std::memcpy(b, &v, sizeof(T));
  std::reverse(b, b + sizeof(T));
  std::memcpy(&v, b, sizeof(T));
  return v;
}

bool parse_float(std::string_view s, float& out) {
  // std::from_chars for float is in GCC 11+; it rejects "nan"/"inf" spelled as such only if we check.
  const auto [p, ec] = std::from_chars(s.data(), s.data() + s.size(), out);
  return ec == std::errc() && p == s.data() + s.size() && std::isfinite(out);
}

std::vector<std::string_view> split_spaces(std::string_view line) {
  std::vector<std::string_view> out;
  std::size_t i = 0;
  while (i < line.size()) {
    while (i < line.size() && (line[i] == ' ' || line[i] == '\t')) ++i;
    const std::size_t b = i;
    while (i < line.size() && line[i] != ' ' && line[i] != '\t') ++i;
    if (i > b) out.push_back(line.substr(b, i - b));
  }
  return out;
}

}  // namespace

Eigen::MatrixXf load_npy_matrix(const std::string& path) {
  const std::string bytes = read_all(path);
  static constexpr char kMagic[] = "\x93NUMPY";
  if (bytes.size() < 10 || bytes.compare(0, 6, kMagic, 6) != 0) fail(path, "is not a .npy file (bad magic)");
  const auto major = static_cast<unsigned char>(bytes[6]);
  std::size_t header_len = 0, header_start = 0;
  if (major == 1) {
    header_len = static_cast<unsigned char>(bytes[8]) |
                 (static_cast<std::size_t>(static_cast<unsigned char>(bytes[9])) << 8);
    header_start = 10;
  } else if (major == 2 || major == 3) {
    if (bytes.size() < 12) fail(path, "truncated .npy header");
    for (int i = 3; i >= 0; --i)
      header_len = (header_len << 8) | static_cast<unsigned char>(bytes[8 + static_cast<std::size_t>(i)]);
    header_start = 12;
  } else {
    fail(path, "unsupported .npy format version " + std::to_string(major));
  }
  if (header_start + header_len > bytes.size())
    fail(path, "truncated .npy header (" + std::to_string(header_len) + " bytes announced, " +
                   std::to_string(bytes.size() - header_start) + " present)");
  std::string descr;
  bool fortran_order = false;
  std::vector<std::int64_t> shape;
  HeaderParser(std::string_view(bytes).substr(header_start, header_len), path)
      .parse(descr, fortran_order, shape);

  if (fortran_order) fail(path, "is in Fortran order; save it in C order (numpy.ascontiguousarray) instead");
  if (shape.size() != 2)
    fail(path, "holds a " + std::to_string(shape.size()) +
                   "-D array; an embedding matrix must be 2-D (tokens, dim)");
  if (descr.size() != 3 || (descr[0] != '<' && descr[0] != '>' && descr[0] != '=') || descr[1] != 'f' ||
      (descr[2] != '4' && descr[2] != '8'))
    fail(path, "has dtype '" + descr + "'; only float32 ('<f4') and float64 ('<f8') are supported");
  const bool big_endian_file = descr[0] == '>';
  const bool swap = big_endian_file != (std::endian::native == std::endian::big);
  const std::size_t item = descr[2] == '4' ? 4 : 8;
  const auto rows = shape[0], cols = shape[1];
  if (cols == 0 && rows > 0) fail(path, "has zero columns (embedding dimension 0)");
  const std::size_t data_start = header_start + header_len;
  const std::size_t want = static_cast<std::size_t>(rows) * static_cast<std::size_t>(cols) * item;
  const std::size_t have = bytes.size() - data_start;
  if (have < want)
    fail(path, "is truncated: shape (" + std::to_string(rows) + ", " + std::to_string(cols) + ") needs " +
                   std::to_string(want) + " bytes of data, the file has " + std::to_string(have));
  if (have > want)
    fail(path, "has " + std::to_string(have - want) + " bytes after the (" + std::to_string(rows) + ", " +
                   std::to_string(cols) + ") data");

  Eigen::MatrixXf m(cols, rows);  // (dim, tokens)
  const char* data = bytes.data() + data_start;
  const std::size_t n = static_cast<std::size_t>(rows) * static_cast<std::size_t>(cols);
  for (std::size_t i = 0; i < n; ++i) {
    float v;
    if (item == 4) {
      std::memcpy(&v, data + i * 4, 4);
      if (swap) v = byteswap_value(v);
    } else {
      double d;
      std::memcpy(&d, data + i * 8, 8);
      if (swap) d = byteswap_value(d);
      v = static_cast<float>(d);
    }
    if (!std::isfinite(v))
      fail(path, "has a non-finite value at row " + std::to_string(i / static_cast<std::size_t>(cols)) +
                     ", column " + std::to_string(i % static_cast<std::size_t>(cols)));
    m.data()[i] = v;
  }
  return m;
}

void save_npy_matrix(const std::string& path, const Eigen::MatrixXf& embeddings) {
  std::string header = "{'descr': '<f4', 'fortran_order': False, 'shape': (" +
                       std::to_string(embeddings.cols()) + ", " + std::to_string(embeddings.rows()) + "), }";
  const std::size_t unpadded = 10 + header.size() + 1;
  header.append((64 - unpadded % 64) % 64, ' ');
  header.push_back('\n');
  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  if (!out) fail(path, "cannot be created");
  out.write("\x93NUMPY\x01\x00", 8);
  const auto len = static_cast<std::uint16_t>(header.size());
  const char len_bytes[2] = {static_cast<char>(len & 0xFF), static_cast<char>(len >> 8)};
  out.write(len_bytes, 2);
  out << header;
  static_assert(std::endian::native == std::endian::little,
                "save_npy_matrix writes '<f4' from native floats");
  out.write(reinterpret_cast<const char*>(embeddings.data()),
            static_cast<std::streamsize>(embeddings.size() * static_cast<Eigen::Index>(sizeof(float))));
  out.flush();
  if (!out) fail(path, "could not be written completely");
}

Word2VecText load_word2vec_text(const std::string& path) {
  const std::string bytes = read_all(path);
  std::istringstream in(bytes);
  std::string line;
  if (!std::getline(in, line)) fail(path, "is empty (expected a \"<count> <dim>\" header line)");
  if (!line.empty() && line.back() == '\r') line.pop_back();
  const auto head = split_spaces(line);
  long long count = -1, dim = -1;
  if (head.size() != 2 ||
      std::from_chars(head[0].data(), head[0].data() + head[0].size(), count).ec != std::errc() ||
      std::from_chars(head[1].data(), head[1].data() + head[1].size(), dim).ec != std::errc() || count < 0 ||
      dim < 1)
    fail(path, "line 1: expected a \"<count> <dim>\" header of two positive integers, got \"" + line + "\"");
  Word2VecText out;
  out.words.reserve(static_cast<std::size_t>(count));
  out.vectors.resize(dim, count);
  std::unordered_map<std::string, long long> seen;
  long long row = 0, line_no = 1;
  while (std::getline(in, line)) {
    ++line_no;
    if (!line.empty() && line.back() == '\r') line.pop_back();
    const auto parts = split_spaces(line);
    if (parts.empty()) continue;
    if (row == count)
      fail(path, "line " + std::to_string(line_no) + ": more than the " + std::to_string(count) +
                     " vectors the header announces");
    if (static_cast<long long>(parts.size()) != dim + 1)
      fail(path, "line " + std::to_string(line_no) + ": expected a word and " + std::to_string(dim) +
                     " values, got " + std::to_string(parts.size() - 1) + " values");
    std::string word(parts[0]);
    if (auto [it, inserted] = seen.emplace(word, line_no); !inserted)
      fail(path, "line " + std::to_string(line_no) + ": word '" + word + "' already appeared on line " +
                     std::to_string(it->second));
    for (long long j = 0; j < dim; ++j) {
      float v;
      if (!parse_float(parts[static_cast<std::size_t>(j + 1)], v))
        fail(path, "line " + std::to_string(line_no) + ": value " + std::to_string(j + 1) + " ('" +
                       std::string(parts[static_cast<std::size_t>(j + 1)]) + "') is not a finite number");
      out.vectors(j, row) = v;
    }
    out.words.push_back(std::move(word));
    ++row;
  }
  if (row != count)
    fail(path, "has " + std::to_string(row) + " vectors but the header announces " + std::to_string(count) +
                   " (truncated?)");
  return out;
}

void save_word2vec_text(const std::string& path, const std::vector<std::string>& words,
                        const Eigen::MatrixXf& vectors) {
  if (static_cast<Eigen::Index>(words.size()) != vectors.cols())
    throw std::invalid_argument("save_word2vec_text('" + path + "'): " + std::to_string(words.size()) +
                                " words but " + std::to_string(vectors.cols()) + " vectors");
  std::ofstream out(path, std::ios::trunc);
  if (!out) fail(path, "cannot be created");
  out << words.size() << ' ' << vectors.rows() << '\n';
  char buf[32];
  for (std::size_t i = 0; i < words.size(); ++i) {
    if (words[i].empty() || words[i].find_first_of(" \t\n\r") != std::string::npos)
      throw std::invalid_argument("save_word2vec_text('" + path + "'): word " + std::to_string(i) + " ('" +
                                  words[i] + "') is empty or holds whitespace");
    out << words[i];
    for (Eigen::Index j = 0; j < vectors.rows(); ++j) {
      const auto [p, ec] = std::to_chars(buf, buf + sizeof(buf), vectors(j, static_cast<Eigen::Index>(i)));
      out << ' ' << std::string_view(buf, static_cast<std::size_t>(p - buf));
    }
    out << '\n';
  }
  out.flush();
  if (!out) fail(path, "could not be written completely");
}

Eigen::MatrixXf align_to_vocab(const Word2VecText& w2v, const Vocabulary& vocab,
                               const EmbeddingLoadOptions& options) {
  const Eigen::Index dim = w2v.vectors.rows();
  Eigen::MatrixXf out = Eigen::MatrixXf::Zero(dim, vocab.size());
  std::vector<char> filled(static_cast<std::size_t>(vocab.size()), 0);
  int unused = 0;
  for (std::size_t i = 0; i < w2v.words.size(); ++i) {
    if (auto id = vocab.find(w2v.words[i])) {
      out.col(*id) = w2v.vectors.col(static_cast<Eigen::Index>(i));
      filled[static_cast<std::size_t>(*id)] = 1;
    } else {
      ++unused;
    }
  }
  if (unused > 0) log::debug("align_to_vocab: ", unused, " word2vec word(s) are not in the vocabulary");
  std::vector<int> missing;
  for (int id = 0; id < vocab.size(); ++id)
    if (!filled[static_cast<std::size_t>(id)]) missing.push_back(id);
  if (missing.empty()) return out;
  switch (options.missing) {
    case MissingTokenPolicy::kError: {
      std::string names;
      for (std::size_t i = 0; i < std::min<std::size_t>(missing.size(), 5); ++i)
        names += (i ? ", '" : "'") + vocab.token(missing[i]) + "'";
      throw std::runtime_error("word2vec vectors: " + std::to_string(missing.size()) + " of " +
                               std::to_string(vocab.size()) + " vocabulary tokens have no vector (" + names +
                               (missing.size() > 5 ? ", ..." : "") +
                               "); choose a zero or random fill to accept this");
    }
    case MissingTokenPolicy::kZero:
      break;
    case MissingTokenPolicy::kRandom: {
      std::mt19937_64 rng(options.seed);
      std::uniform_real_distribution<float> u(-0.5f / static_cast<float>(dim),
                                              0.5f / static_cast<float>(dim));
      for (int id : missing)
        for (Eigen::Index j = 0; j < dim; ++j) out(j, id) = u(rng);
      break;
    }
  }
  return out;
}

Eigen::MatrixXf load_embeddings(const std::string& path, const Vocabulary& vocab,
                                const EmbeddingLoadOptions& options) {
  if (path.size() >= 4 && path.compare(path.size() - 4, 4, ".npy") == 0) {
    Eigen::MatrixXf m = load_npy_matrix(path);
    if (m.cols() != vocab.size())
      fail(path, "has " + std::to_string(m.cols()) + " rows but the vocabulary has " +
                     std::to_string(vocab.size()) + " tokens (row i must be the vector of token id i)");
    return m;
  }
  return align_to_vocab(load_word2vec_text(path), vocab, options);
}

}  // namespace aben::text
