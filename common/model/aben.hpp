#pragma once
// The Attention Branch Encoder-Decoder Network (ABEN, paper Section IV) on aben::nn.
//
//   encoder:    x_e = tanh(FC([target; source; x_rel]))                         (H, B)
//               x_e initialises h_0 of every LSTM layer (c_0 = 0) and pads the LAB context.
//   VAB, step k: z = v_f + P(h_{k-1}) (broadcast over the map), 4 x (conv3x3 + ReLU) (C channels),
//               P_v = FC(GAP(conv4)), att_k = sigmoid(conv1x1(conv3)) (1, pixels),
//               v_k = FC(GAP(att_k .* v_f))                                      (H, B)
//   decoder:    3-layer LSTM, input [embedding(y_{k-1}); v_k], output h_k (top layer)
//   LAB:        c_k = [h_{k-N} .. h_{k-1}] (padded with x_e), 3 x (Conv1d k3 p1 + BN + ReLU),
//               P_l = FC(flatten(conv3)), a_k = sigmoid(BN(conv1x1(conv2))) (1, N),
//               l_k = flatten((1 + a_k) .* c_k)                                   (N*H, B)
//   generation: P_g = FC(ReLU(FC(ReLU(FC([h_k; l_k])))))                          (V, B)
//   loss:       L_v + L_l + L_g, token means over the batch's non-padding targets.
// Storage follows common/nn/README.md: one column per sample. Every parameter is registered in
// the caller's ParamStore under "aben.*". Aben<float> trains and decodes; Aben<double> exists for
// the whole-model gradient check.
#include <Eigen/Core>
#include <filesystem>
#include <memory>
#include <nlohmann/json.hpp>
#include <string>
#include <string_view>
#include <vector>

#include "aben/model/relation_features.hpp"  // kRelationDim
#include "aben/nn/adam.hpp"
#include "aben/nn/params.hpp"
#include "aben/nn/rng.hpp"
#include "aben/nn/tensor.hpp"
#include "aben/text/vocab.hpp"

namespace aben::model {

namespace nn = aben::nn;

struct AbenConfig {  // every size of the network; JSON round trip
  // NOTE: the agreed draft named this field `preset`, which C++ forbids beside the static function
  // preset(name) below; the field is `preset_name` (JSON key "preset").
  std::string preset_name = "cpu";  // "paper" | "cpu" | "table" | "tiny" (tests)
  // Which network (docs/architecture.md, "The paper table's baselines"): "aben" (the paper's),
  // "multi-abn" (Magassouba et al. 2019: the VAB, and a linguistic attention branch over the
  // latent dimensions of h_k whose perception output predicts the word; no context LAB, no
  // generation branch) or "vse" (Vinyals et al. 2015: x_e starts the LSTM, which sees
  // FC(GAP(v_f)) and the word at every step and predicts with one FC; no attention). The
  // baselines ignore the sizes they have no layer for (gen_hidden, vab_channels for vse, context).
  std::string architecture = "aben";
  nn::Index target_dim = 0;        // pooled target crop feature (backbone channels)
  nn::Index source_dim = 0;        // pooled source crop feature
  nn::Index map_channels = 0;      // channels of the scene map v_f
  nn::Index map_h = 7, map_w = 7;  // spatial size of v_f as it enters the VAB
  bool vab_avg_pool = false;       // the paper's 2x2 average pooling of v_f (a flag)
  nn::Index hidden = 768;          // H: LSTM cells, x_e, v_k
  nn::Index embed = 768;           // E: subword embedding width (the LSTM sees E)
  nn::Index gen_hidden = 768;      // G: generation-branch FC width
  nn::Index vab_channels = 512;    // C: VAB convolution channels
  nn::Index lstm_layers = 3;
  nn::Index context = 10;  // N: LAB context length
  nn::Index vocab_size = 0;
  nn::Index max_length = 40;               // decoding limit in subwords (without BOS/EOS)
  int pad_id = 0, bos_id = 2, eos_id = 3;  // from text/special_tokens.hpp
  std::string embedding = "subword";       // "subword" | "bert" | "word-skipgram"
  bool freeze_embedding = false;
  // Added beyond the agreed minimum:
  nn::Index embedding_dim = 0;        // E': width of the embedding TABLE; 0 = embed. When it differs
                                      // from embed, a Linear E' -> E projects the looked-up vectors
                                      // (a given BERT matrix of another width). set_embedding needs
                                      // the matrix to be (E' or embed, vocab_size).
  double dropout = 0.0;               // dropout on the generation branch's hidden layers (training)
  bool standardise_features = false;  // x_f's target and source rows enter as (x - mean) / std with
                                      // the training split's statistics (set_feature_statistics),
                                      // as x_rel does: raw backbone features (mean ~1, up to ~10)
                                      // saturate tanh(FC(x_f)) and drown the 15 x_rel values
  double feature_dropout = 0.0;       // dropout on the pooled target and source features of x_f
                                      // (training): keeps the model from memorising samples by
                                      // their crops, so it learns the geometry x_rel carries
  bool neighbourhood = false;         // x_f also gets the target's neighbourhood on the scene map
                                      // (neighbourhood.hpp; AbenBatch::neighbourhood), standardised
                                      // and dropped like the crop features: what a twin or a
                                      // landmark looks like, beside the target (issue #15)

  nlohmann::json to_json() const;
  static AbenConfig from_json(const nlohmann::json&);  // throws naming the missing/bad key
  // "paper" (H=E=G=768, C=512, 3 layers, N=10), "cpu" (sized so the full default training takes
  // about 30 minutes on 2 cores), "table" (the cpu network, a copy the paper table's runs keep),
  // "tiny" (tests). Feature sizes are filled in by the caller.
  static AbenConfig preset(std::string_view name);
  // The sizes a backbone fixes: target and source crops and the scene map of `channels`, the
  // scene map of `map` cells.
  void fit_backbone(nn::Index channels, nn::Spatial map);
  // The sizes and ids a vocabulary fixes: V, [PAD], BOS ([CLS]) and EOS ([SEP]).
  void fit_vocabulary(nn::Index size, const text::SpecialIds& special);
  // Throws std::invalid_argument naming the first bad field (sizes, ids, embedding kind).
  void validate() const;
  nn::Index table_dim() const { return embedding_dim > 0 ? embedding_dim : embed; }
  nn::Index neighbourhood_dim() const { return neighbourhood ? 6 * map_channels : 0; }  // kNeighbourhoodCells
  // The rows of x_f that standardise_features and feature_dropout act on: target, source and
  // the neighbourhood; x_rel follows them.
  nn::Index visual_dim() const { return target_dim + source_dim + neighbourhood_dim(); }
  bool has_vab() const { return architecture != "vse"; }               // the visual attention branch
  bool has_context_lab() const { return architecture == "aben"; }      // the LAB over c_k and P_g's MLP
  bool has_latent_lab() const { return architecture == "multi-abn"; }  // multi-abn's branch over h_k
  bool has_linguistic_head() const { return has_context_lab() || has_latent_lab(); }  // P_l, loss L_l
  // Spatial size of the map the VAB convolves (after the optional 2x2 pooling).
  nn::Index vab_map_h() const;
  nn::Index vab_map_w() const;
};

template <typename T>
struct AbenBatch {           // B samples, nn layout (one column per sample)
  nn::Mat<T> target;         // (target_dim, B)
  nn::Mat<T> source;         // (source_dim, B)
  nn::Mat<T> relation;       // (15, B) standardised x_rel
  nn::Mat<T> scene;          // (map_channels, map_h*map_w*B) scene map v_f (before optional pooling)
  nn::Mat<T> neighbourhood;  // (6*map_channels, B) with AbenConfig::neighbourhood, else empty
  std::vector<std::vector<int>> tokens;  // per sample: subword ids WITHOUT BOS/EOS (the model
                                         // feeds BOS first and predicts ... EOS); empty for decoding
  std::vector<T> weights;                // per sample: the weight of its tokens in all three losses (empty: 1
                                         // each). Self-critical training passes rewards minus baselines.
  nn::Index size() const { return target.cols(); }  // B
};

struct Losses {  // token means over the batch's non-padding targets (weighted by
                 // AbenBatch::weights when given)
  double visual = 0, linguistic = 0, generation = 0;  // L_v, L_l, L_g
  nn::Index tokens = 0;
  double total() const { return visual + linguistic + generation; }
};

struct TrainStepOptions {
  double teacher_forcing = 1.0;  // probability of feeding the label at each step (scheduled
                                 // sampling epsilon); otherwise feed the generation branch's argmax
  bool training = true;          // BatchNorm batch statistics + dropout
  // Weights of L_v, L_l, L_g in the loss and its gradients. Self-critical training trains only
  // the generation branch on the sentences it drew ({0, 0, 1}): the attention branches are no
  // policy, and pushing their log-probabilities of unrewarded sentences down has no bound.
  struct BranchWeights {
    double visual = 1, linguistic = 1, generation = 1;
  } branches;
};

// The beam width aben's tools decode with unless told otherwise (aben-decoder, aben-train
// --evaluate, aben-viz, the launch scripts): on the validation split of the default data set,
// beam 3 names the target uniquely 5-10 points more often than greedy decoding
// (docs/results.md). DecodeOptions itself defaults to greedy.
inline constexpr int kDefaultToolBeamWidth = 3;

struct DecodeOptions {
  int beam_width = 1;         // 1 = greedy
  double length_alpha = 0.0;  // length normalisation: score / len^alpha (0 = none)
  nn::Index max_length = 0;   // 0 = config.max_length
  bool force_beam = false;    // run the beam-search code even at width 1 (tests compare it
                              // with the greedy code)
  bool sample = false;        // draw each token from softmax(log P_g / temperature) instead of
                              // taking the argmax (beam_width must be 1): the exploration of
                              // self-critical training. log_prob stays the model's own log P_g.
  double temperature = 1.0;
  std::uint64_t seed = 0;  // the sampling stream: the same seed draws the same tokens
};

struct Generation {                      // one decoded sample
  std::vector<int> ids;                  // subword ids, without BOS/EOS
  bool ended = false;                    // false when cut at max_length
  double log_prob = 0;                   // sum of log P_g over the emitted ids (and EOS if ended)
  Eigen::MatrixXf linguistic_attention;  // (N, steps): a_k of the LAB at each emitted step
  Eigen::MatrixXf visual_attention;      // (map_h*map_w, steps): the VAB map at each step
  nn::Index map_h = 0, map_w = 0;        // shape of one visual map (after optional pooling)
};
// "steps" above = ids.size() + (ended ? 1 : 0): one column per emitted token, EOS included.
// linguistic_attention row n is context slot n: row N-1 is h_{k-1}, row 0 is h_{k-N}.

// The precision of the weights decoding streams (issue #17). kBf16 is opt-in: the sentences
// may differ from fp32's where two candidates are close (docs/results.md measures how often).
enum class DecodePrecision { kFp32, kBf16 };
DecodePrecision parse_decode_precision(const std::string& name);  // "fp32" | "bf16"; throws
const char* decode_precision_name(DecodePrecision p);

template <typename T>
class Aben {
 public:
  // Registers every parameter in `store` under "aben.*" names; initialisation from the store's seed.
  // Throws std::invalid_argument when config.validate() fails.
  Aben(const AbenConfig& config, nn::ParamStore<T>& store);
  ~Aben();
  Aben(const Aben&) = delete;
  Aben& operator=(const Aben&) = delete;

  const AbenConfig& config() const;
  nn::ParamStore<T>& store();
  // Forward + backward over a batch (step by step, BPTT): ACCUMULATES gradients into the store
  // (the caller zero_grad()s, clips and steps Adam) and returns the losses. Loss = L_v + L_l + L_g.
  // `rng` draws the scheduled-sampling coins (one per sample and step) and the dropout seeds.
  Losses forward_backward(const AbenBatch<T>& batch, const TrainStepOptions& options, nn::Rng& rng);
  // Forward only, teacher forced, inference mode: the validation loss. No gradients.
  Losses evaluate(const AbenBatch<T>& batch) const;
  // Forward only with explicit options (no gradients, training = BatchNorm batch statistics but the
  // running statistics are NOT updated). Used by the gradient check to evaluate the same loss that
  // forward_backward differentiates.
  Losses loss(const AbenBatch<T>& batch, const TrainStepOptions& options, nn::Rng& rng) const;
  // Greedy (beam_width 1) or beam search with the generation branch's P_g; never crashes on a
  // sequence that never emits EOS (cut at max_length, ended = false). An empty batch returns {}.
  std::vector<Generation> generate(const AbenBatch<T>& batch, const DecodeOptions& options) const;
  // Every finished hypothesis of each sample (up to beam_width; one when greedy or sampling),
  // best first by the order generate() picks with: front() is generate()'s sentence.
  std::vector<std::vector<Generation>> generate_candidates(const AbenBatch<T>& batch,
                                                           const DecodeOptions& options) const;
  // Optional pre-trained embedding matrix (E' x V), projected when E' != embed. The model must have
  // been built with config.embedding_dim = E' (0 when E' == embed) and freeze_embedding = frozen:
  // the layout of the store follows the config so that a saved model reloads; a mismatch throws
  // std::invalid_argument saying which config field to set.
  void set_embedding(const Eigen::MatrixXf& matrix, bool frozen);
  // The per-row statistics of [target; source] features that standardise them (config
  // standardise_features); stored in the model's buffers, so saved with it. Throws
  // std::invalid_argument when the flag is off, a size differs from target_dim + source_dim, or
  // a std is not positive and finite.
  void set_feature_statistics(const Eigen::VectorXf& mean, const Eigen::VectorXf& std);
  // kBf16: generate() multiplies bf16 copies of the weights (nn/bf16.hpp; Aben<float> only,
  // Aben<double> throws std::invalid_argument). The copies are made here and again after any
  // call that changes the weights (forward_backward, set_embedding), before the next generate().
  void set_decode_precision(DecodePrecision precision);
  DecodePrecision decode_precision() const;

  // Input gradients of the last forward_backward call (for the gradient check): dL/dtarget,
  // dL/dsource, dL/drelation, dL/dscene, shaped like the batch's matrices.
  const AbenBatch<T>& input_gradients() const;

  struct Impl;

 private:
  std::unique_ptr<Impl> impl_;
};

// A model file: nn checkpoint (common/nn/checkpoint.hpp) whose config string is the JSON
//   {"format": "aben-model", "version": 1, "config": AbenConfig::to_json(), "extra": extra}
// plus the vocabulary and every tensor of the store (parameters and BatchNorm running statistics).
// With `adam`, Adam's moments and step count are saved too (to resume training bit-exactly).
// Written atomically (temporary file + fsync + rename). Throws std::invalid_argument when the
// vocabulary size differs from config.vocab_size, nn::CheckpointError on an I/O failure.
void save_model(const std::filesystem::path& path, const AbenConfig& config,
                const std::vector<std::string>& vocabulary, const nn::ParamStore<float>& store,
                const nlohmann::json& extra = {},  // extra: e.g. backbone id, relation stats, epoch
                const nn::Adam<float>* adam = nullptr);
struct LoadedModel {
  AbenConfig config;
  std::vector<std::string> vocabulary;
  nlohmann::json extra;
  std::unique_ptr<nn::ParamStore<float>> store;
  std::unique_ptr<Aben<float>> model;
  // When the file holds optimiser state, Adam's moments are already in `store` (adam_m/adam_v):
  // make `nn::Adam<float> adam(*loaded.store, options)` and call adam.set_steps(adam_steps).
  bool has_optimizer_state = false;
  std::int64_t adam_steps = 0;
};
// Throws nn::CheckpointError (a std::runtime_error) naming the file and what is wrong: missing,
// truncated, corrupted (checksum), wrong magic/version, not an aben model, bad config, a tensor
// missing or of the wrong shape.
LoadedModel load_model(const std::filesystem::path& path);

}  // namespace aben::model
