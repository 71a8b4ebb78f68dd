#pragma once
// The table workload, a data set's standard generation workload: each table content's first
// neutral take with every take in the model's styles. On Bandai-Namco-1 with the paper's
// emotions it is the paper's Table 3 (its 14 content labels); on any other data set or choice
// of styles, every content with a neutral take.
#include <filesystem>
#include <string>
#include <vector>

#include "host/motion/dataset.h"
#include "host/run/generation.h"

namespace emovae::run {

// The paper's Table 3 rows (bow, bye, ..., walk-right) where the data set holds them all and the
// styles are the paper's; else every content of the data set with a take in styles[0].
std::vector<std::string> table_contents(const motion::DatasetIndex& index, const data::StyleNames& styles);

struct TableJob {
  motion::MotionEntry content, style;
  GenerationJob job;
};

// One job per (content label, style motion); outputs named CONTENT__STYLE.bvh in out_dir (none
// when out_dir is empty).
std::vector<TableJob> table_workload(const motion::DatasetIndex& index, const data::StyleNames& styles,
                                     const std::filesystem::path& out_dir, float alpha);

}  // namespace emovae::run
