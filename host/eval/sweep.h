#pragma once
// emovae sweep: model variants x seeds, each scored on the held-out protocol (protocol.h) and
// on the paper's table workload, drawn as the frontier of emotion against content
// recognition. Everything it trains and scores is kept in its folder, so an interrupted sweep
// resumes where it stopped; before it starts it says how long the rest will take.
#include <filesystem>
#include <string>
#include <vector>

#include "host/eval/scores.h"
#include "host/model/config.h"
#include "host/motion/dataset.h"
#include "host/nn/backend.h"
#include "host/run/generation.h"

namespace emovae::eval {

struct Variant {
  std::string name;
  model::ModelConfig config;  // config.gain: the gain its clips are generated with
  std::string trained_as;  // another variant whose trained models this one generates with (same config)
  bool foot_contact = true;  // its clips generated with the feet kept (run::GenerationSettings)
  // Frames per training step, in place of the sweep's batch (the style-code model trains on 32
  // windows of 64 frames a step, the pilot's).
  std::optional<uint32_t> batch;
  uint32_t batch_or(uint32_t sweep_batch) const { return batch.value_or(sweep_batch); }
  run::GenerationChoice generation() const { return {config.gain, foot_contact}; }
  // The variant whose folder holds the models this one generates with.
  const std::string& trained_under() const { return trained_as.empty() ? name : trained_as; }
};

// The variants `emovae sweep` knows by name (docs/method.md describes each).
const std::vector<Variant>& builtin_variants();
// The variant `emovae train` and `emovae study` use unless told otherwise: the one the sweep's
// choice rule picked on the held-out protocol (docs/method.md, docs/results.md).
constexpr const char* kDefaultVariant = "residual-weak-0-gain1.25";
// Names of built-in variants, or NAME:KEY=VALUE,... where the keys are objective, mixed_weight,
// window, residual, latent, hidden, alpha, critic (the critic's weight), critic_input,
// critic_training, cycle, smooth, lr (a variant of the paper's configuration, or with kind=temporal
// first, of the temporal model's), gain (generation), and from=OTHER (generate with OTHER's
// trained models: its configuration, this gain), feet=on|off (generation: whether the feet are
// kept, run::GenerationSettings::foot_contact).
std::vector<Variant> parse_variants(const std::vector<std::string>& specs);

// A sweep is independent jobs that share out_dir: job 0 trains the evaluator and scores the
// real takes (the references); jobs 1..N each train and score one model (a variant, a seed, and
// a held-out fold or the table workload), in any order once job 0 is done, as separate
// processes on as many machines as share the folder (a Slurm job array, GNU parallel); the
// report is then built from the jobs that are done.
enum class SweepStep {
  All,       // every job not yet done, then the report
  ListJobs,  // print one command line per job, and the report's
  Job,       // only job `job`
  Report,    // only the report, from the jobs done
};

struct SweepOptions {
  std::vector<Variant> variants;
  data::StyleNames styles;  // the models' conditioning (motion::choose_styles); empty: the data set's default
  SweepStep step = SweepStep::All;
  size_t job = 0;
  std::string command;  // this sweep's command line, to which ListJobs appends --job N / --report
  uint32_t seeds = 3, epochs = 200, evaluator_epochs = 200, folds = 5, batch = 256;
  float alpha = 0.3f;
  bool table = true;  // also train each variant on all data and score the table workload
  std::filesystem::path out_dir = "sweep";
  std::string format = "png";
};

// One variant's figures over seeds: held out, and on the table workload (when run).
struct VariantResult {
  std::string name;
  std::vector<Figures> held_out, table;  // one per seed
};

struct SweepResult {
  std::vector<VariantResult> variants;
  Figures real_takes_held_out, real_takes_table;  // references
};

// Runs (or resumes) the sweep, writes frontier.csv, frontier_<recognizer>.<format> and
// report.md into the out folder, and returns the figures.
SweepResult run_sweep(nn::Backend& backend, const motion::DatasetIndex& index, const SweepOptions& options);

}  // namespace emovae::eval
