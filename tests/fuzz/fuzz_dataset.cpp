// A data set's annotations.json (common/data load_dataset) on arbitrary bytes. The folder also
// holds one file, img.png, so annotations that name it get past the image check into the scene,
// object and sample records. Every rejection must be a DatasetError; an accepted data set must
// answer its accessors (relation features of every sample) without throwing.
#include <string>

#include "aben/data/dataset.hpp"
#include "fuzz_support.hpp"

using namespace aben;

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  static const bool image_written =
      (fuzz::write_scratch("img.png", "not decoded: only its existence is checked"), true);
  (void)image_written;
  fuzz::write_scratch(data::kAnnotationFile, fuzz::as_text(data, size));
  try {
    const data::Dataset ds = data::load_dataset(fuzz::scratch_dir());
    for (const data::Sample& s : ds.samples()) {
      fuzz::require(s.image_index < ds.images().size(), "a sample's image index is out of range");
      fuzz::require(!s.references.empty(), "a sample without references was accepted");
      (void)ds.standardised_relation_features(s);
    }
    (void)ds.num_pairs();
    // The writer's statistics need training samples (std::invalid_argument without any).
    if (!ds.samples(data::Split::kTrain).empty()) (void)data::training_relation_stats(ds);
  } catch (const data::DatasetError&) {
  }
  return 0;
}
