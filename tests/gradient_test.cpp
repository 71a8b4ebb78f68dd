// The reference backend's gradients against central finite differences.
// The objective is L = sum(w * output) (plus the KL term where there is one), evaluated in
// float by the op and summed in double here. Only the outputs that a perturbed input reaches
// change, so the difference carries the rounding of those few outputs: about
// sqrt(n) * 2^-24 * |out| / h ~ 1e-4 for h = 1e-2, and the central difference's truncation
// error h^2 |L'''| / 6 ~ 1e-5 for these smooth ops. The tolerance 1e-3 (1 + |g|) covers both
// with a margin. ReLU is left out (its kink makes finite differences meaningless there; the
// mask is checked exactly against double products in ops_test).
#include <gtest/gtest.h>

#include <cmath>
#include <functional>

#include "host/model/conv_stack.h"
#include "host/model/critic.h"
#include "host/model/temporal.h"
#include "support/backends.h"

namespace emovae {
namespace {
using nn::Tensor;
using testing::cpu;
using testing::tensor_with;
using testing::uniform_values;

constexpr float kStep = 1e-2f;

double weighted_sum(const Tensor& t, const std::vector<float>& w) {
  auto v = cpu().read(t);
  double s = 0;
  for (size_t i = 0; i < v.size(); ++i) s += double(w[i]) * v[i];
  return s;
}

// Checks every element of `input` against the analytic gradient `grad` of `objective`.
void check_gradient(const Tensor& input, const std::vector<float>& grad, const std::function<double()>& objective,
                    const std::string& what) {
  auto values = cpu().read(input);
  ASSERT_EQ(values.size(), grad.size()) << what;
  int reported = 0;
  for (size_t i = 0; i < values.size(); ++i) {
    const float saved = values[i];
    values[i] = saved + kStep;
    cpu().write(input, values);
    double up = objective();
    values[i] = saved - kStep;
    cpu().write(input, values);
    double down = objective();
    values[i] = saved;
    cpu().write(input, values);
    double numeric = (up - down) / (2.0 * kStep);
    if (!(std::abs(numeric - grad[i]) <= 1e-3 * (1 + std::abs(grad[i]))) && reported++ < 5)
      ADD_FAILURE() << what << " element " << i << ": analytic " << grad[i] << ", finite difference " << numeric;
  }
}

// As check_gradient, through ReLU stacks: a perturbation that moves a hidden unit across its
// kink makes the difference meaningless there, so elements where `unit_signs` differ between
// the two perturbed forwards are skipped, and nearly all elements must be checked.
void check_gradient_past_kinks(const Tensor& input, const std::vector<float>& grad, const std::function<double()>& objective,
                               const std::function<std::vector<bool>()>& unit_signs, float step, const std::string& what) {
  auto values = cpu().read(input);
  ASSERT_EQ(values.size(), grad.size()) << what;
  size_t checked = 0;
  int reported = 0;
  for (size_t i = 0; i < values.size(); ++i) {
    const float saved = values[i];
    values[i] = saved + step;
    cpu().write(input, values);
    const double up = objective();
    const auto up_signs = unit_signs();
    values[i] = saved - step;
    cpu().write(input, values);
    const double down = objective();
    const auto down_signs = unit_signs();
    values[i] = saved;
    cpu().write(input, values);
    if (up_signs != down_signs) continue;  // across a kink
    ++checked;
    const double numeric = (up - down) / (2.0 * step);
    if (!(std::abs(numeric - grad[i]) <= 1e-3 * (1 + std::abs(grad[i]))) && reported++ < 5)
      ADD_FAILURE() << what << " element " << i << ": analytic " << grad[i] << ", finite difference " << numeric;
  }
  EXPECT_GT(checked, values.size() * 9 / 10) << what << ": too many elements sit at a ReLU kink to check";
  double largest = 0;
  for (float g : grad) largest = std::max(largest, double(std::abs(g)));
  EXPECT_GT(largest, 1e-3) << what << ": no gradient reaches the input";
}

TEST(GradientTest, LinearInputWeightsAndBias) {
  auto& b = cpu();
  const uint32_t m = 5, n = 7, k = 6;
  Tensor x = tensor_with(b, 2, m, k, uniform_values(2 * m * k, -1, 1, 1));
  Tensor w = tensor_with(b, 2, n, k, uniform_values(2 * n * k, -1, 1, 2));
  Tensor bias = tensor_with(b, 2, 1, n, uniform_values(2 * n, -1, 1, 3));
  auto weights = uniform_values(2 * m * n, -1, 1, 4);
  for (nn::Activation act : {nn::Activation::None, nn::Activation::Tanh}) {
    Tensor y = b.alloc(2, m, n), dz = b.alloc(2, m, n);
    Tensor dx = b.alloc(2, m, k), dw = b.alloc(2, n, k), db = b.alloc(2, 1, n);
    b.begin_plan();
    b.linear(x, w, bias, y, act);
    auto forward = b.end_plan();
    b.run(forward);
    // Through tanh: d pre-activation = dy * (1 - y^2), which the mse op computes for the
    // decoder; here by hand.
    auto yv = b.read(y);
    std::vector<float> dzv(weights);
    if (act == nn::Activation::Tanh)
      for (size_t i = 0; i < dzv.size(); ++i) dzv[i] *= 1 - yv[i] * yv[i];
    b.write(dz, dzv);
    b.begin_plan();
    b.linear_backward_input(dz, w, dx, nullptr);
    b.linear_backward_params(dz, x, dw, db);
    b.run(b.end_plan());
    auto objective = [&] {
      b.run(forward);
      return weighted_sum(y, weights);
    };
    std::string what = act == nn::Activation::Tanh ? "tanh " : "";
    check_gradient(x, b.read(dx), objective, what + "dx");
    check_gradient(w, b.read(dw), objective, what + "dw");
    check_gradient(bias, b.read(db), objective, what + "db");
  }
}

TEST(GradientTest, ReparameterizeWithKl) {
  auto& b = cpu();
  const uint32_t rows = 6;
  const float kl_scale = 0.37f;
  Tensor stats = tensor_with(b, 1, rows, 6, uniform_values(rows * 6, -1, 1, 5));
  Tensor control = b.alloc(1, nn::kControlFloats);
  b.write_control(control, {9, 4, 0, 1, 1});
  auto weights = uniform_values(rows * 3, -1, 1, 6);
  Tensor eps = b.alloc(rows, 3), z = b.alloc(rows, 3), kl = b.alloc(rows, 1), dz = tensor_with(b, 1, rows, 3, weights);
  Tensor dstats = b.alloc(rows, 6);
  b.begin_plan();
  b.reparameterize(stats, control, 0, eps, z, kl);
  auto forward = b.end_plan();
  b.run(forward);
  b.begin_plan();
  b.reparameterize_backward(stats, eps, dz, kl_scale, dstats);
  b.run(b.end_plan());
  check_gradient(stats, b.read(dstats), [&] {
    b.run(forward);
    double sum = weighted_sum(z, weights);
    for (float v : b.read(kl)) sum += kl_scale * double(v);
    return sum;
  }, "dstats");
}

TEST(GradientTest, AdainIntoContentAndStyle) {
  auto& b = cpu();
  for (float alpha : {0.3f, 1.0f}) {
    Tensor x = tensor_with(b, 1, 9, 3, uniform_values(27, -2, 2, 7));
    Tensor y = tensor_with(b, 1, 5, 3, uniform_values(15, -1, 3, 8));
    auto weights = uniform_values(27, -1, 1, 9);
    Tensor out = b.alloc(9, 3), g = tensor_with(b, 1, 9, 3, weights), dx = b.alloc(9, 3), dy = b.alloc(5, 3);
    b.begin_plan();
    b.adain(x, y, alpha, 1e-5f, out);
    auto forward = b.end_plan();
    b.begin_plan();
    b.adain_backward(x, y, alpha, 1e-5f, g, dx, dy);
    b.run(b.end_plan());
    auto objective = [&] {
      b.run(forward);
      return weighted_sum(out, weights);
    };
    check_gradient(x, b.read(dx), objective, "adain dx alpha " + std::to_string(alpha));
    check_gradient(y, b.read(dy), objective, "adain dy alpha " + std::to_string(alpha));
  }
}

// Row weights scale each row's squared error and its gradient (the weak pairs' weights).
TEST(GradientTest, WeightedMseThroughTanh) {
  auto& b = cpu();
  const uint32_t rows = 6, cols = 5;
  auto pre = uniform_values(rows * cols, -1.5f, 1.5f, 10);
  Tensor z = tensor_with(b, 1, rows, cols, pre), y = b.alloc(rows, cols);
  Tensor target = tensor_with(b, 1, 3, cols, uniform_values(3 * cols, -1, 1, 11));
  Tensor weights = tensor_with(b, 1, rows, 1, uniform_values(rows, 0, 2, 12));
  Tensor dz = b.alloc(rows, cols), sq = b.alloc(rows, 1);
  const float scale = 1.0f / (rows * cols);
  auto compute_y = [&] {
    auto v = b.read(z);
    for (auto& e : v) e = std::tanh(e);
    b.write(y, v);
  };
  b.begin_plan();
  b.mse(y, target, &weights, scale, true, dz, sq);
  auto plan = b.end_plan();
  compute_y();
  b.run(plan);
  check_gradient(z, b.read(dz), [&] {
    compute_y();
    b.run(plan);
    double sum = 0;
    for (float v : b.read(sq)) sum += scale * double(v);
    return sum;
  }, "mse dz");
}

// The window critic's gradient into the frames it reads (folded layers, model/critic.h), through
// the squared error the training step gives it, against central differences of that error. A
// perturbation that moves a hidden unit across its ReLU kink makes the difference meaningless
// there: such elements (a unit's sign differs between the two perturbed forwards) are skipped,
// and nearly all elements must be checked. Each frame feature feeds 64 units, so the step is
// 1e-3 here (fewer kinks within reach); the difference's rounding, ~1e-7 |L| / h ~ 1e-4, stays
// well inside the tolerance.
TEST(GradientTest, WindowCriticIntoItsFrames) {
  auto& b = cpu();
  // Frames, frames beside their velocities (computed in the forward plan from the frames, and
  // passed back into them), and pairs (the candidate frames beside fixed normal ones): the
  // gradient is with respect to the candidate frames each time.
  for (const auto input : {model::CriticInput::Frames, model::CriticInput::Velocities, model::CriticInput::Pairs}) {
    model::ModelConfig config;
    config.features = 12;
    config.critic_input = input;
    const std::string what = model::to_string(input);
    const model::MlpShape shape = model::critic_shape(config);
    model::ParameterSet parameters(b, model::mlp_parameters(shape));
    parameters.initialize(7);
    const uint32_t windows = 2, frames = windows * model::kCriticWindow, width = model::critic_inputs(config);
    model::Mlp critic(b, parameters, shape, frames);
    Tensor x = b.alloc(frames, width);
    const uint32_t candidate = model::critic_candidate_column(config);
    const Tensor x_frames = x.col_range(candidate, config.features);
    b.write(x_frames, uniform_values(frames * config.features, -1, 1, 13));
    if (candidate > 0) b.write(x.col_range(0, candidate), uniform_values(frames * candidate, -1, 1, 14));
    Tensor target = tensor_with(b, 1, windows, config.labels, {0, 0, 1, 0, 0, 0, 1, 0, 0, 0});
    Tensor d_scores = b.alloc(windows, config.labels), sq = b.alloc(windows, 1), dx = b.alloc(frames, width);
    const float scale = 0.7f, step = 1e-3f;
    const bool velocities = input == model::CriticInput::Velocities;
    b.begin_plan();
    if (velocities) model::record_velocities(b, x, config.features);
    critic.record_forward(x);
    b.mse(critic.output(), target, nullptr, scale, true, d_scores, sq);
    auto forward = b.end_plan();
    b.begin_plan();
    critic.record_backward(x, d_scores, &dx, false);
    if (velocities) model::record_velocities_backward(b, dx, config.features);
    auto backward = b.end_plan();
    b.run(forward);
    b.run(backward);
    const auto grad = b.read(dx.col_range(candidate, config.features));
    auto objective = [&] {
      b.run(forward);
      double sum = 0;
      for (float v : b.read(sq)) sum += scale * double(v);
      return sum;
    };
    auto unit_signs = [&] {
      std::vector<bool> signs;
      for (size_t layer = 0; layer + 1 < shape.sizes.size() - 1; ++layer)
        for (float v : b.read(critic.activation(layer))) signs.push_back(v > 0);
      return signs;
    };
    check_gradient_past_kinks(x_frames, grad, objective, unit_signs, step, what + ": critic dx");
  }
}

// The temporal model's way from frames to their change (model/temporal.h): the content
// encoder's folded layers, instance normalisation per clip, the decoder beside fixed labels and frames,
// its output unfolded into frames, then the step's squared error against a target and its
// smoothness term (frame-to-frame differences within each clip). The gradient into the encoder's
// input against central differences of that loss, skipping elements where a perturbation moves
// a hidden unit across its ReLU kink, as for the critic; a step of 1e-3 as there.
TEST(GradientTest, TemporalModelFromFramesToItsChange) {
  auto& b = cpu();
  model::ModelConfig config = model::ModelConfig::temporal();
  config.features = 8;
  config.latent = 4;
  config.hidden = {8};
  config.window = 3;
  config.labels = 3;
  const model::MlpShape encoder_shape = model::temporal_encoder_shape(config), decoder_shape = model::temporal_decoder_shape(config);
  auto specs = model::mlp_parameters(encoder_shape);
  for (const auto& spec : model::mlp_parameters(decoder_shape)) specs.push_back(spec);
  model::ParameterSet parameters(b, specs);
  parameters.initialize(5);
  const uint32_t clips = 2, frames = clips * model::kTemporalClip, steps = clips * model::kTemporalSteps;
  const uint32_t F = config.features, D = config.latent;
  model::Mlp encoder(b, parameters, encoder_shape, frames), decoder(b, parameters, decoder_shape, steps);
  const model::InstanceNorm norm(b, D, config.adain_epsilon);
  Tensor x = tensor_with(b, 1, frames, config.window_width(), uniform_values(frames * config.window_width(), -1, 1, 21));
  const uint32_t inputs = model::temporal_decoder_inputs(config);
  Tensor decoder_input = b.alloc(steps, inputs), d_decoder_input = b.alloc(steps, inputs);
  std::vector<float> labels(steps * config.labels, 0.0f);
  for (uint32_t r = 0; r < steps; ++r) labels[r * config.labels + r % config.labels] = 1.0f;
  b.write(decoder_input.col_range(D, config.labels), labels);
  // The steps' own frames beside them: data here (the gradient is into the encoder's input).
  const uint32_t beside = model::kTemporalStride * F;
  b.write(decoder_input.col_range(D + config.labels, beside), uniform_values(steps * beside, -1, 1, 23));
  Tensor target = tensor_with(b, 1, frames, F, uniform_values(frames * F, -0.2f, 0.2f, 22));
  Tensor zeros = b.alloc(1, F), d_change = b.alloc(steps, model::kTemporalStride * F), sq = b.alloc(frames, 1);
  const uint32_t differences = clips * (model::kTemporalClip - 1);
  Tensor diff = b.alloc(differences, F), d_diff = b.alloc(differences, F), diff_sq = b.alloc(differences, 1);
  Tensor d_codes = b.alloc(steps, D), dx = b.alloc(frames, config.window_width());
  const Tensor change = decoder.output().unfold_rows(model::kTemporalStride), d_frames = d_change.unfold_rows(model::kTemporalStride);
  const float scale = 0.7f, smooth = 0.4f;
  b.begin_plan();
  encoder.record_forward(x);
  norm.record(encoder.output(), decoder_input.col_range(0, D));
  decoder.record_forward(decoder_input);
  b.mse(change, target, nullptr, scale, false, d_frames, sq);
  model::record_frame_differences(b, change, diff);
  b.mse(diff, zeros, nullptr, smooth, false, d_diff, diff_sq);
  auto forward = b.end_plan();
  b.begin_plan();
  model::record_frame_differences_backward(b, d_diff, d_frames);
  decoder.record_backward(decoder_input, d_change, &d_decoder_input);
  norm.record_backward(encoder.output(), d_decoder_input.col_range(0, D), d_codes);  // adds into d_codes: zero
  encoder.record_backward(x, d_codes, &dx, false);
  auto backward = b.end_plan();
  b.run(forward);
  b.run(backward);
  const auto grad = b.read(dx);
  auto objective = [&] {
    b.run(forward);
    double sum = 0;
    for (float v : b.read(sq)) sum += scale * double(v);
    for (float v : b.read(diff_sq)) sum += smooth * double(v);
    return sum;
  };
  auto unit_signs = [&] {
    std::vector<bool> signs;
    for (const model::Mlp* mlp : {&encoder, &decoder})
      for (size_t layer = 0; layer + 1 < 3; ++layer)
        for (float v : b.read(mlp->activation(layer))) signs.push_back(v > 0);
    return signs;
  };
  check_gradient_past_kinks(x, grad, objective, unit_signs, 1e-3f, "temporal dx");
}

// The ops over time: each backward against central differences of a weighted sum of its op's
// output (the copies and sums are linear, instance normalisation and the clip affine smooth).
// Shapes: two clips, so that a clip's gradient staying inside it is checked too.
// Records `record` as a plan, runs it once and returns it (the objective runs it again).
nn::PlanId forward_plan(nn::Backend& b, const std::function<void()>& record) {
  b.begin_plan();
  record();
  const nn::PlanId forward = b.end_plan();
  b.run(forward);
  return forward;
}

TEST(GradientTest, TimeWindowsIntoTheirFrames) {
  auto& b = cpu();
  const uint32_t clips = 2, frames = 9, cols = 3;
  for (nn::TimeWindow window : {nn::TimeWindow{5, 1, 2}, nn::TimeWindow{4, 2, 1}, nn::TimeWindow{2, 3, 0}}) {
    const uint32_t steps = window.steps(frames), width = window.size * cols;
    Tensor x = tensor_with(b, 1, clips * frames, cols, uniform_values(clips * frames * cols, -1, 1, 31));
    auto weights = uniform_values(clips * steps * width, -1, 1, 32);
    Tensor windows = b.alloc(clips * steps, width), g = tensor_with(b, 1, clips * steps, width, weights);
    Tensor dx = b.alloc(clips * frames, cols);
    const nn::PlanId forward = forward_plan(b, [&] { b.time_windows(x, frames, window, windows); });
    b.begin_plan();
    b.time_windows_backward(g, frames, window, dx);
    b.run(b.end_plan());
    check_gradient(x, b.read(dx), [&] {
      b.run(forward);
      return weighted_sum(windows, weights);
    }, "time_windows dx, window " + std::to_string(window.size) + "/" + std::to_string(window.stride));
  }
}

TEST(GradientTest, UpsamplingAndTheMeanOverTimeIntoTheirRows) {
  auto& b = cpu();
  const uint32_t rows = 12, cols = 3, frames = 6;
  Tensor x = tensor_with(b, 1, rows, cols, uniform_values(rows * cols, -1, 1, 33));
  // repeat_rows by 2, whose backward is sum_rows by 2; sum_rows as a mean over each clip's
  // frames, whose backward is repeat_rows spreading it back.
  struct Case {
    uint32_t out_rows, count;
    float scale;
    bool repeat;
  };
  for (const Case& c : {Case{rows * 2, 2, 1.0f, true}, Case{rows / frames, frames, 1.0f / frames, false}}) {
    auto weights = uniform_values(c.out_rows * cols, -1, 1, 34 + c.count);
    Tensor out = b.alloc(c.out_rows, cols), g = tensor_with(b, 1, c.out_rows, cols, weights), dx = b.alloc(rows, cols);
    const nn::PlanId forward = forward_plan(b, [&] {
      if (c.repeat) b.repeat_rows(x, c.count, c.scale, out);
      else b.sum_rows(x, c.count, c.scale, out);
    });
    b.begin_plan();
    if (c.repeat) b.sum_rows(g, c.count, c.scale, dx);
    else b.repeat_rows(g, c.count, c.scale, dx);
    b.run(b.end_plan());
    check_gradient(x, b.read(dx), [&] {
      b.run(forward);
      return weighted_sum(out, weights);
    }, c.repeat ? "upsampling dx" : "mean over time dx");
  }
}

TEST(GradientTest, InstanceNormPerClipAndColumn) {
  auto& b = cpu();
  const uint32_t clips = 2, frames = 6, cols = 3, rows = clips * frames;
  Tensor x = tensor_with(b, 1, rows, cols, uniform_values(rows * cols, -2, 3, 35));
  auto weights = uniform_values(rows * cols, -1, 1, 36);
  Tensor out = b.alloc(rows, cols), g = tensor_with(b, 1, rows, cols, weights), dx = b.alloc(rows, cols);
  const nn::PlanId forward = forward_plan(b, [&] { b.instance_norm(x, frames, 1e-5f, out); });
  b.begin_plan();
  b.instance_norm_backward(x, g, frames, 1e-5f, dx);
  b.run(b.end_plan());
  check_gradient(x, b.read(dx), [&] {
    b.run(forward);
    return weighted_sum(out, weights);
  }, "instance_norm dx");
}

TEST(GradientTest, ClipAffineIntoFramesAndCode) {
  auto& b = cpu();
  const uint32_t clips = 2, frames = 5, cols = 3, rows = clips * frames;
  Tensor x = tensor_with(b, 1, rows, cols, uniform_values(rows * cols, -2, 2, 37));
  Tensor ss = tensor_with(b, 1, clips, 2 * cols, uniform_values(clips * 2 * cols, -1, 1, 38));
  auto weights = uniform_values(rows * cols, -1, 1, 39);
  Tensor out = b.alloc(rows, cols), g = tensor_with(b, 1, rows, cols, weights), dx = b.alloc(rows, cols);
  Tensor dss = b.alloc(clips, 2 * cols);
  const nn::PlanId forward = forward_plan(b, [&] { b.clip_affine(x, ss, frames, out); });
  b.begin_plan();
  b.clip_affine_backward(x, ss, g, frames, dx, dss);
  b.run(b.end_plan());
  auto objective = [&] {
    b.run(forward);
    return weighted_sum(out, weights);
  };
  check_gradient(x, b.read(dx), objective, "clip_affine dx");
  check_gradient(ss, b.read(dss), objective, "clip_affine d_scale_shift");
}

// Two convolutions over time with a leaky ReLU between them, backward as the temporal model
// runs it: the second layer's windows hold copies of the first's leaky outputs, so its input
// gradient is masked by them (linear_backward_input with the windows as activation output) and
// then gathered back into frames. Elements whose perturbation moves a unit across the kink are
// skipped, as for ReLU stacks.
TEST(GradientTest, ConvolutionsWithALeakyReluBetweenThem) {
  auto& b = cpu();
  const uint32_t clips = 2, frames = 8, cols = 3, hidden = 4, outputs = 2;
  const nn::TimeWindow first{5, 1, 2}, second{4, 2, 1};
  const uint32_t steps = second.steps(frames);
  Tensor x = tensor_with(b, 1, clips * frames, cols, uniform_values(clips * frames * cols, -1, 1, 40));
  Tensor w1 = tensor_with(b, 1, hidden, 5 * cols, uniform_values(hidden * 5 * cols, -0.5f, 0.5f, 41));
  Tensor b1 = tensor_with(b, 1, 1, hidden, uniform_values(hidden, -0.1f, 0.1f, 42));
  Tensor w2 = tensor_with(b, 1, outputs, 4 * hidden, uniform_values(outputs * 4 * hidden, -0.5f, 0.5f, 43));
  Tensor b2 = tensor_with(b, 1, 1, outputs, uniform_values(outputs, -0.1f, 0.1f, 44));
  Tensor windows1 = b.alloc(clips * frames, 5 * cols), h = b.alloc(clips * frames, hidden);
  Tensor windows2 = b.alloc(clips * steps, 4 * hidden), y = b.alloc(clips * steps, outputs);
  auto weights = uniform_values(clips * steps * outputs, -1, 1, 45);
  Tensor dy = tensor_with(b, 1, clips * steps, outputs, weights);
  Tensor d_windows2 = b.alloc(clips * steps, 4 * hidden), dh = b.alloc(clips * frames, hidden);
  Tensor d_windows1 = b.alloc(clips * frames, 5 * cols), dx = b.alloc(clips * frames, cols);
  Tensor dw1 = b.alloc(hidden, 5 * cols), db1 = b.alloc(1, hidden), dw2 = b.alloc(outputs, 4 * hidden),
         db2 = b.alloc(1, outputs);
  const nn::PlanId forward = forward_plan(b, [&] {
    b.time_windows(x, frames, first, windows1);
    b.linear(windows1, w1, b1, h, nn::Activation::LeakyRelu);
    b.time_windows(h, frames, second, windows2);
    b.linear(windows2, w2, b2, y, nn::Activation::None);
  });
  b.begin_plan();
  b.linear_backward_params(dy, windows2, dw2, db2);
  b.linear_backward_input(dy, w2, d_windows2, &windows2, nn::Activation::LeakyRelu);
  b.time_windows_backward(d_windows2, frames, second, dh);
  b.linear_backward_params(dh, windows1, dw1, db1);
  b.linear_backward_input(dh, w1, d_windows1, nullptr);
  b.time_windows_backward(d_windows1, frames, first, dx);
  b.run(b.end_plan());
  auto objective = [&] {
    b.run(forward);
    return weighted_sum(y, weights);
  };
  auto unit_signs = [&] {
    std::vector<bool> signs;
    for (float v : b.read(h)) signs.push_back(v > 0);
    return signs;
  };
  check_gradient_past_kinks(x, b.read(dx), objective, unit_signs, 1e-3f, "convolutions dx");
  check_gradient_past_kinks(w1, b.read(dw1), objective, unit_signs, 1e-3f, "convolutions dw1");
  check_gradient_past_kinks(w2, b.read(dw2), objective, unit_signs, 1e-3f, "convolutions dw2");
}

// A decoder-like stack (convolution, then two that each read their input upsampled by 2): the
// gradients into its input and its weights against central differences of a weighted sum of
// its output, past the leaky ReLUs' kinks.
TEST(GradientTest, ConvStackWithUpsamplingIntoItsInputAndWeights) {
  auto& b = cpu();
  const model::ConvShape shape{"stack", 3, {{4, {3, 1, 1}}, {4, {3, 1, 1}, true}, {2, {5, 1, 2}, true}}};
  const uint32_t clips = 2, frames = 4;
  model::ParameterSet parameters(b, model::conv_parameters(shape));
  parameters.initialize(7);
  model::ConvStack stack(b, parameters, shape, clips, frames);
  ASSERT_EQ(stack.output_frames(), 4 * frames);
  ASSERT_EQ(shape.frames_after(frames), 4 * frames);
  Tensor x = tensor_with(b, 1, clips * frames, 3, uniform_values(clips * frames * 3, -1, 1, 46));
  auto weights = uniform_values(clips * 4 * frames * 2, -1, 1, 47);
  Tensor dy = tensor_with(b, 1, clips * 4 * frames, 2, weights), dx = b.alloc(clips * frames, 3);
  const nn::PlanId forward = forward_plan(b, [&] { stack.record_forward(x); });
  b.begin_plan();
  stack.record_backward(dy, &dx);
  b.run(b.end_plan());
  auto objective = [&] {
    b.run(forward);
    return weighted_sum(stack.output(), weights);
  };
  auto unit_signs = [&] {
    std::vector<bool> signs;
    for (size_t l = 0; l + 1 < shape.layers.size(); ++l)
      for (float v : b.read(stack.activation(l))) signs.push_back(v > 0);
    return signs;
  };
  check_gradient_past_kinks(x, b.read(dx), objective, unit_signs, 1e-3f, "conv stack dx");
  for (const char* name : {"stack.conv0.weight", "stack.conv1.weight", "stack.conv2.weight", "stack.conv2.bias"})
    check_gradient_past_kinks(parameters.value(name), b.read(parameters.gradient(name)), objective, unit_signs, 1e-3f,
                              std::string("conv stack ") + name);
}

TEST(GradientTest, CrossEntropyIntoItsLogits) {
  auto& b = cpu();
  const uint32_t rows = 4, classes = 5;
  Tensor logits = tensor_with(b, 1, rows, classes, uniform_values(rows * classes, -2, 2, 48));
  Tensor labels = tensor_with(b, 1, rows, 1, {0, 3, 4, 3});
  Tensor d = b.alloc(rows, classes), loss = b.alloc(rows, 1);
  const float scale = 0.5f;
  const nn::PlanId plan = forward_plan(b, [&] { b.cross_entropy(logits, labels, scale, d, loss); });
  check_gradient(logits, b.read(d), [&] {
    b.run(plan);
    double sum = 0;
    for (float v : b.read(loss)) sum += scale * double(v);
    return sum;
  }, "cross_entropy d_logits");
}

TEST(GradientTest, FrameDifferencesIntoTheirFrames) {
  auto& b = cpu();
  const uint32_t frames = 5, rows = 2 * frames, cols = 3;
  Tensor x = tensor_with(b, 1, rows, cols, uniform_values(rows * cols, -1, 1, 56));
  auto weights = uniform_values(rows * cols, -1, 1, 57);
  Tensor out = b.alloc(rows, cols), g = tensor_with(b, 1, rows, cols, weights), dx = b.alloc(rows, cols);
  const nn::PlanId forward = forward_plan(b, [&] { b.frame_differences(x, frames, 10.0f, out); });
  b.begin_plan();
  b.frame_differences_backward(g, frames, 10.0f, dx);
  b.run(b.end_plan());
  check_gradient(x, b.read(dx), [&] {
    b.run(forward);
    return weighted_sum(out, weights);
  }, "frame_differences dx");
}

// The hinge losses are linear away from their kinks: scores at least the step from +-1.
TEST(GradientTest, ScoreLossesIntoTheirScores) {
  auto& b = cpu();
  const uint32_t rows = 6, cols = 4;
  auto values = uniform_values(rows * cols, -3, 3, 58);
  for (auto& v : values)
    if (std::abs(std::abs(v) - 1) < 0.1f) v += 0.3f;
  Tensor scores = tensor_with(b, 1, rows, cols, values), labels = tensor_with(b, 1, rows, 1, {0, 1, 2, 3, 2, 1});
  for (nn::ScoreLoss loss : {nn::ScoreLoss::HingeReal, nn::ScoreLoss::HingeFake, nn::ScoreLoss::Negated}) {
    Tensor d = b.alloc(rows, cols), l = b.alloc(rows, 1);
    const nn::PlanId plan = forward_plan(b, [&] { b.score_loss(scores, labels, loss, 0.25f, d, l); });
    check_gradient(scores, b.read(d), [&] {
      b.run(plan);
      double sum = 0;
      for (float v : b.read(l)) sum += 0.25 * double(v);
      return sum;
    }, "score_loss " + std::to_string(int(loss)));
  }
}

// A penalty of a stack's input gradient (R1's kind: P = sum of u * (d sum(seed * output) / d
// input)): its gradients of the weights by record_penalty_backward against central differences
// of P, each P computed by a forward and a backward pass; past the leaky ReLUs' kinks.
TEST(GradientTest, APenaltyOfTheInputGradientIntoTheWeights) {
  auto& b = cpu();
  const model::ConvShape shape{"critic", 3, {{4, {3, 1, 1}}, {4, {4, 2, 1}}, {2, {3, 1, 1}}}};
  const uint32_t clips = 2, frames = 8;
  model::ParameterSet parameters(b, model::conv_parameters(shape)), penalty(b, model::conv_parameters(shape));
  parameters.initialize(9);
  model::ConvStack stack(b, parameters, shape, clips, frames);
  const uint32_t out_rows = clips * stack.output_frames();
  Tensor x = tensor_with(b, 1, clips * frames, 3, uniform_values(clips * frames * 3, -1, 1, 60));
  Tensor seed = tensor_with(b, 1, out_rows, 2, uniform_values(out_rows * 2, -1, 1, 61));
  const auto u_values = uniform_values(clips * frames * 3, -1, 1, 62);
  Tensor u = tensor_with(b, 1, clips * frames, 3, u_values), dx = b.alloc(clips * frames, 3);
  const nn::PlanId input_gradient = forward_plan(b, [&] {
    stack.record_forward(x);
    stack.record_backward(seed, &dx, false);
  });
  b.begin_plan();
  stack.record_forward(x);
  stack.record_backward(seed, &dx, false);
  stack.record_penalty_backward(seed, u, penalty);
  b.run(b.end_plan());
  auto objective = [&] {
    b.run(input_gradient);
    return weighted_sum(dx, u_values);
  };
  auto unit_signs = [&] {
    std::vector<bool> signs;
    for (size_t l = 0; l + 1 < shape.layers.size(); ++l)
      for (float v : b.read(stack.activation(l))) signs.push_back(v > 0);
    return signs;
  };
  for (const char* name : {"critic.conv0.weight", "critic.conv1.weight", "critic.conv2.weight"})
    check_gradient_past_kinks(parameters.value(name), b.read(penalty.gradient(name)), objective, unit_signs, 1e-3f,
                              std::string("penalty ") + name);
}

}  // namespace
}  // namespace emovae
