#include "capture/capture.hpp"

#include <unistd.h>

#include <chrono>
#include <fstream>
#include <map>
#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <opencv2/videoio.hpp>
#include <sstream>
#include <stdexcept>
#include <thread>

#include "aben/data/dataset.hpp"
#include "aben/util/log.hpp"
#include "aben/util/progress.hpp"
#include "component/in_flight.hpp"
#include "component/node.hpp"

namespace aben::capture {
namespace {

using json = nlohmann::json;

class DatasetSource : public CaptureSource {
 public:
  DatasetSource(const std::filesystem::path& dir, const std::string& split, std::size_t limit,
                std::size_t offset)
      : ds_(data::load_dataset(dir)), split_(split) {
    samples_ = ds_.samples(data::parse_split(split));
    if (offset >= samples_.size())
      samples_.clear();
    else
      samples_.erase(samples_.begin(), samples_.begin() + static_cast<std::ptrdiff_t>(offset));
    if (limit > 0 && samples_.size() > limit) samples_.resize(limit);
  }
  std::optional<CaptureItem> next() override {
    if (next_ >= samples_.size()) return std::nullopt;
    const data::Sample& s = *samples_[next_++];
    const data::ImageEntry& im = ds_.image_of(s);
    CaptureItem item;
    item.sample_id = s.id;
    try {
      item.image_bgr = cached_image(im);
    } catch (const data::DatasetError& e) {
      // One unreadable image must not end the run: the empty item is rejected and counted.
      item.image_error = e.what();
    }
    item.target = s.target_box;
    item.source = s.source_box;
    item.references = s.references;
    if (im.scene) {
      auto it = scene_json_.find(im.id);
      if (it == scene_json_.end()) it = scene_json_.emplace(im.id, json(*im.scene).dump()).first;
      item.scene_graph_json = it->second;
    }
    return item;
  }
  std::int64_t size() const override { return static_cast<std::int64_t>(samples_.size()); }
  std::string describe() const override {
    return "data set " + ds_.root().string() + " split " + split_ + " (" + std::to_string(samples_.size()) +
           " samples)";
  }

 private:
  // Consecutive samples often share an image: keep the last one decoded.
  const cv::Mat& cached_image(const data::ImageEntry& im) {
    if (im.id != cached_id_) {
      cached_ = ds_.load_image(im);
      cached_id_ = im.id;
    }
    return cached_;
  }
  data::Dataset ds_;
  std::string split_;
  std::vector<const data::Sample*> samples_;
  std::size_t next_ = 0;
  std::map<std::string, std::string> scene_json_;
  std::string cached_id_;
  cv::Mat cached_;
};

Box box_from_json(const json& j, const std::string& field) {
  if (!j.is_array() || j.size() != 4 || !j[0].is_number() || !j[1].is_number() || !j[2].is_number() ||
      !j[3].is_number())
    throw std::invalid_argument(field + ": expected [x, y, w, h]");
  return Box{j[0].get<float>(), j[1].get<float>(), j[2].get<float>(), j[3].get<float>()};
}

class FolderSource : public CaptureSource {
 public:
  FolderSource(const std::filesystem::path& dir, const std::filesystem::path& box_file)
      : dir_(dir), file_(box_file) {
    std::ifstream in(box_file);
    if (!in) throw std::runtime_error(box_file.string() + ": cannot open the box file");
    std::string line;
    int n = 0;
    while (std::getline(in, line)) {
      ++n;
      if (line.find_first_not_of(" \t\r") == std::string::npos) continue;
      const std::string where = box_file.string() + ":" + std::to_string(n);
      try {
        const json j = json::parse(line);
        Entry e;
        e.image = j.at("image").get<std::string>();
        e.target = box_from_json(j.at("target"), where + ": target");
        e.source = box_from_json(j.at("source"), where + ": source");
        e.id = j.value(
            "id", std::filesystem::path(e.image).stem().string() + "_" + std::to_string(entries_.size()));
        if (j.contains("references")) e.references = j.at("references").get<std::vector<std::string>>();
        entries_.push_back(std::move(e));
      } catch (const json::exception& ex) {
        throw std::runtime_error(where + ": " + ex.what());
      } catch (const std::invalid_argument& ex) {
        throw std::runtime_error(ex.what());
      }
    }
  }
  std::optional<CaptureItem> next() override {
    if (next_ >= entries_.size()) return std::nullopt;
    const Entry& e = entries_[next_++];
    CaptureItem item;
    item.sample_id = e.id;
    const auto path = dir_ / e.image;
    item.image_bgr = cv::imread(path.string(), cv::IMREAD_COLOR);
    if (item.image_bgr.empty()) log::warn(path.string(), ": cannot read the image (", file_.string(), ")");
    item.target = e.target;
    item.source = e.source;
    item.references = e.references;
    return item;
  }
  std::int64_t size() const override { return static_cast<std::int64_t>(entries_.size()); }
  std::string describe() const override {
    return "folder " + dir_.string() + " with boxes " + file_.string() + " (" +
           std::to_string(entries_.size()) + " queries)";
  }

 private:
  struct Entry {
    std::string image, id;
    Box target, source;
    std::vector<std::string> references;
  };
  std::filesystem::path dir_, file_;
  std::vector<Entry> entries_;
  std::size_t next_ = 0;
};

class VideoSource : public CaptureSource {
 public:
  VideoSource(const std::string& what, const Box& target, const Box& source, std::size_t limit, int every)
      : what_(what), target_(target), source_(source), limit_(limit), every_(every < 1 ? 1 : every) {
    const bool is_index = !what.empty() && what.find_first_not_of("0123456789") == std::string::npos;
    const bool ok = is_index ? cap_.open(std::stoi(what)) : cap_.open(what);
    if (!ok || !cap_.isOpened()) throw std::runtime_error(what + ": cannot open the video file or camera");
    const double frames = cap_.get(cv::CAP_PROP_FRAME_COUNT);
    if (!is_index && frames > 0) {
      known_ = static_cast<std::int64_t>((frames + every_ - 1) / every_);
      if (limit_ > 0 && known_ > static_cast<std::int64_t>(limit_))
        known_ = static_cast<std::int64_t>(limit_);
    }
  }
  std::optional<CaptureItem> next() override {
    if (limit_ > 0 && produced_ >= limit_) return std::nullopt;
    cv::Mat frame;
    for (int k = 0; k < every_; ++k) {
      if (!cap_.read(frame) || frame.empty()) return std::nullopt;
      ++frame_index_;
    }
    CaptureItem item;
    item.sample_id = "frame" + std::to_string(frame_index_ - 1);
    if (frame.type() == CV_8UC1)
      cv::cvtColor(frame, frame, cv::COLOR_GRAY2BGR);
    else if (frame.type() == CV_8UC4)
      cv::cvtColor(frame, frame, cv::COLOR_BGRA2BGR);
    item.image_bgr = frame;
    item.target = target_;
    item.source = source_;
    ++produced_;
    return item;
  }
  std::int64_t size() const override { return known_; }
  std::string describe() const override { return "video " + what_; }

 private:
  std::string what_;
  cv::VideoCapture cap_;
  Box target_, source_;
  std::size_t limit_, produced_ = 0;
  int every_;
  std::int64_t frame_index_ = 0, known_ = -1;
};

class ImageSource : public CaptureSource {
 public:
  ImageSource(const std::filesystem::path& path, const Box& target, const Box& source, std::size_t repeat)
      : path_(path), target_(target), source_(source), repeat_(repeat) {
    image_ = cv::imread(path.string(), cv::IMREAD_COLOR);
    if (image_.empty()) throw std::runtime_error(path.string() + ": cannot read the image");
  }
  std::optional<CaptureItem> next() override {
    if (done_ >= repeat_) return std::nullopt;
    CaptureItem item;
    item.sample_id = path_.stem().string() + (repeat_ > 1 ? "_" + std::to_string(done_) : "");
    item.image_bgr = image_;
    item.target = target_;
    item.source = source_;
    ++done_;
    return item;
  }
  std::int64_t size() const override { return static_cast<std::int64_t>(repeat_); }
  std::string describe() const override { return "image " + path_.string(); }

 private:
  std::filesystem::path path_;
  cv::Mat image_;
  Box target_, source_;
  std::size_t repeat_, done_ = 0;
};

}  // namespace

std::unique_ptr<CaptureSource> make_dataset_source(const std::filesystem::path& dir, const std::string& split,
                                                   std::size_t limit, std::size_t offset) {
  return std::make_unique<DatasetSource>(dir, split, limit, offset);
}
std::unique_ptr<CaptureSource> make_folder_source(const std::filesystem::path& dir,
                                                  const std::filesystem::path& box_file) {
  return std::make_unique<FolderSource>(dir, box_file);
}
std::unique_ptr<CaptureSource> make_video_source(const std::string& path_or_device, const Box& target,
                                                 const Box& source, std::size_t limit, int every) {
  return std::make_unique<VideoSource>(path_or_device, target, source, limit, every);
}
std::unique_ptr<CaptureSource> make_image_source(const std::filesystem::path& image, const Box& target,
                                                 const Box& source, std::size_t repeat) {
  return std::make_unique<ImageSource>(image, target, source, repeat);
}

std::unique_ptr<CaptureSource> open_source(const SourceChoice& c) {
  if (!c.dataset.empty()) return make_dataset_source(c.dataset, c.split, c.limit, c.offset);
  if (!c.folder.empty()) {
    if (c.boxes.empty()) throw std::invalid_argument("--folder needs --boxes FILE");
    return make_folder_source(c.folder, c.boxes);
  }
  if (c.video.empty() && c.camera.empty() && c.image.empty())
    throw std::invalid_argument("give one input: --dataset, --folder, --video, --camera or --image");
  if (c.target.empty() || c.source.empty())
    throw std::invalid_argument("--video/--camera/--image need --target and --source");
  const Box target = parse_box(c.target, "--target"), source = parse_box(c.source, "--source");
  if (!c.image.empty()) return make_image_source(c.image, target, source, c.repeat);
  return make_video_source(c.video.empty() ? c.camera : c.video, target, source, c.limit, c.every);
}

msg::FetchQuery make_query(const CaptureItem& item, const std::string& run_id, std::uint64_t seq,
                           std::int64_t time_ns, const QueryLimits& limits) {
  if (!item.image_error.empty())
    throw std::invalid_argument("FetchQuery.image: sample '" + item.sample_id + "': " + item.image_error);
  if (item.image_bgr.empty())
    throw std::invalid_argument("FetchQuery.image: sample '" + item.sample_id +
                                "' has no image (unreadable file?)");
  if (item.image_bgr.type() != CV_8UC3)
    throw std::invalid_argument("FetchQuery.image: sample '" + item.sample_id +
                                "' is not an 8-bit 3-channel image");
  if (item.image_bgr.cols > limits.max_side || item.image_bgr.rows > limits.max_side)
    throw std::invalid_argument("FetchQuery.image: sample '" + item.sample_id + "' is oversized (" +
                                std::to_string(item.image_bgr.cols) + "x" +
                                std::to_string(item.image_bgr.rows) + ", limit " +
                                std::to_string(limits.max_side) + " per side)");
  msg::FetchQuery q;
  q.request_id = run_id + "/" + std::to_string(seq);
  q.run_id = run_id;
  q.seq = seq;
  q.sample_id = item.sample_id;
  cv::cvtColor(item.image_bgr, q.image, cv::COLOR_BGR2RGB);
  q.encoding = msg::PixelEncoding::kRgb8;
  q.target = item.target;
  q.source = item.source;
  q.references = item.references;
  q.scene_graph_json = item.scene_graph_json;
  q.capture_time_ns = time_ns;
  msg::validate(q);
  return q;
}

Box parse_box(const std::string& text, const std::string& field) {
  std::stringstream ss(text);
  float v[4];
  char sep = 0;
  for (int i = 0; i < 4; ++i) {
    if (!(ss >> v[i])) throw std::invalid_argument(field + ": expected x,y,w,h, got '" + text + "'");
    if (i < 3 && (!(ss >> sep) || sep != ','))
      throw std::invalid_argument(field + ": expected x,y,w,h, got '" + text + "'");
  }
  std::string rest;
  if (ss >> rest) throw std::invalid_argument(field + ": trailing text in '" + text + "'");
  return Box{v[0], v[1], v[2], v[3]};
}

namespace {

// The non-empty parts of "a,b,,c".
std::vector<std::string> comma_list(const std::string& text) {
  std::vector<std::string> parts;
  std::stringstream ss(text);
  for (std::string part; std::getline(ss, part, ',');)
    if (!part.empty()) parts.push_back(part);
  return parts;
}

}  // namespace

std::vector<Fault> parse_faults(const std::string& text) {
  std::vector<Fault> out;
  for (const std::string& part : comma_list(text)) {
    if (part == "image")
      out.push_back(Fault::kCorruptImage);
    else if (part == "box")
      out.push_back(Fault::kBoxOutside);
    else if (part == "features")
      out.push_back(Fault::kWrongSizeFeatures);
    else
      throw std::invalid_argument("--inject-faults: unknown fault '" + part +
                                  "' (expected image, box, features)");
  }
  return out;
}

namespace {

using Clock = std::chrono::steady_clock;

std::chrono::nanoseconds until(Clock::time_point deadline) {
  return std::chrono::duration_cast<std::chrono::nanoseconds>(deadline - Clock::now());
}

// The answers (Instructions) that free the slots of the in-flight window. Read as an observer:
// every answer is seen, and reading never throttles the decoders.
class AnswerWatch {
 public:
  AnswerWatch(component::Node& node, const CaptureConfig& c)
      : node_(node),
        topic_(node.participant()),
        answers_(node.participant(), topic_,
                 dds::reader_qos(dds::topics::kInstruction, dds::ReaderRole::kObserver), node.partitions()),
        waitset_(node.participant()),
        window_(c.window, std::chrono::duration_cast<std::chrono::milliseconds>(
                              std::chrono::duration<double>(c.answer_timeout_s))),
        answer_timeout_s_(c.answer_timeout_s) {
    waitset_.attach(answers_.data_condition(), kAnswers);
    node.attach_stop(waitset_, kStop);
  }

  const dds::Reader<msg::Instruction>& reader() const { return answers_; }
  void sent(const std::string& request_id) { window_.sent(request_id, Clock::now()); }

  // Blocks while the window is full. Returns false when a stop was requested first.
  bool wait_for_slot() {
    take_answers();
    while (window_.full()) {
      if (node_.stop_requested()) return false;
      const auto expiry =
          std::chrono::duration_cast<std::chrono::nanoseconds>(window_.until_next_expiry(Clock::now()));
      waitset_.wait(
          std::min({node_.heartbeat(), expiry, std::chrono::nanoseconds(std::chrono::milliseconds(250))}));
      take_answers();
    }
    return true;
  }
  std::uint64_t unanswered() const { return unanswered_; }
  std::size_t in_flight() const { return window_.size(); }

 private:
  enum : dds_attach_t { kAnswers = 1, kStop };

  void take_answers() {
    answers_.take_all([&](msg::Instruction&& i) { window_.answered(i.request_id); },
                      [](const std::string&) {});  // a malformed answer is the metrics' to count
    for (const auto& id : window_.expire(Clock::now())) {
      ++unanswered_;
      log::warn("query '", id, "' unanswered after ", answer_timeout_s_,
                " s: freeing its window slot (--answer-timeout)");
    }
  }

  component::Node& node_;
  dds::Topic<msg::Instruction> topic_;
  dds::Reader<msg::Instruction> answers_;
  dds::WaitSet waitset_;
  component::InFlightWindow window_;
  double answer_timeout_s_;
  std::uint64_t unanswered_ = 0;
};

// Heartbeats say the components run; their readers must also have matched our writers, or the
// first samples (volatile durability) would miss them. Likewise the decoders' writers must have
// matched our reader of answers, or the first answers would not free their slots.
void wait_for_matched_readers(const CaptureConfig& c, dds::Writer<msg::FetchQuery>& queries,
                              dds::Writer<msg::RunControl>& control, const AnswerWatch& answers,
                              Clock::time_point deadline) {
  if (!c.wait_for.empty()) {
    int query_readers = 0, control_readers = 0, answer_writers = 0;
    for (const auto& w : c.wait_for) {
      if (w.kind == "encoder" || w.kind == "metrics") query_readers += w.count;
      if (w.kind == "metrics") control_readers += w.count;
      if (w.kind == "decoder") answer_writers += w.count;
    }
    if (!queries.wait_for_readers(static_cast<std::uint32_t>(query_readers), until(deadline)) ||
        !control.wait_for_readers(static_cast<std::uint32_t>(control_readers), until(deadline)) ||
        !answers.reader().wait_for_writers(static_cast<std::uint32_t>(answer_writers), until(deadline)))
      throw std::runtime_error(
          "the readers of the components asked for with --wait-for did not match within " +
          std::to_string(c.wait_timeout_s) + " s");
  }
  if (c.wait_readers > 0) {
    log::info("waiting for ", c.wait_readers, " reader(s) on '", queries.topic_name(), "'");
    if (!queries.wait_for_readers(static_cast<std::uint32_t>(c.wait_readers), until(deadline)) ||
        !control.wait_for_readers(static_cast<std::uint32_t>(c.wait_readers), until(deadline)))
      throw std::runtime_error("no " + std::to_string(c.wait_readers) + " reader(s) matched on " +
                               queries.topic_name() + " within " + std::to_string(c.wait_timeout_s) + " s");
  }
}

// The malformed samples of --inject-faults, written once after the first valid query (whose
// image size they copy) on a run id of their own, so the real run stays clean.
class FaultInjector {
 public:
  FaultInjector(component::Node& node, const std::vector<Fault>& faults) : node_(node), faults_(faults) {
    if (faults_.empty()) return;
    features_topic_.emplace(node.participant());
    bad_features_.emplace(node.participant(), *features_topic_,
                          dds::writer_qos(dds::topics::kEncodedFeatures), node.partitions());
  }

  // Returns how many samples it wrote (0 after the first call).
  std::uint64_t after_query(const msg::FetchQuery& q, dds::Writer<msg::FetchQuery>& queries) {
    if (done_ || faults_.empty()) return 0;
    done_ = true;
    for (Fault f : faults_) {
      if (f == Fault::kWrongSizeFeatures)
        node_.write_blocking(*bad_features_, wrong_size_features(q));
      else
        queries.write_raw(*malformed_query(q, f));
    }
    log::info("injected ", faults_.size(), " malformed sample(s)");
    return faults_.size();
  }

 private:
  msg::EncodedFeatures wrong_size_features(const msg::FetchQuery& q) const {
    msg::EncodedFeatures bad;
    bad.request_id = q.run_id + "-fault/features";
    bad.run_id = q.run_id + "-fault";
    bad.image_width = q.image.cols;
    bad.image_height = q.image.rows;
    bad.target = q.target;
    bad.source = q.source;
    bad.target_feature = Eigen::VectorXf::Ones(3);
    bad.source_feature = Eigen::VectorXf::Ones(3);
    bad.x_rel = Eigen::VectorXf::Zero(15);
    bad.backbone_id = "fault-injection";
    bad.worker_id = node_.status().instance_id();
    bad.capture_time_ns = component::now_ns();
    return bad;
  }

  static dds::Sample<aben_FetchQuery> malformed_query(const msg::FetchQuery& q, Fault f) {
    msg::FetchQuery bq = q;
    bq.request_id = q.run_id + "-fault/" + (f == Fault::kCorruptImage ? "image" : "box");
    bq.run_id = q.run_id + "-fault";
    auto raw = dds::to_msg(bq);
    if (f == Fault::kCorruptImage) {
      std::vector<unsigned char> bytes(q.image.total() * 3 - 7, 0x5a);
      dds::set_bytes(raw->image.data, bytes.data(), bytes.size());
    } else {
      raw->target.x = static_cast<float>(q.image.cols);  // starts at the right edge: outside
    }
    return raw;
  }

  component::Node& node_;
  std::vector<Fault> faults_;
  std::optional<dds::Topic<msg::EncodedFeatures>> features_topic_;
  std::optional<dds::Writer<msg::EncodedFeatures>> bad_features_;
  bool done_ = false;
};

// Sleeps until the index-th query is due at --rate (no pacing at rate 0).
void pace(double rate_hz, Clock::time_point start, std::uint64_t index) {
  if (rate_hz <= 0) return;
  const std::chrono::duration<double> period(1.0 / rate_hz);
  std::this_thread::sleep_until(
      start + std::chrono::duration_cast<Clock::duration>(period * static_cast<double>(index)));
}

}  // namespace

CaptureSummary run_capture(CaptureSource& source, const CaptureConfig& c) {
  component::Node node(msg::ComponentKind::kCapture, c.common, c.handle_signals);
  auto& part = node.participant();
  const auto& parts = node.partitions();
  dds::Topic<msg::FetchQuery> query_topic(part);
  dds::Topic<msg::RunControl> control_topic(part);
  dds::Writer<msg::FetchQuery> queries(part, query_topic, dds::writer_qos(dds::topics::kFetchQuery), parts);
  dds::Writer<msg::RunControl> control(part, control_topic, dds::writer_qos(dds::topics::kRunControl), parts);
  FaultInjector faults(node, c.faults);
  AnswerWatch answers(node, c);

  CaptureSummary s;
  s.run_id = c.run_id.empty() ? "run-" + std::to_string(component::now_ns() / 1000000000) + "-" +
                                    std::to_string(::getpid())
                              : c.run_id;
  msg::validate_run_id(s.run_id, "--run-id");
  node.set_state(msg::ComponentState::kStarting);
  const auto wait =
      std::chrono::duration_cast<std::chrono::nanoseconds>(std::chrono::duration<double>(c.wait_timeout_s));
  const auto deadline = Clock::now() + wait;
  if (!c.wait_for.empty() && !component::wait_for_components(node, c.wait_for, deadline)) {
    s.interrupted = true;
    return s;
  }
  wait_for_matched_readers(c, queries, control, answers, deadline);

  node.set_state(msg::ComponentState::kRunning);
  msg::RunControl rc;
  rc.run_id = s.run_id;
  rc.kind = msg::RunControlKind::kStart;
  rc.query_count = source.size() > 0 ? static_cast<std::uint32_t>(source.size()) : 0;
  rc.description = source.describe();
  rc.time_ns = component::now_ns();
  node.write_blocking(control, rc, false);
  log::info("run '", s.run_id, "': ", source.describe());

  std::unique_ptr<ProgressBar> bar;
  if (c.progress) bar = std::make_unique<ProgressBar>("capture", source.size() > 0 ? source.size() : 0);
  const auto start = Clock::now();
  std::uint64_t seq = 0, index = 0;
  while (!node.stop_requested()) {
    std::optional<CaptureItem> item = source.next();
    if (!item) break;
    pace(c.rate_hz, start, index++);
    const auto t0 = Clock::now();
    msg::FetchQuery q;
    try {
      q = make_query(*item, s.run_id, seq, component::now_ns(), c.limits);
    } catch (const std::invalid_argument& e) {
      ++s.rejected;
      node.status().rejected(e.what());
      log::warn("sample '", item->sample_id, "' rejected: ", e.what());
      if (bar) bar->advance(1);
      continue;
    }
    if (!answers.wait_for_slot() || !node.write_blocking(queries, q)) break;
    answers.sent(q.request_id);
    ++seq;
    ++s.published;
    node.status().processed(std::chrono::duration<double, std::milli>(Clock::now() - t0).count());
    node.heartbeat();
    s.faults_injected += faults.after_query(q, queries);
    if (bar) bar->advance(1);
  }
  if (bar) bar->finish();
  s.interrupted = node.stop_requested();
  rc.kind = msg::RunControlKind::kEnd;
  rc.query_count = static_cast<std::uint32_t>(s.published);
  rc.time_ns = component::now_ns();
  node.write_blocking(control, rc, false);
  s.acked = queries.wait_for_acks(wait) && control.wait_for_acks(wait);
  s.seconds = std::chrono::duration<double>(Clock::now() - start).count();
  s.unanswered = answers.unanswered();
  node.set_state(msg::ComponentState::kStopped);
  log::info("run '", s.run_id, "': published ", s.published, " queries (", s.rejected, " rejected) in ",
            s.seconds, " s", s.interrupted ? " (interrupted)" : "");
  return s;
}

}  // namespace aben::capture
