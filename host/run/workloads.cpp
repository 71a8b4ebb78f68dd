#include "host/run/workloads.h"

#include <algorithm>
#include <stdexcept>

#include "host/data/labels.h"

namespace emovae::run {

std::vector<std::string> table_contents(const motion::DatasetIndex& index, const data::StyleNames& styles) {
  const auto& paper = data::paper_table3().contents;
  const bool paper_table = data::are_paper_styles(styles) && std::all_of(paper.begin(), paper.end(), [&](const std::string& c) {
    return std::find(index.contents.begin(), index.contents.end(), c) != index.contents.end();
  });
  if (paper_table) return paper;
  std::vector<std::string> contents;
  for (const auto& content : index.contents)
    if (!index.select({styles.at(0)}, {content}).empty()) contents.push_back(content);
  return contents;
}

std::vector<TableJob> table_workload(const motion::DatasetIndex& index, const data::StyleNames& styles,
                                     const std::filesystem::path& out_dir, float alpha) {
  std::vector<TableJob> jobs;
  const auto style_takes = index.select(data::styled(styles));
  for (const auto& content : table_contents(index, styles)) {
    auto neutral = index.select({styles.at(0)}, {content});
    if (neutral.empty())
      throw std::runtime_error(index.root.string() + ": no " + styles[0] + " motion of content '" + content + "'");
    const motion::MotionEntry& c = neutral.front();  // the first take (id 001)
    for (const auto& style : style_takes) {
      TableJob t{c, style, {c.bvh, style.bvh, data::style_index(styles, style.style), alpha, {}}};
      if (!out_dir.empty()) t.job.out = out_dir / (c.name() + "__" + style.name() + ".bvh");
      jobs.push_back(std::move(t));
    }
  }
  return jobs;
}

}  // namespace emovae::run
