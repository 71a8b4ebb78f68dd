#include "host/cli/commands.h"

#include <cstdio>

namespace emovae::cli {

void add_backend_options(CLI::App& command, nn::BackendOptions& options) {
  command.add_option("--backend", options.kind, "vulkan, cpu (the Eigen reference), or auto (vulkan on a GPU, else cpu)")
      ->capture_default_str()
      ->check(CLI::IsMember({"vulkan", "cpu", "auto"}));
  command.add_option("--device", options.device,
                     "Vulkan device: index or name substring (default: EMOVAE_DEVICE, else a GPU, else the CPU device)");
  command.add_option("--threads", options.threads, "threads of the cpu backend (default: all cores)");
}

void add_style_options(CLI::App& command, StyleArgs& args) {
  command.add_option("--styles", args.styles,
                     "the styles the model is conditioned on, comma-separated (default: Bandai-Namco-1's four emotions "
                     "angry,happy,sad,tired where the data set has them, else all its styles but the neutral one)")
      ->delimiter(',');
  command.add_option("--neutral", args.neutral, "the neutral style: its takes are the content clips")->capture_default_str();
}

data::StyleNames chosen_styles(const StyleArgs& args, const motion::DatasetIndex& index) {
  return motion::choose_styles(index, args.styles, args.neutral);
}

std::unique_ptr<nn::Backend> open_backend(const nn::BackendOptions& options) {
  auto [backend, why] = nn::choose_backend(options);
  std::fprintf(stderr, "backend: %s (%s)\n", backend->describe().c_str(), why.c_str());
  return std::move(backend);
}

void add_commands(CLI::App& app) {
  add_devices_command(app);
  add_dataset_command(app);
  add_train_commands(app);
  add_bench_command(app);
  add_generate_command(app);
  add_render_commands(app);
  add_study_commands(app);
  add_survey_commands(app);
}

}  // namespace emovae::cli
