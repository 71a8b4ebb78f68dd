#include "host/eval/protocol.h"

#include <algorithm>

#include "host/eval/evaluation.h"

namespace emovae::eval {

std::vector<Fold> held_out_folds(const motion::DatasetIndex& index, uint32_t count) {
  auto contents = contents_with_emotional_takes(index);
  std::sort(contents.begin(), contents.end());
  count = std::max<uint32_t>(1, std::min<uint32_t>(count, uint32_t(contents.size())));
  std::vector<Fold> folds(count);
  for (uint32_t k = 0; k < count; ++k) folds[k].number = k;
  for (size_t i = 0; i < contents.size(); ++i) folds[i % count].contents.push_back(contents[i]);
  return folds;
}

bool withheld(const RealClips& real, size_t clip, const Fold& fold) {
  const auto& e = real.entry(clip);
  const auto& emotions = motion::paper_emotions();
  return std::count(fold.contents.begin(), fold.contents.end(), e.content) &&
         std::count(emotions.begin(), emotions.end(), e.style);
}

std::vector<run::GenerationJob> held_out_jobs(const motion::DatasetIndex& index, const Fold& fold, float alpha) {
  std::vector<run::GenerationJob> jobs;
  for (const auto& content : fold.contents) {
    const auto normal = index.select({"normal"}, {content});
    if (normal.empty()) continue;
    for (const auto& style : index.select(motion::paper_emotions()))
      if (!std::count(fold.contents.begin(), fold.contents.end(), style.content))
        jobs.push_back({normal.front().bvh, style.bvh, model::emotion_index(style.style), alpha, {}});
  }
  return jobs;
}

}  // namespace emovae::eval
