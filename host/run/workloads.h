#pragma once
// The paper's evaluation workload (Table 3): the 14 content labels' `normal` motions, each
// with every style motion of the four emotions.
#include <filesystem>
#include <string>
#include <vector>

#include "host/motion/dataset.h"
#include "host/run/generation.h"

namespace emovae::run {

const std::vector<std::string>& table_contents();  // bow, bye, ..., walk-right

struct TableJob {
  motion::MotionEntry content, style;
  GenerationJob job;
};

// One job per (content label, style motion); outputs named CONTENT__STYLE.bvh in out_dir (none
// when out_dir is empty).
std::vector<TableJob> table_workload(const motion::DatasetIndex& index, const std::filesystem::path& out_dir,
                                     float alpha);

}  // namespace emovae::run
