// metrics_bench: items per second of each captioning metric for N synthetic items with K
// references each (fetching-instruction-like sentences from a fixed seed), with 1 thread and
// with 2 threads, plus the tokenizer alone as a baseline. Prints one JSON object.
//   metrics_bench [--items 10000] [--refs 3] [--reps 3]
#include <CLI/CLI.hpp>
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <ctime>
#include <functional>
#include <iostream>
#include <nlohmann/json.hpp>
#include <random>

#include "aben/metrics/bleu.hpp"
#include "aben/metrics/cider.hpp"
#include "aben/metrics/corpus.hpp"
#include "aben/metrics/meteor.hpp"
#include "aben/metrics/rouge.hpp"
#include "aben/metrics/tokenizer.hpp"
#include "bench_util.hpp"

namespace {

using namespace aben::metrics;

std::vector<CaptionItem> make_items(int n, int refs, unsigned seed) {
  const std::vector<std::string> verbs = {"bring me", "fetch", "get me", "take",
                                          "hand me",  "grab",  "pick up"};
  const std::vector<std::string> colors = {"blue",  "red",   "yellow", "white",
                                           "black", "green", "gray",   "pink"};
  const std::vector<std::string> objects = {"glass", "teddy bear", "bottle", "x-ray film", "can",
                                            "towel", "remote",     "cup",    "plate",      "box",
                                            "apple", "t-shirt",    "pen"};
  const std::vector<std::string> furniture = {"metal wagon", "couch",   "sofa",  "shelf",
                                              "nightstand",  "counter", "chair", "2nd-floor cabinet",
                                              "drawer",      "bed"};
  const std::vector<std::string> relations = {"next to", "near", "on the left of", "behind", "in front of"};
  const std::vector<std::string> fillers = {"please", "quickly", "kindly", "now", ""};
  std::mt19937 rng(seed);
  auto pick = [&](const std::vector<std::string>& v) {
    return v[std::uniform_int_distribution<std::size_t>(0, v.size() - 1)(rng)];
  };
  auto sentence = [&](const std::string& color, const std::string& obj, const std::string& rel,
                      const std::string& obj2, const std::string& furn) {
    std::string s = pick(fillers);
    s += (s.empty() ? "" : " ") + pick(verbs) + " the " + color + " " + obj;
    if (std::uniform_int_distribution<int>(0, 1)(rng)) s += " " + rel + " the " + obj2;
    s += " on the " + furn + ".";
    return s;
  };
  std::vector<CaptionItem> items;
  items.reserve(static_cast<std::size_t>(n));
  for (int i = 0; i < n; ++i) {
    const auto color = pick(colors), obj = pick(objects), rel = pick(relations), obj2 = pick(objects),
               furn = pick(furniture);
    CaptionItem it;
    it.id = "b" + std::to_string(i);
    // The candidate sometimes gets the colour or the furniture wrong.
    it.candidate = sentence(std::uniform_int_distribution<int>(0, 3)(rng) ? color : pick(colors), obj, rel,
                            obj2, std::uniform_int_distribution<int>(0, 3)(rng) ? furn : pick(furniture));
    for (int k = 0; k < refs; ++k) it.references.push_back(sentence(color, obj, rel, obj2, furn));
    items.push_back(std::move(it));
  }
  return items;
}

struct Timing {
  double wall = 1e300, cpu = 1e300;  // best of the repetitions, seconds
};

// The machine is shared: the best wall time is the least disturbed one; the process CPU
// time (all threads) shows the work itself.
Timing best_of(const std::function<void()>& fn, int reps) {
  Timing t;
  for (int r = 0; r < reps; ++r) {
    const double c0 = aben::bench::cpu_seconds();
    const auto a = std::chrono::steady_clock::now();
    fn();
    t.wall = std::min(t.wall, std::chrono::duration<double>(std::chrono::steady_clock::now() - a).count());
    t.cpu = std::min(t.cpu, aben::bench::cpu_seconds() - c0);
  }
  return t;
}

}  // namespace

int main(int argc, char** argv) {
  int n = 10000, refs = 3, reps = 3;
  CLI::App app{"metrics_bench: items/s of the captioning metrics"};
  app.add_option("--items", n, "Number of items")->capture_default_str();
  app.add_option("--refs", refs, "References per item")->capture_default_str();
  app.add_option("--reps", reps, "Repetitions (the best time is reported)")->capture_default_str();
  CLI11_PARSE(app, argc, argv);

  const auto items = make_items(n, refs, 1);
  std::vector<TokenizedItem> tok;
  for (const auto& it : items) tok.push_back(tokenize_item(it));
  const EncodedCorpus corpus = encode_corpus(tok);

  nlohmann::ordered_json out;
  out["items"] = n;
  out["references_per_item"] = refs;
  out["load_average_1min_before"] = aben::bench::load_average();
  const auto wn0 = std::chrono::steady_clock::now();
  MeteorScorer m15(MeteorOptions::meteor15());
  MeteorScorer mnltk(MeteorOptions::nltk());
  out["wordnet_load_seconds"] = std::chrono::duration<double>(std::chrono::steady_clock::now() - wn0).count();

  auto record = [&](const std::string& name, const std::function<void(int)>& fn) {
    nlohmann::ordered_json row;
    for (int threads : {1, 2}) {
      const Timing t = best_of([&] { fn(threads); }, reps);
      const std::string key = "threads_" + std::to_string(threads);
      row[key + "_items_per_s"] = static_cast<double>(n) / t.wall;
      row[key + "_wall_seconds"] = t.wall;
      row[key + "_cpu_seconds"] = t.cpu;
    }
    row["speedup_2_over_1"] =
        row["threads_2_items_per_s"].get<double>() / row["threads_1_items_per_s"].get<double>();
    out["metrics"][name] = row;
    std::fprintf(stderr, "%-14s %10.0f items/s (1 thread) %10.0f items/s (2 threads)  cpu %.3f s / %.3f s\n",
                 name.c_str(), row["threads_1_items_per_s"].get<double>(),
                 row["threads_2_items_per_s"].get<double>(), row["threads_1_cpu_seconds"].get<double>(),
                 row["threads_2_cpu_seconds"].get<double>());
  };
  volatile double sink = 0;
  record("tokenizer", [&](int) {
    std::size_t total = 0;
    for (const auto& it : items) {
      total += tokenize(it.candidate).size();
      for (const auto& r : it.references) total += tokenize(r).size();
    }
    sink = sink + static_cast<double>(total);
  });
  record("Bleu_1-4", [&](int t) { sink = sink + bleu_score(corpus, t).corpus[3]; });
  record("ROUGE_L", [&](int t) { sink = sink + rouge_l_score(corpus, t).corpus; });
  record("CIDEr-D", [&](int t) { sink = sink + cider_d_score(corpus, t).corpus; });
  record("METEOR 1.5", [&](int t) { sink = sink + m15.score(corpus, t).corpus; });
  record("METEOR nltk", [&](int t) { sink = sink + mnltk.score(corpus, t).corpus; });
  record("score_corpus", [&](int t) {
    ScoreOptions o;
    o.threads = t;
    sink = sink + score_corpus(items, o).cider;
  });
  out["load_average_1min_after"] = aben::bench::load_average();
  std::cout << out.dump(1) << std::endl;
  return 0;
}
