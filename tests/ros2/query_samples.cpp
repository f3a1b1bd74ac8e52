#include "query_samples.hpp"

#include <cmath>
#include <fstream>
#include <map>
#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <stdexcept>

namespace aben::ros2 {
namespace {

using nlohmann::json;

// A box [x, y, w, h] of whole, non-negative pixels (the data set stores them as floats).
sensor_msgs::msg::dds_::RegionOfInterest_ region_of(const json& box, const std::string& where) {
  if (!box.is_array() || box.size() != 4) throw std::runtime_error(where + ": not a box [x, y, w, h]");
  uint32_t v[4];
  for (std::size_t i = 0; i < 4; ++i) {
    const double x = box.at(i).get<double>();
    if (x < 0 || x != std::floor(x) || x > 1e9)
      throw std::runtime_error(where + ": " + box.dump() + " is not whole pixels");
    v[i] = static_cast<uint32_t>(x);
  }
  sensor_msgs::msg::dds_::RegionOfInterest_ roi;
  roi.x_offset_(v[0]);
  roi.y_offset_(v[1]);
  roi.width_(v[2]);
  roi.height_(v[3]);
  roi.do_rectify_(false);
  return roi;
}

}  // namespace

std::vector<QuerySample> load_query_samples(const std::string& dataset_dir, const std::string& split,
                                            std::size_t limit) {
  const std::string path = dataset_dir + "/annotations.json";
  std::ifstream in(path);
  if (!in) throw std::runtime_error(path + ": cannot open");
  json annotations;
  try {
    annotations = json::parse(in);
    std::map<std::string, std::string> image_files;
    for (const json& image : annotations.at("images")) {
      image_files[image.at("id").get<std::string>()] = image.at("file").get<std::string>();
    }
    std::vector<QuerySample> samples;
    for (const json& s : annotations.at("samples")) {
      if (s.at("split").get<std::string>() != split) continue;
      if (limit != 0 && samples.size() == limit) break;
      QuerySample sample;
      sample.sample_id = s.at("id").get<std::string>();
      const std::string where = path + ": sample " + sample.sample_id;
      const auto file = image_files.find(s.at("image").get<std::string>());
      if (file == image_files.end())
        throw std::runtime_error(where + ": unknown image " + s.at("image").dump());
      sample.image_path = dataset_dir + "/" + file->second;
      sample.target = region_of(s.at("target_box"), where + ": target_box");
      sample.source = region_of(s.at("source_box"), where + ": source_box");
      samples.push_back(std::move(sample));
    }
    return samples;
  } catch (const json::exception& e) {
    throw std::runtime_error(path + ": " + e.what());
  }
}

aben_msgs::msg::dds_::FetchQuery_ make_fetch_query(const QuerySample& sample) {
  const cv::Mat bgr = cv::imread(sample.image_path, cv::IMREAD_COLOR);
  if (bgr.empty()) throw std::runtime_error(sample.image_path + ": cannot read the image");
  cv::Mat rgb;
  cv::cvtColor(bgr, rgb, cv::COLOR_BGR2RGB);  // continuous: rows without padding
  sensor_msgs::msg::dds_::Image_ image;
  image.height_(static_cast<uint32_t>(rgb.rows));
  image.width_(static_cast<uint32_t>(rgb.cols));
  image.encoding_("rgb8");
  image.is_bigendian_(0);
  image.step_(static_cast<uint32_t>(rgb.cols * 3));
  image.data_(std::vector<uint8_t>(rgb.data, rgb.data + rgb.total() * rgb.elemSize()));
  aben_msgs::msg::dds_::FetchQuery_ query;
  query.image_(std::move(image));
  query.target_(sample.target);
  query.source_(sample.source);
  return query;
}

}  // namespace aben::ros2
