#include "host/run/trainer.h"

#include <chrono>
#include <cmath>
#include <fstream>
#include <sstream>

#include "host/run/atomic_file.h"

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
    : model_(model), data_(data), options_(std::move(options)) {
  if (data.feature_count != model.config().features)
    throw TrainingError("the data has " + std::to_string(data.feature_count) + " features per frame, the model takes " +
                        std::to_string(model.config().features));
  if (options_.resume) {
    state_ = load_checkpoint(*options_.resume, model);
    if (!state_.has_adam) throw TrainingError(options_.resume->string() + ": has no Adam state to resume from");
    options_.seed = state_.seed;
    options_.batch = state_.batch;
  } else {
    model.parameters().initialize(options_.seed);
    state_.seed = options_.seed;
    state_.batch = options_.batch;
  }
  state_.total_epochs = options_.epochs;
  state_.skeleton = data.skeleton;
  if (options_.log) {
    log_csv_ = csv_header(model.config());
    if (options_.resume) log_csv_ += read_log_rows(*options_.log, state_.epoch, model::loss_names(model.config()).size());
  }
  g_stop = false;
}

Trainer::~Trainer() = default;

model::TrainingStep& Trainer::step_for(uint32_t rows) {
  auto& step = steps_[rows];
  if (!step) step = std::make_unique<model::TrainingStep>(model_, rows);
  return *step;
}

void Trainer::fill_inputs(model::TrainingStep& step, int set, const Batch& batch, uint64_t global_step) {
  const auto& c = model_.config();
  const uint32_t rows = static_cast<uint32_t>(batch.style_rows.size());
  const uint32_t width = c.features + c.labels;
  const bool style_vae = c.kind == model::ModelKind::StyleVae;
  const FrameSet& style_set = style_vae ? data_.emotions[batch.emotion] : data_.all;
  scratch_.assign(size_t(model_.encoder_groups()) * rows * width, 0.0f);
  auto put = [&](uint32_t group, uint32_t r, const FrameSet& set, uint32_t frame, uint32_t label) {
    float* row = scratch_.data() + (size_t(group) * rows + r) * width;
    std::copy_n(set.features.data() + size_t(frame) * c.features, c.features, row);
    if (c.labels) row[c.features + label] = 1.0f;
  };
  for (uint32_t r = 0; r < rows; ++r) {
    if (style_vae) {
      put(0, r, data_.content, batch.content_rows[r], 0);
      put(1, r, style_set, batch.style_rows[r], batch.emotion);
    } else {
      put(0, r, style_set, batch.style_rows[r], 0);
    }
  }
  model::StepInputs& in = step.inputs(set);
  model_.backend().write(in.encoder_input, scratch_);
  if (style_vae) {
    // Decoder rows [content; style; mixed]: the content latents decode as normal, the others
    // with the batch's emotion.
    std::vector<float> labels(step.decoder_rows(), float(batch.emotion));
    std::fill_n(labels.begin(), rows, 0.0f);
    model_.backend().write(in.decoder_labels, labels);
  }
  const nn::AdamConfig adam;
  const double t = double(global_step + 1);
  model_.backend().write_control(in.control, {options_.seed, global_step, c.learning_rate,
                                              float(1.0 - std::pow(double(adam.beta1), t)),
                                              float(1.0 - std::pow(double(adam.beta2), t))});
}

std::vector<EpochRecord> Trainer::run() {
  std::vector<EpochRecord> done;
  const auto& c = model_.config();
  const uint64_t run_start_step = state_.step;
  const size_t term_count = model::loss_names(c).size();
  auto stop_requested = [&] {  // Ctrl-C, or the step budget of this run
    return g_stop || (options_.max_steps && state_.step - run_start_step >= options_.max_steps);
  };
  while (state_.epoch < options_.epochs && !interrupted_) {
    const auto batches = epoch_batches(data_, c.kind, options_.batch, options_.seed, state_.epoch);
    const auto epoch_start = Clock::now();
    std::vector<double>& sums = state_.epoch_sums;
    uint64_t& pairs = state_.epoch_pairs;
    if (state_.batch_in_epoch == 0 || sums.size() != term_count) {
      sums.assign(term_count, 0.0);
      pairs = 0;
    }
    const uint64_t pairs_before = pairs;  // done before a resume: not part of this run's speed
    size_t index = state_.batch_in_epoch;
    int set = 0;
    if (index < batches.size()) fill_inputs(step_for(uint32_t(batches[index].style_rows.size())), set, batches[index], state_.step);
    for (; index < batches.size(); ++index) {
      model::TrainingStep& step = step_for(uint32_t(batches[index].style_rows.size()));
      auto& backend = model_.backend();
      backend.submit(step.plan(set));
      // While the device runs this step, the host writes the next batch into the other set.
      if (index + 1 < batches.size())
        fill_inputs(step_for(uint32_t(batches[index + 1].style_rows.size())), 1 - set, batches[index + 1], state_.step + 1);
      backend.wait(step.plan(set));
      std::vector<float> terms = backend.read(step.losses());
      for (size_t k = 0; k < terms.size(); ++k)
        if (!std::isfinite(terms[k]))
          throw TrainingError("step " + std::to_string(state_.step) + " (epoch " + std::to_string(state_.epoch + 1) +
                              "): loss term '" + model::loss_names(c)[k] + "' is " + std::to_string(terms[k]) +
                              "; training stopped, the last good checkpoint (" + options_.out.string() + ") is kept");
      const uint32_t rows = uint32_t(batches[index].style_rows.size());
      for (size_t k = 0; k < terms.size(); ++k) sums[k] += double(terms[k]) * rows;
      pairs += rows;
      if (record_steps_) step_records_.push_back({state_.step, terms});
      ++state_.step;
      state_.batch_in_epoch = uint32_t(index + 1);
      set = 1 - set;
      const double elapsed = std::chrono::duration<double>(Clock::now() - epoch_start).count();
      if (on_progress && pairs) {
        std::vector<float> means(term_count);
        for (size_t k = 0; k < term_count; ++k) means[k] = float(sums[k] / double(pairs));
        on_progress(state_.epoch + 1, double(index + 1) / double(batches.size()), double(pairs - pairs_before) / elapsed, means);
      }
      if (stop_requested()) {
        interrupted_ = index + 1 < batches.size();
        if (interrupted_) break;
      }
    }
    if (interrupted_) break;
    EpochRecord record;
    record.epoch = state_.epoch + 1;
    record.step = state_.step;
    for (double s : sums) record.terms.push_back(float(pairs ? s / double(pairs) : 0.0));
    record.total = model::total_loss(c, record.terms);
    record.seconds = std::chrono::duration<double>(Clock::now() - epoch_start).count();
    record.pairs_per_second = double(pairs - pairs_before) / record.seconds;
    ++state_.epoch;
    state_.batch_in_epoch = 0;
    sums.assign(term_count, 0.0);
    pairs = 0;
    done.push_back(record);
    if (on_epoch) on_epoch(record);
    log_epoch(record);
    if (state_.epoch % options_.checkpoint_every == 0 || state_.epoch == options_.epochs) save();
    if (stop_requested()) {
      interrupted_ = state_.epoch < options_.epochs;
      break;
    }
  }
  if (interrupted_) save();
  return done;
}

void Trainer::save() { save_checkpoint(options_.out, model_, state_); }

void Trainer::log_epoch(const EpochRecord& record) {
  if (!options_.log) return;
  log_csv_ += csv_row(record);  // each row formatted once; the file is rewritten whole, atomically
  write_file_atomically(*options_.log, log_csv_);
}

}  // namespace emovae::run
