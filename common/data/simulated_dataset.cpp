#include "aben/data/simulated_dataset.hpp"

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <condition_variable>
#include <cstdio>
#include <fstream>
#include <mutex>
#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <sstream>
#include <thread>

#include "aben/sim/instruction_writer.hpp"
#include "aben/sim/rng.hpp"
#include "aben/sim/scene_generator.hpp"
#include "aben/sim/vocabulary.hpp"

namespace aben::data {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;

constexpr int kMaxTargetsPerImage = 6;

// Per image, after rendering: the scene and, for every object that can be described
// uniquely, three references (labelers 0, 1, 2).
struct Rendered {
  sim::SceneGraph graph;
  struct Candidate {
    int id;
    std::vector<std::string> refs;
    bool needs_relation;
    bool ambiguous;
  };
  std::vector<Candidate> candidates;
};

std::string image_name(int i) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "img%04d", i);
  return buf;
}

Rendered render_one(const SimulationConfig& cfg, int index, const fs::path& image_dir) {
  const std::uint64_t seed = sim::derive_seed(cfg.seed, static_cast<std::uint64_t>(index));
  sim::Scene scene = sim::generate_scene(seed);
  scene.graph.image_id = image_name(index);
  const fs::path file = image_dir / (scene.graph.image_id + ".png");
  if (!cv::imwrite(file.string(), scene.image, {cv::IMWRITE_PNG_COMPRESSION, 3}))
    throw std::runtime_error(file.string() + ": cannot write the image");
  Rendered r;
  r.graph = scene.graph;
  sim::WriterConfig wc;
  wc.misspelling_rate = cfg.misspelling_rate;
  for (const auto& o : r.graph.objects) {
    const auto unique = sim::unique_descriptions(r.graph, o.id);
    if (unique.empty()) continue;
    sim::Rng rng(sim::derive_seed(seed, 1000 + static_cast<std::uint64_t>(o.id)));
    auto refs = sim::write_references(r.graph, o.id, 3, rng, wc, unique);
    if (refs.size() < 3) continue;
    bool needs = true;
    for (const auto& d : unique) needs = needs && d.relation != sim::Relation::kNone;
    r.candidates.push_back({o.id, std::move(refs), needs, sim::type_ambiguous(r.graph, o.id)});
  }
  return r;
}

// Distributes `total` units over bins with the given capacities (each bin gets >= lo),
// at random but deterministically. Throws if impossible.
std::vector<int> distribute(int total, const std::vector<int>& caps, int lo, sim::Rng& rng,
                            const char* what) {
  std::vector<int> out(caps.size(), lo);
  int left = total - lo * static_cast<int>(caps.size());
  int room = 0;
  for (int c : caps) room += std::max(0, c - lo);
  if (left < 0 || left > room)
    throw std::runtime_error(std::string("simulate_dataset: cannot place ") + std::to_string(total) + " " +
                             what + " (room for " + std::to_string(lo * static_cast<int>(caps.size())) +
                             ".." + std::to_string(lo * static_cast<int>(caps.size()) + room) + ")");
  while (left > 0) {
    std::vector<double> w(caps.size());
    for (std::size_t i = 0; i < caps.size(); ++i) w[i] = out[i] < caps[i] ? 1.0 : 0.0;
    ++out[rng.weighted(w)];
    --left;
  }
  return out;
}

}  // namespace

std::string SimulationSummary::to_string() const {
  std::ostringstream o;
  const char* names[] = {"train", "val", "test"};
  int ti = 0, tt = 0, tp = 0;
  for (int s = 0; s < 3; ++s) {
    ti += images[s];
    tt += targets[s];
    tp += pairs[s];
  }
  o << "images " << ti << ", targets " << tt << ", image-sentence pairs " << tp << "\n";
  for (int s = 0; s < 3; ++s)
    o << "  " << names[s] << ": images " << images[s] << ", targets " << targets[s] << ", pairs " << pairs[s]
      << "\n";
  char buf[256];
  std::snprintf(
      buf, sizeof buf,
      "objects per scene %.2f; targets needing a relation to be unique %.1f%%; targets whose type alone is "
      "ambiguous %.1f%%; %.1f s",
      objects_per_scene, 100 * needs_relation_share, 100 * type_ambiguous_share, seconds);
  o << buf;
  return o.str();
}

SimulationSummary simulate_dataset(const SimulationConfig& cfg, const fs::path& out_dir,
                                   const std::function<void(int, int)>& progress) {
  const auto t0 = std::chrono::steady_clock::now();
  const int N = cfg.images;
  if (N < 3)
    throw std::invalid_argument("simulate_dataset: need at least 3 images (one per split), got " +
                                std::to_string(N));
  const int T = cfg.targets > 0 ? cfg.targets : static_cast<int>(std::lround(N * 1099.0 / 308.0));
  const int P = cfg.pairs > 0 ? cfg.pairs : static_cast<int>(std::lround(N * 2865.0 / 308.0));
  if (T < N || P < T || P > 3 * T)
    throw std::invalid_argument("simulate_dataset: need images <= targets <= pairs <= 3 * targets (got " +
                                std::to_string(N) + ", " + std::to_string(T) + ", " + std::to_string(P) +
                                ")");
  // split sizes: images 80/10/10, pairs in the paper's proportions 2295/264/306
  int n_img[3];
  n_img[1] = std::max(1, static_cast<int>(std::lround(N * 0.1)));
  n_img[2] = std::max(1, static_cast<int>(std::lround(N * 0.1)));
  n_img[0] = N - n_img[1] - n_img[2];
  int n_pairs[3], n_targets[3];
  n_pairs[1] = static_cast<int>(std::lround(P * 264.0 / 2865.0));
  n_pairs[2] = static_cast<int>(std::lround(P * 306.0 / 2865.0));
  n_pairs[0] = P - n_pairs[1] - n_pairs[2];
  n_targets[1] = static_cast<int>(std::lround(static_cast<double>(T) * n_pairs[1] / P));
  n_targets[2] = static_cast<int>(std::lround(static_cast<double>(T) * n_pairs[2] / P));
  n_targets[0] = T - n_targets[1] - n_targets[2];
  for (int s = 0; s < 3; ++s) {
    n_targets[s] = std::clamp(n_targets[s], n_img[s], std::max(n_img[s], n_pairs[s]));
    if (n_pairs[s] < n_targets[s] || n_pairs[s] > 3 * n_targets[s])
      throw std::invalid_argument("simulate_dataset: the split sizes leave no valid plan for these counts");
  }
  if (n_targets[0] + n_targets[1] + n_targets[2] != T)
    throw std::invalid_argument("simulate_dataset: too few targets for the images of each split");

  fs::create_directories(out_dir / "images");
  sim::Rng plan(sim::derive_seed(cfg.seed, 0xABE5u));
  std::vector<int> order(static_cast<std::size_t>(N));
  for (int i = 0; i < N; ++i) order[static_cast<std::size_t>(i)] = i;
  plan.shuffle(order);
  std::vector<Split> split_of(static_cast<std::size_t>(N));
  for (int k = 0; k < N; ++k)
    split_of[static_cast<std::size_t>(order[static_cast<std::size_t>(k)])] = k < n_img[0] ? Split::kTrain
                                                                             : k < n_img[0] + n_img[1]
                                                                                 ? Split::kVal
                                                                                 : Split::kTest;

  // Phase 1 (parallel): render, write PNG, write candidate references.
  std::vector<Rendered> rendered(static_cast<std::size_t>(N));
  std::atomic<int> next{0};
  int done = 0;
  std::mutex mu;
  std::condition_variable cv;
  std::exception_ptr error;
  auto worker = [&] {
    for (;;) {
      const int i = next.fetch_add(1);
      if (i >= N) break;
      try {
        rendered[static_cast<std::size_t>(i)] = render_one(cfg, i, out_dir / "images");
      } catch (...) {
        std::lock_guard lk(mu);
        if (!error) error = std::current_exception();
        next = N;
      }
      {
        std::lock_guard lk(mu);
        ++done;
      }
      cv.notify_one();
    }
  };
  const int nthreads = std::max(1, std::min(cfg.threads, N));
  std::vector<std::thread> pool;
  for (int t = 0; t < nthreads; ++t) pool.emplace_back(worker);
  {
    std::unique_lock lk(mu);
    int reported = 0;
    while (reported < N && !error) {
      cv.wait(lk, [&] { return done > reported || error; });
      while (reported < done) {
        ++reported;
        if (progress) {
          lk.unlock();
          progress(reported, N);
          lk.lock();
        }
      }
    }
  }
  for (auto& t : pool) t.join();
  if (error) std::rethrow_exception(error);

  // Phase 2 (serial): targets per image, references per target, exactly the planned counts.
  SimulationSummary sum;
  json images = json::array(), samples = json::array();
  std::vector<RelationFeatures> train_rel;
  double objects = 0;
  int needs = 0, ambiguous = 0;
  for (int s = 0; s < 3; ++s) {
    std::vector<int> idx;
    for (int i = 0; i < N; ++i)
      if (static_cast<int>(split_of[static_cast<std::size_t>(i)]) == s) idx.push_back(i);
    std::vector<int> caps;
    for (int i : idx)
      caps.push_back(std::min(kMaxTargetsPerImage,
                              static_cast<int>(rendered[static_cast<std::size_t>(i)].candidates.size())));
    for (std::size_t k = 0; k < idx.size(); ++k)
      if (caps[k] < 1)
        throw std::runtime_error("simulate_dataset: image " + image_name(idx[k]) +
                                 " has no describable object");
    const auto per_image = distribute(n_targets[s], caps, 1, plan, "targets");
    const auto per_target =
        distribute(n_pairs[s], std::vector<int>(static_cast<std::size_t>(n_targets[s]), 3), 1, plan, "pairs");
    std::size_t tk = 0;
    for (std::size_t k = 0; k < idx.size(); ++k) {
      const int i = idx[k];
      Rendered& r = rendered[static_cast<std::size_t>(i)];
      sim::Rng pick(sim::derive_seed(cfg.seed, 0x7A46E7u + static_cast<std::uint64_t>(i)));
      // prefer targets whose kind alone is ambiguous: they need referring expressions
      std::vector<const Rendered::Candidate*> chosen;
      std::vector<double> w;
      for (const auto& cnd : r.candidates) w.push_back(cnd.ambiguous ? 3.0 : 1.0);
      for (int t = 0; t < per_image[k]; ++t) {
        const std::size_t c = pick.weighted(w);
        w[c] = 0;
        chosen.push_back(&r.candidates[c]);
      }
      std::sort(chosen.begin(), chosen.end(), [](auto* a, auto* b) { return a->id < b->id; });
      const std::string id = image_name(i);
      images.push_back({{"id", id},
                        {"file", "images/" + id + ".png"},
                        {"width", r.graph.width},
                        {"height", r.graph.height},
                        {"split", split_name(static_cast<Split>(s))},
                        {"scene", r.graph}});
      objects += static_cast<double>(r.graph.objects.size());
      for (const auto* cnd : chosen) {
        const sim::Object& o = r.graph.object(cnd->id);
        const sim::Furniture& f = r.graph.furniture_of(o.furniture);
        const int nref = per_target[tk++];
        std::vector<std::string> refs(cnd->refs.begin(), cnd->refs.begin() + nref);
        samples.push_back({{"id", id + "_t" + std::to_string(o.id)},
                           {"image", id},
                           {"split", split_name(static_cast<Split>(s))},
                           {"target_id", o.id},
                           {"source_id", f.id},
                           {"target_box", sim::box_to_json(o.box)},
                           {"source_box", sim::box_to_json(f.box)},
                           {"target", {{"kind", o.kind}, {"colour", o.colour}, {"size", o.size}}},
                           {"source", {{"kind", f.kind}, {"finish", f.finish}, {"level", o.level}}},
                           {"references", refs}});
        if (s == 0)
          train_rel.push_back(model::relation_features(o.box, f.box, r.graph.width, r.graph.height));
        needs += cnd->needs_relation ? 1 : 0;
        ambiguous += cnd->ambiguous ? 1 : 0;
        sum.pairs[s] += nref;
      }
      sum.targets[s] += per_image[k];
    }
    sum.images[s] = static_cast<int>(idx.size());
  }
  // images and samples in image order
  auto by_id = [](const json& a, const json& b) {
    return a.at("id").get<std::string>() < b.at("id").get<std::string>();
  };
  std::sort(images.begin(), images.end(), by_id);
  std::stable_sort(samples.begin(), samples.end(), [](const json& a, const json& b) {
    return a.at("image").get<std::string>() < b.at("image").get<std::string>();
  });
  const RelationStats st = model::compute_relation_stats(train_rel);
  json root = {{"format", "aben-dataset"},
               {"version", 1},
               {"generator", "aben-sim"},
               {"seed", cfg.seed},
               {"misspelling_rate", cfg.misspelling_rate},
               {"colour_order", "PNG files are ordinary RGB PNGs; Dataset::load_image returns BGR (OpenCV)"},
               {"vocabulary",
                {{"object_kinds", sim::object_kinds()},
                 {"colours", sim::colours()},
                 {"sizes", sim::sizes()},
                 {"furniture_kinds", sim::furniture_kinds()},
                 {"finishes", sim::finishes()}}},
               {"relation_stats", {{"split", "train"}, {"mean", st.mean}, {"std", st.std}}},
               {"images", images},
               {"samples", samples}};
  const fs::path ann = out_dir / kAnnotationFile;
  std::ofstream out(ann, std::ios::binary);
  if (!out) throw std::runtime_error(ann.string() + ": cannot write the annotation file");
  out << root.dump(1) << "\n";
  if (!out) throw std::runtime_error(ann.string() + ": write failed");

  const int tt = sum.targets[0] + sum.targets[1] + sum.targets[2];
  sum.objects_per_scene = objects / N;
  sum.needs_relation_share = static_cast<double>(needs) / tt;
  sum.type_ambiguous_share = static_cast<double>(ambiguous) / tt;
  sum.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return sum;
}

std::vector<fs::path> write_previews(const Dataset& ds, const fs::path& out_dir, int count, double scale) {
  fs::create_directories(out_dir);
  std::vector<fs::path> out;
  // one sample per image, images with several objects of the target's kind first
  std::vector<const Sample*> picks;
  for (const auto& s : ds.samples()) {
    if (static_cast<int>(picks.size()) >= count) break;
    if (s.references.size() < 3) continue;
    bool same_image = false;
    for (const auto* p : picks) same_image = same_image || p->image_index == s.image_index;
    if (same_image) continue;
    const auto& im = ds.image_of(s);
    if (im.scene && !sim::type_ambiguous(*im.scene, s.target_id)) continue;
    picks.push_back(&s);
  }
  for (std::size_t k = 0; k < picks.size(); ++k) {
    const Sample& s = *picks[k];
    const ImageEntry& im = ds.image_of(s);
    cv::Mat img = ds.load_image(im);
    cv::Mat small;
    cv::resize(img, small, cv::Size(), scale, scale, cv::INTER_AREA);
    sim::SceneGraph g = im.scene ? *im.scene : sim::SceneGraph{};
    auto sc = [&](Box b) {
      return Box{b.x * static_cast<float>(scale), b.y * static_cast<float>(scale),
                 b.w * static_cast<float>(scale), b.h * static_cast<float>(scale)};
    };
    for (auto& o : g.objects) o.box = sc(o.box);
    for (auto& f : g.furniture) f.box = sc(f.box);
    const cv::Mat shown = sim::draw_annotations(small, g, s.target_id, {}, false);
    // references under the image, wrapped to its width
    std::vector<std::string> lines;
    for (std::size_t r = 0; r < s.references.size(); ++r) {
      std::string line = std::to_string(r + 1) + ". ";
      std::istringstream words(s.references[r]);
      std::string w;
      while (words >> w) {
        int base = 0;
        const auto size = cv::getTextSize(line + w, cv::FONT_HERSHEY_SIMPLEX, 0.38, 1, &base);
        if (size.width > shown.cols - 8 && line.size() > 4) {
          lines.push_back(line);
          line = "   ";
        }
        line += w + " ";
      }
      lines.push_back(line);
    }
    cv::Mat canvas(shown.rows + 16 * static_cast<int>(lines.size()) + 6, shown.cols, CV_8UC3,
                   cv::Scalar(255, 255, 255));
    shown.copyTo(canvas(cv::Rect(0, 0, shown.cols, shown.rows)));
    for (std::size_t l = 0; l < lines.size(); ++l)
      cv::putText(canvas, lines[l], cv::Point(4, shown.rows + 14 + 16 * static_cast<int>(l)),
                  cv::FONT_HERSHEY_SIMPLEX, 0.38, cv::Scalar(20, 20, 20), 1, cv::LINE_AA);
    const fs::path p = out_dir / ("preview_" + std::to_string(k) + ".png");
    if (!cv::imwrite(p.string(), canvas, {cv::IMWRITE_PNG_COMPRESSION, 9}))
      throw std::runtime_error(p.string() + ": cannot write the preview");
    out.push_back(p);
  }
  return out;
}

}  // namespace aben::data
