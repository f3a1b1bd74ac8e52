#include "aben/model/relation_features.hpp"

#include <cmath>
#include <stdexcept>
#include <string>

namespace aben::model {

namespace {
void put(RelationFeatures& out, int at, float x, float y, float w, float h, float W, float H) {
  out[static_cast<std::size_t>(at + 0)] = x / W;
  out[static_cast<std::size_t>(at + 1)] = y / H;
  out[static_cast<std::size_t>(at + 2)] = w / W;
  out[static_cast<std::size_t>(at + 3)] = h / H;
  out[static_cast<std::size_t>(at + 4)] = (w * h) / (W * H);
}
}  // namespace

RelationFeatures relation_features(const Box& t, const Box& s, int image_width, int image_height) {
  if (!(s.w > 0) || !(s.h > 0))
    throw std::invalid_argument("relation_features: source box has a non-positive size (" +
                                std::to_string(s.w) + " x " + std::to_string(s.h) + ")");
  if (image_width <= 0 || image_height <= 0)
    throw std::invalid_argument("relation_features: image has a non-positive size");
  const auto W = static_cast<float>(image_width), H = static_cast<float>(image_height);
  RelationFeatures r{};
  put(r, 0, t.x - s.x, t.y - s.y, t.w, t.h, s.w, s.h);
  put(r, 5, t.x, t.y, t.w, t.h, W, H);
  put(r, 10, s.x, s.y, s.w, s.h, W, H);
  return r;
}

RelationStats compute_relation_stats(const std::vector<RelationFeatures>& features) {
  if (features.empty())
    throw std::invalid_argument("compute_relation_stats: no features (empty training split?)");
  RelationStats st;
  const double n = static_cast<double>(features.size());
  for (int d = 0; d < kRelationDim; ++d) {
    const auto i = static_cast<std::size_t>(d);
    double sum = 0;
    for (const auto& f : features) sum += f[i];
    const double mean = sum / n;
    double var = 0;
    for (const auto& f : features) var += (f[i] - mean) * (f[i] - mean);
    const double sd = std::sqrt(var / n);
    st.mean[i] = static_cast<float>(mean);
    st.std[i] = sd < 1e-8 ? 1.0f : static_cast<float>(sd);
  }
  return st;
}

RelationFeatures standardise(const RelationFeatures& x, const RelationStats& st) {
  RelationFeatures out{};
  for (std::size_t i = 0; i < out.size(); ++i) out[i] = (x[i] - st.mean[i]) / st.std[i];
  return out;
}

}  // namespace aben::model
