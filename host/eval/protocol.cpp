#include "host/eval/protocol.h"

#include <algorithm>

#include "host/eval/evaluation.h"

namespace emovae::eval {

std::vector<Fold> held_out_folds(const motion::DatasetIndex& index, const data::StyleNames& styles, uint32_t count) {
  auto contents = contents_with_styled_takes(index, styles);
  std::sort(contents.begin(), contents.end());
  count = std::max<uint32_t>(1, std::min<uint32_t>(count, uint32_t(contents.size())));
  std::vector<Fold> folds(count);
  for (uint32_t k = 0; k < count; ++k) folds[k].number = k;
  for (size_t i = 0; i < contents.size(); ++i) folds[i % count].contents.push_back(contents[i]);
  return folds;
}

bool withheld(const RealClips& real, size_t clip, const Fold& fold) {
  return real.emotion(clip) > 0 && std::count(fold.contents.begin(), fold.contents.end(), real.entry(clip).content);
}

std::vector<run::GenerationJob> held_out_jobs(const motion::DatasetIndex& index, const data::StyleNames& styles,
                                              const Fold& fold, float alpha) {
  std::vector<run::GenerationJob> jobs;
  for (const auto& content : fold.contents) {
    const auto neutral = index.select({styles.at(0)}, {content});
    if (neutral.empty()) continue;
    for (const auto& style : index.select(data::styled(styles)))
      if (!std::count(fold.contents.begin(), fold.contents.end(), style.content))
        jobs.push_back({neutral.front().bvh, style.bvh, data::style_index(styles, style.style), alpha, {}});
  }
  return jobs;
}

}  // namespace emovae::eval
