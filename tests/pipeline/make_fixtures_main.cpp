// aben-test-fixtures: writes the tiny fixtures of the pipeline tests into a folder, for the
// launch-script tests and for trying the pipeline by hand without a trained model:
//   DIR/data/ (a small simulated data set), DIR/backbone.ckpt (random tiny native backbone),
//   DIR/model.ckpt (random tiny-preset ABEN for that backbone).
#include <CLI/CLI.hpp>
#include <iostream>

#include "../components/fixtures.hpp"

int main(int argc, char** argv) {
  std::filesystem::path dir;
  int images = 8;
  CLI::App app{"aben-test-fixtures: tiny data set, backbone and model for pipeline tests"};
  app.add_option("--out", dir, "Output folder")->required();
  app.add_option("--images", images, "Images of the data set")->capture_default_str();
  CLI11_PARSE(app, argc, argv);
  try {
    std::filesystem::create_directories(dir);
    if (!std::filesystem::exists(dir / "data" / "annotations.json"))
      aben::testing::make_dataset(dir / "data", images);
    const auto ds = aben::data::load_dataset(dir / "data");
    aben::testing::make_tiny_backbone(dir / "backbone.ckpt", ds);
    aben::testing::make_tiny_model(dir / "model.ckpt", dir / "backbone.ckpt", ds);
    std::cout << dir.string() << "\n";
    return 0;
  } catch (const std::exception& e) {
    std::cerr << "aben-test-fixtures: error: " << e.what() << "\n";
    return 1;
  }
}
