#pragma once
// The aben data set: PNG images plus one annotation file, annotations.json (format in
// docs/dataset.md). load_dataset() validates everything and throws
// aben::data::DatasetError naming the file, the sample or image and the field on bad input.
//
// A Sample is one target in one image with its 1-3 reference sentences; an image-sentence
// pair is one (sample, reference). The paper counts pairs (2,865 = 2,295 + 264 + 306).
#include <filesystem>
#include <opencv2/core.hpp>
#include <optional>
#include <stdexcept>
#include <string>
#include <string_view>
#include <vector>

#include "aben/model/relation_features.hpp"
#include "aben/sim/scene_graph.hpp"
#include "aben/util/box.hpp"

namespace aben::data {

// x_rel (Eq. 2) is the model's input (common/model); the data set computes it for its samples.
using model::kRelationDim;
using model::RelationFeatures;
using model::RelationStats;

class DatasetError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

enum class Split { kTrain = 0, kVal = 1, kTest = 2 };
inline constexpr Split kAllSplits[] = {Split::kTrain, Split::kVal, Split::kTest};
// "train", "val", "test".
const char* split_name(Split s);
// Accepts "train", "val", "validation", "test"; throws std::invalid_argument otherwise.
Split parse_split(std::string_view name);

// An object (or a piece of furniture) of an image with its class labels: the crops for
// backbone pre-training. kind_id / colour_id index Dataset::object_kinds() / colours().
struct LabeledBox {
  int id = -1;  // object / furniture id in the scene graph (-1 if none)
  Box box;
  std::string kind;
  std::string colour;  // object colour, or furniture finish
  int kind_id = -1;
  int colour_id = -1;
};

struct ImageEntry {
  std::string id;              // "img0000"
  std::filesystem::path path;  // absolute path of the PNG
  int width = 0, height = 0;
  Split split = Split::kTrain;
  std::vector<LabeledBox> objects;       // every object (kind_id over object_kinds())
  std::vector<LabeledBox> furniture;     // every piece (kind_id over furniture_kinds())
  std::optional<sim::SceneGraph> scene;  // present for simulated data
};

struct Sample {
  std::string id;               // "img0000_t0"
  std::size_t image_index = 0;  // into Dataset::images()
  Split split = Split::kTrain;
  int target_id = -1;  // object id in the scene graph (-1 without a scene)
  int source_id = -1;  // furniture id in the scene graph
  Box target_box;
  Box source_box;
  std::string target_kind, target_colour;  // labels of the target object
  int target_kind_id = -1, target_colour_id = -1;
  std::string source_kind, source_finish;  // labels of the source furniture
  int source_kind_id = -1;
  std::vector<std::string> references;  // 1..n lowercase sentences, none empty
};

class Dataset {
 public:
  const std::filesystem::path& root() const { return root_; }
  const std::vector<ImageEntry>& images() const { return images_; }
  const std::vector<Sample>& samples() const { return samples_; }
  std::vector<const Sample*> samples(Split split) const;
  const ImageEntry& image_of(const Sample& s) const { return images_.at(s.image_index); }
  std::size_t num_pairs() const;
  std::size_t num_pairs(Split split) const;

  // The image as CV_8UC3 in BGR order (cv::imread). Throws DatasetError naming the file if
  // it cannot be read or its size differs from the annotation.
  cv::Mat load_image(const ImageEntry& image) const;
  cv::Mat load_image(const Sample& s) const { return load_image(image_of(s)); }

  // Label sets of the data set; ids are indices into these lists.
  const std::vector<std::string>& object_kinds() const { return object_kinds_; }
  const std::vector<std::string>& colours() const { return colours_; }
  const std::vector<std::string>& furniture_kinds() const { return furniture_kinds_; }

  // x_rel of a sample (Eq. 2), raw and standardised with the stored training statistics.
  RelationFeatures relation_features(const Sample& s) const;
  RelationFeatures standardised_relation_features(const Sample& s) const;
  // Statistics stored with the data set (computed on the training split only).
  const RelationStats& relation_stats() const { return relation_stats_; }

 private:
  friend Dataset load_dataset(const std::filesystem::path& dir);
  std::filesystem::path root_;
  std::vector<ImageEntry> images_;
  std::vector<Sample> samples_;
  std::vector<std::string> object_kinds_, colours_, furniture_kinds_;
  RelationStats relation_stats_;
};

inline constexpr const char* kAnnotationFile = "annotations.json";

// Reads DIR/annotations.json and checks every image file exists. Throws DatasetError.
Dataset load_dataset(const std::filesystem::path& dir);

// Statistics of x_rel over the training samples of `ds` (what the writer stores).
RelationStats training_relation_stats(const Dataset& ds);

}  // namespace aben::data
