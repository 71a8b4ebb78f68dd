#pragma once
// report.html of emovae study and emovae sweep: one self-contained page, readable offline, with
// the results tables (from the report's Markdown), the pictures (embedded as data: URIs) and a
// player of a few generated clips per emotion, each drawn over its content clip.
#include <filesystem>
#include <string>
#include <vector>

#include "host/motion/bvh.h"

namespace emovae::render {

struct ReportPicture {
  std::string caption;
  std::filesystem::path file;  // .png or .svg; one that does not exist is left out
};

struct ReportClip {
  std::string group;  // clips of one group share a player (e.g. the target emotion)
  std::string label;
  const motion::Motion* content;
  const motion::Motion* generated;
};

// The Markdown emovae writes (headings, paragraphs, pipe tables) as HTML.
std::string markdown_html(const std::string& markdown);

// Writes `out` (atomically).
void write_report_page(const std::filesystem::path& out, const std::string& title, const std::string& markdown,
                       const std::vector<ReportPicture>& pictures, const std::vector<ReportClip>& clips);

}  // namespace emovae::render
