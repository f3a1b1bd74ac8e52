#include "aben/nn/checkpoint.hpp"

#include <gtest/gtest.h>
#include <unistd.h>

#include <cstring>
#include <filesystem>
#include <fstream>

#include "aben/nn/batchnorm.hpp"
#include "aben/nn/linear.hpp"
#include "aben/nn/lstm.hpp"
#include "aben/util/hash.hpp"

namespace aben::nn {
namespace {

namespace fs = std::filesystem;

struct Model {
  ParamStore<float> store;
  Linear<float> fc;
  BatchNorm<float> bn;
  Lstm<float> lstm;
  explicit Model(std::uint64_t seed)
      : store(seed), fc(store, "fc", 5, 3), bn(store, "bn", 3), lstm(store, "lstm", 3, 4, 2) {}
};

class CheckpointTest : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() / ("aben_nn_ckpt_" + std::to_string(::getpid()) + "_" +
                                        ::testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }
  std::string path(const std::string& name) const { return (dir_ / name).string(); }

  std::vector<char> read_bytes(const std::string& p) const {
    std::ifstream in(p, std::ios::binary);
    return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
  }
  void write_bytes(const std::string& p, const std::vector<char>& b) const {
    std::ofstream out(p, std::ios::binary | std::ios::trunc);
    out.write(b.data(), static_cast<std::streamsize>(b.size()));
  }
  // Writes a small valid checkpoint and returns its bytes.
  std::vector<char> small_file(const std::string& p) const {
    Checkpoint ck;
    ck.config = R"({"hidden": 4})";
    ck.vocab = {"[PAD]", "bring", "##s"};
    ck.tensors.push_back({"w", 2, 3, true, {1, 2, 3, 4, 5, 6}, {}, {}});
    write_checkpoint(p, ck);
    return read_bytes(p);
  }
  std::string error_of(const std::string& p) const {
    try {
      read_checkpoint(p);
    } catch (const CheckpointError& e) {
      return e.what();
    }
    return "<no error>";
  }
  static void refresh_checksum(std::vector<char>& b) {
    const std::uint64_t h = util::fnv1a64(b.data() + 32, b.size() - 32);
    std::memcpy(b.data() + 24, &h, 8);
  }

  fs::path dir_;
};

TEST_F(CheckpointTest, ConfigAloneIsReadWithoutTheTensorsButWithTheHeaderChecks) {
  const std::string p = path("config.ckpt");
  std::vector<char> bytes = small_file(p);
  EXPECT_TRUE(has_checkpoint_magic(p));
  EXPECT_EQ(read_checkpoint_config(p), R"({"hidden": 4})");
  bytes.back() ^= 0x10;  // a tensor byte: the checksum is not read here
  write_bytes(p, bytes);
  EXPECT_EQ(read_checkpoint_config(p, "feature cache"), R"({"hidden": 4})");
  EXPECT_THROW(read_checkpoint(p), CheckpointError);
  bytes.pop_back();  // a truncated file is still refused
  write_bytes(p, bytes);
  try {
    read_checkpoint_config(p, "feature cache");
    ADD_FAILURE() << "a truncated file was accepted";
  } catch (const CheckpointError& e) {
    EXPECT_EQ(std::string(e.what()).rfind("feature cache '" + p + "': file is truncated", 0), 0u) << e.what();
  }
  write_bytes(p, {'n', 'o', 't', ' ', 'o', 'n', 'e', '!', 'x'});
  EXPECT_FALSE(has_checkpoint_magic(p));
  EXPECT_THROW(read_checkpoint_config(p), CheckpointError);
}

TEST_F(CheckpointTest, RoundTripIsBitExactWithOptimiserState) {
  Model a(1);
  Adam<float> adam_a(a.store, {.lr = 1e-2});
  for (int i = 0; i < 3; ++i) {  // make the moments non-trivial
    for (const auto& e : a.store.entries()) {
      if (!e.trainable) continue;
      auto g = a.store.find(e.name).grad();
      for (Index k = 0; k < g.size(); ++k) g.data()[k] = std::sin(static_cast<float>(k + i + e.offset));
    }
    adam_a.step();
  }
  a.bn.running_mean().value().setConstant(0.125f);
  const std::vector<std::string> vocab = {"[PAD]", "", "gläs", "##es", "teddy bear"};
  const std::string p = path("model.ckpt");
  write_checkpoint(p, checkpoint_from_store(a.store, R"({"layers": 3, "name": "aben"})", vocab, &adam_a));
  EXPECT_FALSE(fs::exists(p + ".tmp." + std::to_string(::getpid())));

  Model b(999);  // different initial values
  Adam<float> adam_b(b.store);
  const Checkpoint ck = read_checkpoint(p);
  EXPECT_EQ(ck.config, R"({"layers": 3, "name": "aben"})");
  EXPECT_EQ(ck.vocab, vocab);
  load_store_from_checkpoint(ck, b.store, &adam_b);
  EXPECT_EQ(adam_b.steps(), 3);
  ASSERT_EQ(a.store.size(), b.store.size());
  const auto n = static_cast<std::size_t>(a.store.size());
  EXPECT_EQ(std::memcmp(a.store.values(), b.store.values(), n * sizeof(float)), 0);
  EXPECT_EQ(std::memcmp(a.store.adam_m(), b.store.adam_m(), n * sizeof(float)), 0);
  EXPECT_EQ(std::memcmp(a.store.adam_v(), b.store.adam_v(), n * sizeof(float)), 0);
  EXPECT_EQ(b.bn.running_mean().value()(2, 0), 0.125f);
  // Writing again gives the same bytes.
  const std::string p2 = path("again.ckpt");
  write_checkpoint(p2, checkpoint_from_store(b.store, ck.config, ck.vocab, &adam_b));
  EXPECT_EQ(read_bytes(p), read_bytes(p2));
}

TEST_F(CheckpointTest, WithoutOptimiserStateLoadsWeightsOnly) {
  Model a(1), b(2);
  const std::string p = path("weights.ckpt");
  write_checkpoint(p, checkpoint_from_store(a.store, "{}", {}));
  const Checkpoint ck = read_checkpoint(p);
  EXPECT_FALSE(ck.has_optimizer);
  load_store_from_checkpoint(ck, b.store);
  EXPECT_EQ(Mat<float>(a.fc.weight().value()), Mat<float>(b.fc.weight().value()));
  Adam<float> adam(b.store);
  try {
    load_store_from_checkpoint(ck, b.store, &adam);
    FAIL();
  } catch (const CheckpointError& e) {
    EXPECT_NE(std::string(e.what()).find("optimiser"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find(p), std::string::npos) << e.what();
  }
}

TEST_F(CheckpointTest, LoadingIntoAnotherModelNamesTheTensor) {
  Model a(1);
  const std::string p = path("a.ckpt");
  write_checkpoint(p, checkpoint_from_store(a.store, "{}", {}));
  ParamStore<float> other(1);
  Linear<float> fc(other, "fc", 5, 7);  // other shape
  try {
    load_store_from_checkpoint(read_checkpoint(p), other, static_cast<Adam<float>*>(nullptr), true);
    FAIL();
  } catch (const CheckpointError& e) {
    EXPECT_NE(std::string(e.what()).find("'fc.weight' has shape (3, 5)"), std::string::npos) << e.what();
  }
  ParamStore<float> missing(1);
  Linear<float> head(missing, "head", 2, 2);
  EXPECT_THROW(load_store_from_checkpoint(read_checkpoint(p), missing), CheckpointError);
  ParamStore<float> subset(1);
  Linear<float> fc_only(subset, "fc", 5, 3);
  EXPECT_THROW(load_store_from_checkpoint(read_checkpoint(p), subset), CheckpointError);  // extra tensors
  EXPECT_NO_THROW(
      load_store_from_checkpoint(read_checkpoint(p), subset, static_cast<Adam<float>*>(nullptr), true));
}

TEST_F(CheckpointTest, TruncatedFilesFailWithAClearMessage) {
  const std::string p = path("t.ckpt");
  const std::vector<char> full = small_file(p);
  for (std::size_t cut : {std::size_t{0}, std::size_t{5}, std::size_t{31}, std::size_t{32}, std::size_t{40},
                          full.size() / 2, full.size() - 1}) {
    const std::string q = path("cut" + std::to_string(cut));
    write_bytes(q, std::vector<char>(full.begin(), full.begin() + static_cast<std::ptrdiff_t>(cut)));
    const std::string err = error_of(q);
    EXPECT_NE(err.find(q), std::string::npos) << err;
    EXPECT_NE(err.find("truncated"), std::string::npos) << "cut at " << cut << ": " << err;
  }
}

TEST_F(CheckpointTest, AFlippedByteFailsTheChecksum) {
  const std::string p = path("f.ckpt");
  std::vector<char> b = small_file(p);
  b[b.size() - 3] ^= 0x10;
  write_bytes(p, b);
  EXPECT_NE(error_of(p).find("checksum mismatch"), std::string::npos) << error_of(p);
}

TEST_F(CheckpointTest, WrongMagicAndWrongVersionAreNamed) {
  const std::string p = path("m.ckpt");
  std::vector<char> b = small_file(p);
  std::vector<char> m = b;
  m[0] = 'X';
  write_bytes(p, m);
  EXPECT_NE(error_of(p).find("not an aben checkpoint"), std::string::npos) << error_of(p);
  std::vector<char> v = b;
  const std::uint32_t version = 2;
  std::memcpy(v.data() + 8, &version, 4);
  write_bytes(p, v);
  EXPECT_NE(error_of(p).find("unsupported format version 2"), std::string::npos) << error_of(p);
  std::vector<char> t = b;
  t.push_back('x');
  write_bytes(p, t);
  EXPECT_NE(error_of(p).find("trailing"), std::string::npos) << error_of(p);
}

TEST_F(CheckpointTest, AbsurdLengthsWithAValidChecksumFailWithoutAllocating) {
  const std::string p = path("a.ckpt");
  const std::vector<char> b = small_file(p);
  // Payload: u64 config length at 0.
  std::vector<char> c = b;
  const std::uint64_t huge = 1ULL << 60;
  std::memcpy(c.data() + 32, &huge, 8);
  refresh_checksum(c);
  write_bytes(p, c);
  EXPECT_NE(error_of(p).find("configuration needs"), std::string::npos) << error_of(p);
  // Vocabulary count right after the 13-byte config.
  std::vector<char> v = b;
  std::memcpy(v.data() + 32 + 8 + 13, &huge, 8);
  refresh_checksum(v);
  write_bytes(p, v);
  EXPECT_NE(error_of(p).find("vocabulary claims"), std::string::npos) << error_of(p);
  // Tensor rows: config (8+13), vocab (8 + 8+5 + 8+5 + 8+3), count 8, name 8+1, flag 1.
  std::vector<char> t = b;
  const std::size_t rows_at = 32 + 21 + 45 + 8 + 9 + 1;
  std::uint64_t rows_now = 0;
  std::memcpy(&rows_now, t.data() + rows_at, 8);
  ASSERT_EQ(rows_now, 2u) << "layout of the test file changed";
  std::memcpy(t.data() + rows_at, &huge, 8);
  refresh_checksum(t);
  write_bytes(p, t);
  EXPECT_NE(error_of(p).find("tensor 'w' claims shape"), std::string::npos) << error_of(p);
}

// Found by fuzz_checkpoint: reading an empty tensor passed a null pointer to memcpy (undefined
// behaviour even for 0 bytes; UBSan's nonnull-attribute check fails this test without the fix).
TEST_F(CheckpointTest, EmptyTensorsRoundTrip) {
  Checkpoint ck;
  ck.has_optimizer = true;
  ck.tensors.push_back(CheckpointTensor{"empty", 0, 0, true, {}, {}, {}});
  ck.tensors.push_back(CheckpointTensor{"no_columns", 3, 0, false, {}, {}, {}});
  const std::string p = path("empty.ckpt");
  write_checkpoint(p, ck);
  const Checkpoint back = read_checkpoint(p);
  ASSERT_EQ(back.tensors.size(), 2u);
  EXPECT_EQ(back.tensors[0].name, "empty");
  EXPECT_TRUE(back.tensors[0].value.empty());
  EXPECT_TRUE(back.tensors[0].adam_m.empty());
  EXPECT_EQ(back.tensors[1].rows, 3);
  EXPECT_EQ(back.tensors[1].cols, 0);
}

TEST_F(CheckpointTest, MissingFileNamesThePath) {
  const std::string p = path("nope.ckpt");
  const std::string err = error_of(p);
  EXPECT_NE(err.find(p), std::string::npos) << err;
  EXPECT_NE(err.find("cannot open"), std::string::npos) << err;
  EXPECT_THROW(write_checkpoint(path("no/such/dir/x.ckpt"), Checkpoint{}), CheckpointError);
}

}  // namespace
}  // namespace aben::nn
