#include "aben/data/simulated_dataset.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <sstream>

#include "aben/sim/instruction_writer.hpp"
#include "aben/sim/rng.hpp"
#include "aben/sim/scene_generator.hpp"
#include "aben/sim/vocabulary.hpp"
#include "aben/util/parallel.hpp"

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

// How many images, targets and pairs each split gets, indexed by Split.
struct SplitPlan {
  int images[3];
  int targets[3];
  int pairs[3];
};

// Images 80/10/10, pairs in the paper's proportions 2295/264/306, targets in proportion to
// the pairs. Throws std::invalid_argument when the counts admit no valid plan.
SplitPlan plan_splits(const SimulationConfig& cfg) {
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
  SplitPlan p;
  p.images[1] = std::max(1, static_cast<int>(std::lround(N * 0.1)));
  p.images[2] = std::max(1, static_cast<int>(std::lround(N * 0.1)));
  p.images[0] = N - p.images[1] - p.images[2];
  p.pairs[1] = static_cast<int>(std::lround(P * 264.0 / 2865.0));
  p.pairs[2] = static_cast<int>(std::lround(P * 306.0 / 2865.0));
  p.pairs[0] = P - p.pairs[1] - p.pairs[2];
  p.targets[1] = static_cast<int>(std::lround(static_cast<double>(T) * p.pairs[1] / P));
  p.targets[2] = static_cast<int>(std::lround(static_cast<double>(T) * p.pairs[2] / P));
  p.targets[0] = T - p.targets[1] - p.targets[2];
  for (int s = 0; s < 3; ++s) {
    p.targets[s] = std::clamp(p.targets[s], p.images[s], std::max(p.images[s], p.pairs[s]));
    if (p.pairs[s] < p.targets[s] || p.pairs[s] > 3 * p.targets[s])
      throw std::invalid_argument("simulate_dataset: the split sizes leave no valid plan for these counts");
  }
  if (p.targets[0] + p.targets[1] + p.targets[2] != T)
    throw std::invalid_argument("simulate_dataset: too few targets for the images of each split");
  return p;
}

// The split of every image: the images shuffled, the first share to train, then val, then test.
std::vector<Split> assign_splits(const SplitPlan& p, int N, sim::Rng& plan) {
  std::vector<int> order(static_cast<std::size_t>(N));
  for (int i = 0; i < N; ++i) order[static_cast<std::size_t>(i)] = i;
  plan.shuffle(order);
  std::vector<Split> split_of(static_cast<std::size_t>(N));
  for (int k = 0; k < N; ++k)
    split_of[static_cast<std::size_t>(order[static_cast<std::size_t>(k)])] = k < p.images[0] ? Split::kTrain
                                                                             : k < p.images[0] + p.images[1]
                                                                                 ? Split::kVal
                                                                                 : Split::kTest;
  return split_of;
}

// Phase 1 (parallel): render, write PNG, write candidate references.
std::vector<Rendered> render_all(const SimulationConfig& cfg, const fs::path& image_dir,
                                 const std::function<void(int, int)>& progress) {
  const auto n = static_cast<std::size_t>(cfg.images);
  std::vector<Rendered> rendered(n);
  int reported = 0;
  util::parallel_for(
      n, std::max(1, cfg.threads),
      [&](std::size_t i) { rendered[i] = render_one(cfg, static_cast<int>(i), image_dir); },
      [&](std::size_t done) {
        reported += static_cast<int>(done);
        if (progress) progress(reported, cfg.images);
      },
      /*block=*/1);
  return rendered;
}

// `count` targets of one image, drawn without replacement; a target whose kind alone is
// ambiguous is three times as likely, since it needs a referring expression. In id order.
std::vector<const Rendered::Candidate*> choose_targets(const Rendered& r, int count, sim::Rng& pick) {
  std::vector<const Rendered::Candidate*> chosen;
  std::vector<double> w;
  for (const auto& cnd : r.candidates) w.push_back(cnd.ambiguous ? 3.0 : 1.0);
  for (int t = 0; t < count; ++t) {
    const std::size_t c = pick.weighted(w);
    w[c] = 0;
    chosen.push_back(&r.candidates[c]);
  }
  std::sort(chosen.begin(), chosen.end(), [](auto* a, auto* b) { return a->id < b->id; });
  return chosen;
}

json image_record(const std::string& id, const sim::SceneGraph& g, Split split) {
  return {{"id", id},           {"file", "images/" + id + ".png"}, {"width", g.width},
          {"height", g.height}, {"split", split_name(split)},      {"scene", g}};
}

json sample_record(const std::string& image_id, const sim::Object& o, const sim::Furniture& f, Split split,
                   const std::vector<std::string>& refs) {
  return {{"id", image_id + "_t" + std::to_string(o.id)},
          {"image", image_id},
          {"split", split_name(split)},
          {"target_id", o.id},
          {"source_id", f.id},
          {"target_box", sim::box_to_json(o.box)},
          {"source_box", sim::box_to_json(f.box)},
          {"target", {{"kind", o.kind}, {"colour", o.colour}, {"size", o.size}}},
          {"source", {{"kind", f.kind}, {"finish", f.finish}, {"level", o.level}}},
          {"references", refs}};
}

// What phase 2 writes (image and sample records) and counts.
struct Annotations {
  json images = json::array(), samples = json::array();
  std::vector<RelationFeatures> train_rel;  // x_rel of the training samples
  double objects = 0;
  int needs = 0, ambiguous = 0;
};

// Phase 2 (serial) for one split: targets per image, references per target, exactly the
// planned counts.
void annotate_split(Split split, const SplitPlan& p, const std::vector<Split>& split_of,
                    const std::vector<Rendered>& rendered, const SimulationConfig& cfg, sim::Rng& plan,
                    Annotations& out, SimulationSummary& sum) {
  const int s = static_cast<int>(split);
  std::vector<int> idx;
  for (int i = 0; i < static_cast<int>(split_of.size()); ++i)
    if (split_of[static_cast<std::size_t>(i)] == split) idx.push_back(i);
  std::vector<int> caps;
  for (int i : idx)
    caps.push_back(std::min(kMaxTargetsPerImage,
                            static_cast<int>(rendered[static_cast<std::size_t>(i)].candidates.size())));
  for (std::size_t k = 0; k < idx.size(); ++k)
    if (caps[k] < 1)
      throw std::runtime_error("simulate_dataset: image " + image_name(idx[k]) +
                               " has no describable object");
  const auto per_image = distribute(p.targets[s], caps, 1, plan, "targets");
  const auto per_target =
      distribute(p.pairs[s], std::vector<int>(static_cast<std::size_t>(p.targets[s]), 3), 1, plan, "pairs");
  std::size_t tk = 0;
  for (std::size_t k = 0; k < idx.size(); ++k) {
    const int i = idx[k];
    const Rendered& r = rendered[static_cast<std::size_t>(i)];
    sim::Rng pick(sim::derive_seed(cfg.seed, 0x7A46E7u + static_cast<std::uint64_t>(i)));
    const auto chosen = choose_targets(r, per_image[k], pick);
    const std::string id = image_name(i);
    out.images.push_back(image_record(id, r.graph, split));
    out.objects += static_cast<double>(r.graph.objects.size());
    for (const auto* cnd : chosen) {
      const sim::Object& o = r.graph.object(cnd->id);
      const sim::Furniture& f = r.graph.furniture_of(o.furniture);
      const int nref = per_target[tk++];
      out.samples.push_back(sample_record(
          id, o, f, split, std::vector<std::string>(cnd->refs.begin(), cnd->refs.begin() + nref)));
      if (split == Split::kTrain)
        out.train_rel.push_back(model::relation_features(o.box, f.box, r.graph.width, r.graph.height));
      out.needs += cnd->needs_relation ? 1 : 0;
      out.ambiguous += cnd->ambiguous ? 1 : 0;
      sum.pairs[s] += nref;
    }
    sum.targets[s] += per_image[k];
  }
  sum.images[s] = static_cast<int>(idx.size());
}

// The annotation file's content: images and samples in image order.
json annotation_root(const SimulationConfig& cfg, Annotations& a) {
  auto by_id = [](const json& x, const json& y) {
    return x.at("id").get<std::string>() < y.at("id").get<std::string>();
  };
  std::sort(a.images.begin(), a.images.end(), by_id);
  std::stable_sort(a.samples.begin(), a.samples.end(), [](const json& x, const json& y) {
    return x.at("image").get<std::string>() < y.at("image").get<std::string>();
  });
  const RelationStats st = model::compute_relation_stats(a.train_rel);
  return {{"format", "aben-dataset"},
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
          {"images", a.images},
          {"samples", a.samples}};
}

void write_annotations(const fs::path& ann, const json& root) {
  std::ofstream out(ann, std::ios::binary);
  if (!out) throw std::runtime_error(ann.string() + ": cannot write the annotation file");
  out << root.dump(1) << "\n";
  if (!out) throw std::runtime_error(ann.string() + ": write failed");
}

}  // namespace

std::string SimulationSummary::to_string() const {
  std::ostringstream o;
  int ti = 0, tt = 0, tp = 0;
  for (int s = 0; s < 3; ++s) {
    ti += images[s];
    tt += targets[s];
    tp += pairs[s];
  }
  o << "images " << ti << ", targets " << tt << ", image-sentence pairs " << tp << "\n";
  for (const Split split : kAllSplits) {
    const int s = static_cast<int>(split);
    o << "  " << split_name(split) << ": images " << images[s] << ", targets " << targets[s] << ", pairs "
      << pairs[s] << "\n";
  }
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
  const SplitPlan p = plan_splits(cfg);
  fs::create_directories(out_dir / "images");
  sim::Rng plan(sim::derive_seed(cfg.seed, 0xABE5u));
  const std::vector<Split> split_of = assign_splits(p, cfg.images, plan);
  const std::vector<Rendered> rendered = render_all(cfg, out_dir / "images", progress);

  SimulationSummary sum;
  Annotations a;
  for (const Split split : kAllSplits) annotate_split(split, p, split_of, rendered, cfg, plan, a, sum);
  write_annotations(out_dir / kAnnotationFile, annotation_root(cfg, a));

  const int tt = sum.targets[0] + sum.targets[1] + sum.targets[2];
  sum.objects_per_scene = a.objects / cfg.images;
  sum.needs_relation_share = static_cast<double>(a.needs) / tt;
  sum.type_ambiguous_share = static_cast<double>(a.ambiguous) / tt;
  sum.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return sum;
}

namespace {

// Up to `count` samples with three references, one per image, whose kind alone is ambiguous.
std::vector<const Sample*> preview_samples(const Dataset& ds, int count) {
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
  return picks;
}

// The numbered references, wrapped to `width` pixels.
std::vector<std::string> reference_lines(const std::vector<std::string>& references, int width) {
  std::vector<std::string> lines;
  for (std::size_t r = 0; r < references.size(); ++r) {
    std::string line = std::to_string(r + 1) + ". ";
    std::istringstream words(references[r]);
    std::string w;
    while (words >> w) {
      int base = 0;
      const auto size = cv::getTextSize(line + w, cv::FONT_HERSHEY_SIMPLEX, 0.38, 1, &base);
      if (size.width > width - 8 && line.size() > 4) {
        lines.push_back(line);
        line = "   ";
      }
      line += w + " ";
    }
    lines.push_back(line);
  }
  return lines;
}

// The image downscaled by `scale`, target and source boxed, the references below.
cv::Mat preview_image(const Dataset& ds, const Sample& s, double scale) {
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
  const std::vector<std::string> lines = reference_lines(s.references, shown.cols);
  cv::Mat canvas(shown.rows + 16 * static_cast<int>(lines.size()) + 6, shown.cols, CV_8UC3,
                 cv::Scalar(255, 255, 255));
  shown.copyTo(canvas(cv::Rect(0, 0, shown.cols, shown.rows)));
  for (std::size_t l = 0; l < lines.size(); ++l)
    cv::putText(canvas, lines[l], cv::Point(4, shown.rows + 14 + 16 * static_cast<int>(l)),
                cv::FONT_HERSHEY_SIMPLEX, 0.38, cv::Scalar(20, 20, 20), 1, cv::LINE_AA);
  return canvas;
}

}  // namespace

std::vector<fs::path> write_previews(const Dataset& ds, const fs::path& out_dir, int count, double scale) {
  fs::create_directories(out_dir);
  std::vector<fs::path> out;
  const auto picks = preview_samples(ds, count);
  for (std::size_t k = 0; k < picks.size(); ++k) {
    const fs::path p = out_dir / ("preview_" + std::to_string(k) + ".png");
    if (!cv::imwrite(p.string(), preview_image(ds, *picks[k], scale), {cv::IMWRITE_PNG_COMPRESSION, 9}))
      throw std::runtime_error(p.string() + ": cannot write the preview");
    out.push_back(p);
  }
  return out;
}

}  // namespace aben::data
