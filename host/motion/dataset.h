#pragma once
// A Bandai-Namco-Research-Motiondataset folder (1 or 2, or any of their layout):
// data/{prefix}{content}_{style}_{id}.bvh with a JSON side file {"content": i, "style": j}
// indexing cfg/content_label.txt and cfg/style_label.txt, whose labels are {prefix}NAME
// ("dataset-1_" for the first data set). The label in the file name and the JSON must agree.
#include <filesystem>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

#include "host/data/styles.h"
#include "host/motion/bvh.h"

namespace emovae::motion {

class DatasetError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

struct MotionEntry {
  std::filesystem::path bvh;
  std::string content;  // e.g. "walk-back"
  std::string style;    // e.g. "not-confident"
  std::string id;       // e.g. "001"
  std::string prefix;   // e.g. "dataset-1_"
  std::string name() const { return content + "_" + style + "_" + id; }
};

struct DatasetIndex {
  std::filesystem::path root;
  std::string prefix;                 // of every label and file name, e.g. "dataset-1_"
  std::vector<std::string> contents;  // cfg/content_label.txt, without the prefix
  std::vector<std::string> styles;    // cfg/style_label.txt, likewise
  std::vector<MotionEntry> motions;   // sorted by file name
  std::vector<std::string> notes;     // things skipped on purpose (a JSON without its BVH)

  std::vector<MotionEntry> select(const std::vector<std::string>& styles,
                                  const std::vector<std::string>& contents = {}) const;
};

// prefix, content, style and id from a data set file name, when it follows the scheme.
std::optional<MotionEntry> parse_motion_name(const std::filesystem::path& path);

// --data DIR if given, else EMOVAE_DATA; throws a DatasetError saying where to get the data.
std::filesystem::path data_root(const std::optional<std::string>& flag);

// Reads cfg/ and the names and JSON of data/; every bad file is named in one error.
DatasetIndex scan_dataset(const std::filesystem::path& root);

// Parses the BVH files, in parallel; every bad file is named in one error.
std::vector<Motion> load_motions(const std::vector<MotionEntry>& entries, unsigned threads = 0);

// Everything wrong with a data set folder, in one pass: names, JSON side files and BVH files
// (every .bvh of data/ is parsed, whatever its name or JSON). `index` and `motions` keep the
// motions that are good in all three. Only a folder that cannot be read at all (no data/, no
// label lists) throws.
struct DatasetCheck {
  DatasetIndex index;
  std::vector<Motion> motions;        // one per index.motions entry
  std::vector<std::string> problems;  // one per bad file, naming it (and the line or field)
};
DatasetCheck check_dataset(const std::filesystem::path& root);

// The labels a style model trained on this data set is conditioned on: `neutral` first (its
// motions are the content set), then `styles` (their motions are the style set). By default the
// paper's four emotions where the data set has them all (Bandai-Namco-1: the paper's split),
// else every other style of the data set. Throws a DatasetError naming a style the data set
// lacks, a repeated one, or the neutral one among the styles.
data::StyleNames choose_styles(const DatasetIndex& index, const std::vector<std::string>& styles = {},
                               const std::string& neutral = "normal");

}  // namespace emovae::motion
