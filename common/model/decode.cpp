// Aben<T>::Impl::generate: greedy and beam-search decoding with the generation branch's P_g.
// Every live hypothesis is one column of the step's batch; after each step the columns are
// gathered (beam reordering, finished samples dropped), so a batch decodes with one GEMM per layer
// and step. BatchNorm runs in inference mode, so the columns do not interact.
#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>

#include "aben/model/aben_impl.hpp"
#include "aben/nn/activations.hpp"

namespace aben::model {
namespace {

// Columns of a decoding state, one per live hypothesis.
template <typename T>
struct Columns {
  nn::Mat<T> h_prev;               // (H, L) h_{k-1} (top layer)
  nn::LstmState<T> state;          // per layer (H, L)
  std::vector<nn::Mat<T>> window;  // N x (H, L): slot t = h_{k-N+t}
  std::vector<nn::Index> sample;   // (L) sample index of each column
};

template <typename T>
nn::Mat<T> gather(const nn::Mat<T>& m, const std::vector<nn::Index>& from, nn::Index block = 1) {
  nn::Mat<T> out(m.rows(), static_cast<nn::Index>(from.size()) * block);
  for (std::size_t j = 0; j < from.size(); ++j)
    out.middleCols(static_cast<nn::Index>(j) * block, block) = m.middleCols(from[j] * block, block);
  return out;
}

struct Hyp {
  std::vector<int> ids;
  double log_prob = 0;
  std::vector<std::vector<float>> lin, vis;  // per step: N and P attention values
  bool ended = false;
};

double normalised(const Hyp& h, double alpha) {
  const double len = static_cast<double>(h.ids.size() + (h.ended ? 1 : 0));
  return alpha == 0.0 ? h.log_prob : h.log_prob / std::pow(std::max(1.0, len), alpha);
}

}  // namespace

template <typename T>
std::vector<Generation> Aben<T>::Impl::generate(const AbenBatch<T>& batch, const DecodeOptions& options) {
  check_batch(batch, false);
  nn::require(options.beam_width >= 1, "Aben::generate",
              "beam_width must be at least 1, got " + std::to_string(options.beam_width));
  nn::require(options.max_length >= 0, "Aben::generate",
              "max_length must be non-negative, got " + std::to_string(options.max_length));
  nn::require(std::isfinite(options.length_alpha) && options.length_alpha >= 0.0, "Aben::generate",
              "length_alpha must be finite and non-negative");
  nn::require(!options.sample || (options.beam_width == 1 && !options.force_beam), "Aben::generate",
              "sampling draws one sequence per sample: beam_width must be 1");
  nn::require(!options.sample || (std::isfinite(options.temperature) && options.temperature > 0.0),
              "Aben::generate", "the sampling temperature must be positive and finite");
  nn::Rng draws(options.seed);
  const nn::Index b = batch.size();
  if (b == 0) return {};
  const nn::Index max_len = options.max_length > 0 ? options.max_length : config.max_length;
  const nn::Index n = config.context, hid = config.hidden, beam = options.beam_width;
  const nn::Index v = config.vocab_size;

  const Mat xe = nn::tanh_forward<T>(enc.forward(encode_input(batch)));
  const Mat vf_all = pooled_scene(batch.scene);
  const Mat a0_all = vab_conv[0]->forward(vf_all, nn::Spatial{config.vab_map_h(), config.vab_map_w()});
  const Mat weff = vab_weff();

  Columns<T> cols;
  cols.h_prev = xe;
  for (nn::Index l = 0; l < config.lstm_layers; ++l) {
    cols.state.h.push_back(xe);
    cols.state.c.push_back(Mat::Zero(hid, b));
  }
  cols.window.assign(static_cast<std::size_t>(n), xe);
  for (nn::Index i = 0; i < b; ++i) cols.sample.push_back(i);
  std::vector<Hyp> live(static_cast<std::size_t>(b));
  std::vector<std::vector<Hyp>> finished(static_cast<std::size_t>(b));

  StepOutput<T> out;
  Mat context;
  std::vector<int> ids(static_cast<std::size_t>(b), config.bos_id);
  for (nn::Index s = 0; s <= max_len && !live.empty(); ++s) {
    const nn::Index cols_n = static_cast<nn::Index>(live.size());
    context.resize(hid, n * cols_n);
    for (nn::Index t = 0; t < n; ++t)
      for (nn::Index j = 0; j < cols_n; ++j)
        context.col(j * n + t) = cols.window[static_cast<std::size_t>(t)].col(j);
    const Mat vf = gather<T>(vf_all, cols.sample, pixels);
    const Mat a0 = gather<T>(a0_all, cols.sample, pixels);
    nn::LstmState<T> next;
    step(ids, vf, a0, weff, cols.h_prev, cols.state, next, context, nullptr, false, nullptr, out,
         /*side_heads=*/false);
    Mat logp = nn::log_softmax<T>(out.logit_g);
    // [PAD] and BOS are never targets: never emit them.
    logp.row(config.pad_id).setConstant(-std::numeric_limits<T>::infinity());
    logp.row(config.bos_id).setConstant(-std::numeric_limits<T>::infinity());

    // Choose successors: (column, token) pairs.
    struct Choice {
      nn::Index col;
      int token;
      double score;
    };
    std::vector<Choice> chosen;
    if (options.sample) {
      for (nn::Index j = 0; j < cols_n; ++j) {
        const auto p =
            ((logp.col(j).array() - logp.col(j).maxCoeff()) / static_cast<T>(options.temperature)).exp();
        double u = draws.uniform() * static_cast<double>(p.sum());
        nn::Index tok = 0;
        for (; tok + 1 < v; ++tok) {
          u -= static_cast<double>(p(tok));
          if (u < 0) break;
        }
        while (!std::isfinite(static_cast<double>(logp(tok, j)))) --tok;  // rounding ran past the end
        chosen.push_back(
            {j, static_cast<int>(tok), live[static_cast<std::size_t>(j)].log_prob + logp(tok, j)});
      }
    } else if (beam == 1 && !options.force_beam) {
      for (nn::Index j = 0; j < cols_n; ++j) {
        nn::Index best = 0;
        logp.col(j).maxCoeff(&best);
        chosen.push_back(
            {j, static_cast<int>(best), live[static_cast<std::size_t>(j)].log_prob + logp(best, j)});
      }
    } else {
      // Group the live columns by sample (they are contiguous: columns are built sample by sample).
      nn::Index j0 = 0;
      while (j0 < cols_n) {
        nn::Index j1 = j0;
        while (j1 < cols_n &&
               cols.sample[static_cast<std::size_t>(j1)] == cols.sample[static_cast<std::size_t>(j0)])
          ++j1;
        std::vector<Choice> cand;
        for (nn::Index j = j0; j < j1; ++j) {
          std::vector<int> order(static_cast<std::size_t>(v));
          for (nn::Index t = 0; t < v; ++t) order[static_cast<std::size_t>(t)] = static_cast<int>(t);
          const nn::Index k = std::min<nn::Index>(beam, v);
          std::partial_sort(order.begin(), order.begin() + k, order.end(), [&](int a, int c) {
            return logp(a, j) > logp(c, j) || (logp(a, j) == logp(c, j) && a < c);
          });
          for (nn::Index t = 0; t < k; ++t) {
            const int tok = order[static_cast<std::size_t>(t)];
            if (!std::isfinite(static_cast<double>(logp(tok, j)))) continue;
            cand.push_back({j, tok, live[static_cast<std::size_t>(j)].log_prob + logp(tok, j)});
          }
        }
        std::stable_sort(cand.begin(), cand.end(),
                         [](const Choice& a, const Choice& c) { return a.score > c.score; });
        if (static_cast<nn::Index>(cand.size()) > beam) cand.resize(static_cast<std::size_t>(beam));
        chosen.insert(chosen.end(), cand.begin(), cand.end());
        j0 = j1;
      }
    }

    // Apply the choices: record attention, finish on EOS, cut at max_len.
    std::vector<Hyp> next_live;
    std::vector<nn::Index> from;
    std::vector<int> next_ids;
    std::vector<char> was_cut(static_cast<std::size_t>(cols_n), 0);
    for (const Choice& c : chosen) {
      const Hyp& parent = live[static_cast<std::size_t>(c.col)];
      const nn::Index sample = cols.sample[static_cast<std::size_t>(c.col)];
      auto& fin = finished[static_cast<std::size_t>(sample)];
      if (static_cast<nn::Index>(fin.size()) >= beam) continue;  // sample already complete
      Hyp h = parent;
      h.log_prob = c.score;
      const bool eos = c.token == config.eos_id;
      if (s == max_len && !eos) {
        // Cut: max_len ids emitted and no EOS. The parent holds them all (once per parent).
        if (was_cut[static_cast<std::size_t>(c.col)]) continue;
        was_cut[static_cast<std::size_t>(c.col)] = 1;
        Hyp cut = parent;
        cut.ended = false;
        fin.push_back(std::move(cut));
        continue;
      }
      std::vector<float> lin(static_cast<std::size_t>(n)), vis(static_cast<std::size_t>(pixels));
      for (nn::Index t = 0; t < n; ++t)
        lin[static_cast<std::size_t>(t)] = static_cast<float>(out.lin_att(0, c.col * n + t));
      for (nn::Index p = 0; p < pixels; ++p)
        vis[static_cast<std::size_t>(p)] = static_cast<float>(out.vis_att(0, c.col * pixels + p));
      h.lin.push_back(std::move(lin));
      h.vis.push_back(std::move(vis));
      if (eos) {
        h.ended = true;
        fin.push_back(std::move(h));
      } else {
        h.ids.push_back(c.token);
        next_live.push_back(std::move(h));
        from.push_back(c.col);
        next_ids.push_back(c.token);
      }
    }
    // Drop the live hypotheses of samples that are complete.
    std::vector<Hyp> kept;
    std::vector<nn::Index> kept_from;
    std::vector<int> kept_ids;
    for (std::size_t i = 0; i < next_live.size(); ++i) {
      const nn::Index sample = cols.sample[static_cast<std::size_t>(from[i])];
      if (static_cast<nn::Index>(finished[static_cast<std::size_t>(sample)].size()) >= beam) continue;
      kept.push_back(std::move(next_live[i]));
      kept_from.push_back(from[i]);
      kept_ids.push_back(next_ids[i]);
    }
    live = std::move(kept);
    ids = std::move(kept_ids);
    if (live.empty()) break;
    // Gather the surviving columns: the new h_k becomes h_prev, the window shifts by one.
    Columns<T> nc;
    nc.h_prev = gather<T>(out.h, kept_from);
    for (std::size_t l = 0; l < next.h.size(); ++l) {
      nc.state.h.push_back(gather<T>(next.h[l], kept_from));
      nc.state.c.push_back(gather<T>(next.c[l], kept_from));
    }
    nc.window.resize(static_cast<std::size_t>(n));
    for (nn::Index t = 0; t + 1 < n; ++t)
      nc.window[static_cast<std::size_t>(t)] =
          gather<T>(cols.window[static_cast<std::size_t>(t) + 1], kept_from);
    nc.window[static_cast<std::size_t>(n) - 1] = nc.h_prev;
    for (nn::Index j : kept_from) nc.sample.push_back(cols.sample[static_cast<std::size_t>(j)]);
    cols = std::move(nc);
  }

  std::vector<Generation> result(static_cast<std::size_t>(b));
  const nn::Index mh = config.vab_map_h(), mw = config.vab_map_w();
  for (nn::Index i = 0; i < b; ++i) {
    const auto& fin = finished[static_cast<std::size_t>(i)];
    nn::require(!fin.empty(), "Aben::generate",
                "internal error: sample " + std::to_string(i) + " has no hypothesis");
    // Prefer hypotheses that ended with EOS; among them the best normalised score.
    const Hyp* best = nullptr;
    for (const Hyp& h : fin) {
      if (!best || (h.ended && !best->ended) ||
          (h.ended == best->ended &&
           normalised(h, options.length_alpha) > normalised(*best, options.length_alpha)))
        best = &h;
    }
    Generation& g = result[static_cast<std::size_t>(i)];
    g.ids = best->ids;
    g.ended = best->ended;
    g.log_prob = best->log_prob;
    g.map_h = mh;
    g.map_w = mw;
    const nn::Index steps = static_cast<nn::Index>(best->lin.size());
    g.linguistic_attention.resize(n, steps);
    g.visual_attention.resize(pixels, steps);
    for (nn::Index k = 0; k < steps; ++k) {
      for (nn::Index t = 0; t < n; ++t)
        g.linguistic_attention(t, k) = best->lin[static_cast<std::size_t>(k)][static_cast<std::size_t>(t)];
      for (nn::Index p = 0; p < pixels; ++p)
        g.visual_attention(p, k) = best->vis[static_cast<std::size_t>(k)][static_cast<std::size_t>(p)];
    }
  }
  return result;
}

template std::vector<Generation> Aben<float>::Impl::generate(const AbenBatch<float>&, const DecodeOptions&);
template std::vector<Generation> Aben<double>::Impl::generate(const AbenBatch<double>&, const DecodeOptions&);

}  // namespace aben::model
