#pragma once
// The training loop: batches of each epoch replayed through a recorded TrainingStep (one per
// batch size in use), with the data set on the device and one step always queued behind the
// one running: the host fills and submits step k + 1 while the device runs step k. Each step
// leaves its loss terms in a slot of a ring that the host reads (and checks for NaN/inf, naming
// the step) every few steps and at the end of each epoch. Checkpoints every few epochs, at the
// end and on interruption, and a loss CSV per epoch.
#include <atomic>
#include <chrono>
#include <filesystem>
#include <functional>
#include <map>
#include <memory>
#include <optional>

#include "host/model/vae.h"
#include "host/run/checkpoint.h"
#include "host/run/critic_training.h"
#include "host/run/training_data.h"

namespace emovae::run {

struct TrainOptions {
  uint32_t epochs = 20;          // train until this many epochs are complete
  uint32_t batch = 256;
  uint64_t seed = 1;
  std::filesystem::path out;     // checkpoint path
  std::optional<std::filesystem::path> resume;
  std::optional<std::filesystem::path> log;  // loss CSV
  uint32_t checkpoint_every = 5;  // epochs
  uint64_t max_steps = 0;         // stop (with a checkpoint) after this many steps in this run; 0: no limit
  // A model with a critic: train it first (run/critic_training.h), or keep the critic parameters
  // the model holds (a critic trained once and shared, as the backend tests do). An adversarial
  // critic resumes from the checkpoint instead, as it goes on training beside the model.
  bool train_critic = true;
};

struct EpochRecord {
  uint32_t epoch = 0;  // 1-based: the epoch just completed
  uint64_t step = 0;
  std::vector<float> terms;  // mean of each loss term over the epoch's pairs
  float total = 0;
  double pairs_per_second = 0;
  double seconds = 0;
};

struct StepRecord {
  uint64_t step;
  std::vector<float> terms;
};

class TrainingError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

class Trainer {
 public:
  Trainer(model::Model& model, const TrainingData& data, TrainOptions options);
  ~Trainer();

  // Runs to options.epochs (or until stop() or max_steps); returns the epochs this run did.
  std::vector<EpochRecord> run();
  // Every step's loss terms (for the equivalence tests), when asked before run().
  void record_steps(bool on) { record_steps_ = on; }
  const std::vector<StepRecord>& steps() const { return step_records_; }
  const TrainingState& state() const { return state_; }
  bool interrupted() const { return interrupted_; }
  // How the window critic trained (a model with a critic: it trains when the trainer is made).
  const std::optional<CriticReport>& critic() const { return critic_; }

  // Called on each epoch's end, and with progress within an epoch (fraction, pairs/s).
  std::function<void(const EpochRecord&)> on_epoch;
  std::function<void(uint32_t epoch, double fraction, double pairs_per_second, const std::vector<float>& terms)> on_progress;

  // Asks a running trainer to stop after the current step (signal-safe).
  static void request_stop();

 private:
  // A submitted step whose losses the host has not read yet.
  struct Pending {
    uint64_t step;
    uint32_t slot, rows;
    size_t batch_index;
    nn::PlanId plan;
  };
  static constexpr uint32_t kRingSlots = 32;
  static constexpr size_t kReadEvery = 16;  // steps between reads of the ring (at most kRingSlots - 2)

  model::Step& step_for(uint32_t rows);
  void fill_inputs(model::Step& step, int set, const Batch& batch, uint64_t global_step, uint32_t slot);
  // Appends (row, first and last row of its clip) of each row to indices_.
  void append_references(const std::vector<uint32_t>& rows);
  void fill_temporal_inputs(model::StepInputs& in, const Batch& batch);
  // An adversarial critic's real windows (as many as its generated ones) and control.
  void fill_adversary_inputs(model::StepInputs& in, uint64_t global_step, nn::StepControl control);
  // Reads the losses of the first `count` pending steps (waiting for them), checks them and
  // adds them to the epoch's sums.
  void read_losses(std::vector<Pending>& pending, size_t count);
  void save();
  void log_epoch(const EpochRecord& record);

  model::Model& model_;
  const TrainingData& data_;
  TrainOptions options_;
  TrainingState state_;
  nn::Allocations memory_;  // the data table and the loss ring; before steps_, whose plans use them
  nn::Tensor table_, ring_;
  std::map<uint32_t, std::unique_ptr<model::Step>> steps_;
  std::map<uint32_t, int> next_set_;  // by batch size: the input set of its step to fill next
  std::map<std::pair<uint32_t, int>, nn::PlanId> last_plan_;  // by (batch size, input set): the plan it last ran
  std::string log_csv_;  // the loss log so far (header and one row per epoch), when logging
  std::vector<StepRecord> step_records_;
  bool record_steps_ = false;
  bool interrupted_ = false;
  std::optional<CriticReport> critic_;
  std::vector<CriticWindow> real_windows_;  // an adversarial critic's real windows, drawn from each step
  std::vector<uint32_t> indices_, base_indices_;
  std::vector<float> values_;
  // The epoch in progress, for progress reports.
  std::chrono::steady_clock::time_point epoch_start_;
  uint64_t pairs_before_ = 0;  // pairs of this epoch done before a resume
  size_t epoch_batches_ = 0;
};

// Options that train to `epochs` epochs into `out` with its loss log, resuming `out` where it
// exists, with ten checkpoints along the way.
TrainOptions resumable_options(uint32_t epochs, uint32_t batch, uint64_t seed, const std::filesystem::path& out,
                               const std::optional<std::filesystem::path>& log);

// Trains a model of `config` to `epochs` epochs into the checkpoint `out` (with its loss log):
// from scratch, or resumed where `out` already exists, or kept where it already has them.
// Ctrl-C saves and throws, naming the checkpoint to resume. `report` gets one line per few
// epochs. Returns whether any training was done. A damaged `out` is refused saying to delete it,
// then `retrain_hint` (the caller's own way to train it again, if it has one).
bool train_or_resume(nn::Backend& backend, const TrainingData& data, const model::ModelConfig& config, uint32_t epochs,
                     uint32_t batch, uint64_t seed, const std::filesystem::path& out, const std::filesystem::path& log,
                     const std::function<void(const std::string&)>& report, const std::string& retrain_hint = "");

}  // namespace emovae::run
