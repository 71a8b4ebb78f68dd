#include "host/motion/dataset.h"

#include <algorithm>
#include <atomic>
#include <cstdlib>
#include <fstream>
#include <map>
#include <mutex>
#include <nlohmann/json.hpp>
#include <sstream>
#include <thread>

namespace emovae::motion {
namespace fs = std::filesystem;

namespace {

// Labels are PREFIX_NAME (dataset-1_walk, dataset-2_walk-turn-left): the prefix is the first
// label's text up to its underscore, and every label of the data set must share it.
std::vector<std::string> read_labels(const fs::path& path, std::string& prefix) {
  std::ifstream in(path);
  if (!in) throw DatasetError(path.string() + ": cannot open the label list");
  std::vector<std::string> labels;
  std::string line;
  size_t number = 0;
  while (std::getline(in, line)) {
    ++number;
    while (!line.empty() && std::isspace(static_cast<unsigned char>(line.back()))) line.pop_back();
    if (line.empty()) continue;
    const size_t underscore = line.find('_');
    if (underscore == 0 || underscore == std::string::npos || underscore + 1 == line.size() ||
        line.find('_', underscore + 1) != std::string::npos)
      throw DatasetError(path.string() + ":" + std::to_string(number) +
                         ": expected a label PREFIX_NAME (one underscore, e.g. dataset-1_walk), found '" + line + "'");
    const std::string own = line.substr(0, underscore + 1);
    if (prefix.empty()) prefix = own;
    if (own != prefix)
      throw DatasetError(path.string() + ":" + std::to_string(number) + ": expected a label '" + prefix +
                         "NAME' (the data set's prefix), found '" + line + "'");
    labels.push_back(line.substr(prefix.size()));
  }
  if (labels.empty()) throw DatasetError(path.string() + ": the label list is empty");
  return labels;
}

}  // namespace

// "dataset-1_walk-back_not-confident_001.bvh" -> prefix, content, style, id. Labels hold
// hyphens, never underscores, so the name splits into exactly four parts at its underscores.
std::optional<MotionEntry> parse_motion_name(const fs::path& path) {
  std::vector<std::string> parts;
  std::stringstream ss(path.stem().string());
  std::string part;
  while (std::getline(ss, part, '_')) parts.push_back(part);
  if (parts.size() != 4 || std::any_of(parts.begin(), parts.end(), [](const std::string& p) { return p.empty(); }))
    return std::nullopt;
  return MotionEntry{path, parts[1], parts[2], parts[3], parts[0] + "_"};
}

namespace {

int json_index(const nlohmann::json& json, const char* field, size_t limit, const fs::path& path,
               const char* list) {
  if (!json.contains(field) || !json[field].is_number_integer())
    throw DatasetError(path.string() + ": field '" + field + "': expected an integer index into cfg/" + list);
  int64_t value = json[field].get<int64_t>();
  if (value < 0 || size_t(value) >= limit)
    throw DatasetError(path.string() + ": field '" + field + "' is " + std::to_string(value) + ", outside cfg/" + list +
                       " (0.." + std::to_string(limit - 1) + ")");
  return static_cast<int>(value);
}

}  // namespace

fs::path data_root(const std::optional<std::string>& flag) {
  if (flag && !flag->empty()) return *flag;
  if (const char* env = std::getenv("EMOVAE_DATA"); env && *env) return env;
  throw DatasetError(
      "no data set given: pass --data DIR or set EMOVAE_DATA to the folder of Bandai-Namco-Research-Motiondataset-1 "
      "(it holds data/ and cfg/; get it from the GitHub repository "
      "BandaiNamcoResearchInc/Bandai-Namco-Research-Motiondataset)");
}

namespace {

// Indexes data/: the good motions into `index`, one line per bad file into `problems`; the .bvh
// files found (good or not) into `bvh_files`.
DatasetIndex index_folder(const fs::path& root, std::vector<std::string>& problems, std::vector<fs::path>& bvh_files) {
  DatasetIndex index;
  index.root = root;
  if (!fs::is_directory(root / "data"))
    throw DatasetError(root.string() + ": expected a data set folder holding data/ and cfg/ (no data/ folder there)");
  index.contents = read_labels(root / "cfg" / "content_label.txt", index.prefix);
  index.styles = read_labels(root / "cfg" / "style_label.txt", index.prefix);

  std::vector<fs::path> json_files;
  for (const auto& item : fs::directory_iterator(root / "data")) {
    if (item.path().extension() == ".bvh") bvh_files.push_back(item.path());
    if (item.path().extension() == ".json") json_files.push_back(item.path());
  }
  std::sort(bvh_files.begin(), bvh_files.end());
  std::sort(json_files.begin(), json_files.end());
  if (bvh_files.empty()) throw DatasetError((root / "data").string() + ": no .bvh files in this folder");

  for (const fs::path& path : bvh_files) {
    auto entry = parse_motion_name(path);
    if (!entry || entry->prefix != index.prefix) {
      problems.push_back(path.string() + ": the name does not follow " + index.prefix + "{content}_{style}_{id}.bvh");
      continue;
    }
    auto content = std::find(index.contents.begin(), index.contents.end(), entry->content);
    auto style = std::find(index.styles.begin(), index.styles.end(), entry->style);
    if (content == index.contents.end()) {
      problems.push_back(path.string() + ": content '" + entry->content + "' is not in cfg/content_label.txt");
      continue;
    }
    if (style == index.styles.end()) {
      problems.push_back(path.string() + ": style '" + entry->style + "' is not in cfg/style_label.txt");
      continue;
    }
    fs::path json_path = fs::path(path).replace_extension(".json");
    try {
      std::ifstream in(json_path);
      if (!in) throw DatasetError(json_path.string() + ": missing (every .bvh needs its .json)");
      nlohmann::json json;
      try {
        json = nlohmann::json::parse(in);
      } catch (const nlohmann::json::exception& e) {
        throw DatasetError(json_path.string() + ": not valid JSON: " + e.what());
      }
      int c = json_index(json, "content", index.contents.size(), json_path, "content_label.txt");
      int s = json_index(json, "style", index.styles.size(), json_path, "style_label.txt");
      if (index.contents[c] != entry->content || index.styles[s] != entry->style)
        throw DatasetError(json_path.string() + ": says content '" + index.contents[c] + "', style '" + index.styles[s] +
                           "' but the file name says content '" + entry->content + "', style '" + entry->style + "'");
      index.motions.push_back(*entry);
    } catch (const DatasetError& e) {
      problems.push_back(e.what());
    }
  }
  for (const fs::path& json : json_files)
    if (!fs::exists(fs::path(json).replace_extension(".bvh")))
      index.notes.push_back(json.filename().string() + " has no .bvh beside it: skipped");
  return index;
}

}  // namespace

DatasetIndex scan_dataset(const fs::path& root) {
  std::vector<std::string> problems;
  std::vector<fs::path> bvh_files;
  DatasetIndex index = index_folder(root, problems, bvh_files);
  if (!problems.empty()) {
    std::string message = std::to_string(problems.size()) + " bad file(s) in " + root.string() + ":";
    for (const auto& p : problems) message += "\n  " + p;
    throw DatasetError(message);
  }
  return index;
}

data::StyleNames choose_styles(const DatasetIndex& index, const std::vector<std::string>& styles,
                               const std::string& neutral) {
  std::string known;
  for (const auto& s : index.styles) known += (known.empty() ? "" : ", ") + s;
  auto check = [&](const std::string& name, const char* what) {
    if (std::find(index.styles.begin(), index.styles.end(), name) == index.styles.end())
      throw DatasetError(std::string(what) + " '" + name + "' is not a style of the data set at " + index.root.string() +
                         " (cfg/style_label.txt: " + known + ")");
  };
  check(neutral, "the neutral style");
  data::StyleNames names{neutral};
  if (styles.empty()) {
    const auto paper = data::styled(data::paper_styles());
    const bool has_paper = neutral == data::paper_styles()[0] && std::all_of(paper.begin(), paper.end(), [&](const std::string& e) {
      return std::find(index.styles.begin(), index.styles.end(), e) != index.styles.end();
    });
    if (has_paper) return data::paper_styles();
    for (const auto& s : index.styles)
      if (s != neutral) names.push_back(s);
    return names;
  }
  for (const auto& s : styles) {
    check(s, "style");
    if (s == neutral) throw DatasetError("style '" + s + "' is the neutral style: the styles are the others");
    if (std::count(names.begin(), names.end(), s)) throw DatasetError("style '" + s + "' is named twice");
    names.push_back(s);
  }
  return names;
}

std::vector<MotionEntry> DatasetIndex::select(const std::vector<std::string>& style_names,
                                              const std::vector<std::string>& content_names) const {
  auto allowed = [](const std::vector<std::string>& names, const std::string& name) {
    return names.empty() || std::find(names.begin(), names.end(), name) != names.end();
  };
  std::vector<MotionEntry> out;
  for (const MotionEntry& m : motions)
    if (allowed(style_names, m.style) && allowed(content_names, m.content)) out.push_back(m);
  return out;
}

namespace {

// Parses every file, in parallel; the error of each file that fails, else an empty string.
std::vector<std::string> parse_all(const std::vector<fs::path>& files, std::vector<Motion>& motions, unsigned threads) {
  if (threads == 0) threads = std::max(1u, std::thread::hardware_concurrency());
  motions.assign(files.size(), {});
  std::vector<std::string> errors(files.size());
  std::atomic<size_t> next{0};
  auto work = [&] {
    for (size_t i = next++; i < files.size(); i = next++) {
      try {
        motions[i] = read_bvh(files[i]);
      } catch (const std::exception& e) {
        errors[i] = e.what();
      }
    }
  };
  std::vector<std::thread> pool;
  for (unsigned t = 1; t < threads; ++t) pool.emplace_back(work);
  work();
  for (auto& t : pool) t.join();
  return errors;
}

}  // namespace

DatasetCheck check_dataset(const fs::path& root) {
  DatasetCheck check;
  std::vector<fs::path> bvh_files;
  check.index = index_folder(root, check.problems, bvh_files);
  std::vector<Motion> parsed;
  const auto errors = parse_all(bvh_files, parsed, 0);
  std::map<fs::path, size_t> at;
  for (size_t i = 0; i < bvh_files.size(); ++i) {
    if (!errors[i].empty()) check.problems.push_back(errors[i]);
    at[bvh_files[i]] = i;
  }
  std::vector<MotionEntry> good;
  for (const MotionEntry& entry : check.index.motions)
    if (errors[at.at(entry.bvh)].empty()) {
      good.push_back(entry);
      check.motions.push_back(std::move(parsed[at.at(entry.bvh)]));
    }
  check.index.motions = std::move(good);
  std::sort(check.problems.begin(), check.problems.end());
  return check;
}

std::vector<Motion> load_motions(const std::vector<MotionEntry>& entries, unsigned threads) {
  std::vector<fs::path> files;
  for (const auto& e : entries) files.push_back(e.bvh);
  std::vector<Motion> motions;
  const auto errors = parse_all(files, motions, threads);
  std::string message;
  size_t bad = 0;
  for (const auto& e : errors)
    if (!e.empty()) {
      message += "\n  " + e;
      ++bad;
    }
  if (bad) throw DatasetError(std::to_string(bad) + " motion file(s) could not be read:" + message);
  return motions;
}

}  // namespace emovae::motion
