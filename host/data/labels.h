#pragma once
// The label tables of data/, read from the copies embedded in the program at build time: one
// place for what the code knows of the data set's labels and of the paper's results.
// - data/emotions.txt: the emotion labels of the one-hot conditioning, in index order;
// - data/table3.csv: the paper's Table 3, whose rows are the evaluation workload's contents.
#include <array>
#include <string>
#include <vector>

namespace emovae::data {

// data/emotions.txt is read here too, as data::paper_styles() (styles.h).

struct PaperTable {
  std::vector<std::string> contents;           // rows, without the average
  std::vector<std::array<double, 4>> fid;       // [content][angry, happy, sad, tired]
  std::array<double, 4> average{};
  const std::array<double, 4>* row(const std::string& content) const;  // nullptr when not a row
};
const PaperTable& paper_table3();

}  // namespace emovae::data
