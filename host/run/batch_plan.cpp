#include "host/run/batch_plan.h"

#include <fstream>
#include <stdexcept>

#include "host/model/config.h"
#include "host/motion/dataset.h"

namespace emovae::run {
namespace fs = std::filesystem;

uint32_t style_emotion(const std::string& path, const std::string& given, const std::string& where,
                       const data::StyleNames& styles) {
  if (!given.empty()) {
    try {
      return data::style_index(styles, given);
    } catch (const std::invalid_argument& e) {
      throw std::runtime_error(where + ": field emotion: " + e.what());
    }
  }
  if (auto e = style_from_name(path, styles)) return *e;
  if (const auto entry = motion::parse_motion_name(path))
    throw std::runtime_error(where + ": " + path + " is a take in style '" + entry->style +
                             "', which the model was not trained on: it is conditioned on " + data::styled_list(styles) +
                             " (neutral: " + styles.at(0) + ")");
  throw std::runtime_error(where + ": the style of " + path + " cannot be told from its name ({prefix}{content}_{style}_{id}.bvh " +
                           "with style " + data::styled_list(styles) + " or " + styles.at(0) + ", the model's): give --emotion");
}

std::vector<GenerationJob> read_batch_plan(const fs::path& path, const fs::path& out_dir, float default_alpha,
                                          const std::string& default_emotion, const data::StyleNames& styles,
                                          const fs::path& clips_dir) {
  std::ifstream in(path);
  if (!in) throw std::runtime_error(path.string() + ": cannot open the batch plan");
  auto split = [](const std::string& line) {  // keeps empty fields, trailing ones too
    std::vector<std::string> cells(1);
    for (char ch : line) {
      if (ch == ',') cells.emplace_back();
      else if (ch != '\r') cells.back() += ch;
    }
    for (auto& cell : cells)
      while (!cell.empty() && std::isspace(static_cast<unsigned char>(cell.back()))) cell.pop_back();
    return cells;
  };
  std::string line;
  if (!std::getline(in, line)) throw std::runtime_error(path.string() + ":1: expected a header line");
  auto header = split(line);
  auto column = [&](const std::string& name) {
    for (size_t i = 0; i < header.size(); ++i)
      if (header[i] == name) return int(i);
    return -1;
  };
  const int content = column("content"), style = column("style"), emotion = column("emotion"), alpha = column("alpha"),
            out = column("out");
  if (content < 0 || (style < 0 && emotion < 0))
    throw std::runtime_error(path.string() + ":1: the header must name columns content and style, or content and emotion");
  std::vector<GenerationJob> jobs;
  const fs::path base = clips_dir.empty() ? path.parent_path() : clips_dir;
  for (size_t number = 2; std::getline(in, line); ++number) {
    if (line.empty()) continue;
    auto cells = split(line);
    const std::string where = path.string() + ":" + std::to_string(number);
    if (cells.size() != header.size())
      throw std::runtime_error(where + ": expected " + std::to_string(header.size()) + " fields (the header's), found " +
                               std::to_string(cells.size()));
    if (cells[content].empty()) throw std::runtime_error(where + ": field content: expected a BVH file, found nothing");
    // No style clip (no style column, or an empty field): the style the model stores for the
    // row's emotion, which must then be given.
    const bool has_style = style >= 0 && !cells[style].empty();
    const std::string given = emotion >= 0 && !cells[emotion].empty() ? cells[emotion] : default_emotion;
    if (!has_style && given.empty())
      throw std::runtime_error(where + ": field style: expected a BVH file, or an emotion in field emotion, found neither");
    GenerationJob job;
    job.content = base / cells[content];
    if (has_style) job.style = base / cells[style];
    job.emotion = style_emotion(job.style.string(), given, where, styles);
    job.alpha = default_alpha;
    if (alpha >= 0 && !cells[alpha].empty()) {
      try {
        job.alpha = std::stof(cells[alpha]);
      } catch (const std::exception&) {
        throw std::runtime_error(where + ": field alpha: expected a number in [0, 1], got '" + cells[alpha] + "'");
      }
      if (!(job.alpha >= 0 && job.alpha <= 1))
        throw std::runtime_error(where + ": field alpha: expected a number in [0, 1], got '" + cells[alpha] + "'");
    }
    std::string name = out >= 0 && !cells[out].empty()
                           ? cells[out]
                           : job.content.stem().string() + "__" + (has_style ? job.style.stem().string() : styles[job.emotion]) +
                                 "_" + std::to_string(number) + ".bvh";
    job.out = out_dir / name;
    jobs.push_back(job);
  }
  if (jobs.empty()) throw std::runtime_error(path.string() + ": the batch plan lists no pairs");
  return jobs;
}

}  // namespace emovae::run
