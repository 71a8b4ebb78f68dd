// emovae render: skeleton contact sheets. emovae plot: the loss curve of a training log.
#include <cstdio>

#include "host/cli/commands.h"
#include "host/render/contact_sheet.h"
#include "host/render/plot.h"

namespace emovae::cli {

void add_render_commands(CLI::App& app) {
  auto* render = app.add_subcommand("render", "Draw clips as skeleton contact sheets (PNG): one row per clip");
  auto files = std::make_shared<std::vector<std::string>>();
  auto out = std::make_shared<std::string>();
  auto options = std::make_shared<render::SheetOptions>();
  render->add_option("--bvh", *files, "a clip to draw (repeat for more rows)")->required();
  render->add_option("--out", *out, "PNG to write")->required();
  render->add_option("--frames", options->frames, "poses per clip")->capture_default_str()->check(CLI::Range(1, 64));
  render->add_option("--every", options->every, "seconds between poses")->capture_default_str()->check(CLI::NonNegativeNumber);
  render->add_option("--start", options->start, "time of the first pose (s)")->capture_default_str()->check(CLI::NonNegativeNumber);
  render->callback([files, out, options] {
    std::vector<motion::Motion> motions;
    for (const auto& f : *files) motions.push_back(motion::read_bvh(f));
    std::vector<render::SheetClip> clips;
    for (size_t i = 0; i < motions.size(); ++i)
      clips.push_back({std::filesystem::path((*files)[i]).filename().string(), &motions[i]});
    render::render_contact_sheet(clips, *options, *out);
    std::fprintf(stderr, "wrote %s\n", out->c_str());
  });

  auto* plot = app.add_subcommand("plot", "Plot the loss curve of a training log (emovae train --log) as PNG");
  auto csv = std::make_shared<std::string>();
  auto png = std::make_shared<std::string>();
  plot->add_option("--log", *csv, "the loss CSV")->required();
  plot->add_option("--out", *png, "PNG to write")->required();
  plot->callback([csv, png] {
    render::plot_loss_csv(*csv, *png);
    std::fprintf(stderr, "wrote %s\n", png->c_str());
  });
}

}  // namespace emovae::cli
