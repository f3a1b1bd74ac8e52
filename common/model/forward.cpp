// Aben<T>::Impl: construction, one step forward / backward, and a whole teacher-forced (or
// scheduled-sampling) pass over a batch with back-propagation through time.
#include <algorithm>
#include <cmath>
#include <span>
#include <stdexcept>
#include <string>

#include "aben/model/aben_impl.hpp"
#include "aben/nn/activations.hpp"
#include "aben/nn/gemm.hpp"
#include "aben/nn/loss.hpp"
#include "aben/nn/pooling.hpp"

namespace aben::model {

namespace {
const AbenConfig& validated(const AbenConfig& c) {
  c.validate();
  return c;
}
// (rows*n, cols) view <-> (rows, n*cols) with the same memory: flatten / unflatten of the
// (H, N*B) context layout into (N*H, B) and back.
// acc += x, where an empty acc means zero.
template <typename T>
void accumulate(nn::Mat<T>& acc, nn::Mat<T>&& x) {
  if (acc.size() == 0)
    acc = std::move(x);
  else
    acc += x;
}
template <typename T>
nn::Mat<T> reshaped(const nn::Mat<T>& x, nn::Index rows, nn::Index cols) {
  return nn::ConstMatMap<T>(x.data(), rows, cols);
}
// A layer only the architectures that use it build, in the member initialiser list: the store
// draws initial values in the order of registration, so aben's stays the one it always had.
template <typename Layer, typename... Args>
std::optional<Layer> layer_if(bool wanted, Args&&... args) {
  if (!wanted) return std::nullopt;
  return std::optional<Layer>(std::in_place, std::forward<Args>(args)...);
}
}  // namespace

template <typename T>
Aben<T>::Impl::Impl(const AbenConfig& c, nn::ParamStore<T>& s)
    : config(validated(c)),
      store(s),
      pixels(c.vab_map_h() * c.vab_map_w()),
      enc(s, "aben.encoder.fc", c.visual_dim() + kRelationDim, c.hidden),
      embedding(s, "aben.embedding", c.vocab_size, c.table_dim(), !c.freeze_embedding),
      vab_proj(layer_if<nn::Linear<T>>(c.has_vab(), s, "aben.vab.proj", c.hidden, c.map_channels)),
      vab_att(layer_if<nn::Conv2d<T>>(c.has_vab(), s, "aben.vab.att", c.vab_channels, 1, 1)),
      vab_cls(layer_if<nn::Linear<T>>(c.has_vab(), s, "aben.vab.cls", c.vab_channels, c.vocab_size)),
      vab_out(s, "aben.vab.out", c.map_channels, c.hidden),
      lstm(s, "aben.decoder.lstm", c.embed + c.hidden, c.hidden, c.lstm_layers),
      lab_att(
          layer_if<nn::Conv1d<T>>(c.has_context_lab(), s, "aben.lab.att", c.hidden, 1, 1, 0, /*bias=*/false)),
      lab_att_bn(layer_if<nn::BatchNorm<T>>(c.has_context_lab(), s, "aben.lab.att_bn", 1)),
      lab_cls(layer_if<nn::Linear<T>>(c.has_linguistic_head(), s, "aben.lab.cls",
                                      c.has_context_lab() ? c.context * c.hidden : c.hidden, c.vocab_size)),
      latent_fc(layer_if<nn::Linear<T>>(c.has_latent_lab(), s, "aben.lab.latent_fc", c.hidden, c.hidden)),
      latent_att(layer_if<nn::Linear<T>>(c.has_latent_lab(), s, "aben.lab.latent_att", c.hidden, c.hidden)),
      gen1(layer_if<nn::Linear<T>>(c.has_context_lab(), s, "aben.gen.fc1", c.hidden + c.context * c.hidden,
                                   c.gen_hidden)),
      gen2(layer_if<nn::Linear<T>>(c.has_context_lab(), s, "aben.gen.fc2", c.gen_hidden, c.gen_hidden)),
      gen_out(s, "aben.gen.out", c.has_context_lab() ? c.gen_hidden : c.hidden, c.vocab_size),
      gen_drop{nn::Dropout<T>(c.dropout, 1), nn::Dropout<T>(c.dropout, 2)},
      feature_drop(c.feature_dropout, 3) {
  if (c.table_dim() != c.embed) emb_proj.emplace(s, "aben.embedding.projection", c.table_dim(), c.embed);
  for (int i = 0; i < 4 && c.has_vab(); ++i)
    vab_conv[static_cast<std::size_t>(i)].emplace(s, "aben.vab.conv" + std::to_string(i + 1),
                                                  i == 0 ? c.map_channels : c.vab_channels, c.vab_channels, 3,
                                                  1, 1);
  for (int i = 0; i < 3 && c.has_context_lab(); ++i) {
    lab_conv[static_cast<std::size_t>(i)].emplace(s, "aben.lab.conv" + std::to_string(i + 1), c.hidden,
                                                  c.hidden, 3, 1, /*bias=*/false);
    lab_bn[static_cast<std::size_t>(i)].emplace(s, "aben.lab.bn" + std::to_string(i + 1), c.hidden);
  }
  const nn::Index mh = c.vab_map_h(), mw = c.vab_map_w();
  std::vector<nn::Index> class_of_key(16, -1);
  for (nn::Index y = 0; y < mh; ++y)
    for (nn::Index x = 0; x < mw; ++x) {
      const auto key =
          static_cast<std::size_t>((y == 0) | (y == mh - 1) << 1 | (x == 0) << 2 | (x == mw - 1) << 3);
      if (class_of_key[key] < 0) class_of_key[key] = vab_classes++;
      vab_pixel_class.push_back(class_of_key[key]);
    }
  if (c.standardise_features) {
    feature_mean = s.add_buffer("aben.encoder.feature_mean", c.visual_dim(), 1, nn::Init::zeros());
    feature_std = s.add_buffer("aben.encoder.feature_std", c.visual_dim(), 1, nn::Init::ones());
  }
}

template <typename T>
void Aben<T>::Impl::check_batch(const AbenBatch<T>& b, bool need_tokens) const {
  const nn::Index n = b.size();
  const std::string w = "Aben batch";
  nn::require_shape(b.target, config.target_dim, n, w + " target");
  nn::require_shape(b.source, config.source_dim, n, w + " source");
  nn::require_shape(b.relation, kRelationDim, n, w + " relation");
  nn::require_shape(b.scene, config.map_channels, config.map_h * config.map_w * n, w + " scene");
  if (config.neighbourhood)
    nn::require_shape(b.neighbourhood, config.neighbourhood_dim(), n, w + " neighbourhood");
  if (need_tokens) {
    nn::require(static_cast<nn::Index>(b.tokens.size()) == n, w,
                std::to_string(b.tokens.size()) + " token lists for " + std::to_string(n) + " samples");
    for (std::size_t i = 0; i < b.tokens.size(); ++i)
      for (std::size_t t = 0; t < b.tokens[i].size(); ++t) {
        const int id = b.tokens[i][t];
        nn::require(id >= 0 && id < config.vocab_size && id != config.pad_id && id != config.bos_id &&
                        id != config.eos_id,
                    w,
                    "sample " + std::to_string(i) + " token " + std::to_string(t) + " has id " +
                        std::to_string(id) +
                        " (outside the vocabulary, or [PAD]/BOS/EOS, which the model adds itself)");
      }
    nn::require(b.weights.empty() || static_cast<nn::Index>(b.weights.size()) == n, w,
                std::to_string(b.weights.size()) + " weights for " + std::to_string(n) + " samples");
    for (std::size_t i = 0; i < b.weights.size(); ++i)
      nn::require(std::isfinite(static_cast<double>(b.weights[i])), w,
                  "sample " + std::to_string(i) + " has a non-finite weight");
  }
}

template <typename T>
nn::Mat<T> Aben<T>::Impl::encode_input(const AbenBatch<T>& b) const {
  Mat xf(config.visual_dim() + kRelationDim, b.size());
  xf.topRows(config.target_dim) = b.target;
  xf.middleRows(config.target_dim, config.source_dim) = b.source;
  if (config.neighbourhood)
    xf.middleRows(config.target_dim + config.source_dim, config.neighbourhood_dim()) = b.neighbourhood;
  xf.bottomRows(kRelationDim) = b.relation;
  if (config.standardise_features) {
    auto visual = xf.topRows(config.visual_dim());
    visual = (visual.colwise() - feature_mean->value().col(0)).array().colwise() /
             feature_std->value().col(0).array();
  }
  return xf;
}

template <typename T>
nn::Mat<T> Aben<T>::Impl::pooled_scene(const Mat& scene) const {
  if (!config.vab_avg_pool) return scene;
  return nn::avg_pool2d_forward<T>(scene, nn::Spatial{config.map_h, config.map_w}, 2, 2);
}

template <typename T>
void Aben<T>::Impl::build_context(const std::vector<Mat>& hist, nn::Index s, Mat& context) const {
  const nn::Index n = config.context, hid = config.hidden, batch = hist[0].cols();
  context.resize(hid, n * batch);
  for (nn::Index t = 0; t < n; ++t) {
    const Mat& h = hist[static_cast<std::size_t>(std::max<nn::Index>(0, s + 1 - n + t))];
    for (nn::Index b = 0; b < batch; ++b) context.col(b * n + t) = h.col(b);
  }
}

// Calls tap(p, k) for every pixel p of the VAB's map and every 3x3 kernel tap k that falls inside
// the map there (pad 1): Weff_p is the sum of conv1's weight blocks k over those taps.
template <typename T>
template <typename Tap>
void Aben<T>::Impl::for_each_inside_tap(Tap&& tap) const {
  const nn::Index mh = config.vab_map_h(), mw = config.vab_map_w();
  for (nn::Index y = 0; y < mh; ++y)
    for (nn::Index x = 0; x < mw; ++x)
      for (nn::Index ky = 0; ky < 3; ++ky)
        for (nn::Index kx = 0; kx < 3; ++kx) {
          const nn::Index iy = y - 1 + ky, ix = x - 1 + kx;
          if (iy < 0 || iy >= mh || ix < 0 || ix >= mw) continue;
          tap(y * mw + x, ky * 3 + kx);
        }
}

template <typename T>
nn::Mat<T> Aben<T>::Impl::vab_weff() const {
  const nn::Index c = config.vab_channels, cm = config.map_channels;
  const auto w = vab_conv[0]->weight().value();  // (C, 9*Cm), column (ky*3 + kx)*Cm + c_in
  Mat weff = Mat::Zero(pixels * c, cm);
  for_each_inside_tap(
      [&](nn::Index p, nn::Index k) { weff.middleRows(p * c, c) += w.middleCols(k * cm, cm); });
  return weff;
}

template <typename T>
nn::Mat<T> Aben<T>::Impl::vab_weff_compact() const {
  const nn::Index c = config.vab_channels, cm = config.map_channels;
  const auto w = vab_conv[0]->weight().value();
  Mat weff = Mat::Zero(vab_classes * c, cm);
  std::vector<char> done(static_cast<std::size_t>(vab_classes), 0);
  nn::Index last = -1;
  for_each_inside_tap([&](nn::Index p, nn::Index k) {
    const nn::Index cls = vab_pixel_class[static_cast<std::size_t>(p)];
    if (p != last && done[static_cast<std::size_t>(cls)]) return;  // a class's first pixel only
    if (p != last) done[static_cast<std::size_t>(cls)] = 1;
    last = p;
    weff.middleRows(cls * c, c) += w.middleCols(k * cm, cm);
  });
  return weff;
}

template <typename T>
void Aben<T>::Impl::vab_weff_backward(const Mat& dweff) {
  const nn::Index c = config.vab_channels, cm = config.map_channels;
  auto g = vab_conv[0]->weight().grad();
  for_each_inside_tap(
      [&](nn::Index p, nn::Index k) { g.middleCols(k * cm, cm) += dweff.middleRows(p * c, c); });
}

template <typename T>
nn::Mat<T> Aben<T>::Impl::lab_wst() const {
  const nn::Index h = config.hidden;
  const auto w = lab_conv[0]->weight().value();  // (H, 3H), column kx*H + c_in
  Mat wst(3 * h, h);
  for (nn::Index m = 0; m < 3; ++m) wst.middleRows(m * h, h) = w.middleCols(m * h, h);
  return wst;
}

template <typename T>
void Aben<T>::Impl::lab_wst_backward(const Mat& dwst) {
  const nn::Index h = config.hidden;
  auto g = lab_conv[0]->weight().grad();
  for (nn::Index m = 0; m < 3; ++m) g.middleCols(m * h, h) += dwst.middleRows(m * h, h);
}

template <typename T>
void Aben<T>::Impl::lab_pre1_from_products(const std::vector<Mat>& q, nn::Index s, Mat& pre1) const {
  const nn::Index n = config.context, h = config.hidden, batch = q[0].cols();
  pre1.setZero(h, n * batch);
  for (nn::Index t = 0; t < n; ++t)
    for (nn::Index m = 0; m < 3; ++m) {
      const nn::Index slot = t - 1 + m;
      if (slot < 0 || slot >= n) continue;
      const Mat& qj = q[static_cast<std::size_t>(std::max<nn::Index>(0, s + 1 - n + slot))];
      for (nn::Index b = 0; b < batch; ++b) pre1.col(b * n + t) += qj.block(m * h, b, h, 1);
    }
}

template <typename T>
void Aben<T>::Impl::lab_pre1_backward(const Mat& dpre1, nn::Index s, std::vector<Mat>& dq) const {
  const nn::Index n = config.context, h = config.hidden, batch = dpre1.cols() / n;
  for (nn::Index t = 0; t < n; ++t)
    for (nn::Index m = 0; m < 3; ++m) {
      const nn::Index slot = t - 1 + m;
      if (slot < 0 || slot >= n) continue;
      Mat& dqj = dq[static_cast<std::size_t>(std::max<nn::Index>(0, s + 1 - n + slot))];
      for (nn::Index b = 0; b < batch; ++b) dqj.block(m * h, b, h, 1) += dpre1.col(b * n + t);
    }
}

template <typename T>
void Aben<T>::Impl::step(const std::vector<int>& ids, const Mat& vf, const Mat& a0, const Mat& weff,
                         const Mat& h_prev, const nn::LstmState<T>& prev, nn::LstmState<T>& next,
                         const Mat& context, const Mat* lab_pre1, bool training, StepCache<T>* cache,
                         StepOutput<T>& out, bool side_heads) {
  const nn::Index batch = h_prev.cols(), hid = config.hidden;
  const Mat v = config.has_vab() ? vab_forward(vf, a0, weff, h_prev, cache, out, side_heads)
                                 // vse: the scene's mean feature, the same at every step
                                 : vab_out.forward(nn::global_avg_pool_forward<T>(vf, pixels),
                                                   cache ? &cache->vab_out : nullptr);
  // ---- decoder: [embedding(y_{k-1}); v_k] -> LSTM.
  Mat emb = embedding.forward(ids);
  if (emb_proj) emb = emb_proj->forward(emb, cache ? &cache->emb_proj : nullptr);
  Mat x(config.embed + hid, batch);
  x.topRows(config.embed) = emb;
  x.bottomRows(hid) = v;
  out.h = lstm.step_forward(x, prev, next, cache ? &cache->lstm : nullptr);
  if (config.has_context_lab())
    lab_and_generation_forward(context, lab_pre1, training, cache, out, side_heads);
  else
    baseline_heads_forward(training, cache, out, side_heads);
  if (!config.has_vab()) out.vis_att.resize(1, 0);
  if (cache) cache->in_ids = ids;
}

template <typename T>
nn::Mat<T> Aben<T>::Impl::vab_forward(const Mat& vf, const Mat& a0, const Mat& weff, const Mat& h_prev,
                                      StepCache<T>* cache, StepOutput<T>& out, bool side_heads) {
  const nn::Index batch = h_prev.cols();
  const nn::Spatial map{config.vab_map_h(), config.vab_map_w()};
  // ---- VAB: conv1(v_f + P(h_{k-1})) = a0 + Weff P(h_{k-1}); three more 3x3 ReLU convolutions.
  Mat u = vab_proj->forward(h_prev, cache ? &cache->vab_proj : nullptr);  // (Cm, B)
  Mat pre1 = a0;                                                          // (C, P*B)
  const nn::Index vc = config.vab_channels;
  if (weff.rows() == pixels * vc) {
    nn::gemm<T>(weff, false, u, false, nn::MatMap<T>(pre1.data(), pixels * vc, batch), T(1), T(1));
  } else {  // compact: one product per pixel class, added to each pixel of the class
    const Mat wu = nn::matmul<T>(weff, false, u, false);  // (K*C, B)
    for (nn::Index b = 0; b < batch; ++b)
      for (nn::Index p = 0; p < pixels; ++p)
        pre1.col(b * pixels + p) += wu.block(vab_pixel_class[static_cast<std::size_t>(p)] * vc, b, vc, 1);
  }
  std::array<Mat, 4> local_relu;
  std::array<Mat, 4>& relu = cache ? cache->relu : local_relu;
  relu[0] = nn::relu_forward<T>(pre1);
  for (std::size_t i = 1; i < (side_heads ? 4u : 3u); ++i)
    relu[i] = nn::relu_forward<T>(vab_conv_forward(i, relu[i - 1], map, cache));
  out.vis_att = nn::sigmoid_forward<T>(vab_att->forward(relu[2], map, cache ? &cache->att_conv : nullptr));
  if (side_heads)
    out.logit_v =
        vab_cls->forward(nn::global_avg_pool_forward<T>(relu[3], pixels), cache ? &cache->vab_cls : nullptr);
  if (cache) {
    cache->vab_u = std::move(u);
    cache->vis_att = out.vis_att;
  }
  return vab_out.forward(nn::global_avg_pool_forward<T>(nn::scale_columns<T>(vf, out.vis_att), pixels),
                         cache ? &cache->vab_out : nullptr);
}

template <typename T>
void Aben<T>::Impl::lab_and_generation_forward(const Mat& context, const Mat* lab_pre1, bool training,
                                               StepCache<T>* cache, StepOutput<T>& out, bool side_heads) {
  const nn::Index batch = out.h.cols(), n = config.context, hid = config.hidden;
  // ---- LAB over the context c_k (H, N*B).
  std::array<Mat, 3> local_lrelu;
  std::array<Mat, 3>& lrelu = cache ? cache->lrelu : local_lrelu;
  for (std::size_t i = 0; i < (side_heads ? 3u : 2u); ++i) {
    const Mat conv =
        i == 0 ? (lab_pre1 ? *lab_pre1 : lab_conv[0]->forward(context, n, cache ? &cache->lconv[0] : nullptr))
               : lab_conv[i]->forward(lrelu[i - 1], n, cache ? &cache->lconv[i] : nullptr);
    lrelu[i] = nn::relu_forward<T>(lab_bn[i]->forward(conv, training, cache ? &cache->lbn[i] : nullptr));
  }
  out.lin_att = nn::sigmoid_forward<T>(
      lab_att_bn->forward(lab_att->forward(lrelu[1], n, cache ? &cache->latt_conv : nullptr), training,
                          cache ? &cache->latt_bn : nullptr));
  if (side_heads)
    out.logit_l = lab_cls->forward(reshaped<T>(lrelu[2], n * hid, batch), cache ? &cache->lab_cls : nullptr);
  const Mat one_plus_a = out.lin_att.array() + T(1);
  const Mat l = reshaped<T>(nn::scale_columns<T>(context, one_plus_a), n * hid, batch);
  // ---- generation branch on [h_k; l_k].
  Mat g(hid + n * hid, batch);
  g.topRows(hid) = out.h;
  g.bottomRows(n * hid) = l;
  std::array<Mat, 2> local_gr;
  std::array<Mat, 2>& gr = cache ? cache->gen_relu : local_gr;
  gr[0] = nn::relu_forward<T>(gen1->forward(g, cache ? &cache->gen[0] : nullptr));
  Mat d0 = gen_drop[0].forward(gr[0], training, cache ? &cache->gen_drop[0] : nullptr);
  gr[1] = nn::relu_forward<T>(gen2->forward(d0, cache ? &cache->gen[1] : nullptr));
  Mat d1 = gen_drop[1].forward(gr[1], training, cache ? &cache->gen_drop[1] : nullptr);
  out.logit_g = gen_out.forward(d1, cache ? &cache->gen[2] : nullptr);
  if (cache) {
    cache->lin_att = out.lin_att;
    cache->context = context;
  }
}

template <typename T>
void Aben<T>::Impl::baseline_heads_forward(bool training, StepCache<T>* cache, StepOutput<T>& out,
                                           bool side_heads) {
  out.lin_att.resize(1, 0);
  if (!config.has_latent_lab()) {  // vse: P = FC(h_k)
    const Mat d = gen_drop[0].forward(out.h, training, cache ? &cache->gen_drop[0] : nullptr);
    out.logit_g = gen_out.forward(d, cache ? &cache->gen[2] : nullptr);
    return;
  }
  // multi-abn: the linguistic branch over h_k's latent dimensions; its attention scales h_k for the
  // perception output, the word.
  Mat g = nn::relu_forward<T>(latent_fc->forward(out.h, cache ? &cache->latent_fc : nullptr));
  if (side_heads) out.logit_l = lab_cls->forward(g, cache ? &cache->lab_cls : nullptr);
  Mat a = nn::sigmoid_forward<T>(latent_att->forward(g, cache ? &cache->latent_att : nullptr));  // (H, B)
  const Mat l = (a.array() + T(1)) * out.h.array();
  const Mat d = gen_drop[0].forward(l, training, cache ? &cache->gen_drop[0] : nullptr);
  out.logit_g = gen_out.forward(d, cache ? &cache->gen[2] : nullptr);
  if (cache) {
    cache->latent_relu = std::move(g);
    cache->latent_h = out.h;
    cache->lin_att = std::move(a);
  }
}

template <typename T>
void Aben<T>::Impl::step_backward_heads(StepCache<T>& c, Mat& dh, Mat& dcontext, Mat* dlab_pre1) {
  if (!config.has_context_lab()) return baseline_heads_backward(c, dh);
  const nn::Index n = config.context, hid = config.hidden;
  const nn::Index batch = c.dlogit_g.cols();
  // ---- generation branch.
  Mat dg = gen_out.backward(c.dlogit_g, c.gen[2]);
  dg = gen2->backward(nn::relu_backward<T>(gen_drop[1].backward(dg, c.gen_drop[1]), c.gen_relu[1]), c.gen[1]);
  dg = gen1->backward(nn::relu_backward<T>(gen_drop[0].backward(dg, c.gen_drop[0]), c.gen_relu[0]), c.gen[0]);
  dh += dg.topRows(hid);
  const Mat dl = reshaped<T>(Mat(dg.bottomRows(n * hid)), hid, n * batch);
  // l = (1 + a) .* c
  const Mat one_plus_a = c.lin_att.array() + T(1);
  Mat da;
  nn::scale_columns_backward<T>(dl, c.context, one_plus_a, &dcontext, &da);
  // ---- LAB: P_l head, attention head, three conv blocks.
  std::array<Mat, 3> dr;
  dr[2] = reshaped<T>(lab_cls->backward(c.dlogit_l, c.lab_cls), hid, n * batch);
  Mat datt = lab_att_bn->backward(nn::sigmoid_backward<T>(da, c.lin_att), c.latt_bn);
  dr[1] = lab_att->backward(datt, c.latt_conv);
  for (int i = 2; i >= 0; --i) {
    const auto si = static_cast<std::size_t>(i);
    Mat dconv = lab_bn[si]->backward(nn::relu_backward<T>(dr[si], c.lrelu[si]), c.lbn[si]);
    if (i > 0)
      accumulate<T>(dr[si - 1], lab_conv[si]->backward(dconv, c.lconv[si]));
    else if (dlab_pre1)
      *dlab_pre1 = std::move(dconv);
    else
      dcontext += lab_conv[0]->backward(dconv, c.lconv[0]);
  }
}

template <typename T>
void Aben<T>::Impl::baseline_heads_backward(StepCache<T>& c, Mat& dh) {
  const Mat dd = gen_drop[0].backward(gen_out.backward(c.dlogit_g, c.gen[2]), c.gen_drop[0]);
  if (!config.has_latent_lab()) {  // vse
    dh += dd;
    return;
  }
  // l = (1 + a) .* h, a = sigmoid(FC(g)), g = ReLU(FC(h)), P_l = FC(g)
  dh += (dd.array() * (c.lin_att.array() + T(1))).matrix();
  const Mat da = dd.array() * c.latent_h.array();
  Mat dg = latent_att->backward(nn::sigmoid_backward<T>(da, c.lin_att), c.latent_att);
  dg += lab_cls->backward(c.dlogit_l, c.lab_cls);
  dh += latent_fc->backward(nn::relu_backward<T>(dg, c.latent_relu), c.latent_fc);
}

template <typename T>
void Aben<T>::Impl::step_backward_core(StepCache<T>& c, const Mat& dh, nn::LstmState<T>& dstate,
                                       const Mat& vf, const Mat& weff, Mat& dvf, Mat& da0, Mat& dh_prev) {
  const nn::Index hid = config.hidden, batch = dh.cols();
  // ---- decoder.
  const Mat dx = lstm.step_backward(dh, dstate, c.lstm);
  Mat demb = dx.topRows(config.embed);
  if (emb_proj) demb = emb_proj->backward(demb, c.emb_proj);
  embedding.backward(demb, c.in_ids);
  const Mat dpooled =
      nn::global_avg_pool_backward<T>(vab_out.backward(dx.bottomRows(hid), c.vab_out), pixels);
  if (!config.has_vab()) {  // vse: v_k = FC(GAP(v_f))
    dvf += dpooled;
    return;
  }
  // ---- VAB: v_k = FC(GAP(att .* v_f)).
  Mat dvf_att, datt;
  nn::scale_columns_backward<T>(dpooled, vf, c.vis_att, &dvf_att, &datt);
  dvf += dvf_att;
  std::array<Mat, 4> dr;
  dr[3] = nn::global_avg_pool_backward<T>(vab_cls->backward(c.dlogit_v, c.vab_cls), pixels);
  dr[2] = vab_att->backward(nn::sigmoid_backward<T>(datt, c.vis_att), c.att_conv);
  for (int i = 3; i >= 1; --i) {
    const auto si = static_cast<std::size_t>(i);
    accumulate<T>(dr[si - 1], vab_conv_backward(si, nn::relu_backward<T>(dr[si], c.relu[si]), c.conv[si]));
  }
  // conv1: pre1 = a0 + Weff u, u = P(h_{k-1}).
  c.vab_dpre1 = nn::relu_backward<T>(dr[0], c.relu[0]);
  da0 += c.vab_dpre1;
  Mat du(config.map_channels, batch);
  nn::gemm<T>(weff, true, nn::ConstMatMap<T>(c.vab_dpre1.data(), pixels * config.vab_channels, batch), false,
              du);
  dh_prev += vab_proj->backward(du, c.vab_proj);
}

namespace {

// Targets of every step: the tokens, then EOS, padded. Step s predicts targets[s] from y_s
// (y_0 = BOS); targets[s][i] is sample i's.
std::vector<std::vector<int>> step_targets(const std::vector<std::vector<int>>& tokens, int pad_id,
                                           int eos_id) {
  std::size_t longest = 0;
  for (const auto& t : tokens) longest = std::max(longest, t.size());
  std::vector<std::vector<int>> targets(longest + 1, std::vector<int>(tokens.size(), pad_id));
  for (std::size_t i = 0; i < tokens.size(); ++i) {
    const auto& t = tokens[i];
    for (std::size_t s = 0; s < t.size(); ++s) targets[s][i] = t[s];
    targets[t.size()][i] = eos_id;
  }
  return targets;
}

}  // namespace

template <typename T>
void Aben<T>::Impl::check_train_options(const TrainStepOptions& options) const {
  nn::require(options.teacher_forcing >= 0.0 && options.teacher_forcing <= 1.0, "Aben::forward_backward",
              "teacher_forcing must be in [0, 1], got " + std::to_string(options.teacher_forcing));
  for (const double w : {options.branches.visual, options.branches.linguistic, options.branches.generation})
    nn::require(std::isfinite(w) && w >= 0.0, "Aben::forward_backward",
                "branch weights must be finite and >= 0");
}

template <typename T>
Losses Aben<T>::Impl::run(const AbenBatch<T>& batch, const TrainStepOptions& options, nn::Rng& rng,
                          bool backward) {
  check_batch(batch, true);
  check_train_options(options);
  const nn::Index b = batch.size();
  if (backward) {
    input_grads.target = Mat::Zero(config.target_dim, b);
    input_grads.source = Mat::Zero(config.source_dim, b);
    input_grads.relation = Mat::Zero(kRelationDim, b);
    input_grads.neighbourhood = Mat::Zero(config.neighbourhood_dim(), config.neighbourhood ? b : 0);
    input_grads.scene = Mat::Zero(config.map_channels, config.map_h * config.map_w * b);
  }
  if (b == 0) return Losses{};
  SequenceTrace<T> trace;
  trace.targets = step_targets(batch.tokens, config.pad_id, config.eos_id);
  struct ClearWinograd {  // also when a step throws: stale transformed weights must not outlive the pass
    std::array<std::optional<nn::Winograd3x3<T>>, 4>& forms;
    ~ClearWinograd() {
      for (auto& f : forms) f.reset();
    }
  } clear{vab_wino};
  prepare_vab_winograd(b);
  const Losses losses = run_sequence(batch, options, rng, backward, trace);
  if (backward) {
    backward_sequence(trace);
    for (auto& f : vab_wino)
      if (f) f->flush_weight_grad();
  }
  return losses;
}

template <typename T>
void Aben<T>::Impl::prepare_vab_winograd(nn::Index batch) {
  if (!config.has_vab()) return;
  const nn::Spatial map{config.vab_map_h(), config.vab_map_w()};
  for (std::size_t i = 1; i < vab_conv.size(); ++i)
    if (nn::Winograd3x3<T>::chosen_for(*vab_conv[i], map, batch)) vab_wino[i].emplace(*vab_conv[i], map);
}

template <typename T>
nn::Mat<T> Aben<T>::Impl::vab_conv_forward(std::size_t i, const Mat& x, nn::Spatial map,
                                           StepCache<T>* cache) const {
  if (!vab_wino[i]) return vab_conv[i]->forward(x, map, cache ? &cache->conv[i] : nullptr);
  if (cache) {
    cache->conv[i].x = x;
    cache->conv[i].in = map;
  }
  return vab_wino[i]->forward(x);
}

template <typename T>
nn::Mat<T> Aben<T>::Impl::vab_conv_backward(std::size_t i, const Mat& dy,
                                            const typename nn::Conv2d<T>::Cache& cache) {
  return vab_wino[i] ? vab_wino[i]->backward(dy, cache.x) : vab_conv[i]->backward(dy, cache);
}

template <typename T>
void Aben<T>::Impl::encode_sequence_inputs(const AbenBatch<T>& batch, bool training, nn::Rng& rng,
                                           bool backward, SequenceTrace<T>& trace) {
  if (training) {
    gen_drop[0].reseed(rng.next_u64());
    gen_drop[1].reseed(rng.next_u64());
  }
  // Drawn only when used, so runs without it keep their random streams.
  trace.drop_features = training && config.feature_dropout > 0;
  if (trace.drop_features) feature_drop.reseed(rng.next_u64());
  const nn::Index visual_rows = config.visual_dim();
  Mat xf = encode_input(batch);
  if (trace.drop_features)
    xf.topRows(visual_rows) = feature_drop.forward(xf.topRows(visual_rows), true, &trace.feature_drop_cache);
  trace.xe = nn::tanh_forward<T>(enc.forward(xf, backward ? &trace.enc_cache : nullptr));
  trace.vf = pooled_scene(batch.scene);
  if (config.has_vab()) {
    trace.a0 = vab_conv[0]->forward(trace.vf, nn::Spatial{config.vab_map_h(), config.vab_map_w()},
                                    backward ? &trace.a0_cache : nullptr);
    trace.weff = vab_weff();
  }
  if (config.has_context_lab()) trace.wst = lab_wst();
}

template <typename T>
Losses Aben<T>::Impl::run_sequence(const AbenBatch<T>& batch, const TrainStepOptions& options, nn::Rng& rng,
                                   bool backward, SequenceTrace<T>& trace) {
  const nn::Index b = batch.size();
  const auto& targets = trace.targets;
  const nn::Index steps = static_cast<nn::Index>(targets.size());
  nn::Index count = 0;
  for (const auto& t : targets) count += nn::count_tokens(t, config.pad_id);
  const T scale = T(1) / static_cast<T>(count);
  const auto& bw = options.branches;
  const T scale_v = scale * static_cast<T>(bw.visual), scale_l = scale * static_cast<T>(bw.linguistic),
          scale_g = scale * static_cast<T>(bw.generation);
  encode_sequence_inputs(batch, options.training, rng, backward, trace);

  auto& hist = trace.hist;
  auto& q = trace.q;  // q[j] = Wst hist[j] (3H, B)
  hist.assign(static_cast<std::size_t>(steps) + 1, Mat());
  q.assign(static_cast<std::size_t>(steps) + 1, Mat());
  hist[0] = trace.xe;
  const bool lab = config.has_context_lab();
  if (lab) q[0] = nn::matmul<T>(trace.wst, false, trace.xe, false);
  nn::LstmState<T> state;
  for (nn::Index l = 0; l < config.lstm_layers; ++l) {
    state.h.push_back(trace.xe);
    state.c.push_back(Mat::Zero(config.hidden, b));
  }
  if (backward && static_cast<nn::Index>(caches.size()) < steps)
    caches.resize(static_cast<std::size_t>(steps));
  StepOutput<T> out;
  Mat context, lab_pre1;
  std::vector<int> ids(static_cast<std::size_t>(b), config.bos_id);
  std::vector<int> argmax(static_cast<std::size_t>(b), config.bos_id);
  const std::span<const T> wts(batch.weights);
  double sum_v = 0, sum_l = 0, sum_g = 0;
  for (nn::Index s = 0; s < steps; ++s) {
    if (s > 0) {
      const auto& label = targets[static_cast<std::size_t>(s - 1)];
      for (std::size_t i = 0; i < ids.size(); ++i) {
        const bool teacher = options.teacher_forcing >= 1.0 || rng.uniform() < options.teacher_forcing;
        ids[i] = teacher ? label[i] : argmax[i];
      }
    }
    if (lab) {
      build_context(hist, s, context);
      lab_pre1_from_products(q, s, lab_pre1);
    }
    StepCache<T>* cache = backward ? &caches[static_cast<std::size_t>(s)] : nullptr;
    nn::LstmState<T> next;
    step(ids, trace.vf, trace.a0, trace.weff, hist[static_cast<std::size_t>(s)], state, next, context,
         &lab_pre1, options.training, cache, out);
    state = std::move(next);
    hist[static_cast<std::size_t>(s) + 1] = out.h;
    if (lab) q[static_cast<std::size_t>(s) + 1] = nn::matmul<T>(trace.wst, false, out.h, false);
    const auto& tgt = targets[static_cast<std::size_t>(s)];
    auto branch_loss = [&](const Mat& logit, T branch_scale, Mat* dlogit) {
      return nn::softmax_cross_entropy<T>(logit, tgt, config.pad_id, branch_scale, dlogit, wts).loss_sum;
    };
    if (config.has_vab())
      sum_v += bw.visual * branch_loss(out.logit_v, scale_v, cache ? &cache->dlogit_v : nullptr);
    if (config.has_linguistic_head())
      sum_l += bw.linguistic * branch_loss(out.logit_l, scale_l, cache ? &cache->dlogit_l : nullptr);
    sum_g += bw.generation * branch_loss(out.logit_g, scale_g, cache ? &cache->dlogit_g : nullptr);
    if (options.teacher_forcing < 1.0)
      for (nn::Index i = 0; i < b; ++i) {
        nn::Index best = 0;
        out.logit_g.col(i).maxCoeff(&best);
        argmax[static_cast<std::size_t>(i)] = static_cast<int>(best);
      }
  }
  Losses losses;
  losses.tokens = count;
  losses.visual = sum_v / static_cast<double>(count);
  losses.linguistic = sum_l / static_cast<double>(count);
  losses.generation = sum_g / static_cast<double>(count);
  return losses;
}

template <typename T>
void Aben<T>::Impl::backward_sequence(const SequenceTrace<T>& trace) {
  // Back-propagation through time.
  const nn::Index n = config.context, b = trace.xe.cols();
  const nn::Index steps = static_cast<nn::Index>(trace.targets.size());
  const bool lab = config.has_context_lab();
  std::vector<Mat> dhist(static_cast<std::size_t>(steps) + 1, Mat::Zero(config.hidden, b));
  nn::LstmState<T> dstate;  // dL/d(state after step s); empty = zeros
  std::vector<Mat> dq(lab ? static_cast<std::size_t>(steps) + 1 : 0, Mat::Zero(3 * config.hidden, b));
  Mat dvf = Mat::Zero(trace.vf.rows(), trace.vf.cols());
  Mat da0 = Mat::Zero(trace.a0.rows(), trace.a0.cols());
  Mat dcontext, dlab_pre1;
  for (nn::Index s = steps - 1; s >= 0; --s) {
    auto& c = caches[static_cast<std::size_t>(s)];
    Mat& dh = dhist[static_cast<std::size_t>(s) + 1];
    step_backward_heads(c, dh, dcontext, &dlab_pre1);
    if (lab) {
      for (nn::Index t = 0; t < n; ++t) {
        Mat& target = dhist[static_cast<std::size_t>(std::max<nn::Index>(0, s + 1 - n + t))];
        for (nn::Index i = 0; i < b; ++i) target.col(i) += dcontext.col(i * n + t);
      }
      lab_pre1_backward(dlab_pre1, s, dq);
      // Every step that reads h_{s+1} is done: add the shared LAB products' gradient.
      nn::gemm<T>(trace.wst, true, dq[static_cast<std::size_t>(s) + 1], false, dh, T(1), T(1));
    }
    step_backward_core(c, dh, dstate, trace.vf, trace.weff, dvf, da0, dhist[static_cast<std::size_t>(s)]);
  }
  if (lab) nn::gemm<T>(trace.wst, true, dq[0], false, dhist[0], T(1), T(1));
  shared_products_backward(trace, dq);
  // conv1's v_f part: weight, bias, dL/dv_f
  if (config.has_vab()) dvf += vab_conv[0]->backward(da0, trace.a0_cache);
  Mat dxe = dhist[0];
  for (const auto& dh0 : dstate.h) dxe += dh0;  // x_e is h_0 of every layer
  set_input_grads(trace, enc.backward(nn::tanh_backward<T>(dxe, trace.xe), trace.enc_cache), dvf);
}

// Weight gradients of the products shared by the steps (Wst h_j, Weff u_k), one GEMM each.
template <typename T>
void Aben<T>::Impl::shared_products_backward(const SequenceTrace<T>& trace, const std::vector<Mat>& dq) {
  const nn::Index b = trace.xe.cols();
  const nn::Index steps = static_cast<nn::Index>(trace.targets.size());
  if (config.has_context_lab()) {
    Mat dq_all(3 * config.hidden, (steps + 1) * b), h_all(config.hidden, (steps + 1) * b);
    for (nn::Index j = 0; j <= steps; ++j) {
      dq_all.middleCols(j * b, b) = dq[static_cast<std::size_t>(j)];
      h_all.middleCols(j * b, b) = trace.hist[static_cast<std::size_t>(j)];
    }
    lab_wst_backward(nn::matmul<T>(dq_all, false, h_all, true));
  }
  if (!config.has_vab()) return;
  const nn::Index pc = pixels * config.vab_channels;
  Mat dp_all(pc, steps * b), u_all(config.map_channels, steps * b);
  for (nn::Index j = 0; j < steps; ++j) {
    const auto& c = caches[static_cast<std::size_t>(j)];
    dp_all.middleCols(j * b, b) = nn::ConstMatMap<T>(c.vab_dpre1.data(), pc, b);
    u_all.middleCols(j * b, b) = c.vab_u;
  }
  vab_weff_backward(nn::matmul<T>(dp_all, false, u_all, true));
}

// dL/dx_f and dL/dv_f back through the feature dropout, the standardisation and the pooling.
template <typename T>
void Aben<T>::Impl::set_input_grads(const SequenceTrace<T>& trace, Mat dxf, const Mat& dvf) {
  const nn::Index visual_rows = config.visual_dim();
  if (trace.drop_features)
    dxf.topRows(visual_rows) = feature_drop.backward(dxf.topRows(visual_rows), trace.feature_drop_cache);
  if (config.standardise_features)
    dxf.topRows(visual_rows) =
        dxf.topRows(visual_rows).array().colwise() / feature_std->value().col(0).array();
  input_grads.target = dxf.topRows(config.target_dim);
  input_grads.source = dxf.middleRows(config.target_dim, config.source_dim);
  if (config.neighbourhood)
    input_grads.neighbourhood =
        dxf.middleRows(config.target_dim + config.source_dim, config.neighbourhood_dim());
  input_grads.relation = dxf.bottomRows(kRelationDim);
  input_grads.scene = config.vab_avg_pool
                          ? nn::avg_pool2d_backward<T>(dvf, nn::Spatial{config.map_h, config.map_w}, 2, 2)
                          : dvf;
}

template <typename T>
std::vector<nn::Mat<T>> Aben<T>::Impl::save_running_stats() const {
  std::vector<Mat> saved;
  auto keep = [&](const nn::BatchNorm<T>& bn) {
    saved.push_back(bn.running_mean().value());
    saved.push_back(bn.running_var().value());
  };
  for (const auto& bn : lab_bn)
    if (bn) keep(*bn);
  if (lab_att_bn) keep(*lab_att_bn);
  return saved;
}

template <typename T>
void Aben<T>::Impl::restore_running_stats(const std::vector<Mat>& saved) {
  std::size_t i = 0;
  auto put = [&](const nn::BatchNorm<T>& bn) {
    bn.running_mean().value() = saved[i++];
    bn.running_var().value() = saved[i++];
  };
  for (const auto& bn : lab_bn)
    if (bn) put(*bn);
  if (lab_att_bn) put(*lab_att_bn);
}

template struct Aben<float>::Impl;
template struct Aben<double>::Impl;

}  // namespace aben::model
