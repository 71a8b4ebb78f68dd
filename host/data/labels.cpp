#include "host/data/labels.h"

#include "host/data/styles.h"

#include <sstream>
#include <stdexcept>

namespace emovae::embedded {
std::string_view data_tables(std::string_view file_name);  // cmake/EmbedText.cmake
}

namespace emovae::data {
namespace {

// The lines of a table that are neither empty nor comments (#), trimmed.
std::vector<std::string> table_lines(std::string_view name) {
  std::istringstream in{std::string(embedded::data_tables(name))};
  std::vector<std::string> lines;
  for (std::string line; std::getline(in, line);) {
    while (!line.empty() && std::isspace(static_cast<unsigned char>(line.back()))) line.pop_back();
    if (!line.empty() && line[0] != '#') lines.push_back(line);
  }
  return lines;
}

}  // namespace

const StyleNames& paper_styles() {
  static const std::vector<std::string> names = table_lines("emotions.txt");
  return names;
}

const std::array<double, 4>* PaperTable::row(const std::string& content) const {
  for (size_t i = 0; i < contents.size(); ++i)
    if (contents[i] == content) return &fid[i];
  return nullptr;
}

const PaperTable& paper_table3() {
  static const PaperTable table = [] {
    PaperTable t;
    const auto lines = table_lines("table3.csv");
    for (size_t i = 1; i < lines.size(); ++i) {  // after the header
      std::istringstream cells(lines[i]);
      std::string name, value;
      std::getline(cells, name, ',');
      std::array<double, 4> row{};
      for (double& v : row) {
        if (!std::getline(cells, value, ',')) throw std::logic_error("data/table3.csv: row '" + name + "' lacks a column");
        v = std::stod(value);
      }
      if (name == "average") t.average = row;
      else {
        t.contents.push_back(name);
        t.fid.push_back(row);
      }
    }
    return t;
  }();
  return table;
}

}  // namespace emovae::data
