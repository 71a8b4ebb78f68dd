#include "host/eval/survey.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <map>
#include <random>
#include <set>
#include <sstream>

#include "host/io/atomic_file.h"
#include "host/model/config.h"
#include "host/render/web_page.h"

namespace emovae::eval {
namespace fs = std::filesystem;

namespace {

// A CSV line's fields (quotes as the page writes them: "a ""b"" c").
std::vector<std::string> csv_fields(const std::string& line) {
  std::vector<std::string> out(1);
  bool quoted = false;
  for (size_t i = 0; i < line.size(); ++i) {
    const char c = line[i];
    if (quoted) {
      if (c == '"' && i + 1 < line.size() && line[i + 1] == '"') out.back() += line[++i];
      else if (c == '"') quoted = false;
      else out.back() += c;
    } else if (c == '"') quoted = true;
    else if (c == ',') out.emplace_back();
    else if (c != '\r') out.back() += c;
  }
  return out;
}

struct CsvTable {
  std::vector<std::string> header;
  std::vector<std::pair<size_t, std::vector<std::string>>> rows;  // (line number, fields)
  int column(const std::string& name) const {
    auto it = std::find(header.begin(), header.end(), name);
    return it == header.end() ? -1 : int(it - header.begin());
  }
};

CsvTable read_csv(const fs::path& path, const std::vector<std::string>& needed) {
  std::ifstream in(path);
  if (!in) throw std::runtime_error(path.string() + ": cannot open");
  CsvTable t;
  std::string line;
  if (!std::getline(in, line)) throw std::runtime_error(path.string() + ":1: expected a header line");
  t.header = csv_fields(line);
  for (const auto& n : needed)
    if (t.column(n) < 0) throw std::runtime_error(path.string() + ":1: the header has no column '" + n + "'");
  for (size_t number = 2; std::getline(in, line); ++number) {
    if (line.empty() || line == "\r") continue;
    auto fields = csv_fields(line);
    if (fields.size() != t.header.size())
      throw std::runtime_error(path.string() + ":" + std::to_string(number) + ": expected " +
                               std::to_string(t.header.size()) + " fields, found " + std::to_string(fields.size()));
    t.rows.emplace_back(number, std::move(fields));
  }
  return t;
}

std::string content_of(const fs::path& file) {
  if (auto entry = motion::parse_motion_name(file)) return entry->content;
  return file.stem().string();
}

}  // namespace

std::vector<SurveyClip> build_survey(const SurveyOptions& o, const RealClips* real) {
  const CsvTable index = read_csv(o.from / "index.csv", {"content", "emotion", "file"});
  std::vector<SurveyClip> generated;
  for (const auto& [number, f] : index.rows) {
    SurveyClip c;
    c.kind = "generated";
    c.content = content_of(f[index.column("content")]);
    try {
      c.target = data::style_index(o.styles, f[index.column("emotion")]);
    } catch (const std::invalid_argument& e) {
      throw std::runtime_error((o.from / "index.csv").string() + ":" + std::to_string(number) + ": field emotion: " + e.what());
    }
    c.source = o.from / f[index.column("file")];
    if (!fs::is_regular_file(c.source))
      throw std::runtime_error((o.from / "index.csv").string() + ":" + std::to_string(number) + ": field file: " +
                               c.source.string() + " does not exist");
    generated.push_back(c);
  }
  std::mt19937_64 rng(o.seed);
  std::shuffle(generated.begin(), generated.end(), rng);
  generated.resize(std::min<size_t>(generated.size(), o.clips));
  std::vector<SurveyClip> trials = generated;
  if (o.controls > 0) {
    if (!real) throw std::runtime_error("real takes as controls need the data set (--data or EMOVAE_DATA), or --controls 0");
    std::vector<SurveyClip> takes;
    for (size_t i = 0; i < real->size(); ++i)
      if (real->emotion(i) > 0)
        takes.push_back({"", "real", real->entry(i).content, uint32_t(real->emotion(i)), {}, real->entry(i).bvh});
    std::shuffle(takes.begin(), takes.end(), rng);
    takes.resize(std::min<size_t>(takes.size(), o.controls));
    trials.insert(trials.end(), takes.begin(), takes.end());
  }
  if (trials.empty()) throw std::runtime_error((o.from / "index.csv").string() + ": no clips to show");
  std::shuffle(trials.begin(), trials.end(), rng);

  fs::create_directories(o.out / "clips");
  std::ostringstream manifest;
  manifest << "id,kind,content,target,file,source\n";
  nlohmann::json data{{"participant", "p" + std::to_string(rng() % 100000)}, {"emotions", o.styles}};
  nlohmann::json shown = nlohmann::json::array();
  for (size_t k = 0; k < trials.size(); ++k) {
    SurveyClip& c = trials[k];
    char id[32];
    std::snprintf(id, sizeof id, "c%03zu", k + 1);
    c.id = id;
    c.file = fs::path("clips") / (c.id + ".bvh");
    const motion::Motion m = motion::read_bvh(c.source);
    motion::write_bvh(m, o.out / c.file);
    manifest << c.id << "," << c.kind << "," << c.content << "," << o.styles[c.target] << "," << c.file.string()
             << "," << c.source.string() << "\n";
    shown.push_back({{"id", c.id}, {"content", c.content}, {"clip", render::player_clip(m, "")}});
  }
  data["trials"] = shown;
  const std::string json = render::script_json(data);
  io::write_file_atomically(o.out / "manifest.csv", manifest.str());
  std::string labels;
  for (const auto& s : o.styles) labels += s + "\n";
  io::write_file_atomically(o.out / "styles.txt", labels);
  io::write_file_atomically(o.out / "index.html",
                            render::fill_page("survey", {{"TITLE", o.title}, {"DATA", json},
                                                         {"COUNT", std::to_string(trials.size())}}));
  return trials;
}

data::StyleNames read_survey_styles(const fs::path& survey) {
  const fs::path path = survey / "styles.txt";
  if (!fs::exists(path)) return data::paper_styles();
  std::ifstream in(path);
  data::StyleNames styles;
  for (std::string line; std::getline(in, line);)
    if (!line.empty()) styles.push_back(line);
  if (styles.size() < 2) throw std::runtime_error(path.string() + ": expected the neutral style and at least one other, a line each");
  return styles;
}

std::vector<SurveyClip> read_manifest(const fs::path& survey, const data::StyleNames& styles) {
  const fs::path path = survey / "manifest.csv";
  const CsvTable t = read_csv(path, {"id", "kind", "content", "target", "file"});
  std::vector<SurveyClip> clips;
  for (const auto& [number, f] : t.rows) {
    SurveyClip c{f[t.column("id")], f[t.column("kind")], f[t.column("content")], 0, survey / f[t.column("file")], {}};
    try {
      c.target = data::style_index(styles, f[t.column("target")]);
    } catch (const std::invalid_argument& e) {
      throw std::runtime_error(path.string() + ":" + std::to_string(number) + ": field target: " + e.what());
    }
    clips.push_back(c);
  }
  return clips;
}

std::vector<SurveyAnswer> read_answers(const std::vector<fs::path>& files, const data::StyleNames& styles) {
  std::vector<SurveyAnswer> answers;
  for (const fs::path& file : files) {
    const CsvTable t = read_csv(file, {"participant", "clip", "answer_emotion", "still_content"});
    for (const auto& [number, f] : t.rows) {
      const std::string where = file.string() + ":" + std::to_string(number);
      SurveyAnswer a{f[t.column("participant")], f[t.column("clip")], f[t.column("answer_emotion")],
                     f[t.column("still_content")], where};
      if (a.participant.empty()) throw std::runtime_error(where + ": field participant: expected a name, found nothing");
      if (a.clip.empty()) throw std::runtime_error(where + ": field clip: expected a clip id (c001...), found nothing");
      // The page's own bookkeeping, checked where present: a positive trial number, seconds >= 0.
      auto check_number = [&](const char* field, double least, bool whole, const char* expected) {
        const int c = t.column(field);
        if (c < 0) return;
        const std::string& text = f[c];
        char* end = nullptr;
        const double value = std::strtod(text.c_str(), &end);
        if (text.empty() || *end != '\0' || !std::isfinite(value) || value < least || (whole && value != std::floor(value)))
          throw std::runtime_error(where + ": field " + field + ": expected " + expected + ", got '" + text + "'");
      };
      check_number("trial", 1, true, "a trial number (1, 2, ...)");
      check_number("seconds", 0, false, "seconds (a number >= 0)");
      try {
        data::style_index(styles, a.emotion);
      } catch (const std::invalid_argument& e) {
        throw std::runtime_error(where + ": field answer_emotion: " + e.what());
      }
      if (a.still != "yes" && a.still != "no")
        throw std::runtime_error(where + ": field still_content: expected yes or no, got '" + a.still + "'");
      answers.push_back(a);
    }
  }
  return answers;
}

Interval wilson(size_t k, size_t n) {
  Interval i{k, n, 0, 0, 1};
  if (n == 0) return i;
  const double z = 1.959964, p = double(k) / double(n), nn = double(n);
  const double centre = (p + z * z / (2 * nn)) / (1 + z * z / nn);
  const double half = z * std::sqrt(p * (1 - p) / nn + z * z / (4 * nn * nn)) / (1 + z * z / nn);
  i.share = p;
  i.low = std::max(0.0, centre - half);
  i.high = std::min(1.0, centre + half);
  return i;
}

std::string tabulate_survey(const std::vector<SurveyClip>& clips, const std::vector<SurveyAnswer>& answers,
                            const data::StyleNames& styles, const Recognizers* recognizers,
                            const std::vector<std::string>& contents) {
  std::map<std::string, const SurveyClip*> by_id;
  for (const auto& c : clips) by_id[c.id] = &c;
  struct Cell {
    size_t trials = 0, emotion = 0, still = 0;
    std::array<size_t, kRecognizers> machine_emotion{}, machine_content{};
    size_t clips = 0;
  };
  std::map<std::pair<std::string, uint32_t>, Cell> cells;  // (kind, target)
  std::set<std::string> participants;
  for (const SurveyAnswer& a : answers) {
    auto it = by_id.find(a.clip);
    if (it == by_id.end())
      throw std::runtime_error(a.where + ": field clip: '" + a.clip + "' is not a clip of this survey (manifest.csv)");
    Cell& cell = cells[{it->second->kind, it->second->target}];
    ++cell.trials;
    cell.emotion += a.emotion == styles.at(it->second->target);
    cell.still += a.still == "yes";
    participants.insert(a.participant);
  }
  if (recognizers)
    for (const SurveyClip& c : clips) {
      Cell& cell = cells[{c.kind, c.target}];
      const Verdict v = recognizers->judge(describe(motion::read_bvh(c.file)));
      const int content = int(std::find(contents.begin(), contents.end(), c.content) - contents.begin());
      for (int r = 0; r < kRecognizers; ++r) {
        cell.machine_emotion[r] += v.emotion[r] == int(c.target);
        cell.machine_content[r] += v.content[r] == content;
      }
      ++cell.clips;
    }
  auto show = [](const Interval& i) {
    char b[64];
    std::snprintf(b, sizeof b, "%zu/%zu = %.0f%% (%.0f-%.0f%%)", i.k, i.n, 100 * i.share, 100 * i.low, 100 * i.high);
    return std::string(b);
  };
  std::ostringstream md;
  md << answers.size() << " answers from " << participants.size() << " participant(s). Shares with their 95% Wilson "
     << "intervals.\n\n| clips | target | people: target emotion | people: still the content |";
  if (recognizers)
    for (int r = 0; r < kRecognizers; ++r) md << " " << recognizer_name(r) << ": emotion | " << recognizer_name(r) << ": content |";
  md << "\n|---|---|---|---|" << (recognizers ? "---|---|---|---|" : "") << "\n";
  for (const auto& [key, cell] : cells) {
    md << "| " << key.first << " | " << styles.at(key.second) << " | " << show(wilson(cell.emotion, cell.trials))
       << " | " << show(wilson(cell.still, cell.trials)) << " |";
    if (recognizers)
      for (int r = 0; r < kRecognizers; ++r)
        md << " " << show(wilson(cell.machine_emotion[r], cell.clips)) << " | " << show(wilson(cell.machine_content[r], cell.clips)) << " |";
    md << "\n";
  }
  if (recognizers)
    md << "\nThe recognizers judge each clip once (people, every time it was shown); they were trained on every real take, "
          "the controls among them.\n";
  return md.str();
}

}  // namespace emovae::eval
