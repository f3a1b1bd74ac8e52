#include "aben/features/feature_cache.hpp"

#include <algorithm>
#include <cctype>
#include <cstdint>
#include <cstring>
#include <exception>
#include <fstream>
#include <limits>
#include <nlohmann/json.hpp>
#include <stdexcept>
#include <thread>
#include <unordered_map>
#include <utility>

#include "aben/nn/checkpoint.hpp"
#include "aben/util/hash.hpp"
#include "aben/util/log.hpp"
#include "aben/util/parallel.hpp"
#include "aben/util/progress.hpp"

namespace aben::features {

using vision::Backbone;
using vision::bgr_to_rgb;
using vision::crop_box;
using vision::Features;
using vision::images_to_tensor;
using vision::InputKind;
using vision::InputSpec;
using vision::pack_image;
using vision::resize_to;

namespace fs = std::filesystem;
using nn::Index;

std::optional<std::size_t> FeatureCache::index_of(const std::string& sample_id) const {
  for (std::size_t i = 0; i < sample_ids.size(); ++i)
    if (sample_ids[i] == sample_id) return i;
  return std::nullopt;
}

std::uint64_t dataset_hash(const data::Dataset& dataset) {
  const fs::path p = dataset.root() / data::kAnnotationFile;
  try {
    return util::fnv1a64_of_file(p);
  } catch (const std::runtime_error& e) {
    throw FeatureCacheError(std::string("feature cache: cannot read the annotation file ") + e.what());
  }
}

namespace {

// One image's inputs, prepared by the loader thread.
struct Job {
  std::size_t image = 0;
  nn::Mat<float> scene_x;                     // (3, H*W)
  nn::Mat<float> crop_x;                      // (3, h*w*K) unique boxes of the image's samples
  std::vector<std::size_t> samples;           // dataset sample indices
  std::vector<int> target_crop, source_crop;  // per sample: column block of crop_x
  std::exception_ptr error;
};

Job prepare(const data::Dataset& ds, std::size_t image, const std::vector<std::size_t>& samples,
            const InputSpec& scene_spec, const InputSpec& crop_spec) {
  Job job;
  job.image = image;
  job.samples = samples;
  try {
    const cv::Mat rgb = bgr_to_rgb(ds.load_image(ds.images()[image]));
    job.scene_x = images_to_tensor(std::span<const cv::Mat>(&rgb, 1), scene_spec);
    std::vector<Box> boxes;
    auto crop_index = [&](const Box& b) {
      for (std::size_t k = 0; k < boxes.size(); ++k)
        if (boxes[k] == b) return static_cast<int>(k);
      boxes.push_back(b);
      return static_cast<int>(boxes.size() - 1);
    };
    for (std::size_t s : samples) {
      const auto& sample = ds.samples()[s];
      job.target_crop.push_back(crop_index(sample.target_box));
      job.source_crop.push_back(crop_index(sample.source_box));
    }
    const Index pixels = static_cast<Index>(crop_spec.width) * crop_spec.height;
    job.crop_x.resize(3, pixels * static_cast<Index>(boxes.size()));
    for (std::size_t s = 0; s < samples.size(); ++s) {
      const auto& sample = ds.samples()[samples[s]];
      for (auto [k, box, field] : {std::tuple{job.target_crop[s], sample.target_box, "target_box"},
                                   std::tuple{job.source_crop[s], sample.source_box, "source_box"}}) {
        const cv::Mat crop = crop_box(rgb, box, "sample " + sample.id + " " + field);
        pack_image(resize_to(crop, crop_spec.width, crop_spec.height), crop_spec.norm,
                   job.crop_x.middleCols(static_cast<Index>(k) * pixels, pixels));
      }
    }
  } catch (...) {
    job.error = std::current_exception();
  }
  return job;
}

}  // namespace

FeatureCache build_feature_cache(const data::Dataset& ds, Backbone& backbone,
                                 const FeatureCacheOptions& options) {
  FeatureCache cache;
  cache.backbone_id = backbone.id();
  cache.data_hash = dataset_hash(ds);
  cache.channels = backbone.channels();
  cache.scene_size = backbone.map_size(InputKind::kScene);
  const std::size_t n = ds.samples().size(), n_images = ds.images().size();
  std::vector<std::vector<std::size_t>> by_image(n_images);
  for (std::size_t i = 0; i < n; ++i) {
    cache.sample_ids.push_back(ds.samples()[i].id);
    cache.sample_image.push_back(static_cast<std::int32_t>(ds.samples()[i].image_index));
    by_image.at(ds.samples()[i].image_index).push_back(i);
  }
  for (const auto& im : ds.images()) cache.image_ids.push_back(im.id);
  const Index c = cache.channels, hw = cache.scene_size.pixels();
  cache.target.setZero(c, static_cast<Index>(n));
  cache.source.setZero(c, static_cast<Index>(n));
  cache.scenes.setZero(c, hw * static_cast<Index>(n_images));

  const InputSpec scene_spec = backbone.input_spec(InputKind::kScene);
  const InputSpec crop_spec = backbone.input_spec(InputKind::kCrop);
  const Index scene_px = static_cast<Index>(scene_spec.width) * scene_spec.height;
  const Index crop_px = static_cast<Index>(crop_spec.width) * crop_spec.height;

  util::BoundedQueue<Job> queue(16);
  std::thread loader([&] {
    for (std::size_t i = 0; i < n_images; ++i) queue.push(prepare(ds, i, by_image[i], scene_spec, crop_spec));
    queue.finish();
  });
  std::unique_ptr<ProgressBar> bar;
  if (options.progress) bar = std::make_unique<ProgressBar>("features", static_cast<std::int64_t>(n_images));
  try {
    Job first;
    while (queue.pop(&first)) {
      // Group images until `batch` crops, so the backbone runs on batches.
      std::vector<Job> group;
      group.push_back(std::move(first));
      Index crops = group.back().crop_x.cols() / crop_px;
      Job more;
      while (crops < options.batch && queue.try_pop(&more)) {
        crops += more.crop_x.cols() / crop_px;
        group.push_back(std::move(more));
      }
      for (const auto& j : group)
        if (j.error) std::rethrow_exception(j.error);
      nn::Mat<float> sx(3, scene_px * static_cast<Index>(group.size()));
      nn::Mat<float> cx(3, crops * crop_px);
      Index col = 0;
      for (std::size_t g = 0; g < group.size(); ++g) {
        sx.middleCols(static_cast<Index>(g) * scene_px, scene_px) = group[g].scene_x;
        cx.middleCols(col, group[g].crop_x.cols()) = group[g].crop_x;
        col += group[g].crop_x.cols();
      }
      const Features sf = backbone.forward_tensor(sx, InputKind::kScene);
      const Features cf = crops > 0 ? backbone.forward_tensor(cx, InputKind::kCrop) : Features{};
      Index first_crop = 0;
      for (std::size_t g = 0; g < group.size(); ++g) {
        const Job& j = group[g];
        cache.scenes.middleCols(static_cast<Index>(j.image) * hw, hw) = sf.map_of(static_cast<Index>(g));
        for (std::size_t s = 0; s < j.samples.size(); ++s) {
          cache.target.col(static_cast<Index>(j.samples[s])) = cf.pooled.col(first_crop + j.target_crop[s]);
          cache.source.col(static_cast<Index>(j.samples[s])) = cf.pooled.col(first_crop + j.source_crop[s]);
        }
        first_crop += j.crop_x.cols() / crop_px;
      }
      if (bar) bar->advance(static_cast<std::int64_t>(group.size()));
    }
  } catch (...) {
    queue.close();
    loader.join();
    throw;
  }
  loader.join();
  if (bar) bar->finish();
  return cache;
}

namespace {

constexpr std::string_view kKind = "feature cache";
constexpr std::string_view kFormat = "aben-feature-cache";
constexpr char kOldMagic[8] = {'A', 'B', 'E', 'N', 'F', 'E', 'A', 'T'};  // version 1, its own container

FeatureCacheError error(const fs::path& path, const std::string& what) {
  return FeatureCacheError("feature cache '" + path.string() + "': " + what);
}

nlohmann::json header_json(const FeatureCache& c) {
  return {{"format", kFormat},
          {"version", kFeatureCacheVersion},
          {"backbone_id", c.backbone_id},
          {"data_hash", util::hex64(c.data_hash)},
          {"channels", c.channels},
          {"scene_h", c.scene_size.h},
          {"scene_w", c.scene_size.w},
          {"sample_ids", c.sample_ids},
          {"image_ids", c.image_ids},
          {"sample_image", c.sample_image}};
}

// A JSON integer as T; a float (get<T>() would cast it: undefined behaviour for 1e30) or an
// integer beyond T (get<T>() would wrap it) is a corrupt header.
template <typename T>
T integer_of(const nlohmann::json& v, const char* key) {
  const bool fits = v.is_number_unsigned()
                        ? v.get<std::uint64_t>() <= std::uint64_t{std::numeric_limits<T>::max()}
                    : v.is_number_integer() ? std::in_range<T>(v.get<std::int64_t>())
                                            : false;
  if (!fits)
    throw std::invalid_argument(std::string("'") + key + "' is not an integer within range: " + v.dump());
  return static_cast<T>(v.get<std::int64_t>());
}
template <typename T>
T integer_at(const nlohmann::json& j, const char* key) {
  return integer_of<T>(j.at(key), key);
}

// The cache without its arrays, from the container's configuration text.
FeatureCache parse_header(const std::string& text, const fs::path& path) {
  FeatureCache c;
  try {
    const auto j = nlohmann::json::parse(text);
    if (!j.is_object() || j.value("format", "") != kFormat)
      throw error(path, "not an aben feature cache (an aben file of another kind)");
    const auto version = integer_at<std::uint32_t>(j, "version");
    if (version != kFeatureCacheVersion)
      throw error(path, "version " + std::to_string(version) + ", this build reads version " +
                            std::to_string(kFeatureCacheVersion));
    c.backbone_id = j.at("backbone_id").get<std::string>();
    c.data_hash = std::stoull(j.at("data_hash").get<std::string>(), nullptr, 16);
    c.channels = integer_at<Index>(j, "channels");
    c.scene_size = {integer_at<Index>(j, "scene_h"), integer_at<Index>(j, "scene_w")};
    c.sample_ids = j.at("sample_ids").get<std::vector<std::string>>();
    c.image_ids = j.at("image_ids").get<std::vector<std::string>>();
    const nlohmann::json& sample_image = j.at("sample_image");
    if (!sample_image.is_array()) throw error(path, "corrupt header: 'sample_image' is not an array");
    for (const auto& im : sample_image)
      c.sample_image.push_back(integer_of<std::int32_t>(im, "sample_image"));
  } catch (const FeatureCacheError&) {
    throw;
  } catch (const std::exception& e) {
    throw error(path, std::string("corrupt header: ") + e.what());
  }
  if (c.channels <= 0 || c.scene_size.h <= 0 || c.scene_size.w <= 0 ||
      c.sample_image.size() != c.sample_ids.size())
    throw error(path, "corrupt header: inconsistent sizes");
  // The reader multiplies them (h * w * images columns): a product beyond Index is no real cache.
  constexpr Index kMaxIndex = std::numeric_limits<Index>::max();
  const auto images = std::max<Index>(1, static_cast<Index>(c.image_ids.size()));
  if (c.scene_size.h > kMaxIndex / c.scene_size.w || c.scene_size.pixels() > kMaxIndex / images)
    throw error(path, "corrupt header: scene maps of " + std::to_string(c.scene_size.h) + "x" +
                          std::to_string(c.scene_size.w) + " are too large");
  for (auto im : c.sample_image)
    if (im < 0 || static_cast<std::size_t>(im) >= c.image_ids.size())
      throw error(path, "corrupt header: image index");
  return c;
}

bool has_old_magic(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  char magic[8] = {};
  return in.read(magic, 8) && std::memcmp(magic, kOldMagic, 8) == 0;
}

// The container's header checks, with a feature cache's words for a file that is not one.
void check_container(const fs::path& path) {
  if (!fs::exists(path)) throw error(path, "cannot open");
  if (has_old_magic(path))
    throw error(path, "written by an older aben (format ABENFEAT 1): delete it or rebuild");
  if (fs::file_size(path) >= 8 && !nn::has_checkpoint_magic(path.string()))
    throw error(path, "not an aben feature cache (bad magic)");
}

nn::CheckpointTensor tensor_of(std::string name, const nn::Mat<float>& m) {
  nn::CheckpointTensor t;
  t.name = std::move(name);
  t.rows = m.rows();
  t.cols = m.cols();
  t.trainable = false;
  t.value.assign(m.data(), m.data() + m.size());
  return t;
}

nn::Mat<float> take_tensor(const nn::Checkpoint& ck, const std::string& name, Index rows, Index cols,
                           const fs::path& path) {
  const nn::CheckpointTensor* t = ck.find(name);
  if (!t) throw error(path, "has no '" + name + "' array");
  if (t->rows != rows || t->cols != cols)
    throw error(path, "'" + name + "' is (" + std::to_string(t->rows) + ", " + std::to_string(t->cols) +
                          "), the header implies (" + std::to_string(rows) + ", " + std::to_string(cols) +
                          ")");
  return Eigen::Map<const nn::Mat<float>>(t->value.data(), rows, cols);
}

}  // namespace

std::string default_cache_file_name(const std::string& backbone_id) {
  std::string name = "features_";
  for (const char ch : backbone_id) {
    const bool safe =
        std::isalnum(static_cast<unsigned char>(ch)) || ch == '@' || ch == '.' || ch == '_' || ch == '-';
    name += safe ? ch : '_';
  }
  name += ".bin";
  return name;
}

void write_feature_cache(const FeatureCache& c, const fs::path& path) {
  nn::Checkpoint ck;
  ck.config = header_json(c).dump();
  ck.tensors.push_back(tensor_of("target", c.target));
  ck.tensors.push_back(tensor_of("source", c.source));
  ck.tensors.push_back(tensor_of("scenes", c.scenes));
  try {
    if (!path.parent_path().empty()) fs::create_directories(path.parent_path());
    nn::write_checkpoint(path.string(), ck, kKind);
  } catch (const std::exception& e) {
    throw FeatureCacheError(e.what());
  }
}

FeatureCache read_feature_cache_header(const fs::path& path) {
  check_container(path);
  try {
    return parse_header(nn::read_checkpoint_config(path.string(), kKind), path);
  } catch (const nn::CheckpointError& e) {
    throw FeatureCacheError(e.what());
  }
}

FeatureCache read_feature_cache(const fs::path& path) {
  check_container(path);
  nn::Checkpoint ck;
  try {
    ck = nn::read_checkpoint(path.string(), kKind);
  } catch (const nn::CheckpointError& e) {
    throw FeatureCacheError(e.what());
  }
  FeatureCache c = parse_header(ck.config, path);
  const auto n = static_cast<Index>(c.sample_ids.size()), images = static_cast<Index>(c.image_ids.size());
  c.target = take_tensor(ck, "target", c.channels, n, path);
  c.source = take_tensor(ck, "source", c.channels, n, path);
  c.scenes = take_tensor(ck, "scenes", c.channels, c.scene_size.pixels() * images, path);
  return c;
}

FeatureCache load_or_build(const data::Dataset& ds, Backbone& backbone, const fs::path& path,
                           const FeatureCacheOptions& options) {
  std::string why;
  if (options.rebuild) {
    why = "rebuild requested";
  } else if (!fs::exists(path)) {
    why = "no cache file yet";
  } else if (has_old_magic(path)) {
    why = "it was written by an older aben (format ABENFEAT 1)";
  } else {
    const FeatureCache head = read_feature_cache_header(path);  // throws on a corrupt file
    const std::uint64_t hash = dataset_hash(ds);
    if (head.backbone_id != backbone.id()) {
      why = "it was built with backbone " + head.backbone_id + ", now " + backbone.id();
    } else if (head.data_hash != hash) {
      why = "the data set changed (annotation hash " + util::hex64(head.data_hash) + ", now " +
            util::hex64(hash) + ")";
    } else {
      FeatureCache c = read_feature_cache(path);
      if (c.sample_ids.size() != ds.samples().size())
        throw FeatureCacheError("feature cache " + path.string() + ": " +
                                std::to_string(c.sample_ids.size()) + " samples but the data set has " +
                                std::to_string(ds.samples().size()));
      log::info("feature cache ", path.string(), ": reusing (", c.size(), " samples, backbone ",
                c.backbone_id, ")");
      return c;
    }
  }
  log::info("feature cache ", path.string(), ": computing features (", why, ")");
  FeatureCache c = build_feature_cache(ds, backbone, options);
  write_feature_cache(c, path);
  return c;
}

}  // namespace aben::features
