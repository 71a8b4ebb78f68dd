#pragma once
#include <CLI/CLI.hpp>

#include "host/motion/dataset.h"
#include "host/nn/backend.h"

namespace emovae::cli {

// Registers every subcommand; each runs in its callback and throws on failure.
void add_commands(CLI::App& app);

// --backend, --device, --threads on a subcommand.
void add_backend_options(CLI::App& command, nn::BackendOptions& options);
// The backend the options name (auto: Vulkan on a GPU, else Eigen); says on stderr which one
// runs and why.
std::unique_ptr<nn::Backend> open_backend(const nn::BackendOptions& options);

// --styles and --neutral: the labels a style model is conditioned on.
struct StyleArgs {
  std::vector<std::string> styles;  // empty: the data set's default
  std::string neutral = "normal";
  bool given() const { return !styles.empty() || neutral != "normal"; }
};
void add_style_options(CLI::App& command, StyleArgs& args);
// The labels the options choose from the data set (motion::choose_styles: throws naming a style
// the data set lacks).
data::StyleNames chosen_styles(const StyleArgs& args, const motion::DatasetIndex& index);

void add_devices_command(CLI::App& app);
void add_dataset_command(CLI::App& app);
void add_train_commands(CLI::App& app);
void add_bench_command(CLI::App& app);
void add_generate_command(CLI::App& app);
void add_render_commands(CLI::App& app);
void add_study_commands(CLI::App& app);
void add_survey_commands(CLI::App& app);
void add_bench_generate(CLI::App& bench);

}  // namespace emovae::cli
