#include "host/model/config.h"

#include <cmath>
#include <cstdio>
#include <stdexcept>

#include "host/model/temporal.h"

namespace emovae::model {

void ModelConfig::set_styles(const data::StyleNames& names) {
  styles = names;
  labels = uint32_t(names.size());
}

std::string ModelConfig::critic_problem() const {
  if (!(critic_weight >= 0.0f && critic_weight <= 100.0f))
    return "the critic's weight is " + std::to_string(critic_weight) + ", expected a value in [0, 100]";
  if (critic_weight == 0.0f) return "";
  if (!is_stylizer()) return "only a style model has a critic";
  if (kind == ModelKind::StyleCode)
    return critic_training == CriticTraining::Adversarial
               ? ""
               : "a style-code model's critic is an adversary trained beside it (critic_training adversarial)";
  // The temporal model's critic reads the clips it generates, 32 frames each (model/temporal.h).
  if (kind == ModelKind::Temporal)
    return critic_input == CriticInput::Frames || critic_input == CriticInput::Velocities
               ? ""
               : "a temporal model's critic reads its generated clips (critic_input frames or velocities)";
  // The critic reads the residual decoder's mixed rows (their change, or content + change), one
  // frame per row.
  if (!residual || !has_mixed_term() || window != 1)
    return "a critic needs the residual decoder, a mixed term (objective paper or weak-pairs) and window 1";
  // Real takes are frames; the change a real take makes exists only where it has a normal take.
  if (critic_training == CriticTraining::Adversarial && !critic_reads_frames())
    return "an adversarial critic reads frames (critic_input frames, velocities or pairs), not changes";
  return "";
}

ModelConfig ModelConfig::evaluator() {
  ModelConfig c;
  c.kind = ModelKind::Evaluator;
  c.set_styles({});
  c.objective = Objective::Self;
  return c;
}

ModelConfig ModelConfig::temporal() {
  ModelConfig c;
  c.kind = ModelKind::Temporal;
  c.latent = 32;
  c.hidden = {256};
  c.window = 5;
  c.residual = true;  // it always adds a change to the clip it is given
  c.learning_rate = 5e-4f;
  // Its instance normalisation divides each content channel by its deviation over a clip: a
  // channel that hardly moves would be blown up (by 1/sqrt(eps), 300x at AdaIN's 1e-5) into
  // noise, rounding and all, and training parts between backends within a few steps. At 1e-2 a
  // channel of deviation below 0.1 is damped instead (measured: TrainingTest's 50 steps).
  c.adain_epsilon = 1e-2f;
  c.objective = Objective::WeakPairs;  // aligned takes are its direct targets where they exist
  return c;
}

ModelConfig ModelConfig::style_code() {
  ModelConfig c;
  c.kind = ModelKind::StyleCode;
  c.hidden = {128};
  c.latent = 128;  // the style code's size
  c.residual = true;  // it always adds a change to the clip it is given
  c.objective = Objective::Self;  // its terms are its own (model/style_code.h)
  c.learning_rate = 3e-4f;
  // As the temporal model's (its instance normalisation): a content channel that hardly moves
  // over a window is damped, not blown up into rounding noise.
  c.adain_epsilon = 1e-2f;
  c.cycle_weight = 1.0f;
  c.smooth_weight = 1000.0f;  // the pilot's 10 x 100 on the mean squared frame-to-frame change
  c.critic_weight = 1.0f;     // its adversary's term
  c.critic_training = CriticTraining::Adversarial;
  c.critic_input = CriticInput::Velocities;  // features beside their frame-to-frame differences
  // R1's weight: at the pilot's written 10 the critic stays at D = 0 (its hinge 1.98 all run
  // long), at 0.1 it tells real from generated (hinge 1.1-1.6); chosen on held-out figures
  // (docs/method.md, "The style-code model").
  c.penalty_gamma = 0.1f;
  return c;
}

std::string to_string(ModelKind kind) {
  return kind == ModelKind::StyleVae    ? "style-vae"
         : kind == ModelKind::Temporal  ? "temporal"
         : kind == ModelKind::StyleCode ? "style-code"
                                        : "evaluator";
}

ModelKind model_kind_from_string(const std::string& name) {
  if (name == "style-vae") return ModelKind::StyleVae;
  if (name == "evaluator") return ModelKind::Evaluator;
  if (name == "temporal") return ModelKind::Temporal;
  if (name == "style-code") return ModelKind::StyleCode;
  throw std::invalid_argument("unknown model kind '" + name + "': expected style-vae, temporal, style-code or evaluator");
}
std::string to_string(Objective objective) {
  return objective == Objective::Paper ? "paper" : objective == Objective::Self ? "self" : "weak-pairs";
}

Objective objective_from_string(const std::string& name) {
  if (name == "paper" || name == "mixed") return Objective::Paper;  // "mixed": checkpoints before the name changed
  if (name == "self") return Objective::Self;
  if (name == "weak-pairs") return Objective::WeakPairs;
  throw std::invalid_argument("unknown objective '" + name + "': expected paper, self or weak-pairs");
}

std::string to_string(CriticInput input) {
  switch (input) {
    case CriticInput::Frames: return "frames";
    case CriticInput::Change: return "change";
    case CriticInput::Velocities: return "velocities";
    case CriticInput::Pairs: return "pairs";
  }
  return "";
}

CriticInput critic_input_from_string(const std::string& name) {
  if (name == "frames") return CriticInput::Frames;
  if (name == "change") return CriticInput::Change;
  if (name == "velocities") return CriticInput::Velocities;
  if (name == "pairs") return CriticInput::Pairs;
  throw std::invalid_argument("unknown critic input '" + name + "': expected frames, change, velocities or pairs");
}

std::string to_string(CriticTraining training) {
  return training == CriticTraining::Frozen ? "frozen" : "adversarial";
}

CriticTraining critic_training_from_string(const std::string& name) {
  if (name == "frozen") return CriticTraining::Frozen;
  if (name == "adversarial") return CriticTraining::Adversarial;
  throw std::invalid_argument("unknown critic training '" + name + "': expected frozen or adversarial");
}

nlohmann::json ModelConfig::to_json() const {
  return {{"kind", to_string(kind)},   {"features", features}, {"labels", labels},
          {"latent", latent},          {"hidden", hidden},     {"beta", beta},
          {"alpha", alpha},            {"adain_epsilon", adain_epsilon},
          {"learning_rate", learning_rate}, {"objective", to_string(objective)},
          {"mixed_weight", mixed_weight},   {"window", window},     {"residual", residual},
          {"gain", gain},              {"styles", styles},     {"critic_weight", critic_weight},
          {"critic_input", to_string(critic_input)}, {"critic_training", to_string(critic_training)},
          {"cycle_weight", cycle_weight}, {"smooth_weight", smooth_weight}, {"penalty_gamma", penalty_gamma},
          {"change_scales", change_scales},
          {"feature_means", feature_means}, {"feature_spreads", feature_spreads}};
}

ModelConfig ModelConfig::from_json(const nlohmann::json& j) {
  ModelConfig c;
  auto field = [&](const char* name) -> const nlohmann::json& {
    if (!j.contains(name)) throw std::runtime_error(std::string("model config: field '") + name + "' is missing");
    return j.at(name);
  };
  try {
    try {
      c.kind = model_kind_from_string(field("kind").get<std::string>());
    } catch (const std::invalid_argument& e) {
      throw std::runtime_error(std::string("model config: field 'kind': ") + e.what());
    }
    c.features = field("features").get<uint32_t>();
    c.labels = field("labels").get<uint32_t>();
    c.latent = field("latent").get<uint32_t>();
    c.hidden = field("hidden").get<std::vector<uint32_t>>();
    c.beta = field("beta").get<float>();
    c.alpha = field("alpha").get<float>();
    c.adain_epsilon = field("adain_epsilon").get<float>();
    c.learning_rate = field("learning_rate").get<float>();
    try {
      c.objective = objective_from_string(field("objective").get<std::string>());
    } catch (const std::invalid_argument& e) {
      throw std::runtime_error(std::string("model config: field 'objective': ") + e.what());
    }
    // Fields added later: checkpoints written before them hold the paper's values.
    if (j.contains("mixed_weight")) c.mixed_weight = j.at("mixed_weight").get<float>();
    if (j.contains("window")) c.window = j.at("window").get<uint32_t>();
    if (j.contains("residual")) c.residual = j.at("residual").get<bool>();
    if (j.contains("gain")) c.gain = j.at("gain").get<float>();
    if (j.contains("critic_weight")) c.critic_weight = j.at("critic_weight").get<float>();
    if (j.contains("cycle_weight")) c.cycle_weight = j.at("cycle_weight").get<float>();
    if (j.contains("smooth_weight")) c.smooth_weight = j.at("smooth_weight").get<float>();
    if (j.contains("penalty_gamma")) c.penalty_gamma = j.at("penalty_gamma").get<float>();
    if (!(c.penalty_gamma >= 0.0f && c.penalty_gamma <= 100.0f))
      throw std::runtime_error("model config: field 'penalty_gamma' is " + std::to_string(c.penalty_gamma) +
                               ", expected a value in [0, 100]");
    if (j.contains("feature_means")) c.feature_means = j.at("feature_means").get<std::vector<float>>();
    if (j.contains("feature_spreads")) c.feature_spreads = j.at("feature_spreads").get<std::vector<float>>();
    if (c.feature_means.size() != c.feature_spreads.size() || (!c.feature_means.empty() && c.feature_means.size() != c.features))
      throw std::runtime_error("model config: fields 'feature_means' and 'feature_spreads' have " +
                               std::to_string(c.feature_means.size()) + " and " + std::to_string(c.feature_spreads.size()) +
                               " values, expected none or one per feature (" + std::to_string(c.features) + ")");
    for (size_t f = 0; f < c.feature_spreads.size(); ++f)
      if (!(c.feature_spreads[f] >= kFeatureSpreadFloor && c.feature_spreads[f] <= 2.0f && std::isfinite(c.feature_means[f])))
        throw std::runtime_error("model config: field 'feature_spreads' has " + std::to_string(c.feature_spreads[f]) +
                                 " at feature " + std::to_string(f) + ", expected a spread in [" +
                                 std::to_string(kFeatureSpreadFloor) + ", 2] of a finite mean");
    if (j.contains("change_scales")) {
      c.change_scales = j.at("change_scales").get<std::vector<float>>();
      if (!c.change_scales.empty() && c.change_scales.size() != c.features)
        throw std::runtime_error("model config: field 'change_scales' has " + std::to_string(c.change_scales.size()) +
                                 " values, expected one per feature (" + std::to_string(c.features) + ")");
      for (size_t f = 0; f < c.change_scales.size(); ++f)
        if (!(c.change_scales[f] >= 0.0f && c.change_scales[f] < 1e4f))
          throw std::runtime_error("model config: field 'change_scales' has " + std::to_string(c.change_scales[f]) +
                                   " at feature " + std::to_string(f) + ", expected a value in [0, 10000)");
    } else if (j.contains("still_features")) {  // checkpoints before the scales: 0 at these, 1 elsewhere
      c.change_scales.assign(c.features, 1.0f);
      for (uint32_t f : j.at("still_features").get<std::vector<uint32_t>>()) {
        if (f >= c.features)
          throw std::runtime_error("model config: field 'still_features' names feature " + std::to_string(f) + " of " +
                                   std::to_string(c.features));
        c.change_scales[f] = 0.0f;
      }
    }
    if (j.contains("critic_input")) {
      try {
        c.critic_input = critic_input_from_string(j.at("critic_input").get<std::string>());
      } catch (const std::invalid_argument& e) {
        throw std::runtime_error(std::string("model config: field 'critic_input': ") + e.what());
      }
    }
    if (j.contains("critic_training")) {
      try {
        c.critic_training = critic_training_from_string(j.at("critic_training").get<std::string>());
      } catch (const std::invalid_argument& e) {
        throw std::runtime_error(std::string("model config: field 'critic_training': ") + e.what());
      }
    }
    // Checkpoints from before "styles" hold the paper's labels (style models) or none (the evaluator).
    if (j.contains("styles")) c.styles = j.at("styles").get<data::StyleNames>();
    else c.styles = c.kind == ModelKind::Evaluator ? data::StyleNames{} : data::paper_styles();
    if (c.styles.size() != c.labels)
      throw std::runtime_error("model config: field 'styles' names " + std::to_string(c.styles.size()) +
                               " labels, field 'labels' says " + std::to_string(c.labels));
    if (!(c.gain >= 0.0f && c.gain <= 10.0f) || (c.gain != 1.0f && !c.residual))
      throw std::runtime_error("model config: field 'gain' is " + std::to_string(c.gain) +
                               ", expected 1, or a value in [0, 10] for a residual model");
    if (c.kind == ModelKind::Temporal)
      if (const std::string problem = temporal_problem(c); !problem.empty())
        throw std::runtime_error("model config: a temporal model's fields: " + problem);
    if (c.window == 0 || c.window % 2 == 0)
      throw std::runtime_error("model config: field 'window' is " + std::to_string(c.window) + ", expected an odd count of frames");
    if (const std::string problem = c.critic_problem(); !problem.empty())
      throw std::runtime_error("model config: field 'critic_weight': " + problem);
  } catch (const nlohmann::json::exception& e) {
    throw std::runtime_error(std::string("model config: ") + e.what());
  }
  return c;
}

std::string ModelConfig::difference(const ModelConfig& o) const {
  if (kind != o.kind) return "kind (" + to_string(kind) + " vs " + to_string(o.kind) + ")";
  if (features != o.features) return "features (" + std::to_string(features) + " vs " + std::to_string(o.features) + ")";
  if (labels != o.labels) return "labels (" + std::to_string(labels) + " vs " + std::to_string(o.labels) + ")";
  if (styles != o.styles) return "styles (" + nlohmann::json(styles).dump() + " vs " + nlohmann::json(o.styles).dump() + ")";
  if (latent != o.latent) return "latent (" + std::to_string(latent) + " vs " + std::to_string(o.latent) + ")";
  if (hidden != o.hidden) return "hidden layer sizes (" + nlohmann::json(hidden).dump() + " vs " + nlohmann::json(o.hidden).dump() + ")";
  if (window != o.window) return "window (" + std::to_string(window) + " vs " + std::to_string(o.window) + " frames)";
  if (residual != o.residual) return std::string("residual decoder (") + (residual ? "yes" : "no") + " vs " + (o.residual ? "yes" : "no") + ")";
  // An adversarial critic's weights belong to the model's training state (a frozen one's do not).
  if (has_adversary() != o.has_adversary())
    return std::string("adversarial critic (") + (has_adversary() ? "yes" : "no") + " vs " + (o.has_adversary() ? "yes" : "no") + ")";
  if (has_style_adversary() != o.has_style_adversary())
    return std::string("style adversary (") + (has_style_adversary() ? "yes" : "no") + " vs " +
           (o.has_style_adversary() ? "yes" : "no") + ")";
  if (feature_means != o.feature_means || feature_spreads != o.feature_spreads)
    return "feature means and spreads (" + std::to_string(feature_spreads.size()) + " vs " +
           std::to_string(o.feature_spreads.size()) + " values, not all equal)";
  if (change_scales != o.change_scales)  // the data's spreads: another data set, or other held-out contents
    return "change scales (" + std::to_string(change_scales.size()) + " vs " + std::to_string(o.change_scales.size()) +
           " values, not all equal)";
  return "";
}

namespace {

// A setting outside its range (NaN included) is refused before any training, by both of its names.
void check_range(const char* what, const std::optional<float>& value, float low, float high, bool low_open) {
  if (!value) return;
  const float v = *value;
  if ((low_open ? v > low : v >= low) && v <= high) return;
  char text[200];
  std::snprintf(text, sizeof text, "%s must lie in %s%g, %g], got %g", what, low_open ? "(" : "[", low, high, v);
  throw std::invalid_argument(text);
}

}  // namespace

void ModelOverrides::check_ranges() const {
  check_range("the learning rate (--lr, learning_rate)", learning_rate, 0.0f, 1.0f, true);
  check_range("the KL weight (--beta, beta)", beta, 0.0f, 100.0f, false);
  check_range("the AdaIN blend (--alpha, alpha)", alpha, 0.0f, 1.0f, false);
  check_range("the mixed term's weight (--mixed-weight, mixed_weight)", mixed_weight, 0.0f, 100.0f, false);
  check_range("the critic's weight (--critic-weight, critic_weight)", critic_weight, 0.0f, 100.0f, false);
  check_range("the cycle term's weight (--cycle-weight, cycle_weight)", cycle_weight, 0.0f, 100.0f, false);
  check_range("the smoothness term's weight (--smooth-weight, smooth_weight)", smooth_weight, 0.0f, 10000.0f, false);
  check_range("the adversary's R1 weight (--penalty-gamma, penalty_gamma)", penalty_gamma, 0.0f, 100.0f, false);
}

ModelConfig ModelOverrides::applied_to(ModelConfig config) const {
  check_ranges();
  if (learning_rate) config.learning_rate = *learning_rate;
  if (beta) config.beta = *beta;
  if (alpha) config.alpha = *alpha;
  if (window) config.window = *window;
  if (objective) config.objective = objective_from_string(*objective);
  if (mixed_weight) config.mixed_weight = *mixed_weight;
  if (residual) config.residual = *residual;
  if (critic_weight) config.critic_weight = *critic_weight;
  if (cycle_weight) config.cycle_weight = *cycle_weight;
  if (smooth_weight) config.smooth_weight = *smooth_weight;
  if (penalty_gamma) config.penalty_gamma = *penalty_gamma;
  if (critic_input) config.critic_input = critic_input_from_string(*critic_input);
  if (critic_training) config.critic_training = critic_training_from_string(*critic_training);
  if (const std::string problem = config.critic_problem(); !problem.empty()) throw std::invalid_argument(problem);
  return config;
}

}  // namespace emovae::model
