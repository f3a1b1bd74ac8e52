// Aben<T>::Impl::generate_candidates: greedy and beam-search decoding with the generation branch's P_g.
// Every live hypothesis is one column of the step's batch; after each step the columns are
// gathered (beam reordering, finished samples dropped), so a batch decodes with one GEMM per layer
// and step. BatchNorm runs in inference mode, so the columns do not interact. As in the
// teacher-forced pass, the LAB's first convolution of the sliding context is summed from the
// products W_m h_j, computed once per h_j (Impl::lab_wst), and the VAB's first one from a0 and
// one Weff matrix per pixel class (Impl::vab_weff_compact).
#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>

#include "aben/model/aben_impl.hpp"
#include "aben/nn/activations.hpp"
#include "aben/nn/gemm.hpp"

namespace aben::model {
namespace {

std::size_t at(nn::Index i) { return static_cast<std::size_t>(i); }

// Columns of a decoding state, one per live hypothesis.
template <typename T>
struct Columns {
  nn::Mat<T> h_prev;               // (H, L) h_{k-1} (top layer)
  nn::LstmState<T> state;          // per layer (H, L)
  std::vector<nn::Mat<T>> window;  // N x (H, L): slot t = h_{k-N+t}
  std::vector<nn::Mat<T>> q;       // N x (3H, L): slot t = Wst h_{k-N+t} (LAB conv1 products)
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

// A successor: extend the hypothesis of column `col` by `token`, reaching `score`.
struct Choice {
  nn::Index col;
  int token;
  double score;
};

void check_options(const DecodeOptions& options) {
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
}

// Every sample starts with one column: h_0 = x_e in every layer and window slot, c_0 = 0.
template <typename T>
Columns<T> initial_columns(const nn::Mat<T>& xe, const nn::Mat<T>& q0, nn::Index layers, nn::Index context) {
  Columns<T> cols;
  cols.q.assign(at(context), q0);
  cols.h_prev = xe;
  for (nn::Index l = 0; l < layers; ++l) {
    cols.state.h.push_back(xe);
    cols.state.c.push_back(nn::Mat<T>::Zero(xe.rows(), xe.cols()));
  }
  cols.window.assign(at(context), xe);  // empty without a context LAB (context 0)
  for (nn::Index i = 0; i < xe.cols(); ++i) cols.sample.push_back(i);
  return cols;
}

// The N window slots of every column side by side, column j's at j*N .. j*N+N-1.
template <typename T>
void fill_context(const Columns<T>& cols, nn::Index context, nn::Mat<T>& out) {
  const nn::Index cols_n = static_cast<nn::Index>(cols.sample.size());
  out.resize(cols.h_prev.rows(), context * cols_n);
  for (nn::Index t = 0; t < context; ++t)
    for (nn::Index j = 0; j < cols_n; ++j) out.col(j * context + t) = cols.window[at(t)].col(j);
}

// The LAB's first convolution of the context (H, N*L) from the window's products, summed as
// Impl::lab_pre1_from_products sums them in the teacher-forced pass.
template <typename T>
void fill_lab_pre1(const Columns<T>& cols, nn::Index context, nn::Index hid, nn::Mat<T>& pre1) {
  const nn::Index cols_n = static_cast<nn::Index>(cols.sample.size());
  pre1.setZero(hid, context * cols_n);
  for (nn::Index t = 0; t < context; ++t)
    for (nn::Index m = 0; m < 3; ++m) {
      const nn::Index slot = t - 1 + m;
      if (slot < 0 || slot >= context) continue;
      const nn::Mat<T>& qj = cols.q[at(slot)];
      for (nn::Index j = 0; j < cols_n; ++j) pre1.col(j * context + t) += qj.block(m * hid, j, hid, 1);
    }
}

// One token per column, drawn from softmax(logp / temperature).
template <typename T>
std::vector<Choice> sampled_choices(const nn::Mat<T>& logp, const std::vector<Hyp>& live, double temperature,
                                    nn::Rng& draws) {
  std::vector<Choice> chosen;
  const nn::Index v = logp.rows();
  for (nn::Index j = 0; j < logp.cols(); ++j) {
    const auto p = ((logp.col(j).array() - logp.col(j).maxCoeff()) / static_cast<T>(temperature)).exp();
    double u = draws.uniform() * static_cast<double>(p.sum());
    nn::Index tok = 0;
    for (; tok + 1 < v; ++tok) {
      u -= static_cast<double>(p(tok));
      if (u < 0) break;
    }
    while (!std::isfinite(static_cast<double>(logp(tok, j)))) --tok;  // rounding ran past the end
    chosen.push_back({j, static_cast<int>(tok), live[at(j)].log_prob + logp(tok, j)});
  }
  return chosen;
}

template <typename T>
std::vector<Choice> greedy_choices(const nn::Mat<T>& logp, const std::vector<Hyp>& live) {
  std::vector<Choice> chosen;
  for (nn::Index j = 0; j < logp.cols(); ++j) {
    nn::Index best = 0;
    logp.col(j).maxCoeff(&best);
    chosen.push_back({j, static_cast<int>(best), live[at(j)].log_prob + logp(best, j)});
  }
  return chosen;
}

// The `beam` best extensions of the columns j0 .. j1-1 (one sample's hypotheses); ties go to
// the lower token id, then to the earlier column.
template <typename T>
std::vector<Choice> best_extensions(const nn::Mat<T>& logp, const std::vector<Hyp>& live, nn::Index j0,
                                    nn::Index j1, nn::Index beam) {
  const nn::Index v = logp.rows();
  std::vector<Choice> cand;
  for (nn::Index j = j0; j < j1; ++j) {
    std::vector<int> order(at(v));
    for (nn::Index t = 0; t < v; ++t) order[at(t)] = static_cast<int>(t);
    const nn::Index k = std::min<nn::Index>(beam, v);
    std::partial_sort(order.begin(), order.begin() + k, order.end(), [&](int a, int c) {
      return logp(a, j) > logp(c, j) || (logp(a, j) == logp(c, j) && a < c);
    });
    for (nn::Index t = 0; t < k; ++t) {
      const int tok = order[at(t)];
      if (!std::isfinite(static_cast<double>(logp(tok, j)))) continue;
      cand.push_back({j, tok, live[at(j)].log_prob + logp(tok, j)});
    }
  }
  std::stable_sort(cand.begin(), cand.end(),
                   [](const Choice& a, const Choice& c) { return a.score > c.score; });
  if (static_cast<nn::Index>(cand.size()) > beam) cand.resize(at(beam));
  return cand;
}

template <typename T>
std::vector<Choice> beam_choices(const nn::Mat<T>& logp, const std::vector<Hyp>& live,
                                 const std::vector<nn::Index>& sample_of, nn::Index beam) {
  // A sample's live columns are contiguous: columns are built sample by sample.
  std::vector<Choice> chosen;
  const nn::Index cols_n = logp.cols();
  for (nn::Index j0 = 0, j1 = 0; j0 < cols_n; j0 = j1) {
    while (j1 < cols_n && sample_of[at(j1)] == sample_of[at(j0)]) ++j1;
    const std::vector<Choice> cand = best_extensions(logp, live, j0, j1, beam);
    chosen.insert(chosen.end(), cand.begin(), cand.end());
  }
  return chosen;
}

// What the steps need to know of the model and the options.
struct Shape {
  nn::Index context;  // N
  nn::Index pixels;   // P
  nn::Index map_h, map_w;
  nn::Index beam;
  int eos_id;
};

// The hypotheses that go on to the next step, and the column each one extends.
struct Survivors {
  std::vector<Hyp> live;
  std::vector<nn::Index> from;
  std::vector<int> ids;
};

// Applies the choices of step s: records the attention, finishes on EOS, cuts at max_len and
// drops the live hypotheses of samples that have `beam` finished ones.
template <typename T>
Survivors apply_choices(const std::vector<Choice>& chosen, const std::vector<Hyp>& live,
                        const std::vector<nn::Index>& sample_of, const StepOutput<T>& out, const Shape& shape,
                        bool last_step, std::vector<std::vector<Hyp>>& finished) {
  const nn::Index n = shape.context, pixels = shape.pixels, beam = shape.beam;
  Survivors next;
  std::vector<char> was_cut(live.size(), 0);
  for (const Choice& c : chosen) {
    const Hyp& parent = live[at(c.col)];
    auto& fin = finished[at(sample_of[at(c.col)])];
    if (static_cast<nn::Index>(fin.size()) >= beam) continue;  // sample already complete
    const bool eos = c.token == shape.eos_id;
    if (last_step && !eos) {
      // Cut: max_len ids emitted and no EOS. The parent holds them all (once per parent).
      if (was_cut[at(c.col)]) continue;
      was_cut[at(c.col)] = 1;
      Hyp cut = parent;
      cut.ended = false;
      fin.push_back(std::move(cut));
      continue;
    }
    Hyp h = parent;
    h.log_prob = c.score;
    std::vector<float> lin(at(n)), vis(at(pixels));
    for (nn::Index t = 0; t < n; ++t) lin[at(t)] = static_cast<float>(out.lin_att(0, c.col * n + t));
    for (nn::Index p = 0; p < pixels; ++p)
      vis[at(p)] = static_cast<float>(out.vis_att(0, c.col * pixels + p));
    h.lin.push_back(std::move(lin));
    h.vis.push_back(std::move(vis));
    if (eos) {
      h.ended = true;
      fin.push_back(std::move(h));
    } else {
      h.ids.push_back(c.token);
      next.live.push_back(std::move(h));
      next.from.push_back(c.col);
      next.ids.push_back(c.token);
    }
  }
  // Drop the live hypotheses of samples that became complete after they were extended.
  Survivors kept;
  for (std::size_t i = 0; i < next.live.size(); ++i) {
    if (static_cast<nn::Index>(finished[at(sample_of[at(next.from[i])])].size()) >= beam) continue;
    kept.live.push_back(std::move(next.live[i]));
    kept.from.push_back(next.from[i]);
    kept.ids.push_back(next.ids[i]);
  }
  return kept;
}

// The surviving columns after a step: the new h_k becomes h_prev and the window (and its LAB
// products) shifts by one.
template <typename T>
Columns<T> advance_columns(const Columns<T>& cols, const nn::Mat<T>& h_top, const nn::LstmState<T>& next,
                           const std::vector<nn::Index>& from) {
  Columns<T> nc;
  nc.h_prev = gather<T>(h_top, from);
  for (std::size_t l = 0; l < next.h.size(); ++l) {
    nc.state.h.push_back(gather<T>(next.h[l], from));
    nc.state.c.push_back(gather<T>(next.c[l], from));
  }
  const std::size_t n = cols.window.size();
  nc.window.resize(n);
  for (std::size_t t = 0; t + 1 < n; ++t) nc.window[t] = gather<T>(cols.window[t + 1], from);
  if (n > 0) nc.window[n - 1] = nc.h_prev;
  nc.q.resize(n);
  for (std::size_t t = 0; t + 1 < n; ++t) nc.q[t] = gather<T>(cols.q[t + 1], from);
  // nc.q[n - 1], the products of the new h_prev, is the caller's.
  for (nn::Index j : from) nc.sample.push_back(cols.sample[at(j)]);
  return nc;
}

// True when `a` goes before `b`: hypotheses that ended with EOS first, then the better
// normalised score.
bool better(const Hyp& a, const Hyp& b, double length_alpha) {
  if (a.ended != b.ended) return a.ended;
  return normalised(a, length_alpha) > normalised(b, length_alpha);
}

Generation to_generation(const Hyp& h, const Shape& shape) {
  Generation g;
  g.ids = h.ids;
  g.ended = h.ended;
  g.log_prob = h.log_prob;
  g.map_h = shape.map_h;
  g.map_w = shape.map_w;
  const nn::Index steps = static_cast<nn::Index>(h.lin.size());
  const nn::Index n = shape.context, pixels = shape.pixels;
  g.linguistic_attention.resize(n, steps);
  g.visual_attention.resize(pixels, steps);
  for (nn::Index k = 0; k < steps; ++k) {
    for (nn::Index t = 0; t < n; ++t) g.linguistic_attention(t, k) = h.lin[at(k)][at(t)];
    for (nn::Index p = 0; p < pixels; ++p) g.visual_attention(p, k) = h.vis[at(k)][at(p)];
  }
  return g;
}

// A sample's finished hypotheses, best first. The sort is stable, so among equals the one found
// first leads, as it always has for the single best.
// With `every` false only the best is converted (generate()'s path: no attention copies of the
// others).
std::vector<Generation> ranked_generations(std::vector<Hyp>& fin, double length_alpha, const Shape& shape,
                                           bool every) {
  std::stable_sort(fin.begin(), fin.end(),
                   [&](const Hyp& a, const Hyp& b) { return better(a, b, length_alpha); });
  std::vector<Generation> out;
  const std::size_t n = every ? fin.size() : 1;
  out.reserve(n);
  for (std::size_t i = 0; i < n; ++i) out.push_back(to_generation(fin[i], shape));
  return out;
}

}  // namespace

template <typename T>
std::vector<std::vector<Generation>> Aben<T>::Impl::generate_candidates(const AbenBatch<T>& batch,
                                                                        const DecodeOptions& options,
                                                                        bool every) {
  check_batch(batch, false);
  check_options(options);
  nn::Rng draws(options.seed);
  const nn::Index b = batch.size();
  if (b == 0) return {};
  const nn::Index max_len = options.max_length > 0 ? options.max_length : config.max_length;
  // The baselines have no context LAB (n = 0) and vse no visual attention map.
  const bool lab = config.has_context_lab(), vab = config.has_vab();
  const nn::Index n = lab ? config.context : 0, beam = options.beam_width;
  const Shape shape{n, vab ? pixels : 0, config.vab_map_h(), config.vab_map_w(), beam, config.eos_id};

  const Mat xe = nn::tanh_forward<T>(enc.forward(encode_input(batch)));
  const Mat vf_all = pooled_scene(batch.scene);
  // bf16: every product with a registered weight takes its bf16 copy (nn/bf16.hpp).
  const bool bf16_weights = precision == DecodePrecision::kBf16;
  if (bf16_weights && bf16_stale) pack_bf16_weights();
  const nn::ScopedBf16Weights bf16_scope(bf16_weights ? &bf16 : nullptr);
  const Mat a0_all =
      vab ? vab_conv[0]->forward(vf_all, nn::Spatial{config.vab_map_h(), config.vab_map_w()}) : Mat();
  Mat fp32_weff;
  if (vab && !bf16_weights) fp32_weff = vab_weff_compact();
  const Mat& weff = bf16_weights ? decode_weff : fp32_weff;  // by reference: bf16's copy is found by address

  // q = Wst h (3H, L) from conv1's weight (H, 3H) in place: block m is W_m h.
  const nn::Index hid = config.hidden;
  auto lab_products = [&](const Mat& h) {
    if (!lab) return Mat();
    const auto lab_w = lab_conv[0]->weight().value();
    Mat q(3 * hid, h.cols());
    for (nn::Index m = 0; m < 3; ++m)
      nn::gemm<T>(lab_w.middleCols(m * hid, hid), false, h, false, q.middleRows(m * hid, hid));
    return q;
  };
  Columns<T> cols = initial_columns<T>(xe, lab_products(xe), config.lstm_layers, n);
  std::vector<Hyp> live(at(b));
  std::vector<std::vector<Hyp>> finished(at(b));
  std::vector<int> ids(at(b), config.bos_id);
  StepOutput<T> out;
  Mat context, lab_pre1;
  for (nn::Index s = 0; s <= max_len && !live.empty(); ++s) {
    if (lab) {
      fill_context(cols, n, context);
      fill_lab_pre1(cols, n, hid, lab_pre1);
    }
    const Mat vf = gather<T>(vf_all, cols.sample, pixels);
    const Mat a0 = vab ? gather<T>(a0_all, cols.sample, pixels) : Mat();
    nn::LstmState<T> next;
    step(ids, vf, a0, weff, cols.h_prev, cols.state, next, context, &lab_pre1, false, nullptr, out,
         /*side_heads=*/false);
    Mat logp = nn::log_softmax<T>(out.logit_g);
    // [PAD] and BOS are never targets: never emit them.
    logp.row(config.pad_id).setConstant(-std::numeric_limits<T>::infinity());
    logp.row(config.bos_id).setConstant(-std::numeric_limits<T>::infinity());

    const std::vector<Choice> chosen =
        options.sample                     ? sampled_choices(logp, live, options.temperature, draws)
        : beam == 1 && !options.force_beam ? greedy_choices(logp, live)
                                           : beam_choices(logp, live, cols.sample, beam);
    Survivors survivors = apply_choices(chosen, live, cols.sample, out, shape, s == max_len, finished);
    live = std::move(survivors.live);
    ids = std::move(survivors.ids);
    if (live.empty()) break;
    cols = advance_columns(cols, out.h, next, survivors.from);
    if (lab) cols.q.back() = lab_products(cols.h_prev);
  }

  std::vector<std::vector<Generation>> result;
  for (nn::Index i = 0; i < b; ++i) {
    nn::require(!finished[at(i)].empty(), "Aben::generate",
                "internal error: sample " + std::to_string(i) + " has no hypothesis");
    result.push_back(ranked_generations(finished[at(i)], options.length_alpha, shape, every));
  }
  return result;
}

template std::vector<std::vector<Generation>> Aben<float>::Impl::generate_candidates(const AbenBatch<float>&,
                                                                                     const DecodeOptions&,
                                                                                     bool);
template std::vector<std::vector<Generation>> Aben<double>::Impl::generate_candidates(
    const AbenBatch<double>&, const DecodeOptions&, bool);

}  // namespace aben::model
