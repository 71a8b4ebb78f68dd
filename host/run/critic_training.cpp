#include "host/run/critic_training.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <random>
#include <stdexcept>

#include "host/model/critic.h"
#include "host/run/seed_mix.h"

namespace emovae::run {
namespace {

constexpr uint32_t kEpochs = 15;
constexpr uint32_t kBatchWindows = 64;
constexpr uint32_t kStride = 8;  // frames between window starts (an epoch draws its offset)
constexpr float kLearningRate = 1e-3f;

// The window starts of a clip, kStride apart from `offset` (a clip shorter than a window gives
// one, its last frame repeated).
template <class Add>
void clip_windows(const Clip& clip, uint32_t offset, const Add& add) {
  const uint32_t last = clip.first + clip.count - 1;
  if (clip.count <= model::kCriticWindow) {
    add(clip.first, last);
    return;
  }
  for (uint32_t start = clip.first + offset % kStride; start + model::kCriticWindow <= clip.first + clip.count; start += kStride)
    add(start, last);
}

}  // namespace

std::vector<CriticWindow> critic_windows(const TrainingData& data, model::CriticInput input, uint32_t offset) {
  std::vector<CriticWindow> windows;
  for (const Clip& clip : data.clips) {
    const int style = data::style_position(data.styles, clip.style);
    if (style < 0) continue;
    if (input != model::CriticInput::Change && input != model::CriticInput::Pairs) {
      clip_windows(clip, offset, [&](uint32_t start, uint32_t last) { windows.push_back({start, last, uint32_t(style), 0}); });
      continue;
    }
    if (style != 0) continue;
    std::vector<std::pair<uint32_t, uint32_t>> takes;  // (style, take) aligned with this clip
    for (uint32_t e = 1; e < data.aligned.size(); ++e)
      if (clip.first < data.aligned[e].size())
        for (uint32_t k = 0; k < data.aligned[e][clip.first].size(); ++k) takes.push_back({e, k});
    if (takes.empty()) continue;
    clip_windows(clip, offset, [&](uint32_t start, uint32_t last) {
      windows.push_back({start, last, 0, 0, true});
      for (const auto& [e, k] : takes) windows.push_back({start, last, e, k, true});
    });
  }
  return windows;
}

WindowFrame window_frame(const TrainingData& data, const CriticWindow& w, uint32_t i) {
  const uint32_t row = std::min(w.first_row + i, w.clip_last);
  return {row, w.paired && w.style > 0 ? data.aligned[w.style][row][w.take] : row};
}

CriticReport train_critic(model::Model& model, const TrainingData& data, const nn::Tensor& table, uint64_t seed) {
  const model::ModelConfig& c = model.config();
  model::ParameterSet* parameters = model.critic_parameters();
  if (!parameters) throw std::logic_error("train_critic: the model has no critic");
  nn::Backend& b = model.backend();
  CriticReport report;
  const bool change = c.critic_input == model::CriticInput::Change;
  const bool paired = change || c.critic_input == model::CriticInput::Pairs;  // reads normal frames too
  report.windows = uint32_t(critic_windows(data, c.critic_input, 0).size());
  if (report.windows == 0)
    throw std::runtime_error(paired ? "the critic of changes or pairs has no weak pairs to learn from (no content has both a "
                                      "neutral take and a take in the model's styles)"
                                    : "the critic has no real clips in the model's styles to learn from");
  const uint32_t batch = std::min(kBatchWindows, report.windows), frames = batch * model::kCriticWindow;
  const uint32_t classes = model::critic_classes(c);  // an adversary's generated class is never a target here
  const float scale = 1.0f / float(batch * classes);
  parameters->initialize(mix(seed ^ 0xC417C0DEull));  // apart from the model's own draws

  model::Mlp critic(b, *parameters, model::critic_shape(c), frames);
  nn::Allocations memory(b);  // after the critic: its plan is freed before the critic's activations
  // Rows of the windows' frames; for changes and pairs also of the normal frames they stand for.
  const nn::Tensor index = memory.alloc(frames, 3, nn::HostAccess::Input);
  const nn::Tensor base_index = paired ? memory.alloc(frames, 3, nn::HostAccess::Input) : nn::Tensor{};
  const nn::Tensor labels = memory.alloc(batch, 1, nn::HostAccess::Input);
  const nn::Tensor control = memory.alloc(1, nn::kControlFloats, nn::HostAccess::Input);
  const nn::Tensor input = memory.alloc(frames, model::critic_inputs(c)), target = memory.alloc(batch, classes);
  const nn::Tensor changed = change ? memory.alloc(frames, c.features) : nn::Tensor{};
  const nn::Tensor base = change ? memory.alloc(frames, c.features) : nn::Tensor{};
  const nn::Tensor d_output = memory.alloc(batch, classes), sq_rows = memory.alloc(batch, 1);
  const nn::Tensor loss = memory.alloc(1, 1, nn::HostAccess::Result);
  b.begin_plan();
  for (const nn::Tensor* t : {&index, &base_index, &labels, &control})
    if (t->valid()) b.upload(*t);
  if (change) {
    b.gather_windows(table, index, 1, changed);
    b.gather_windows(table, base_index, 1, base);
    b.add_scaled(changed, base, -1.0f, input);
  } else if (c.critic_input == model::CriticInput::Pairs) {
    b.gather_windows(table, base_index, 1, input.col_range(0, c.features));
    b.gather_windows(table, index, 1, input.col_range(model::critic_candidate_column(c), c.features));
  } else {
    b.gather_windows(table, index, 1, input.col_range(0, c.features));
    if (c.critic_input == model::CriticInput::Velocities) model::record_velocities(b, input, c.features);
  }
  b.onehot(labels, target);
  critic.record_forward(input);
  b.mse(critic.output(), target, nullptr, scale, true, d_output, sq_rows);
  b.segment_sums(sq_rows, batch, scale, loss);
  critic.record_backward(input, d_output, nullptr);
  b.adam(parameters->flat_values(), parameters->flat_gradients(), parameters->flat_m(), parameters->flat_v(), control, {});
  const nn::PlanId plan = memory.end_plan();

  const nn::AdamConfig adam;
  std::vector<uint32_t> rows, base_rows;
  std::vector<float> label_values;
  uint64_t step = 0;
  for (uint32_t epoch = 0; epoch < kEpochs; ++epoch) {
    std::mt19937_64 rng(mix(seed ^ mix(epoch + 1)));
    std::vector<CriticWindow> windows = critic_windows(data, c.critic_input, uint32_t(rng() % kStride));
    std::shuffle(windows.begin(), windows.end(), rng);
    double sum = 0;
    size_t steps = 0, right = 0;
    for (size_t first = 0; first + batch <= windows.size(); first += batch, ++steps, ++step) {  // whole batches
      rows.clear();
      base_rows.clear();
      label_values.clear();
      for (size_t w = first; w < first + batch; ++w) {
        const CriticWindow& win = windows[w];
        for (uint32_t i = 0; i < model::kCriticWindow; ++i) {
          const auto [row, shown] = window_frame(data, win, i);
          rows.insert(rows.end(), {shown, shown, shown});
          base_rows.insert(base_rows.end(), {row, row, row});
        }
        label_values.push_back(float(win.style));
      }
      b.write_indices(index, rows);
      if (paired) b.write_indices(base_index, base_rows);
      b.write(labels, label_values);
      const double t = double(step + 1);
      b.write_control(control, {seed, step, kLearningRate, float(1.0 - std::pow(double(adam.beta1), t)),
                                float(1.0 - std::pow(double(adam.beta2), t)), 0});
      b.run(plan);
      sum += b.read(loss)[0];
      if (epoch + 1 == kEpochs) {
        const std::vector<float> s = b.read(critic.output());  // the scores, read once the step is done
        for (uint32_t r = 0; r < batch; ++r) {
          const auto row = s.begin() + std::ptrdiff_t(r) * classes;
          right += uint32_t(std::max_element(row, row + classes) - row) == uint32_t(label_values[r]);
        }
      }
    }
    report.epoch_losses.push_back(float(sum / double(std::max<size_t>(steps, 1))));
    if (epoch + 1 == kEpochs) report.accuracy = double(right) / double(std::max<size_t>(steps * batch, 1));
  }
  return report;
}

std::string critic_summary(const CriticReport& r) {
  char line[200];
  std::snprintf(line, sizeof line,
                "critic: %zu epochs on %u windows of %u frames, loss %.4f -> %.4f, style told right in %.1f%% of its last epoch's",
                r.epoch_losses.size(), r.windows, model::kCriticWindow, r.epoch_losses.front(), r.epoch_losses.back(),
                100 * r.accuracy);
  return line;
}

}  // namespace emovae::run
