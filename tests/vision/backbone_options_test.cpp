#include "aben/vision/backbone_options.hpp"

#include <gtest/gtest.h>

#include <CLI/CLI.hpp>
#include <string>
#include <vector>

namespace aben::vision {
namespace {

// Parses `args` (without the program name) into a spec whose default path is "default.ckpt".
BackboneSpec parse(std::vector<std::string> args, const BackboneOptionNames& names = {}) {
  CLI::App app{"test"};
  BackboneSpec spec;
  spec.path = "default.ckpt";
  add_backbone_options(app, spec, names);
  std::vector<const char*> argv{"test"};
  for (const auto& a : args) argv.push_back(a.c_str());
  app.parse(static_cast<int>(argv.size()), argv.data());
  return spec;
}

TEST(BackboneOptions, DefaultsAreTheNativeBackboneAt224) {
  const BackboneSpec s = parse({});
  EXPECT_EQ(s.path, "default.ckpt");
  EXPECT_TRUE(s.layer.empty());
  EXPECT_TRUE(s.config.empty());
  EXPECT_EQ(s.size, 224);
  EXPECT_FALSE(s.bgr);
}

TEST(BackboneOptions, EveryOptionReachesTheSpec) {
  const BackboneSpec s =
      parse({"--backbone", "resnet50.onnx", "--backbone-layer", "onnx_node!/layer4/layer4.0/relu_1/Relu",
             "--backbone-size", "256", "--backbone-bgr"});
  EXPECT_EQ(s.path, "resnet50.onnx");
  EXPECT_EQ(s.layer, "onnx_node!/layer4/layer4.0/relu_1/Relu");
  EXPECT_EQ(s.size, 256);
  EXPECT_TRUE(s.bgr);
}

TEST(BackboneOptions, AliasesAreAcceptedOnlyWhenAsked) {
  BackboneOptionNames names;
  names.alias_prefixes = {"dnn"};
  const BackboneSpec s = parse({"--dnn-layer", "conv5", "--dnn-size", "128", "--dnn-bgr"}, names);
  EXPECT_EQ(s.layer, "conv5");
  EXPECT_EQ(s.size, 128);
  EXPECT_TRUE(s.bgr);
  EXPECT_THROW(parse({"--dnn-layer", "conv5"}), CLI::ParseError);
}

TEST(BackboneOptions, RejectsANonPositiveSizeAndAMissingConfig) {
  EXPECT_THROW(parse({"--backbone-size", "0"}), CLI::ParseError);
  EXPECT_THROW(parse({"--backbone-size", "-3"}), CLI::ParseError);
  EXPECT_THROW(parse({"--backbone-config", "/nonexistent/net.prototxt"}), CLI::ParseError);
}

}  // namespace
}  // namespace aben::vision
