#pragma once
// What a style VAE needs of a style in place of a style clip: the style encoder's AdaIN
// statistics (mean and biased variance of each latent dimension over a clip's frames), averaged
// over every training take in that style. The trainer stores them in each checkpoint
// (TrainingState::style_statistics), so that `generate --emotion sad` runs from the model file
// alone, without a clip of the data set.
#include <cstdint>
#include <vector>

#include "host/model/vae.h"

namespace emovae::run {

struct TrainingData;

// By label of the model (its styles, the neutral one first): the latent means, then the latent
// variances, averaged over the data's takes in that style, each take encoded (means) with its
// own label: labels x 2 x latent values. A style-code model's: the mean of its takes' codes
// (Generator::style_codes), then their variance over the takes. A label with no take in `data`
// gets NaN throughout.
std::vector<float> style_statistics(model::Model& model, const TrainingData& data);

// One clip's statistics from its latent rows (rows x latent): the means, then the biased
// variances, as AdaIN computes them.
std::vector<double> latent_statistics(const std::vector<float>& latents, uint32_t latent);

// Two latent rows (2 x latent) whose mean is `mean` and biased variance `variance` in every
// dimension: mean ± standard deviation. AdaIN over them takes exactly those statistics, so a
// stored style is mixed by the same kernel as a style clip.
std::vector<float> rows_with_statistics(const float* mean, const float* variance, uint32_t latent);

}  // namespace emovae::run
