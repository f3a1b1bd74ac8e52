#pragma once
// The per-epoch record of a training run: the CSV log (one row per epoch) and what the loss
// plot (the paper's Fig. 4) is drawn from. The CSV is rewritten in full after every epoch, so
// after a resume it still holds the whole run.
#include <filesystem>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

namespace aben::train {

struct EpochRecord {
  int epoch = 0;                                                        // 1-based
  std::int64_t step = 0;                                                // optimiser steps so far
  double train_visual = 0, train_linguistic = 0, train_generation = 0;  // token means over the epoch
  double val_visual = 0, val_linguistic = 0, val_generation = 0;        // teacher forced, inference mode
  double val_meteor = 0, val_bleu4 = 0, val_cider = 0;                  // greedy decoding of val
  double val_referential = 0;    // share of decoded val instructions passing the referential check
  double teacher_forcing = 1.0;  // epsilon used in this epoch
  double train_reward = 0;       // self-critical epochs: mean reward of the drawn training sentences
                                 // (0 in cross-entropy epochs)
  double seconds = 0;            // wall time of the epoch (training + validation)

  double train_total() const { return train_visual + train_linguistic + train_generation; }
  double val_total() const { return val_visual + val_linguistic + val_generation; }
};

nlohmann::json to_json(const EpochRecord& r);
EpochRecord epoch_record_from_json(const nlohmann::json& j);  // throws naming the missing key

// Validation floors of a selection: an epoch below one of them is chosen only when no epoch
// clears them all (a model that picks out its target but no longer words it like the references).
struct SelectionFloors {
  double meteor = 0;
  double bleu4 = 0;
  bool cleared_by(const EpochRecord& r) const { return r.val_meteor >= meteor && r.val_bleu4 >= bleu4; }
};

// The epoch `best.ckpt` keeps under selection rule `select`: "meteor" = the first epoch with the
// highest val_meteor; "referential" = the highest val_referential, ties by val_meteor, then the
// earliest; among the epochs that clear `floors` when there are any. 0 for no records. Throws
// std::invalid_argument on another rule. Adding a record moves the choice only to that record.
int best_epoch(const std::vector<EpochRecord>& records, const std::string& select,
               const SelectionFloors& floors = {});
// The first epoch with a self-critical reward (train_reward > 0), 0 when there is none.
int first_self_critical_epoch(const std::vector<EpochRecord>& records);

// The CSV header, in column order.
const std::vector<std::string>& csv_columns();
// Writes header + one row per record (atomically: a temporary file renamed over `path`).
// Throws std::runtime_error naming the path if it cannot be written.
void write_csv(const std::filesystem::path& path, const std::vector<EpochRecord>& records);
// Reads a file written by write_csv. Throws std::runtime_error naming the path and line on a
// bad header, a wrong column count or a value that is not a number.
std::vector<EpochRecord> read_csv(const std::filesystem::path& path);

}  // namespace aben::train
