#pragma once
// The samples of one split of an aben data set (docs/dataset.md) as the peer sends them: read
// with nlohmann-json and OpenCV only, as a ROS 2 user without aben's libraries would.
#include <cstddef>
#include <string>
#include <vector>

#include "aben_msgs/msg/FetchQuery_.h"

namespace aben::ros2 {

struct QuerySample {
  std::string sample_id;
  std::string image_path;
  sensor_msgs::msg::dds_::RegionOfInterest_ target;
  sensor_msgs::msg::dds_::RegionOfInterest_ source;
};

// The first `limit` samples of `split` (0: all) in the file's order; throws std::runtime_error
// naming the file and the sample when a field is missing or a box is not whole pixels.
std::vector<QuerySample> load_query_samples(const std::string& dataset_dir, const std::string& split,
                                            std::size_t limit);

// The sample's image as rgb8 (step = width * 3, little-endian flag 0), boxes as regions of
// interest; the caller sets header and query_id. Throws when the image cannot be read.
aben_msgs::msg::dds_::FetchQuery_ make_fetch_query(const QuerySample& sample);

}  // namespace aben::ros2
