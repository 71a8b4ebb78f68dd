#include "host/run/workloads.h"

#include <stdexcept>

#include "host/data/labels.h"
#include "host/model/config.h"

namespace emovae::run {

const std::vector<std::string>& table_contents() { return data::paper_table3().contents; }

std::vector<TableJob> table_workload(const motion::DatasetIndex& index, const std::filesystem::path& out_dir, float alpha) {
  std::vector<TableJob> jobs;
  for (const auto& content : table_contents()) {
    auto normals = index.select({"normal"}, {content});
    if (normals.empty()) throw std::runtime_error(index.root.string() + ": no normal motion of content '" + content + "'");
    const motion::MotionEntry& c = normals.front();  // the first take (id 001)
    for (const auto& style : index.select(motion::paper_emotions())) {
      TableJob t{c, style, {c.bvh, style.bvh, model::emotion_index(style.style), alpha, {}}};
      if (!out_dir.empty()) t.job.out = out_dir / (c.name() + "__" + style.name() + ".bvh");
      jobs.push_back(std::move(t));
    }
  }
  return jobs;
}

}  // namespace emovae::run
