#include "host/run/step_timing.h"

#include <algorithm>
#include <chrono>
#include <map>
#include <random>

#include "host/model/critic.h"
#include "host/model/style_code.h"
#include "host/model/temporal.h"
#include "host/nn/allocations.h"

namespace emovae::run {
namespace {

using Clock = std::chrono::steady_clock;

double median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  return v[v.size() / 2];
}

// Adds one replay's op times, merged by label, to `shares` (in order of first appearance).
void add_profile(const std::vector<nn::OpTime>& replay, int replays, std::vector<OpShare>& shares) {
  std::map<std::string, size_t> index;
  for (size_t i = 0; i < shares.size(); ++i) index[shares[i].label] = i;
  std::map<std::string, int> seen;
  for (const nn::OpTime& op : replay) {
    auto [it, fresh] = index.try_emplace(op.label, shares.size());
    if (fresh) shares.push_back({op.label});
    OpShare& share = shares[it->second];
    share.ms += op.ms / replays;
    share.per_step = std::max(share.per_step, ++seen[op.label]);
  }
}

}  // namespace

StepTiming time_training_step(nn::Backend& backend, const model::ModelConfig& config, uint32_t batch, int repeats) {
  model::Model model(backend, config);
  model.parameters().initialize(1);
  if (config.has_style_adversary()) model.critic_parameters()->initialize(2);
  nn::Allocations memory(backend);
  const uint32_t frames = 4096;
  std::mt19937 rng(1);
  std::uniform_real_distribution<float> u(-1, 1);
  std::vector<float> values(size_t(frames) * config.features);
  for (auto& v : values) v = u(rng);
  const nn::Tensor table = memory.alloc(frames, config.features);
  backend.write(table, values);
  const nn::Tensor ring = memory.alloc(32, uint32_t(model::loss_names(config).size()), nn::HostAccess::Result);
  const std::unique_ptr<model::Step> made = model::make_training_step(model, batch, table, ring);
  model::Step& step = *made;
  std::uniform_int_distribution<uint32_t> row(0, frames - 1);
  auto references = [&](uint32_t count) {
    std::vector<uint32_t> refs;
    for (uint32_t r = 0; r < count; ++r) refs.insert(refs.end(), {row(rng), 0, frames - 1});
    return refs;
  };
  for (int set = 0; set < 2; ++set) {
    auto& in = step.inputs(set);
    backend.write_indices(in.frames, references(in.frames.rows));
    for (const nn::Tensor* labels : {&in.encoder_labels, &in.decoder_labels})
      if (labels->valid()) backend.write(*labels, std::vector<float>(labels->elements(), 1.0f));
    if (in.mixed_targets.valid()) {
      backend.write_indices(in.mixed_targets, references(in.mixed_targets.rows));
      backend.write(in.mixed_weights, std::vector<float>(in.mixed_weights.rows, 1.0f));
    }
    backend.write_control(in.control, {1, 0, 1e-4f, 0.1f, 0.001f});
    if (in.critic_control.valid()) backend.write_control(in.critic_control, {1, 0, 1e-4f, 0.5f, 0.01f});
  }
  for (int i = 0; i < 4; ++i) backend.run(step.plan(i % 2));  // warm-up: first touch of memory
  std::vector<double> per_step, device;
  std::vector<OpShare> ops;
  const int in_round = 8;
  for (int i = 0; i < repeats; ++i) {
    auto start = Clock::now();
    // Each step the plan the trainer would run (a style-code step's R1 on one in kPenaltySteps).
    std::vector<nn::PlanId> last(2, step.plan(0));
    last[1] = step.plan(1);
    for (int k = 0; k < in_round; ++k) {
      backend.wait(last[k % 2]);
      backend.write_control(step.inputs(k % 2).control, {1, uint64_t(k), 1e-4f, 0.1f, 0.001f, uint32_t(k)});
      last[k % 2] = step.plan_for(k % 2, uint64_t(k));
      backend.submit(last[k % 2]);
    }
    backend.wait(last[0]);
    backend.wait(last[1]);
    per_step.push_back(std::chrono::duration<double, std::milli>(Clock::now() - start).count() / in_round);
    device.push_back(backend.stats(step.plan(1)).device_ms);
    add_profile(backend.profile(step.plan(1)), repeats, ops);
  }
  auto stats = backend.stats(step.plan(0));
  return {median(per_step), median(device), stats.dispatches, stats.copies, stats.barriers, stats.upload_bytes, std::move(ops)};
}

double training_flops_per_pair(const model::ModelConfig& config) {
  // Forward multiply-adds of a stack per row of its input: each layer's inputs x outputs, over
  // the rows left after the folds before it.
  auto per_input_row = [](const model::MlpShape& shape) {
    double flops = 0, rows = 1;
    for (size_t l = 0; l + 1 < shape.sizes.size(); ++l) {
      rows /= shape.fold(l);
      flops += 2.0 * rows * shape.layer_inputs(l) * shape.sizes[l + 1];
    }
    return flops * shape.groups;
  };
  // A stack of convolutions per frame of its input clips of `frames` frames: each layer's window
  // x inputs x outputs, over the output steps per input frame.
  auto conv_per_frame = [](const model::ConvShape& shape, uint32_t frames) {
    double flops = 0;
    for (size_t l = 0; l < shape.layers.size(); ++l)
      flops += 2.0 * double(shape.frames_after(frames, l)) / frames * shape.layers[l].window.size * shape.layer_inputs(l) *
               shape.layers[l].channels;
    return flops;
  };
  double forward = 0;
  if (config.kind == model::ModelKind::StyleCode) {
    // Per frame of a window A: the content encoder over A and y, the style encoder over A, B and
    // y, the decoder over two blocks (A with A's code and with B's) and the way back (its steps
    // are a quarter of the frames).
    const model::StyleCodeShapes s = model::style_code_shapes(config);
    const uint32_t T = model::kStyleCodeClip;
    forward = 2 * conv_per_frame(s.content, T) + 3 * conv_per_frame(s.style, T) +
              3 * conv_per_frame(s.decoder, T / model::kStyleCodeStride) / model::kStyleCodeStride;
    // Its adversary reads B and y; its passes back (the model's term, its own step, R1 every
    // kPenaltySteps steps) are counted as the 2 of the 3 below, R1's double pass left out.
    if (config.has_style_adversary()) forward += 2 * conv_per_frame(model::style_critic_shape(config), T);
  } else if (config.kind == model::ModelKind::Temporal) {
    // Per frame: the encoder twice (the clip and its stylised version), the decoder over two
    // blocks of steps and then one (the way back), each of its rows a step of kTemporalStride frames.
    forward = 2 * per_input_row(model::temporal_encoder_shape(config)) +
              3 * per_input_row(model::temporal_decoder_shape(config)) / model::kTemporalStride;
  } else {
    // Per pair: each encoder reads a row (its group), the decoder one row per block (content,
    // style, mixed; the evaluator: one).
    const model::MlpShape encoder = model::style_vae_encoder_shape(config);
    forward = per_input_row(encoder) +
              (encoder.groups + (config.has_mixed_term() ? 1 : 0)) * per_input_row(model::style_vae_decoder_shape(config));
  }
  if (config.has_critic()) forward += (config.has_adversary() ? 2 : 1) * per_input_row(model::critic_shape(config));
  return 3 * forward;
}

}  // namespace emovae::run
