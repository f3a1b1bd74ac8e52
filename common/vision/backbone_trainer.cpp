#include "aben/vision/backbone_trainer.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <nlohmann/json.hpp>
#include <numeric>
#include <opencv2/core.hpp>
#include <stdexcept>

#include "aben/nn/checkpoint.hpp"
#include "aben/nn/loss.hpp"
#include "aben/nn/pooling.hpp"
#include "aben/util/progress.hpp"
#include "aben/vision/native_backbone.hpp"

namespace aben::vision {

using nn::Index;
using nn::Mat;

void CropSet::validate(int kinds, int colours) const {
  for (std::size_t i = 0; i < images.size(); ++i)
    if (images[i].empty() || images[i].type() != CV_8UC3)
      throw std::invalid_argument("CropSet image " + std::to_string(i) + " is not an RGB CV_8UC3 image");
  for (std::size_t i = 0; i < examples.size(); ++i) {
    const auto& e = examples[i];
    const std::string where = "CropSet example " + std::to_string(i);
    if (e.image < 0 || static_cast<std::size_t>(e.image) >= images.size())
      throw std::invalid_argument(where + ": image index " + std::to_string(e.image) + " outside [0, " +
                                  std::to_string(images.size()) + ")");
    if (e.kind < -1 || e.kind >= kinds)
      throw std::invalid_argument(where + ": kind " + std::to_string(e.kind) + " outside [-1, " +
                                  std::to_string(kinds) + ")");
    if (e.colour < -1 || e.colour >= colours)
      throw std::invalid_argument(where + ": colour " + std::to_string(e.colour) + " outside [-1, " +
                                  std::to_string(colours) + ")");
  }
}

CropClassifier::CropClassifier(const NativeCnnConfig& config, std::vector<std::string> kinds,
                               std::vector<std::string> colours, const Normalization& norm,
                               std::uint64_t seed)
    : config_(config),
      spec_{config.crop_size, config.crop_size, norm},
      kinds_(std::move(kinds)),
      colours_(std::move(colours)),
      store_(std::make_unique<nn::ParamStore<float>>(seed)) {
  if (kinds_.empty() || colours_.empty())
    throw std::invalid_argument("CropClassifier: needs at least one kind and one colour label");
  cnn_ = std::make_unique<NativeCnn<float>>(*store_, kNativeBackbonePrefix, config_);
  kind_head_ = std::make_unique<nn::Linear<float>>(*store_, "head.kind", config_.out_channels(),
                                                   static_cast<Index>(kinds_.size()));
  colour_head_ = std::make_unique<nn::Linear<float>>(*store_, "head.colour", config_.out_channels(),
                                                     static_cast<Index>(colours_.size()));
}

CropClassifier::Logits CropClassifier::forward(const Mat<float>& x, bool training) {
  const nn::Spatial in = spec_.spatial();
  const Mat<float> map = cnn_->forward(x, in, training);
  const Mat<float> pooled = nn::global_avg_pool_forward<float>(map, cnn_->output_size(in).pixels());
  return {kind_head_->forward(pooled), colour_head_->forward(pooled)};
}

namespace {
void count_correct(const Mat<float>& logits, const std::vector<int>& labels, double* correct,
                   std::int64_t* count) {
  for (Index b = 0; b < logits.cols(); ++b) {
    if (labels[static_cast<std::size_t>(b)] < 0) continue;
    Index arg = 0;
    logits.col(b).maxCoeff(&arg);
    *correct += (arg == labels[static_cast<std::size_t>(b)]) ? 1 : 0;
    ++*count;
  }
}
}  // namespace

double CropClassifier::train_step(const Mat<float>& x, const std::vector<int>& kinds,
                                  const std::vector<int>& colours, nn::Adam<float>& adam, Accuracy* acc) {
  const nn::Spatial in = spec_.spatial();
  const Index pixels = cnn_->output_size(in).pixels();
  typename NativeCnn<float>::Cache cache;
  typename nn::Linear<float>::Cache kc, cc;
  store_->zero_grad();
  const Mat<float> map = cnn_->forward(x, in, /*training=*/true, &cache);
  const Mat<float> pooled = nn::global_avg_pool_forward<float>(map, pixels);
  const Mat<float> kl = kind_head_->forward(pooled, &kc);
  const Mat<float> cl = colour_head_->forward(pooled, &cc);
  Mat<float> dk, dc;
  const double loss = nn::softmax_cross_entropy_mean<float>(kl, kinds, -1, &dk) +
                      nn::softmax_cross_entropy_mean<float>(cl, colours, -1, &dc);
  Mat<float> dpooled = kind_head_->backward(dk, kc);
  dpooled += colour_head_->backward(dc, cc);
  cnn_->backward(nn::global_avg_pool_backward<float>(dpooled, pixels), cache);
  adam.step();
  if (acc) {
    double k = acc->kind * static_cast<double>(acc->kind_count);
    double c = acc->colour * static_cast<double>(acc->colour_count);
    count_correct(kl, kinds, &k, &acc->kind_count);
    count_correct(cl, colours, &c, &acc->colour_count);
    acc->kind = acc->kind_count ? k / static_cast<double>(acc->kind_count) : 0;
    acc->colour = acc->colour_count ? c / static_cast<double>(acc->colour_count) : 0;
  }
  return loss;
}

namespace {
Mat<float> plain_batch(const CropSet& set, std::size_t begin, std::size_t end, const InputSpec& spec) {
  const Index pixels = static_cast<Index>(spec.width) * spec.height;
  Mat<float> x(3, pixels * static_cast<Index>(end - begin));
  for (std::size_t i = begin; i < end; ++i) {
    const auto& e = set.examples[i];
    const cv::Mat crop = crop_box(set.images[static_cast<std::size_t>(e.image)], e.box,
                                  "crop example " + std::to_string(i) + " box");
    pack_image(resize_to(crop, spec.width, spec.height), spec.norm,
               x.middleCols(static_cast<Index>(i - begin) * pixels, pixels));
  }
  return x;
}
}  // namespace

void CropClassifier::predict(const CropSet& set, std::vector<int>* kinds, std::vector<int>* colours,
                             int batch) {
  kinds->assign(set.examples.size(), -1);
  colours->assign(set.examples.size(), -1);
  const std::size_t step = static_cast<std::size_t>(std::max(1, batch));
  for (std::size_t b0 = 0; b0 < set.examples.size(); b0 += step) {
    const std::size_t b1 = std::min(set.examples.size(), b0 + step);
    const Logits l = forward(plain_batch(set, b0, b1, spec_), false);
    for (std::size_t i = b0; i < b1; ++i) {
      Index k = 0, c = 0;
      l.kind.col(static_cast<Index>(i - b0)).maxCoeff(&k);
      l.colour.col(static_cast<Index>(i - b0)).maxCoeff(&c);
      (*kinds)[i] = static_cast<int>(k);
      (*colours)[i] = static_cast<int>(c);
    }
  }
}

Accuracy CropClassifier::evaluate(const CropSet& set, int batch) {
  std::vector<int> k, c;
  predict(set, &k, &c, batch);
  Accuracy a;
  double kc = 0, cc = 0;
  for (std::size_t i = 0; i < set.examples.size(); ++i) {
    if (set.examples[i].kind >= 0) {
      ++a.kind_count;
      kc += k[i] == set.examples[i].kind;
    }
    if (set.examples[i].colour >= 0) {
      ++a.colour_count;
      cc += c[i] == set.examples[i].colour;
    }
  }
  a.kind = a.kind_count ? kc / static_cast<double>(a.kind_count) : 0;
  a.colour = a.colour_count ? cc / static_cast<double>(a.colour_count) : 0;
  return a;
}

void CropClassifier::save(const std::filesystem::path& path, const std::string& record) const {
  nlohmann::json cfg = {{"type", kNativeBackboneType},
                        {"cnn", config_.to_json()},
                        {"norm", normalization_to_json(spec_.norm)},
                        {"kinds", kinds_},
                        {"colours", colours_}};
  if (!record.empty()) cfg["trained"] = nlohmann::json::parse(record);
  if (path.has_parent_path()) std::filesystem::create_directories(path.parent_path());
  nn::write_checkpoint(path.string(), nn::checkpoint_from_store<float>(*store_, cfg.dump(2), {}));
}

Mat<float> augmented_batch(const CropSet& set, const std::vector<std::size_t>& examples,
                           const InputSpec& spec, const TrainConfig& config, nn::Rng& rng) {
  const Index pixels = static_cast<Index>(spec.width) * spec.height;
  Mat<float> x(3, pixels * static_cast<Index>(examples.size()));
  for (std::size_t j = 0; j < examples.size(); ++j) {
    const auto& e = set.examples[examples[j]];
    const cv::Mat& img = set.images[static_cast<std::size_t>(e.image)];
    Box b = e.box;
    if (config.jitter > 0) {
      const float j0 = static_cast<float>(rng.uniform(-config.jitter, config.jitter)) * b.w;
      const float j1 = static_cast<float>(rng.uniform(-config.jitter, config.jitter)) * b.w;
      const float j2 = static_cast<float>(rng.uniform(-config.jitter, config.jitter)) * b.h;
      const float j3 = static_cast<float>(rng.uniform(-config.jitter, config.jitter)) * b.h;
      const float x0 = b.x + j0, x1 = std::max(x0 + 1.f, b.right() + j1);
      const float y0 = b.y + j2, y1 = std::max(y0 + 1.f, b.bottom() + j3);
      b = Box{x0, y0, x1 - x0, y1 - y0};
      // Jitter must not push a small box off the image: fall back to the original box.
      if (b.right() <= 0 || b.bottom() <= 0 || b.x >= img.cols || b.y >= img.rows) b = e.box;
    }
    cv::Mat crop = resize_to(crop_box(img, b, "crop example " + std::to_string(examples[j]) + " box"),
                             spec.width, spec.height);
    if (config.brightness > 0 || config.flip) crop = crop.clone();
    if (config.brightness > 0) {
      const double f = rng.uniform(1 - config.brightness, 1 + config.brightness);
      crop.convertTo(crop, -1, f, 0);
    }
    if (config.flip && rng.uniform() < 0.5) cv::flip(crop, crop, 1);
    pack_image(crop, spec.norm, x.middleCols(static_cast<Index>(j) * pixels, pixels));
  }
  return x;
}

std::vector<EpochStats> train_classifier(CropClassifier& model, const CropSet& train, const CropSet& held_out,
                                         const TrainConfig& config,
                                         const std::function<void(const EpochStats&)>& on_epoch) {
  const int kinds = static_cast<int>(model.kinds().size());
  const int colours = static_cast<int>(model.colours().size());
  train.validate(kinds, colours);
  held_out.validate(kinds, colours);
  if (train.examples.empty()) throw std::invalid_argument("train_classifier: the training set is empty");
  if (config.epochs <= 0 || config.batch <= 1)
    throw std::invalid_argument("train_classifier: epochs must be positive and batch at least 2");

  nn::AdamOptions opt;
  opt.lr = config.lr;
  opt.beta1 = config.beta1;
  opt.beta2 = config.beta2;
  opt.weight_decay = config.weight_decay;
  nn::Adam<float> adam(model.store(), opt);
  nn::Rng rng(config.seed);

  const std::size_t n = train.examples.size();
  const std::size_t bs = static_cast<std::size_t>(config.batch);
  // A last batch of one sample would break training-mode BN statistics: drop the remainder < 2.
  const std::size_t batches = n / bs + ((n % bs) >= 2 ? 1 : 0);
  const double total_steps = static_cast<double>(batches) * config.epochs;
  std::vector<std::size_t> order(n);
  std::iota(order.begin(), order.end(), std::size_t{0});
  std::vector<EpochStats> history;
  std::int64_t step = 0;
  for (int epoch = 1; epoch <= config.epochs; ++epoch) {
    for (std::size_t i = n; i > 1; --i) std::swap(order[i - 1], order[rng.below(i)]);
    const auto t0 = std::chrono::steady_clock::now();
    std::unique_ptr<ProgressBar> bar;
    if (config.progress)
      bar = std::make_unique<ProgressBar>(
          "epoch " + std::to_string(epoch) + "/" + std::to_string(config.epochs),
          static_cast<std::int64_t>(batches));
    EpochStats st;
    st.epoch = epoch;
    double loss_sum = 0;
    std::size_t seen = 0;
    for (std::size_t b = 0; b < batches; ++b) {
      const std::size_t b0 = b * bs, b1 = std::min(n, b0 + bs);
      std::vector<std::size_t> idx(order.begin() + static_cast<std::ptrdiff_t>(b0),
                                   order.begin() + static_cast<std::ptrdiff_t>(b1));
      std::vector<int> k, c;
      for (std::size_t i : idx) {
        k.push_back(train.examples[i].kind);
        c.push_back(train.examples[i].colour);
      }
      const double progress = static_cast<double>(step) / std::max(1.0, total_steps - 1);
      adam.set_lr(config.lr *
                  (config.lr_final + (1 - config.lr_final) * 0.5 * (1 + std::cos(M_PI * progress))));
      const Mat<float> x = augmented_batch(train, idx, model.input_spec(), config, rng);
      const double loss = model.train_step(x, k, c, adam, &st.train);
      if (!std::isfinite(loss))
        throw std::runtime_error("train_classifier: loss became non-finite at epoch " +
                                 std::to_string(epoch) + ", batch " + std::to_string(b));
      loss_sum += loss * static_cast<double>(idx.size());
      seen += idx.size();
      ++step;
      if (bar) {
        const double secs = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
        char status[160];
        std::snprintf(status, sizeof status, "loss %.3f kind %.1f%% colour %.1f%% %.0f samples/s",
                      loss_sum / static_cast<double>(seen), 100 * st.train.kind, 100 * st.train.colour,
                      secs > 0 ? static_cast<double>(seen) / secs : 0.0);
        bar->advance(1, status);
      }
    }
    if (bar) bar->finish();
    st.loss = loss_sum / static_cast<double>(std::max<std::size_t>(seen, 1));
    st.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    st.samples_per_second = st.seconds > 0 ? static_cast<double>(seen) / st.seconds : 0;
    if (!held_out.examples.empty()) st.held_out = model.evaluate(held_out);
    history.push_back(st);
    if (on_epoch) on_epoch(st);
  }
  return history;
}

}  // namespace aben::vision
