// emovae dataset: what the data set folder holds, per style and per content, and the paper's split.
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
  command->add_option("--data", *data, "data set folder (default: EMOVAE_DATA)");
  command->callback([data] {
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
    auto table = [](const char* title, const std::vector<std::string>& order, std::map<std::string, Count>& counts) {
      std::printf("\n| %-14s | motions | frames |\n|%s|---------|--------|\n", title, std::string(16, '-').c_str());
      for (const auto& name : order)
        if (counts.count(name)) std::printf("| %-14s | %7zu | %6zu |\n", name.c_str(), counts[name].motions, counts[name].frames);
    };
    std::printf("data set: %s\n", root.c_str());
    table("style", index.styles, by_style);
    table("content", index.contents, by_content);
    Count emotions;
    for (const auto& e : motion::paper_emotions()) {
      emotions.motions += by_style[e].motions;
      emotions.frames += by_style[e].frames;
    }
    std::printf("\nall: %zu motions / %zu frames\n", all.motions, all.frames);
    std::printf("paper split: content set (normal) %zu motions / %zu frames; style set (angry, happy, sad, tired) "
                "%zu motions / %zu frames\n",
                by_style["normal"].motions, by_style["normal"].frames, emotions.motions, emotions.frames);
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
