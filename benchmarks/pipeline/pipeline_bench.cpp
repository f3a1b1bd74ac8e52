// pipeline_bench: end-to-end latency (capture publish -> instruction received here) and
// throughput of the real processes (aben-encoder, 1 or 2 aben-decoder, aben-capture) over the
// loopback config, next to the per-stage compute times measured in the same run
// (EncodedFeatures.encode_ms + Instruction.decode_ms). Prints JSON.
//
//   pipeline_bench [--model M] [--backbone B] [--data DIR] [--count N] [--rate HZ]
//                  [--decoders 1,2] [--decoder-args "--batch 8 --batch-wait 10"]
// Defaults: models/backbone.ckpt; models/aben-cpu.ckpt when shipped, otherwise a random-weight
// "cpu"-preset ABEN for that backbone (same compute as a trained one, but it seldom emits EOS
// early, so it decodes to max_length: an upper bound of the decoding time); a 12-image
// simulated data set in a temporary folder.
//   latency mode:    queries at --rate (default 2 Hz, no queueing): median / p99 of capture ->
//                    instruction, against encode + decode compute of the same queries;
//   throughput mode: as fast as the readers take them, instructions per second.
// Each case also reports the decoders' mean batch (processed / batches of their summary lines).
// --hops also reads the queries and the features (latency cases only) and splits each query's
// latency at the times this process first saw them: capture -> query (the image's hop), query ->
// features (the encoder: encode_ms and the rest), features -> instruction (the decoder: decode_ms
// and the rest). Reading the 921,600-byte images costs this process a copy each, so the hop run's
// own latency is a little higher than a plain one.
#include <CLI/CLI.hpp>
#include <algorithm>
#include <chrono>
#include <filesystem>
#include <iostream>
#include <map>
#include <nlohmann/json.hpp>
#include <numeric>
#include <optional>
#include <sstream>

#include "../../tests/components/fixtures.hpp"
#include "../../tests/support/child_process.hpp"
#include "aben/dds/dds.hpp"
#include "component/status.hpp"

namespace {

using namespace std::chrono_literals;
using aben::test::Child;
using json = nlohmann::json;

std::string bin(const std::string& t) { return std::string(ABEN_BENCH_BIN_DIR) + "/" + t; }

double percentile(std::vector<double> v, double p) {
  if (v.empty()) return 0;
  std::sort(v.begin(), v.end());
  const double idx = p * static_cast<double>(v.size() - 1);
  const auto lo = static_cast<std::size_t>(idx);
  const auto hi = std::min(lo + 1, v.size() - 1);
  return v[lo] + (v[hi] - v[lo]) * (idx - static_cast<double>(lo));
}

json run_case(const std::filesystem::path& work, const std::string& model, const std::string& backbone,
              const std::string& data, int decoders, int count, double rate, const std::string& tag,
              const std::vector<std::string>& decoder_args, bool hops) {
  const std::string part = "bench-" + std::to_string(::getpid()) + "-" + tag;
  aben::dds::Participant p;
  aben::dds::Topic<aben::msg::Instruction> topic(p);
  aben::dds::Reader<aben::msg::Instruction> reader(p, topic, aben::dds::qos_reliable_keep_all(), {part});
  std::vector<std::unique_ptr<Child>> kids;
  auto start = [&](std::vector<std::string> argv, const std::string& log) -> Child& {
    argv.insert(argv.begin() + 1, {"--partition", part, "--log-level", "warn"});
    kids.push_back(std::make_unique<Child>(argv, (work / (tag + "-" + log)).string()));
    return *kids.back();
  };
  start({bin("aben-encoder"), "--backbone", backbone}, "encoder");
  std::vector<Child*> decoder_kids;
  for (int d = 0; d < decoders; ++d) {
    std::vector<std::string> argv{bin("aben-decoder"), "--model", model, "--instance",
                                  "decoder#" + std::to_string(d + 1)};
    argv.insert(argv.end(), decoder_args.begin(), decoder_args.end());
    decoder_kids.push_back(&start(argv, "decoder" + std::to_string(d)));
  }
  // The benchmark is the metrics stand-in: it reads the instructions.
  Child& capture = start({bin("aben-capture"), "--dataset", data, "--split", "train", "--limit",
                          std::to_string(count), "--rate", std::to_string(rate), "--run-id", tag,
                          "--wait-for", "encoder,decoder=" + std::to_string(decoders), "--no-progress"},
                         "capture");
  aben::dds::WaitSet ws(p);
  ws.attach(reader.data_condition(), 1);
  // --hops: when this process first saw each request's query and features (now_ns()).
  std::optional<aben::dds::Topic<aben::msg::FetchQuery>> query_topic;
  std::optional<aben::dds::Topic<aben::msg::EncodedFeatures>> features_topic;
  std::optional<aben::dds::Reader<aben::msg::FetchQuery>> queries;
  std::optional<aben::dds::Reader<aben::msg::EncodedFeatures>> features;
  std::map<std::string, std::int64_t> query_seen, features_seen;
  if (hops) {
    query_topic.emplace(p);
    features_topic.emplace(p);
    queries.emplace(p, *query_topic, aben::dds::qos_reliable_keep_all(), std::vector<std::string>{part});
    features.emplace(p, *features_topic, aben::dds::qos_reliable_keep_all(), std::vector<std::string>{part});
    ws.attach(queries->data_condition(), 2);
    ws.attach(features->data_condition(), 3);
  }
  std::vector<double> image_hop, encoder_stage, encoder_rest, decoder_stage, decoder_rest;
  std::vector<double> latency, compute, encode, decode;
  std::chrono::steady_clock::time_point first{}, last{};
  const auto deadline = std::chrono::steady_clock::now() + 600s;
  while (static_cast<int>(latency.size()) < count && std::chrono::steady_clock::now() < deadline) {
    ws.wait(1s);
    if (hops) {
      for (const auto& q : queries->take().samples)
        query_seen.try_emplace(q.request_id, aben::component::now_ns());
      for (const auto& f : features->take().samples)
        features_seen.try_emplace(f.request_id, aben::component::now_ns());
    }
    for (const auto& ins : reader.take().samples) {
      const auto now = std::chrono::steady_clock::now();
      if (hops && query_seen.count(ins.request_id) && features_seen.count(ins.request_id)) {
        const double q = static_cast<double>(query_seen.at(ins.request_id));
        const double f = static_cast<double>(features_seen.at(ins.request_id));
        const double i = static_cast<double>(aben::component::now_ns());
        image_hop.push_back((q - static_cast<double>(ins.capture_time_ns)) / 1e6);
        encoder_stage.push_back((f - q) / 1e6);
        encoder_rest.push_back((f - q) / 1e6 - ins.encode_ms);
        decoder_stage.push_back((i - f) / 1e6);
        decoder_rest.push_back((i - f) / 1e6 - ins.decode_ms);
      }
      if (latency.empty()) first = now;
      last = now;
      latency.push_back(static_cast<double>(aben::component::now_ns() - ins.capture_time_ns) / 1e6);
      encode.push_back(ins.encode_ms);
      decode.push_back(ins.decode_ms);
      compute.push_back(ins.encode_ms + ins.decode_ms);
    }
  }
  (void)capture.wait_for(30s);
  for (auto& k : kids) k->stop();
  double processed = 0, batches = 0;
  for (Child* d : decoder_kids) {
    const auto f = aben::test::summary_fields(d->err(), "batches");
    if (f.count("processed") && f.count("batches")) {
      processed += std::stod(f.at("processed"));
      batches += std::stod(f.at("batches"));
    }
  }
  const double secs = std::chrono::duration<double>(last - first).count();
  const double med_lat = percentile(latency, 0.5), med_cmp = percentile(compute, 0.5);
  json j{{"case", tag},
         {"decoders", decoders},
         {"rate_hz", rate},
         {"received", latency.size()},
         {"latency_ms", {{"median", med_lat}, {"p99", percentile(latency, 0.99)}}},
         {"compute_ms",
          {{"median", med_cmp},
           {"encode_median", percentile(encode, 0.5)},
           {"decode_median", percentile(decode, 0.5)}}},
         {"transport_overhead_ratio", med_cmp > 0 ? med_lat / med_cmp : 0.0},
         {"mean_batch", batches > 0 ? processed / batches : 0.0},
         {"throughput_per_s", secs > 0 ? static_cast<double>(latency.size() - 1) / secs : 0.0}};
  if (hops)
    j["hops_ms"] = {{"measured", image_hop.size()},
                    {"capture_to_query_median", percentile(image_hop, 0.5)},
                    {"query_to_features_median", percentile(encoder_stage, 0.5)},
                    {"query_to_features_minus_encode_ms_median", percentile(encoder_rest, 0.5)},
                    {"features_to_instruction_median", percentile(decoder_stage, 0.5)},
                    {"features_to_instruction_minus_decode_ms_median", percentile(decoder_rest, 0.5)}};
  std::cerr << j.dump() << std::endl;
  return j;
}

}  // namespace

int main(int argc, char** argv) {
  std::string model, backbone = std::string(ABEN_BENCH_SOURCE_DIR) + "/models/backbone.ckpt", data;
  int count = 40;
  double rate = 2;
  CLI::App app{"pipeline_bench: end-to-end latency and throughput of the DDS pipeline (JSON)"};
  app.add_option("--model", model,
                 "ABEN model (default: models/aben-cpu.ckpt, else a random cpu-preset model)");
  app.add_option("--backbone", backbone, "Backbone checkpoint")->capture_default_str();
  app.add_option("--data", data, "Data set (default: a 12-image simulated set in a temporary folder)");
  app.add_option("--count", count, "Queries per case")->capture_default_str();
  app.add_option("--rate", rate, "Query rate of the latency cases")->capture_default_str();
  std::vector<int> decoder_counts{1, 2};
  std::string decoder_args_line;
  app.add_option("--decoders", decoder_counts,
                 "Decoder counts to run (each: a latency and a throughput case)")
      ->delimiter(',')
      ->capture_default_str();
  bool hops = false;
  app.add_flag("--hops", hops,
               "Also split each latency case's latency at the query and the features (see above)");
  app.add_option("--decoder-args", decoder_args_line,
                 "Extra aben-decoder arguments, split at spaces (e.g. \"--batch 8 --batch-wait 10\")");
  CLI11_PARSE(app, argc, argv);
  std::vector<std::string> decoder_args;
  {
    std::istringstream words(decoder_args_line);
    for (std::string w; words >> w;) decoder_args.push_back(w);
  }
  try {
    const auto work = aben::testing::temp_dir("pipeline-bench");
    if (data.empty()) {
      data = (work / "data").string();
      if (!std::filesystem::exists(work / "data" / "annotations.json"))
        aben::testing::make_dataset(work / "data", 12);
    }
    const auto ds = aben::data::load_dataset(data);
    count = std::min<int>(count, static_cast<int>(ds.samples(aben::data::Split::kTrain).size()));
    std::string model_kind = "given";
    if (model.empty()) {
      const auto shipped = std::filesystem::path(ABEN_BENCH_SOURCE_DIR) / "models" / "aben-cpu.ckpt";
      if (std::filesystem::exists(shipped)) {
        model = shipped.string();
        model_kind = "shipped";
      } else {
        // A cpu-preset network for the backbone, random weights.
        const auto bb = aben::vision::NativeBackbone::load(backbone);
        std::vector<std::string> refs;
        for (const auto& s : ds.samples()) refs.insert(refs.end(), s.references.begin(), s.references.end());
        aben::text::WordpieceTrainerOptions vo;
        vo.vocab_size = 1000;
        const auto vocab = aben::text::train_wordpiece(refs, vo);
        const auto sp = aben::text::special_ids(vocab);
        auto cfg = aben::model::AbenConfig::preset("cpu");
        cfg.fit_backbone(bb->channels(), bb->map_size(aben::vision::InputKind::kScene));
        cfg.fit_vocabulary(vocab.size(), sp);
        aben::nn::ParamStore<float> store(5);
        aben::model::Aben<float> net(cfg, store);
        const auto& st = ds.relation_stats();
        model = (work / "random-cpu.ckpt").string();
        aben::model::save_model(model, cfg, vocab.tokens(), store,
                                {{"backbone_id", bb->id()},
                                 {"tokenizer", "wordpiece"},
                                 {"relation_stats", {{"mean", st.mean}, {"std", st.std}}}});
        model_kind = "random cpu preset";
      }
    }
    json out{{"model", model}, {"model_kind", model_kind},          {"backbone", backbone},
             {"count", count}, {"decoder_args", decoder_args_line}, {"cases", json::array()}};
    for (int d : decoder_counts) {
      out["cases"].push_back(run_case(work, model, backbone, data, d, count, rate,
                                      "latency-" + std::to_string(d), decoder_args, hops));
      out["cases"].push_back(run_case(work, model, backbone, data, d, count, 0,
                                      "throughput-" + std::to_string(d), decoder_args, false));
    }
    std::cout << out.dump(2) << std::endl;
    return 0;
  } catch (const std::exception& e) {
    std::cerr << "pipeline_bench: error: " << e.what() << std::endl;
    return 1;
  }
}
