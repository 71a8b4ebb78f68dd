#include "host/run/checkpoint.h"

#include <algorithm>
#include <cmath>

#include <nlohmann/json.hpp>

#include "host/run/safetensors.h"

namespace emovae::run {
namespace {

// Biases are vectors; stacked encoders get a leading group dimension.
std::vector<int64_t> shape_of(const model::ParameterSpec& s) {
  std::vector<int64_t> shape;
  if (s.groups > 1) shape.push_back(s.groups);
  if (s.rows > 1) shape.push_back(s.rows);
  shape.push_back(s.cols);
  return shape;
}

std::string shape_text(const std::vector<int64_t>& shape) { return nlohmann::json(shape).dump(); }

constexpr const char* kStyleStatistics = "style_statistics";

}  // namespace

void save_checkpoint(const std::filesystem::path& path, const model::Model& model, const TrainingState& state) {
  SafetensorsFile file;
  file.metadata = {{"format", "emovae"},
                   {"kind", model::to_string(model.config().kind)},
                   {"config", model.config().to_json().dump()},
                   {"skeleton", state.skeleton},
                   {"rig", state.rig},
                   {"training", nlohmann::json{{"step", state.step},
                                               {"epoch", state.epoch},
                                               {"batch_in_epoch", state.batch_in_epoch},
                                               {"seed", state.seed},
                                               {"batch", state.batch},
                                               {"total_epochs", state.total_epochs},
                                               {"epoch_sums", state.epoch_sums},
                                               {"epoch_pairs", state.epoch_pairs}}
                                    .dump()}};
  // An adversarial critic trains beside the model: its weights and moments are training state.
  std::vector<const model::ParameterSet*> sets{&model.parameters()};
  if (model.config().has_adversary() || model.config().has_style_adversary()) sets.push_back(model.critic_parameters());
  for (const model::ParameterSet* params : sets) {
    auto values = params->read(model::ParameterSet::Slot::Value);
    auto m = params->read(model::ParameterSet::Slot::AdamM);
    auto v = params->read(model::ParameterSet::Slot::AdamV);
    for (const auto& spec : params->specs()) {
      auto shape = shape_of(spec);
      file.tensors[spec.name] = {shape, std::move(values[spec.name])};
      file.tensors["adam_m." + spec.name] = {shape, std::move(m[spec.name])};
      file.tensors["adam_v." + spec.name] = {shape, std::move(v[spec.name])};
    }
  }
  if (!state.style_statistics.empty()) {
    const auto& c = model.config();
    file.tensors[kStyleStatistics] = {{int64_t(c.styles.size()), 2, int64_t(c.latent)}, state.style_statistics};
  }
  write_safetensors(path, file);
}

namespace {
model::ModelConfig config_of(const SafetensorsFile& file, const std::filesystem::path& path) {
  auto it = file.metadata.find("format");
  if (it == file.metadata.end() || it->second != "emovae")
    throw SafetensorsError(path.string() + ": not an emovae checkpoint (no __metadata__.format = emovae)");
  auto config = file.metadata.find("config");
  if (config == file.metadata.end()) throw SafetensorsError(path.string() + ": the checkpoint has no config");
  try {
    return model::ModelConfig::from_json(nlohmann::json::parse(config->second));
  } catch (const std::exception& e) {
    throw SafetensorsError(path.string() + ": " + e.what());
  }
}
}  // namespace

model::ModelConfig checkpoint_config(const std::filesystem::path& path) {
  return config_of(read_safetensors(path), path);
}

namespace {
// Loads every tensor of `parameters` (and Adam's moments, if the file has them all; returns
// whether it does), refusing a missing tensor, another shape or a non-finite value by name.
bool load_parameters(SafetensorsFile& file, const std::filesystem::path& path, model::ParameterSet& parameters) {
  std::map<std::string, std::vector<float>> values, m, v;
  bool has_adam = true;
  for (const auto& spec : parameters.specs()) {
    auto expected = shape_of(spec);
    auto take = [&](const std::string& name, std::map<std::string, std::vector<float>>& into, bool required) {
      auto it = file.tensors.find(name);
      if (it == file.tensors.end()) {
        if (required) throw SafetensorsError(path.string() + ": tensor '" + name + "' is missing");
        return false;
      }
      if (it->second.shape != expected)
        throw SafetensorsError(path.string() + ": tensor '" + name + "' has shape " + shape_text(it->second.shape) +
                               ", expected " + shape_text(expected));
      // A non-finite weight (or moment) would give NaN frames downstream, silently: refuse it here.
      const auto& vals = it->second.values;
      for (size_t k = 0; k < vals.size(); ++k)
        if (!std::isfinite(vals[k]))
          throw SafetensorsError(path.string() + ": tensor '" + name + "' holds a non-finite value (" +
                                 std::to_string(vals[k]) + ") at element " + std::to_string(k) +
                                 "; the checkpoint is damaged or its training diverged");
      into[spec.name] = std::move(it->second.values);
      return true;
    };
    take(spec.name, values, true);
    has_adam = take("adam_m." + spec.name, m, false) && take("adam_v." + spec.name, v, false) && has_adam;
  }
  parameters.write(model::ParameterSet::Slot::Value, values);
  if (has_adam) {
    parameters.write(model::ParameterSet::Slot::AdamM, m);
    parameters.write(model::ParameterSet::Slot::AdamV, v);
  }
  return has_adam;
}

TrainingState load_into(SafetensorsFile& file, const std::filesystem::path& path, model::Model& model) {
  model::ModelConfig stored = config_of(file, path);
  std::string difference = model.config().difference(stored);
  if (!difference.empty())
    throw SafetensorsError(path.string() + ": the checkpoint's model differs in " + difference +
                           " (this model vs the checkpoint)");
  bool has_adam = load_parameters(file, path, model.parameters());
  if (model.config().has_adversary() || model.config().has_style_adversary())
    has_adam = load_parameters(file, path, *model.critic_parameters()) && has_adam;
  TrainingState state;
  state.has_adam = has_adam;
  if (auto it = file.metadata.find("skeleton"); it != file.metadata.end()) state.skeleton = it->second;
  if (auto it = file.metadata.find("rig"); it != file.metadata.end()) state.rig = it->second;
  if (auto it = file.tensors.find(kStyleStatistics); it != file.tensors.end()) {
    const auto& c = model.config();
    const std::vector<int64_t> expected{int64_t(c.styles.size()), 2, int64_t(c.latent)};
    if (it->second.shape != expected)
      throw SafetensorsError(path.string() + ": tensor '" + kStyleStatistics + "' has shape " + shape_text(it->second.shape) +
                             ", expected " + shape_text(expected) + " (the model's styles x 2 x latent)");
    // A style the model saw no take of is NaN throughout; anything else must be finite.
    const size_t per_style = 2 * size_t(c.latent);
    for (size_t s = 0; s < c.styles.size(); ++s) {
      const auto first = it->second.values.begin() + long(s * per_style), last = first + long(per_style);
      const bool none = std::all_of(first, last, [](float v) { return std::isnan(v); });
      if (!none && !std::all_of(first, last, [](float v) { return std::isfinite(v); }))
        throw SafetensorsError(path.string() + ": tensor '" + kStyleStatistics + "' holds a non-finite value for style '" +
                               c.styles[s] + "'; the checkpoint is damaged");
    }
    state.style_statistics = std::move(it->second.values);
  }
  if (auto it = file.metadata.find("training"); it != file.metadata.end()) {
    try {
      auto t = nlohmann::json::parse(it->second);
      state.step = t.at("step").get<uint64_t>();
      state.epoch = t.at("epoch").get<uint32_t>();
      state.batch_in_epoch = t.at("batch_in_epoch").get<uint32_t>();
      state.seed = t.at("seed").get<uint64_t>();
      state.batch = t.at("batch").get<uint32_t>();
      state.total_epochs = t.at("total_epochs").get<uint32_t>();
      state.epoch_sums = t.at("epoch_sums").get<std::vector<double>>();
      state.epoch_pairs = t.at("epoch_pairs").get<uint64_t>();
    } catch (const nlohmann::json::exception& e) {
      throw SafetensorsError(path.string() + ": __metadata__.training is malformed: " + e.what());
    }
  }
  return state;
}
}  // namespace

TrainingState load_checkpoint(const std::filesystem::path& path, model::Model& model) {
  SafetensorsFile file = read_safetensors(path);
  return load_into(file, path, model);
}

LoadedModel load_model(nn::Backend& backend, const std::filesystem::path& path) {
  SafetensorsFile file = read_safetensors(path);
  LoadedModel loaded;
  loaded.model = std::make_unique<model::Model>(backend, config_of(file, path));
  loaded.state = load_into(file, path, *loaded.model);
  return loaded;
}

}  // namespace emovae::run
