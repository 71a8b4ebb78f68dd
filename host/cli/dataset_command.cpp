// emovae dataset: what the data set folder holds, per style and per content, and the paper's split.
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <map>

#include "host/cli/commands.h"
#include "host/motion/dataset.h"

namespace emovae::cli {

void add_dataset_command(CLI::App& app) {
  auto* command = app.add_subcommand("dataset", "Summarise the motion data set (motions and frames), and name every "
                                                "problem in it (exit status 1 if there is any)");
  auto data = std::make_shared<std::optional<std::string>>();
  auto styles = std::make_shared<StyleArgs>();
  command->add_option("--data", *data, "data set folder (default: EMOVAE_DATA)");
  add_style_options(*command, *styles);
  command->callback([data, styles] {
    auto root = motion::data_root(*data);
    auto start = std::chrono::steady_clock::now();
    // Every problem of the folder at once: names, JSON side files and BVH files together.
    const motion::DatasetCheck check = motion::check_dataset(root);
    const motion::DatasetIndex& index = check.index;
    const std::vector<motion::Motion>& motions = check.motions;
    double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    struct Count {
      size_t motions = 0, frames = 0;
    };
    std::map<std::string, Count> by_style, by_content;
    Count all;
    for (size_t i = 0; i < motions.size(); ++i) {
      for (Count* c : {&by_style[index.motions[i].style], &by_content[index.motions[i].content], &all}) {
        c->motions += 1;
        c->frames += motions[i].frame_count;
      }
    }
    size_t width = 14;  // the label column fits the longest label
    for (const auto* labels : {&index.styles, &index.contents})
      for (const auto& name : *labels) width = std::max(width, name.size());
    auto table = [width](const char* title, const std::vector<std::string>& order, std::map<std::string, Count>& counts) {
      std::printf("\n| %-*s | motions | frames |\n|%s|---------|--------|\n", int(width), title, std::string(width + 2, '-').c_str());
      for (const auto& name : order)
        if (counts.count(name))
          std::printf("| %-*s | %7zu | %6zu |\n", int(width), name.c_str(), counts[name].motions, counts[name].frames);
    };
    std::printf("data set: %s\n", root.c_str());
    table("style", index.styles, by_style);
    table("content", index.contents, by_content);
    // The split a style model trains on: the neutral style's takes and those of its styles (by
    // default the paper's four emotions where the data set has them).
    const data::StyleNames labels = chosen_styles(*styles, index);
    Count styled_count;
    for (const auto& e : data::styled(labels)) {
      styled_count.motions += by_style[e].motions;
      styled_count.frames += by_style[e].frames;
    }
    std::printf("\nall: %zu motions / %zu frames\n", all.motions, all.frames);
    std::printf("%s: content set (%s) %zu motions / %zu frames; style set (%s) %zu motions / %zu frames\n",
                data::are_paper_styles(labels) ? "paper split" : "split", labels[0].c_str(), by_style[labels[0]].motions,
                by_style[labels[0]].frames, data::styled_list(labels).c_str(), styled_count.motions, styled_count.frames);
    for (const auto& note : index.notes) std::printf("note: %s\n", note.c_str());
    std::printf("read and parsed in %.2f s\n", seconds);
    if (!check.problems.empty()) {
      std::string message = std::to_string(check.problems.size()) + " bad file(s) in " + root.string() +
                            " (the counts above leave them out):";
      for (const auto& p : check.problems) message += "\n  " + p;
      throw std::runtime_error(message);
    }
  });
}

}  // namespace emovae::cli
