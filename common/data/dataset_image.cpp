// Dataset::load_image in its own object file: programs that read annotations only (aben-eval's
// --data) then link no image codecs, whose ~120 shared libraries cost ~0.15 s at every start.
#include <opencv2/imgcodecs.hpp>

#include "aben/data/dataset.hpp"

namespace aben::data {

cv::Mat Dataset::load_image(const ImageEntry& image) const {
  cv::Mat m = cv::imread(image.path.string(), cv::IMREAD_COLOR);
  if (m.empty()) throw DatasetError(image.path.string() + ": cannot read the image of " + image.id);
  if (m.cols != image.width || m.rows != image.height)
    throw DatasetError(image.path.string() + ": image is " + std::to_string(m.cols) + "x" +
                       std::to_string(m.rows) + ", annotations say " + std::to_string(image.width) + "x" +
                       std::to_string(image.height));
  return m;
}

}  // namespace aben::data
