// emovae render: skeleton contact sheets. emovae plot: the loss curve of a training log.
#include <cstdio>
#include <stdexcept>

#include "host/cli/commands.h"
#include "host/render/contact_sheet.h"
#include "host/io/atomic_file.h"
#include "host/render/plot.h"
#include "host/render/web_page.h"

namespace emovae::cli {

void add_render_commands(CLI::App& app) {
  auto* render = app.add_subcommand("render", "Draw clips as skeleton contact sheets (PNG or SVG): one row per clip");
  auto files = std::make_shared<std::vector<std::string>>();
  auto out = std::make_shared<std::string>();
  auto options = std::make_shared<render::SheetOptions>();
  auto overlay = std::make_shared<bool>(false);
  render->add_option("--bvh", *files, "a clip to draw (repeat for more rows)")->required();
  render->add_flag("--overlay", *overlay,
                   "two clips, content then generated: the generated one drawn over the content (faint), with a strip "
                   "of how much each body part changed over time");
  render->add_option("--out", *out, "picture to write: .png or .svg")->required();
  render->add_option("--frames", options->frames, "poses per clip")->capture_default_str()->check(CLI::Range(1, 64));
  render->add_option("--every", options->every, "seconds between poses")->capture_default_str()->check(CLI::NonNegativeNumber);
  render->add_option("--start", options->start, "time of the first pose (s)")->capture_default_str()->check(CLI::NonNegativeNumber);
  render->callback([files, out, options, overlay] {
    if (*overlay && files->size() != 2)
      throw std::runtime_error("--overlay takes two clips: --bvh CONTENT --bvh GENERATED");
    std::vector<motion::Motion> motions;
    for (const auto& f : *files) motions.push_back(motion::read_bvh(f));
    std::vector<render::SheetClip> clips;
    for (size_t i = 0; i < motions.size(); ++i)
      clips.push_back({std::filesystem::path((*files)[i]).filename().string(), &motions[i]});
    if (*overlay) render::render_change_sheet(clips[0], clips[1], *options, *out);
    else render::render_contact_sheet(clips, *options, *out);
    std::fprintf(stderr, "wrote %s\n", out->c_str());
  });

  auto* view = app.add_subcommand("view", "Animated skeletons of clips side by side, as one self-contained HTML page");
  auto view_files = std::make_shared<std::vector<std::string>>();
  auto page = std::make_shared<std::string>();
  auto title = std::make_shared<std::string>("emovae view");
  auto size = std::make_shared<int>(360);
  auto view_overlay = std::make_shared<bool>(false);
  view->add_option("--bvh", *view_files, "a clip to show (repeat for more, side by side)")->required();
  view->add_flag("--overlay", *view_overlay, "the first clip (the content) drawn faint under each of the others");
  view->add_option("--out", *page, "HTML file to write")->required();
  view->add_option("--title", *title, "the page's title")->capture_default_str();
  view->add_option("--size", *size, "pixels per clip")->capture_default_str()->check(CLI::Range(120, 2000));
  view->callback([view_files, page, title, size, view_overlay] {
    std::vector<motion::Motion> motions;
    for (const auto& f : *view_files) motions.push_back(motion::read_bvh(f));
    std::vector<render::PageClip> clips;
    for (size_t i = 0; i < motions.size(); ++i)
      clips.push_back({std::filesystem::path((*view_files)[i]).filename().string(), &motions[i]});
    io::write_file_atomically(*page, render::view_page(clips, *title, *size, *view_overlay));
    std::fprintf(stderr, "wrote %s (open it in a browser: play, pause, the time slider, speed; drag to turn the camera)\n", page->c_str());
  });

  auto* plot = app.add_subcommand("plot", "Plot the loss curve of a training log (emovae train --log) as PNG or SVG");
  auto csv = std::make_shared<std::string>();
  auto png = std::make_shared<std::string>();
  plot->add_option("--log", *csv, "the loss CSV")->required();
  plot->add_option("--out", *png, "picture to write: .png or .svg")->required();
  plot->callback([csv, png] {
    render::plot_loss_csv(*csv, *png);
    std::fprintf(stderr, "wrote %s\n", png->c_str());
  });
}

}  // namespace emovae::cli
