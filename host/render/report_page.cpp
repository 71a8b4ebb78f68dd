#include "host/render/report_page.h"

#include <fstream>
#include <map>
#include <sstream>
#include <stdexcept>

#include "host/io/atomic_file.h"
#include "host/render/web_page.h"

namespace emovae::render {
namespace {

std::string base64(const std::string& bytes) {
  static const char* digits = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
  std::string out;
  out.reserve((bytes.size() + 2) / 3 * 4);
  for (size_t i = 0; i < bytes.size(); i += 3) {
    uint32_t v = uint32_t(uint8_t(bytes[i])) << 16;
    if (i + 1 < bytes.size()) v |= uint32_t(uint8_t(bytes[i + 1])) << 8;
    if (i + 2 < bytes.size()) v |= uint8_t(bytes[i + 2]);
    out += digits[(v >> 18) & 63];
    out += digits[(v >> 12) & 63];
    out += i + 1 < bytes.size() ? digits[(v >> 6) & 63] : '=';
    out += i + 2 < bytes.size() ? digits[v & 63] : '=';
  }
  return out;
}

// The cells of a Markdown table row "| a | b |".
std::vector<std::string> cells(const std::string& row) {
  std::vector<std::string> out;
  std::string cell;
  for (size_t i = 1; i < row.size(); ++i) {
    if (row[i] == '|') {
      const size_t a = cell.find_first_not_of(' '), b = cell.find_last_not_of(' ');
      out.push_back(a == std::string::npos ? "" : cell.substr(a, b - a + 1));
      cell.clear();
    } else {
      cell += row[i];
    }
  }
  return out;
}

// **bold** spans of escaped text.
std::string inline_html(const std::string& text) {
  std::string escaped = html_escaped(text), out;
  bool open = false;
  for (size_t i = 0; i < escaped.size(); ++i) {
    if (escaped.compare(i, 2, "**") == 0) {
      out += open ? "</b>" : "<b>";
      open = !open;
      ++i;
    } else {
      out += escaped[i];
    }
  }
  return open ? out + "</b>" : out;
}

}  // namespace

std::string markdown_html(const std::string& markdown) {
  std::istringstream in(markdown);
  std::string line, html, paragraph;
  std::vector<std::string> table;
  auto flush_paragraph = [&] {
    if (!paragraph.empty()) html += "<p>" + inline_html(paragraph) + "</p>\n";
    paragraph.clear();
  };
  auto flush = [&] {
    flush_paragraph();
    if (table.empty()) return;
    html += "<table>\n";
    for (size_t r = 0; r < table.size(); ++r) {
      if (r == 1 && table[r].find_first_not_of("|-: ") == std::string::npos) continue;  // the separator row
      const char* tag = r == 0 ? "th" : "td";
      html += "<tr>";
      for (const auto& c : cells(table[r])) html += std::string("<") + tag + ">" + inline_html(c) + "</" + tag + ">";
      html += "</tr>\n";
    }
    html += "</table>\n";
    table.clear();
  };
  while (std::getline(in, line)) {
    if (line.starts_with("|")) {
      flush_paragraph();
      table.push_back(line);
      continue;
    }
    flush();
    size_t level = 0;
    while (level < line.size() && line[level] == '#') ++level;
    if (level > 0 && level <= 4 && level < line.size() && line[level] == ' ') {
      const std::string tag = "h" + std::to_string(std::min<size_t>(level + 1, 4));  // the page's own title is h1
      html += "<" + tag + ">" + inline_html(line.substr(level + 1)) + "</" + tag + ">\n";
    } else if (!line.empty()) {
      paragraph += (paragraph.empty() ? "" : " ") + line;
    }
  }
  flush();
  return html;
}

void write_report_page(const std::filesystem::path& out, const std::string& title, const std::string& markdown,
                       const std::vector<ReportPicture>& pictures, const std::vector<ReportClip>& clips) {
  std::string figures;
  for (const auto& p : pictures) {
    std::ifstream in(p.file, std::ios::binary);
    if (!in) continue;
    const std::string bytes((std::istreambuf_iterator<char>(in)), {});
    const std::string type = p.file.extension() == ".svg" ? "image/svg+xml" : "image/png";
    figures += "<figure class=\"picture\"><img alt=\"" + html_escaped(p.caption) + "\" src=\"data:" + type + ";base64," +
               base64(bytes) + "\"><figcaption>" + html_escaped(p.caption) + "</figcaption></figure>\n";
  }
  if (!figures.empty()) figures = "<h2>Pictures</h2>\n" + figures;
  nlohmann::json groups = nlohmann::json::array();
  std::map<std::string, size_t> group_at;
  std::map<const motion::Motion*, nlohmann::json> unders;  // a content under several clips: its frames once
  for (const auto& c : clips) {
    if (!group_at.count(c.group)) {
      group_at[c.group] = groups.size();
      groups.push_back({{"name", c.group}, {"clips", nlohmann::json::array()}});
    }
    nlohmann::json clip = player_clip(*c.generated, c.label);
    auto under = unders.find(c.content);
    if (under == unders.end()) under = unders.emplace(c.content, player_clip(*c.content, "")).first;
    clip["under"] = under->second;
    groups[group_at[c.group]]["clips"].push_back(std::move(clip));
  }
  io::write_file_atomically(out, fill_page("report", {{"TITLE", html_escaped(title)},
                                                      {"TABLES", markdown_html(markdown)},
                                                      {"PICTURES", figures},
                                                      {"DATA", script_json(groups)}}));
}

}  // namespace emovae::render
