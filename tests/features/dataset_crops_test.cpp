// Pre-training crops from a simulated data set: labels of objects and furniture, furniture
// labelled by its number of levels where a kind's pieces differ in it.
#include "aben/features/dataset_crops.hpp"

#include <gtest/gtest.h>
#include <unistd.h>

#include <algorithm>
#include <filesystem>
#include <set>

#include "aben/data/simulated_dataset.hpp"

namespace aben::features {
namespace {

using namespace aben::vision;  // the backbones the cache is built with

namespace fs = std::filesystem;

TEST(DatasetCrops, FurnitureLabelsNameTheLevelsWhereAKindsPiecesDiffer) {
  const fs::path dir = fs::temp_directory_path() / ("aben_crops_" + std::to_string(::getpid()));
  fs::remove_all(dir);
  data::SimulationConfig sc;
  sc.seed = 5;
  sc.images = 40;
  sc.threads = 1;
  data::simulate_dataset(sc, dir);
  const data::Dataset ds = data::load_dataset(dir);
  const CropLabels labels = crop_labels(ds);
  ASSERT_EQ(labels.furniture.size(), labels.kinds.size() - static_cast<std::size_t>(labels.object_kinds));
  std::set<int> shelf_levels;
  for (const auto& [kind, levels] : labels.furniture)
    if (kind == "shelf") shelf_levels.insert(levels);
  EXPECT_EQ(shelf_levels, (std::set<int>{3, 4})) << "simulated shelves have 3 or 4 levels";
  EXPECT_NE(std::find(labels.kinds.begin(), labels.kinds.end(), "shelf (4 levels)"), labels.kinds.end());
  EXPECT_NE(std::find(labels.kinds.begin(), labels.kinds.end(), "table"), labels.kinds.end())
      << "one level: plain";

  const CropSet set = dataset_crops(ds, {data::Split::kTrain, data::Split::kVal, data::Split::kTest}, labels);
  ASSERT_NO_THROW(
      set.validate(static_cast<int>(labels.kinds.size()), static_cast<int>(labels.colours.size())));
  std::size_t furniture = 0, image = 0;
  std::size_t seen_in_image = 0;
  for (const auto& im : ds.images()) {
    for (const auto& f : im.furniture) {
      // Furniture crops follow the objects of their image.
      while (set.examples[seen_in_image].image != static_cast<int>(image) ||
             set.examples[seen_in_image].kind < labels.object_kinds)
        ++seen_in_image;
      const CropExample& e = set.examples[seen_in_image++];
      const auto& [kind, levels] = labels.furniture[static_cast<std::size_t>(e.kind - labels.object_kinds)];
      EXPECT_EQ(kind, f.kind);
      int true_levels = 0;
      for (const auto& p : im.scene->furniture)
        if (p.id == f.id) true_levels = p.levels;
      if (levels != 0) {
        EXPECT_EQ(levels, true_levels) << im.id << " furniture " << f.id;
      }
      ++furniture;
    }
    ++image;
  }
  EXPECT_GT(furniture, 40u);
  EXPECT_EQ(labels.furniture_index("spaceship", 1), -1);
  fs::remove_all(dir);
}

}  // namespace
}  // namespace aben::features
