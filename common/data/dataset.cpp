#include "aben/data/dataset.hpp"

#include <climits>
#include <cmath>
#include <cstdint>
#include <fstream>
#include <iterator>
#include <map>
#include <nlohmann/json.hpp>
#include <set>
#include <sstream>

#include "aben/sim/vocabulary.hpp"
#include "aben/util/enum_names.hpp"

namespace aben::data {

const char* split_name(Split s) {
  static constexpr const char* kNames[] = {"train", "val", "test"};  // indexed by Split
  static_assert(std::size(kNames) == static_cast<std::size_t>(Split::kTest) + 1);
  return util::enum_name(s, kNames);
}

Split parse_split(std::string_view name) {
  if (name == "train") return Split::kTrain;
  if (name == "val" || name == "validation") return Split::kVal;
  if (name == "test") return Split::kTest;
  throw std::invalid_argument("unknown split '" + std::string(name) + "' (expected train, val or test)");
}

std::vector<const Sample*> Dataset::samples(Split split) const {
  std::vector<const Sample*> out;
  for (const auto& s : samples_)
    if (s.split == split) out.push_back(&s);
  return out;
}

std::size_t Dataset::num_pairs() const {
  std::size_t n = 0;
  for (const auto& s : samples_) n += s.references.size();
  return n;
}

std::size_t Dataset::num_pairs(Split split) const {
  std::size_t n = 0;
  for (const auto& s : samples_)
    if (s.split == split) n += s.references.size();
  return n;
}

RelationFeatures Dataset::relation_features(const Sample& s) const {
  const auto& im = image_of(s);
  return model::relation_features(s.target_box, s.source_box, im.width, im.height);
}

RelationFeatures Dataset::standardised_relation_features(const Sample& s) const {
  return model::standardise(relation_features(s), relation_stats_);
}

RelationStats training_relation_stats(const Dataset& ds) {
  std::vector<RelationFeatures> f;
  for (const auto* s : ds.samples(Split::kTrain)) f.push_back(ds.relation_features(*s));
  return model::compute_relation_stats(f);
}

namespace {

using nlohmann::json;

// Field access that names the file, the record and the field on failure.
struct Ctx {
  std::string file;
  std::string where;  // "samples[3] (img0001_t0)"
  [[noreturn]] void fail(const std::string& field, const std::string& what) const {
    throw DatasetError(file + ": " + where + (field.empty() ? "" : ": field '" + field + "'") + ": " + what);
  }
  const json& at(const json& j, const std::string& field) const {
    if (!j.is_object()) fail("", "expected a JSON object");
    const auto it = j.find(field);
    if (it == j.end()) fail(field, "missing");
    return *it;
  }
  std::string str(const json& j, const std::string& field, bool non_empty = true) const {
    const json& v = at(j, field);
    if (!v.is_string()) fail(field, "expected a string");
    auto s = v.get<std::string>();
    if (non_empty && s.empty()) fail(field, "empty string");
    return s;
  }
  int integer(const json& j, const std::string& field) const {
    const json& v = at(j, field);
    if (!v.is_number_integer()) fail(field, "expected an integer");
    // get<int>() wraps: a width of 4294967936 would be read as 640.
    const bool fits = v.is_number_unsigned()
                          ? v.get<std::uint64_t>() <= INT_MAX
                          : v.get<std::int64_t>() >= INT_MIN && v.get<std::int64_t>() <= INT_MAX;
    if (!fits) fail(field, "integer " + v.dump() + " is out of range");
    return static_cast<int>(v.get<std::int64_t>());
  }
  Box box(const json& j, const std::string& field, int w, int h) const {
    const json& v = at(j, field);
    try {
      const Box b = sim::box_from_json(v, field);
      validate_box(b, w, h, field);
      return b;
    } catch (const std::invalid_argument& e) {
      fail("", e.what());
    }
  }
  std::vector<std::string> strings(const json& j, const std::string& field) const {
    const json& v = at(j, field);
    if (!v.is_array()) fail(field, "expected an array of strings");
    std::vector<std::string> out;
    for (const auto& e : v) {
      if (!e.is_string()) fail(field, "expected an array of strings");
      out.push_back(e.get<std::string>());
    }
    return out;
  }
};

RelationFeatures floats15(const Ctx& c, const json& j, const std::string& field) {
  const json& v = c.at(j, field);
  if (!v.is_array() || v.size() != kRelationDim) c.fail(field, "expected an array of 15 numbers");
  RelationFeatures out{};
  for (std::size_t i = 0; i < out.size(); ++i) {
    if (!v[i].is_number()) c.fail(field, "expected an array of 15 numbers");
    out[i] = v[i].get<float>();
    if (!std::isfinite(out[i])) c.fail(field, "non-finite value");
  }
  return out;
}

int label_id(const Ctx& c, const std::vector<std::string>& vocab, const std::string& label,
             const std::string& field, const char* vocab_name) {
  const int id = sim::index_of(vocab, label);
  if (id < 0) c.fail(field, "label '" + label + "' is not in vocabulary." + vocab_name);
  return id;
}

json read_annotation_file(const std::filesystem::path& dir, const std::string& fname) {
  std::ifstream in(dir / kAnnotationFile, std::ios::binary);
  if (!in)
    throw DatasetError(fname + ": cannot open the annotation file (is " + dir.string() + " a data set?)");
  try {
    return json::parse(in);
  } catch (const json::exception& e) {  // parse_error, and out_of_range for a number like 1e999
    throw DatasetError(fname + ": malformed JSON: " + e.what());
  }
}

// The array `name` of the top level.
const json& records(Ctx& c, const json& root, const char* name) {
  c.where = "top level";
  const json& v = c.at(root, name);
  if (!v.is_array()) c.fail(name, "expected an array");
  return v;
}

// Enters record i of array `name` for the error messages and returns its id, which must be new.
template <typename Ids>
std::string enter_record(Ctx& c, const json& j, const char* array, std::size_t i, const char* noun,
                         const Ids& ids) {
  c.where = std::string(array) + "[" + std::to_string(i) + "]";
  std::string id = c.str(j, "id");
  c.where += " (" + id + ")";
  if (ids.count(id)) c.fail("id", std::string("duplicate ") + noun + " id");
  return id;
}

Split read_split(const Ctx& c, const json& j) {
  try {
    return parse_split(c.str(j, "split"));
  } catch (const std::invalid_argument& e) {
    c.fail("split", e.what());
  }
}

// The labelled boxes of a simulated image, from its scene graph.
void read_scene(const Ctx& c, const json& j, const Dataset& ds, ImageEntry& im) {
  try {
    im.scene = j.at("scene").get<sim::SceneGraph>();
    im.scene->validate();
  } catch (const std::exception& e) {
    c.fail("scene", e.what());
  }
  if (im.scene->width != im.width || im.scene->height != im.height)
    c.fail("scene", "scene size differs from the image size");
  for (const auto& o : im.scene->objects)
    im.objects.push_back(
        LabeledBox{o.id, o.box, o.kind, o.colour,
                   label_id(c, ds.object_kinds(), o.kind, "scene.objects.kind", "object_kinds"),
                   label_id(c, ds.colours(), o.colour, "scene.objects.colour", "colours")});
  for (const auto& f : im.scene->furniture)
    im.furniture.push_back(
        LabeledBox{f.id, f.box, f.kind, f.finish,
                   label_id(c, ds.furniture_kinds(), f.kind, "scene.furniture.kind", "furniture_kinds"),
                   sim::index_of(ds.colours(), f.finish)});
}

// The labelled boxes of an image without a scene graph, from its "objects" list.
void read_listed_objects(const Ctx& c, const json& j, const Dataset& ds, ImageEntry& im) {
  const json& objs = j.at("objects");
  if (!objs.is_array()) c.fail("objects", "expected an array");
  for (std::size_t k = 0; k < objs.size(); ++k) {
    const std::string f = "objects[" + std::to_string(k) + "]";
    LabeledBox lb;
    lb.kind = c.str(objs[k], "kind");
    lb.colour = c.str(objs[k], "colour");
    lb.box = c.box(objs[k], "box", im.width, im.height);
    lb.kind_id = label_id(c, ds.object_kinds(), lb.kind, f + ".kind", "object_kinds");
    lb.colour_id = label_id(c, ds.colours(), lb.colour, f + ".colour", "colours");
    im.objects.push_back(lb);
  }
}

ImageEntry read_image(const Ctx& c, const json& j, std::string id, const std::filesystem::path& dir,
                      const Dataset& ds) {
  namespace fs = std::filesystem;
  ImageEntry im;
  im.id = std::move(id);
  const std::string rel = c.str(j, "file");
  im.path = fs::absolute(dir / rel);
  if (!fs::is_regular_file(im.path)) c.fail("file", "image file " + im.path.string() + " does not exist");
  im.width = c.integer(j, "width");
  im.height = c.integer(j, "height");
  if (im.width <= 0 || im.height <= 0) c.fail("width", "non-positive image size");
  im.split = read_split(c, j);
  if (j.contains("scene"))
    read_scene(c, j, ds, im);
  else if (j.contains("objects"))
    read_listed_objects(c, j, ds, im);
  return im;
}

// A sample that names a scene object must agree with the scene about it.
void check_against_scene(const Ctx& c, const Sample& s, const ImageEntry& im) {
  const sim::Object* o = nullptr;
  for (const auto& ob : im.scene->objects)
    if (ob.id == s.target_id) o = &ob;
  if (!o) c.fail("target_id", "no object " + std::to_string(s.target_id) + " in the scene of " + im.id);
  if (!(o->box == s.target_box))
    c.fail("target_box", "differs from the scene's box of object " + std::to_string(o->id));
  if (o->kind != s.target_kind || o->colour != s.target_colour)
    c.fail("target", "labels differ from the scene's object " + std::to_string(o->id));
  if (s.source_id >= 0 && o->furniture != s.source_id)
    c.fail("source_id", "the target stands on furniture " + std::to_string(o->furniture));
}

Sample read_sample(const Ctx& c, const json& j, std::string id, const Dataset& ds,
                   const std::map<std::string, std::size_t>& image_index) {
  Sample s;
  s.id = std::move(id);
  const std::string image_id = c.str(j, "image");
  const auto it = image_index.find(image_id);
  if (it == image_index.end()) c.fail("image", "unknown image id '" + image_id + "'");
  s.image_index = it->second;
  const ImageEntry& im = ds.images()[s.image_index];
  s.split = read_split(c, j);
  if (s.split != im.split)
    c.fail("split", std::string("sample is in '") + split_name(s.split) + "' but its image is in '" +
                        split_name(im.split) + "'");
  s.target_box = c.box(j, "target_box", im.width, im.height);
  s.source_box = c.box(j, "source_box", im.width, im.height);
  s.target_id = j.contains("target_id") ? c.integer(j, "target_id") : -1;
  s.source_id = j.contains("source_id") ? c.integer(j, "source_id") : -1;
  const json& t = c.at(j, "target");
  s.target_kind = c.str(t, "kind");
  s.target_colour = c.str(t, "colour");
  s.target_kind_id = label_id(c, ds.object_kinds(), s.target_kind, "target.kind", "object_kinds");
  s.target_colour_id = label_id(c, ds.colours(), s.target_colour, "target.colour", "colours");
  const json& src = c.at(j, "source");
  s.source_kind = c.str(src, "kind");
  s.source_finish = src.contains("finish") ? c.str(src, "finish", false) : std::string();
  s.source_kind_id = label_id(c, ds.furniture_kinds(), s.source_kind, "source.kind", "furniture_kinds");
  s.references = c.strings(j, "references");
  if (s.references.empty()) c.fail("references", "no reference sentence");
  for (std::size_t r = 0; r < s.references.size(); ++r) {
    const auto& ref = s.references[r];
    if (ref.find_first_not_of(" \t\r\n") == std::string::npos)
      c.fail("references[" + std::to_string(r) + "]", "empty reference");
  }
  if (im.scene && s.target_id >= 0) check_against_scene(c, s, im);
  return s;
}

}  // namespace

Dataset load_dataset(const std::filesystem::path& dir) {
  const std::string fname = (dir / kAnnotationFile).string();
  const json root = read_annotation_file(dir, fname);
  Dataset ds;
  ds.root_ = std::filesystem::absolute(dir);
  Ctx c{fname, "top level"};
  if (!root.is_object()) c.fail("", "expected a JSON object");
  const json& vocab = c.at(root, "vocabulary");
  c.where = "vocabulary";
  ds.object_kinds_ = c.strings(vocab, "object_kinds");
  ds.colours_ = c.strings(vocab, "colours");
  ds.furniture_kinds_ = c.strings(vocab, "furniture_kinds");

  c.where = "relation_stats";
  const json& rs = c.at(root, "relation_stats");
  ds.relation_stats_.mean = floats15(c, rs, "mean");
  ds.relation_stats_.std = floats15(c, rs, "std");
  for (float s : ds.relation_stats_.std)
    if (!(s > 0)) c.fail("std", "standard deviations must be > 0");

  std::map<std::string, std::size_t> image_index;
  const json& images = records(c, root, "images");
  for (std::size_t i = 0; i < images.size(); ++i) {
    std::string id = enter_record(c, images[i], "images", i, "image", image_index);
    image_index[id] = ds.images_.size();
    ds.images_.push_back(read_image(c, images[i], std::move(id), dir, ds));
  }
  std::set<std::string> sample_ids;
  const json& samples = records(c, root, "samples");
  for (std::size_t i = 0; i < samples.size(); ++i) {
    std::string id = enter_record(c, samples[i], "samples", i, "sample", sample_ids);
    sample_ids.insert(id);
    ds.samples_.push_back(read_sample(c, samples[i], std::move(id), ds, image_index));
  }
  return ds;
}

}  // namespace aben::data
