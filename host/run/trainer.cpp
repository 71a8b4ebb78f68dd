#include "host/run/trainer.h"

#include <chrono>
#include <cmath>
#include <csignal>
#include <cstdio>
#include <fstream>
#include <optional>
#include <random>
#include <sstream>

#include "host/io/atomic_file.h"
#include "host/model/critic.h"
#include "host/model/style_code.h"
#include "host/model/temporal.h"
#include "host/run/safetensors.h"
#include "host/run/seed_mix.h"
#include "host/run/style_statistics.h"

namespace emovae::run {
namespace {

std::atomic<bool> g_stop{false};

using Clock = std::chrono::steady_clock;

std::string csv_header(const model::ModelConfig& config) {
  std::string header = "epoch,step";
  for (const auto& name : model::loss_names(config)) header += "," + name;
  return header + ",total,pairs_per_second,seconds\n";
}

std::string csv_row(const EpochRecord& r) {
  std::ostringstream out;
  out.precision(8);
  out << r.epoch << "," << r.step;
  for (float t : r.terms) out << "," << t;
  out << "," << r.total << "," << r.pairs_per_second << "," << r.seconds << "\n";
  return out.str();
}

// The rows of an earlier log up to `epochs`, as written, so a resumed run's CSV keeps the
// whole curve.
std::string read_log_rows(const std::filesystem::path& path, uint32_t epochs, size_t terms) {
  std::string rows;
  std::ifstream in(path);
  std::string line;
  if (!std::getline(in, line)) return rows;  // header
  while (std::getline(in, line)) {
    std::stringstream ss(line);
    std::string cell;
    std::vector<double> cells;
    while (std::getline(ss, cell, ',')) cells.push_back(std::stod(cell));
    if (cells.size() == terms + 5 && cells[0] <= epochs) rows += line + "\n";
  }
  return rows;
}

}  // namespace

void Trainer::request_stop() { g_stop = true; }

Trainer::Trainer(model::Model& model, const TrainingData& data, TrainOptions options)
    : model_(model), data_(data), options_(std::move(options)), memory_(model.backend()) {
  if (data.feature_count != model.config().features)
    throw TrainingError("the data has " + std::to_string(data.feature_count) + " features per frame, the model takes " +
                        std::to_string(model.config().features));
  const model::ModelConfig& c = model.config();
  if (c.is_stylizer() && c.styles != data.styles)
    throw TrainingError("the model is conditioned on " + data::styled_list(c.styles) + " (neutral: " +
                        (c.styles.empty() ? std::string("none") : c.styles[0]) + "), the data on " +
                        data::styled_list(data.styles) + ": train a model on its own styles (--styles, --neutral)");
  // A style-transfer model pairs neutral frames with takes in its styles: data without any
  // would train on nothing, silently.
  if (pairs_per_epoch(data, c.kind) == 0)
    throw TrainingError(c.kind == model::ModelKind::StyleCode
                            ? "nothing to train: a style-code model trains on takes of at least " +
                                  std::to_string(model::kStyleCodeClip) + " frames, and the data has none in its styles (" +
                                  data.styles[0] + ", " + data::styled_list(data.styles) + ")"
                            : "nothing to train: the data has no pairs of a " + data.styles[0] + " take and a take in " +
                                  data::styled_list(data.styles) + " (the styles the model is conditioned on)");
  if (options_.resume) {
    state_ = load_checkpoint(*options_.resume, model);
    if (!state_.has_adam) throw TrainingError(options_.resume->string() + ": has no Adam state to resume from");
    options_.seed = state_.seed;
    options_.batch = state_.batch;
  } else {
    model.parameters().initialize(options_.seed);
    // A style-code model's adversary starts with the model (the window critic is trained first).
    if (c.has_style_adversary()) model.critic_parameters()->initialize(mix(options_.seed ^ 0xC417C0DEull));
    state_.seed = options_.seed;
    state_.batch = options_.batch;
  }
  state_.total_epochs = options_.epochs;
  state_.skeleton = data.skeleton;
  state_.rig = data.rig;
  if (options_.log) {
    log_csv_ = csv_header(model.config());
    if (options_.resume) log_csv_ += read_log_rows(*options_.log, state_.epoch, model::loss_names(model.config()).size());
  }
  // The data set goes to the device once; steps gather their frames there.
  table_ = memory_.alloc(data.frame_count(), data.feature_count);
  // A style-code model reads standardised features (ModelConfig::feature_spreads).
  model.backend().write(table_, model::standardized_features(model.config(), data.frames));
  ring_ = memory_.alloc(kRingSlots, uint32_t(model::loss_names(model.config()).size()), nn::HostAccess::Result);
  if (c.has_critic() && options_.train_critic && !(c.has_adversary() && options_.resume)) {
    critic_ = train_critic(model, data, table_, options_.seed);
    // Beside the model, its Adam counts the model's steps: it starts afresh on what it learned.
    if (c.has_adversary()) model.critic_parameters()->reset_moments();
  }
  if (c.has_adversary()) {
    // Pairs: normal windows standing for their aligned takes (or themselves); else any real take's.
    real_windows_ = critic_windows(data, c.critic_input == model::CriticInput::Pairs ? c.critic_input : model::CriticInput::Frames, 0);
    if (real_windows_.empty()) throw TrainingError("the adversarial critic has no real clips in the model's styles to learn from");
  }
  g_stop = false;
}

Trainer::~Trainer() = default;

model::Step& Trainer::step_for(uint32_t rows) {
  auto& step = steps_[rows];
  if (!step) step = model::make_training_step(model_, rows, table_, ring_);
  return *step;
}

void Trainer::append_references(const std::vector<uint32_t>& rows) {
  for (uint32_t row : rows) {
    const Clip& clip = data_.clips[data_.clip_of[row]];
    indices_.insert(indices_.end(), {row, clip.first, clip.first + clip.count - 1});
  }
}

void Trainer::fill_temporal_inputs(model::StepInputs& in, const Batch& batch) {
  auto& backend = model_.backend();
  indices_.clear();
  append_references(batch.style_rows);
  backend.write_indices(in.frames, indices_);
  indices_.clear();
  append_references(batch.mixed_targets);
  backend.write_indices(in.mixed_targets, indices_);
  backend.write(in.mixed_weights, batch.mixed_weights);
  // Each content step's own style, then the batch's.
  values_.clear();
  for (uint32_t style : batch.clip_styles) values_.insert(values_.end(), model::kTemporalSteps, float(style));
  values_.resize(2 * values_.size(), float(batch.emotion));
  backend.write(in.decoder_labels, values_);
}

void Trainer::fill_inputs(model::Step& generic_step, int set, const Batch& batch, uint64_t global_step, uint32_t slot) {
  const auto& c = model_.config();
  auto& backend = model_.backend();
  model::StepInputs& in = generic_step.inputs(set);
  const uint32_t rows = static_cast<uint32_t>(batch.style_rows.size());
  const bool style_vae = c.kind == model::ModelKind::StyleVae;
  if (c.kind == model::ModelKind::Temporal) {
    fill_temporal_inputs(in, batch);
  } else if (c.kind == model::ModelKind::StyleCode) {
    indices_.clear();
    append_references(batch.style_rows);  // A's windows, then B's
    append_references(batch.content_rows);
    backend.write_indices(in.frames, indices_);
    values_.assign(batch.clip_styles.begin(), batch.clip_styles.end());
    backend.write(in.encoder_labels, values_);
    if (c.has_style_adversary()) {
      // Every patch of B and of y scored in B's style.
      const size_t clips = batch.clip_styles.size() / 2, patches = in.critic_labels.rows / (2 * clips);
      values_.clear();
      for (int block = 0; block < 2; ++block)
        for (size_t k = 0; k < clips; ++k) values_.insert(values_.end(), patches, float(batch.clip_styles[clips + k]));
      backend.write(in.critic_labels, values_);
    }
  } else {
    indices_.clear();
    if (style_vae) append_references(batch.content_rows);
    append_references(batch.style_rows);
    backend.write_indices(in.frames, indices_);
  }
  if (style_vae) {
    const auto& step = static_cast<model::TrainingStep&>(generic_step);
    values_.assign(2 * rows, float(batch.emotion));
    std::fill_n(values_.begin(), rows, 0.0f);  // content frames are normal
    backend.write(in.encoder_labels, values_);
    // Decoder rows [content; style; mixed]: the content latents decode as normal, the others
    // with the batch's emotion.
    values_.assign(step.decoder_rows(), float(batch.emotion));
    std::fill_n(values_.begin(), rows, 0.0f);
    backend.write(in.decoder_labels, values_);
  }
  if (c.has_mixed_term()) {
    indices_.clear();
    append_references(batch.mixed_targets);
    backend.write_indices(in.mixed_targets, indices_);
    backend.write(in.mixed_weights, batch.mixed_weights);
  }
  const nn::AdamConfig adam;
  const double t = double(global_step + 1);
  nn::StepControl control{options_.seed, global_step, c.learning_rate, float(1.0 - std::pow(double(adam.beta1), t)),
                          float(1.0 - std::pow(double(adam.beta2), t)), slot};
  backend.write_control(in.control, control);
  if (c.has_adversary() && in.real_frames.valid()) fill_adversary_inputs(in, global_step, control);
  if (c.has_style_adversary()) {
    const nn::AdamConfig& critic = model::kCriticAdam;
    backend.write_control(in.critic_control, {options_.seed, global_step, model::kCriticLearningRate,
                                              float(1.0 - std::pow(double(critic.beta1), t)),
                                              float(1.0 - std::pow(double(critic.beta2), t)), slot});
  }
}

void Trainer::fill_adversary_inputs(model::StepInputs& in, uint64_t global_step, nn::StepControl control) {
  const auto& c = model_.config();
  auto& backend = model_.backend();
  // As many real windows as generated ones, drawn uniformly from every real take by the step
  // alone (a resumed run draws the same); labels: the generated class, then their styles.
  std::mt19937_64 rng(mix(options_.seed ^ mix(global_step ^ 0xAD5E55A7ull)));
  const uint32_t windows = in.critic_labels.rows / 2;
  indices_.clear();
  base_indices_.clear();
  values_.assign(windows, float(model::critic_classes(c) - 1));
  for (uint32_t w = 0; w < windows; ++w) {
    const CriticWindow& win = real_windows_[rng() % real_windows_.size()];
    for (uint32_t i = 0; i < model::kCriticWindow; ++i) {
      const auto [row, shown] = window_frame(data_, win, i);
      indices_.insert(indices_.end(), {shown, shown, shown});
      base_indices_.insert(base_indices_.end(), {row, row, row});
    }
    values_.push_back(float(win.style));
  }
  backend.write_indices(in.real_frames, indices_);
  if (in.real_base_frames.valid()) backend.write_indices(in.real_base_frames, base_indices_);
  backend.write(in.critic_labels, values_);
  control.learning_rate = c.learning_rate * model::kAdversaryLearningRateRatio;
  backend.write_control(in.critic_control, control);
}

void Trainer::read_losses(std::vector<Pending>& pending, size_t count) {
  if (count == 0) return;
  const auto& c = model_.config();
  auto& backend = model_.backend();
  backend.wait(pending[count - 1].plan);  // the queue runs in order: every earlier step is done too
  const std::vector<float> ring = backend.read(ring_);
  const size_t terms = model::loss_names(c).size();
  std::vector<double>& sums = state_.epoch_sums;
  for (size_t i = 0; i < count; ++i) {
    const Pending& p = pending[i];
    const std::vector<float> step_terms(ring.begin() + p.slot * terms, ring.begin() + (p.slot + 1) * terms);
    for (size_t k = 0; k < terms; ++k)
      if (!std::isfinite(step_terms[k]))
        throw TrainingError("step " + std::to_string(p.step) + " (epoch " + std::to_string(state_.epoch + 1) +
                            "): loss term '" + model::loss_names(c)[k] + "' is " + std::to_string(step_terms[k]) +
                            "; training stopped, the last good checkpoint (" + options_.out.string() + ") is kept");
    for (size_t k = 0; k < terms; ++k) sums[k] += double(step_terms[k]) * p.rows;
    state_.epoch_pairs += p.rows;
    if (record_steps_) step_records_.push_back({p.step, step_terms});
    state_.step = p.step + 1;
    state_.batch_in_epoch = uint32_t(p.batch_index + 1);
  }
  pending.erase(pending.begin(), pending.begin() + std::ptrdiff_t(count));
  if (on_progress && state_.epoch_pairs) {
    const double elapsed = std::chrono::duration<double>(Clock::now() - epoch_start_).count();
    std::vector<float> means(terms);
    for (size_t k = 0; k < terms; ++k) means[k] = float(sums[k] / double(state_.epoch_pairs));
    on_progress(state_.epoch + 1, double(state_.batch_in_epoch) / double(epoch_batches_),
                double(state_.epoch_pairs - pairs_before_) / elapsed, means);
  }
}

std::vector<EpochRecord> Trainer::run() {
  std::vector<EpochRecord> done;
  const auto& c = model_.config();
  auto& backend = model_.backend();
  const uint64_t run_start_step = state_.step;
  const size_t term_count = model::loss_names(c).size();
  uint64_t next_step = state_.step;  // the step number of the next submission
  auto stop_requested = [&] {  // Ctrl-C, or the step budget of this run
    return g_stop || (options_.max_steps && next_step - run_start_step >= options_.max_steps);
  };
  std::vector<Pending> pending;
  while (state_.epoch < options_.epochs && !interrupted_) {
    const auto batches = epoch_batches(data_, c, options_.batch, options_.seed, state_.epoch);
    epoch_start_ = Clock::now();
    epoch_batches_ = batches.size();
    if (state_.batch_in_epoch == 0 || state_.epoch_sums.size() != term_count) {
      state_.epoch_sums.assign(term_count, 0.0);
      state_.epoch_pairs = 0;
    }
    pairs_before_ = state_.epoch_pairs;
    for (size_t index = state_.batch_in_epoch; index < batches.size(); ++index) {
      if (stop_requested()) {
        interrupted_ = true;
        break;
      }
      const uint32_t rows = uint32_t(batches[index].style_rows.size());
      model::Step& step = step_for(rows);
      const int set = next_set_[rows];
      next_set_[rows] = 1 - set;
      // The step that last used this input set (whichever of its plans it ran) is done with it.
      if (auto last = last_plan_.find({rows, set}); last != last_plan_.end()) backend.wait(last->second);
      const uint32_t slot = uint32_t(next_step % kRingSlots);
      fill_inputs(step, set, batches[index], next_step, slot);
      const nn::PlanId plan = step.plan_for(set, next_step);
      backend.submit(plan);
      last_plan_[{rows, set}] = plan;
      pending.push_back({next_step, slot, rows, index, plan});
      ++next_step;
      // Read all but the step just submitted, which keeps the device busy meanwhile.
      if (pending.size() > kReadEvery) read_losses(pending, pending.size() - 1);
    }
    read_losses(pending, pending.size());
    if (interrupted_) break;
    EpochRecord record;
    record.epoch = state_.epoch + 1;
    record.step = state_.step;
    const uint64_t pairs = state_.epoch_pairs;
    for (double sum : state_.epoch_sums) record.terms.push_back(float(pairs ? sum / double(pairs) : 0.0));
    record.total = model::total_loss(c, record.terms);
    record.seconds = std::chrono::duration<double>(Clock::now() - epoch_start_).count();
    record.pairs_per_second = double(pairs - pairs_before_) / record.seconds;
    ++state_.epoch;
    state_.batch_in_epoch = 0;
    state_.epoch_sums.assign(term_count, 0.0);
    state_.epoch_pairs = 0;
    done.push_back(record);
    if (on_epoch) on_epoch(record);
    log_epoch(record);
    if (state_.epoch % options_.checkpoint_every == 0 || state_.epoch == options_.epochs) save();
    if (stop_requested() && state_.epoch < options_.epochs) interrupted_ = true;
  }
  if (interrupted_) save();
  return done;
}

void Trainer::save() {
  // What generation takes for an emotion without a style clip, from the weights being saved.
  if (model_.config().kind == model::ModelKind::StyleVae || model_.config().kind == model::ModelKind::StyleCode)
    state_.style_statistics = style_statistics(model_, data_);
  save_checkpoint(options_.out, model_, state_);
}

void Trainer::log_epoch(const EpochRecord& record) {
  if (!options_.log) return;
  log_csv_ += csv_row(record);  // each row formatted once; the file is rewritten whole, atomically
  io::write_table_atomically(*options_.log, log_csv_);
}

TrainOptions resumable_options(uint32_t epochs, uint32_t batch, uint64_t seed, const std::filesystem::path& out,
                               const std::optional<std::filesystem::path>& log) {
  TrainOptions options;
  options.epochs = epochs;
  options.batch = batch;
  options.seed = seed;
  options.out = out;
  options.log = log;
  options.checkpoint_every = std::max(1u, epochs / 10);
  if (std::filesystem::exists(out)) options.resume = out;
  return options;
}

bool train_or_resume(nn::Backend& backend, const TrainingData& data, const model::ModelConfig& config, uint32_t epochs,
                     uint32_t batch, uint64_t seed, const std::filesystem::path& out, const std::filesystem::path& log,
                     const std::function<void(const std::string&)>& report, const std::string& retrain_hint) {
  model::Model model(backend, conditioned_on(config, data));
  std::optional<Trainer> resumed;
  try {
    resumed.emplace(model, data, resumable_options(epochs, batch, seed, out, log));
  } catch (const SafetensorsError& e) {
    // A folder's damaged checkpoint: say what to do, not only what is wrong.
    throw TrainingError(std::string(e.what()) + "; this model cannot be resumed: delete " + out.string() +
                        " to train it again from scratch" + (retrain_hint.empty() ? "" : " (" + retrain_hint + ")"));
  }
  Trainer& trainer = *resumed;
  if (trainer.state().epoch >= epochs) return false;
  if (const auto& critic = trainer.critic()) report(critic_summary(*critic));
  trainer.on_epoch = [&](const EpochRecord& r) {
    if (r.epoch % std::max(1u, epochs / 20) != 0 && r.epoch != epochs) return;
    char line[160];
    std::snprintf(line, sizeof line, "%s epoch %u/%u  loss %.5f  recon %.5f  %.0f pairs/s", model::to_string(config.kind).c_str(),
                  r.epoch, epochs, r.total, r.terms[0], r.pairs_per_second);
    report(line);
  };
  std::signal(SIGINT, [](int) { Trainer::request_stop(); });
  trainer.run();
  std::signal(SIGINT, SIG_DFL);
  if (trainer.interrupted())
    throw std::runtime_error("interrupted: " + out.string() + " saved; run the same command again to resume");
  return true;
}

}  // namespace emovae::run
