#pragma once
// Everything that defines a model, with the paper's values as defaults (paper-notes, Model).
#include <cstdint>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

namespace emovae::model {

// The emotion labels of the model's one-hot conditioning, in this order.
const std::vector<std::string>& emotion_names();
// Index of an emotion name; throws std::invalid_argument listing the names.
uint32_t emotion_index(const std::string& name);

enum class ModelKind { StyleVae, Evaluator };
enum class Objective { Mixed, Self };

struct ModelConfig {
  ModelKind kind = ModelKind::StyleVae;
  uint32_t features = 132;                   // 66 Euler angles as (cos, sin)
  uint32_t labels = 5;                       // one-hot emotions (0 for the evaluator: no conditioning)
  uint32_t latent = 3;
  std::vector<uint32_t> hidden = {216, 648, 216};
  float beta = 0.001f;                       // weight of the KL terms
  float alpha = 0.3f;                        // AdaIN blend in training (mixed objective)
  float adain_epsilon = 1e-5f;
  float learning_rate = 1e-4f;
  Objective objective = Objective::Mixed;

  static ModelConfig evaluator();
  nlohmann::json to_json() const;
  static ModelConfig from_json(const nlohmann::json& json);  // throws naming the field
  // Empty when both describe the same network; else the first field that differs.
  std::string difference(const ModelConfig& other) const;
};

std::string to_string(ModelKind kind);
std::string to_string(Objective objective);

}  // namespace emovae::model
