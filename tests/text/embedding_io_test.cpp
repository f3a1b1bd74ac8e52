#include "aben/text/embedding_io.hpp"

#include <gtest/gtest.h>

#include <cstring>
#include <filesystem>
#include <fstream>

namespace aben::text {
namespace {

namespace fs = std::filesystem;

class EmbeddingIo : public testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() / ("aben_embedding_io_test_" + std::to_string(::getpid()));
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }

  std::string write(const std::string& name, const std::string& bytes) {
    const std::string path = (dir_ / name).string();
    std::ofstream(path, std::ios::binary) << bytes;
    return path;
  }
  // A .npy written by hand, the way numpy.save lays it out (version 1.0, header padded to 64).
  static std::string npy(const std::string& dict, const std::string& data, int version = 1) {
    std::string header = dict;
    const std::size_t prefix = version == 1 ? 10 : 12;
    header.append((64 - (prefix + header.size() + 1) % 64) % 64, ' ');
    header.push_back('\n');
    std::string out = "\x93NUMPY";
    out.push_back(static_cast<char>(version));
    out.push_back('\0');
    const std::size_t n = header.size();
    out.push_back(static_cast<char>(n & 0xFF));
    out.push_back(static_cast<char>((n >> 8) & 0xFF));
    if (version != 1) out.append(2, '\0');
    return out + header + data;
  }
  template <typename T>
  static std::string raw(std::initializer_list<T> values) {
    std::string s(values.size() * sizeof(T), '\0');
    std::size_t i = 0;
    for (T v : values) std::memcpy(s.data() + sizeof(T) * i++, &v, sizeof(T));
    return s;
  }
  static void expect_error(const std::function<void()>& f, const std::string& needle) {
    try {
      f();
      FAIL() << "expected an error mentioning '" << needle << "'";
    } catch (const std::exception& e) {
      EXPECT_NE(std::string(e.what()).find(needle), std::string::npos) << e.what();
    }
  }

  fs::path dir_;
  Vocabulary vocab3_{std::vector<std::string>{"[PAD]", "cup", "glass"}};
};

TEST_F(EmbeddingIo, NpyFloat32RowsBecomeColumns) {
  const std::string p = write("e.npy", npy("{'descr': '<f4', 'fortran_order': False, 'shape': (3, 2), }",
                                           raw<float>({0, 1, 10, 11, 20, 21})));
  const Eigen::MatrixXf m = load_embeddings(p, vocab3_);
  ASSERT_EQ(m.rows(), 2);
  ASSERT_EQ(m.cols(), 3);
  EXPECT_EQ(m(0, 1), 10.f);  // token "cup" (id 1), component 0
  EXPECT_EQ(m(1, 2), 21.f);
}

TEST_F(EmbeddingIo, NpyFloat64AndVersion2AndBigEndian) {
  const std::string p8 = write("d.npy", npy("{'descr': '<f8', 'fortran_order': False, 'shape': (3, 1)}",
                                            raw<double>({0.5, -1.25, 3}), 2));
  EXPECT_EQ(load_npy_matrix(p8), (Eigen::MatrixXf(1, 3) << 0.5f, -1.25f, 3.f).finished());
  std::string be = raw<float>({1.5f});
  std::reverse(be.begin(), be.end());
  const std::string pb =
      write("b.npy", npy("{\"descr\": \">f4\", \"fortran_order\": False, \"shape\": (1, 1)}", be));
  EXPECT_EQ(load_npy_matrix(pb)(0, 0), 1.5f);
}

TEST_F(EmbeddingIo, NpySaveLoadRoundTrip) {
  const Eigen::MatrixXf m = Eigen::MatrixXf::Random(4, 3);
  const std::string p = (dir_ / "rt.npy").string();
  save_npy_matrix(p, m);
  EXPECT_EQ(load_embeddings(p, vocab3_), m);
}

TEST_F(EmbeddingIo, NpyCorruptionsGiveClearErrors) {
  const std::string ok_dict = "{'descr': '<f4', 'fortran_order': False, 'shape': (3, 2), }";
  const std::string data = raw<float>({0, 1, 2, 3, 4, 5});
  // Headers of a layout or type it does not read: the file, its header, the error it gives.
  const struct {
    const char *file, *dict, *error;
  } bad_headers[] = {
      {"f.npy", "{'descr': '<f4', 'fortran_order': True, 'shape': (3, 2), }", "Fortran order"},
      {"i.npy", "{'descr': '<i4', 'fortran_order': False, 'shape': (3, 2), }", "dtype '<i4'"},
      {"h.npy", "{'descr': '<f2', 'fortran_order': False, 'shape': (3, 2), }", "dtype '<f2'"},
      {"r.npy", "{'descr': '<f4', 'fortran_order': False, 'shape': (6,), }", "1-D"},
  };
  for (const auto& bad : bad_headers)
    expect_error([&] { load_npy_matrix(write(bad.file, npy(bad.dict, data))); }, bad.error);
  expect_error([&] { load_npy_matrix(write("t.npy", npy(ok_dict, data.substr(0, 20)))); }, "truncated");
  expect_error([&] { load_npy_matrix(write("x.npy", npy(ok_dict, data + "xyzw"))); }, "4 bytes after");
  expect_error([&] { load_npy_matrix(write("m.npy", "PK\x03\x04 not numpy")); }, "bad magic");
  expect_error([&] { load_npy_matrix(write("s.npy", npy("{'descr': '<f4', 'shape': (3, 2), }", data))); },
               "lacks one of");
  expect_error([&] { load_npy_matrix(write("g.npy", npy("{'descr': '<f4' 'fortran_order': False}", data))); },
               "malformed");
  const std::string nan = raw<float>({0, 1, 2, std::numeric_limits<float>::quiet_NaN(), 4, 5});
  expect_error([&] { load_npy_matrix(write("n.npy", npy(ok_dict, nan))); }, "row 1, column 1");
  expect_error([&] { load_npy_matrix((dir_ / "absent.npy").string()); }, "cannot be opened");
  // Row count must match the vocabulary; the message names both and the file.
  const std::string p =
      write("v.npy", npy("{'descr': '<f4', 'fortran_order': False, 'shape': (2, 3), }", data));
  expect_error([&] { load_embeddings(p, vocab3_); }, "has 2 rows but the vocabulary has 3 tokens");
  expect_error([&] { load_embeddings(p, vocab3_); }, "v.npy");
}

TEST_F(EmbeddingIo, Word2VecTextAlignedByWord) {
  const std::string p = write("w.txt", "3 2\nglass 1 2\ncup -0.5 1e-3\nteapot 9 9\n");
  const Word2VecText w = load_word2vec_text(p);
  EXPECT_EQ(w.words, (std::vector<std::string>{"glass", "cup", "teapot"}));
  EXPECT_EQ(w.vectors(1, 1), 1e-3f);
  EmbeddingLoadOptions zero;
  zero.missing = MissingTokenPolicy::kZero;
  const Eigen::MatrixXf m = load_embeddings(p, vocab3_, zero);
  ASSERT_EQ(m.cols(), 3);
  EXPECT_EQ(m.col(0), Eigen::Vector2f::Zero());  // [PAD] has no vector
  EXPECT_EQ(m.col(1), Eigen::Vector2f(-0.5f, 1e-3f));
  EXPECT_EQ(m.col(2), Eigen::Vector2f(1, 2));
  EmbeddingLoadOptions rnd;
  rnd.missing = MissingTokenPolicy::kRandom;
  const Eigen::MatrixXf r = load_embeddings(p, vocab3_, rnd);
  EXPECT_GT(r.col(0).cwiseAbs().maxCoeff(), 0.f);
  EXPECT_LE(r.col(0).cwiseAbs().maxCoeff(), 0.25f);
  EXPECT_EQ(r, load_embeddings(p, vocab3_, rnd));  // seeded
  expect_error([&] { load_embeddings(p, vocab3_); }, "1 of 3 vocabulary tokens have no vector ('[PAD]')");
}

TEST_F(EmbeddingIo, Word2VecSaveLoadRoundTrip) {
  const Eigen::MatrixXf m = Eigen::MatrixXf::Random(5, 3);
  const std::string p = (dir_ / "rt.txt").string();
  save_word2vec_text(p, vocab3_.tokens(), m);
  EXPECT_EQ(load_embeddings(p, vocab3_), m);  // shortest round-trip float formatting
}

TEST_F(EmbeddingIo, Word2VecCorruptionsGiveClearErrors) {
  expect_error([&] { load_word2vec_text(write("e.txt", "")); }, "is empty");
  expect_error([&] { load_word2vec_text(write("h.txt", "two 2\n")); }, "line 1");
  expect_error([&] { load_word2vec_text(write("c.txt", "2 3\ncup 1 2 3\nglass 1 2\n")); },
               "line 3: expected a word and 3 values, got 2");
  expect_error([&] { load_word2vec_text(write("v.txt", "1 2\ncup 1 x\n")); }, "value 2 ('x')");
  expect_error([&] { load_word2vec_text(write("n.txt", "1 2\ncup 1 nan\n")); }, "not a finite number");
  expect_error([&] { load_word2vec_text(write("d.txt", "2 1\ncup 1\ncup 2\n")); },
               "already appeared on line 2");
  expect_error([&] { load_word2vec_text(write("t.txt", "3 1\ncup 1\nglass 2\n")); },
               "has 2 vectors but the header announces 3");
  expect_error([&] { load_word2vec_text(write("l.txt", "1 1\ncup 1\nglass 2\n")); },
               "more than the 1 vectors");
}

}  // namespace
}  // namespace aben::text
