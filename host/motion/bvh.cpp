#include "host/motion/bvh.h"

#include <charconv>
#include <cmath>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>

#include "host/io/atomic_file.h"

namespace emovae::motion {

const char* channel_name(Channel c) {
  static const char* names[] = {"Xposition", "Yposition", "Zposition", "Xrotation", "Yrotation", "Zrotation"};
  return names[static_cast<int>(c)];
}

size_t Skeleton::channel_count() const {
  size_t n = 0;
  for (const Joint& j : joints) n += j.channels.size();
  return n;
}

bool Skeleton::same_layout(const Skeleton& other) const {
  if (joints.size() != other.joints.size()) return false;
  for (size_t i = 0; i < joints.size(); ++i)
    if (joints[i].name != other.joints[i].name || joints[i].parent != other.joints[i].parent ||
        joints[i].channels != other.joints[i].channels)
      return false;
  return true;
}

std::string Skeleton::signature() const {
  nlohmann::json joints_json = nlohmann::json::array();
  for (const Joint& j : joints) {
    nlohmann::json channels_json = nlohmann::json::array();
    for (Channel c : j.channels) channels_json.push_back(channel_name(c));
    joints_json.push_back({{"name", j.name}, {"parent", j.parent}, {"channels", channels_json}});
  }
  return joints_json.dump();
}

std::string Skeleton::difference_from(const std::string& expected_text) const {
  nlohmann::json expected = nlohmann::json::parse(expected_text, nullptr, false);
  nlohmann::json actual = nlohmann::json::parse(signature());
  if (!expected.is_array()) return "the model's skeleton description is unreadable";
  if (expected.size() != actual.size())
    return std::to_string(actual.size()) + " joints, the model expects " + std::to_string(expected.size());
  for (size_t i = 0; i < actual.size(); ++i)
    if (actual[i] != expected[i])
      return "joint " + std::to_string(i) + " is " + actual[i].dump() + ", the model expects " + expected[i].dump();
  return "";
}

namespace {

// Splits the text into whitespace-separated words that remember their line.
class Lexer {
 public:
  Lexer(const std::string& text, const std::string& source) : text_(text), source_(source) {}

  bool at_end() {
    skip_space();
    return pos_ >= text_.size();
  }
  size_t line() const { return line_; }

  std::string_view next(const char* expected) {
    skip_space();
    if (pos_ >= text_.size()) fail("expected " + std::string(expected) + ", found the end of the file");
    size_t start = pos_;
    while (pos_ < text_.size() && !std::isspace(static_cast<unsigned char>(text_[pos_]))) ++pos_;
    return std::string_view(text_).substr(start, pos_ - start);
  }

  void expect(std::string_view word) {
    std::string_view got = next(("'" + std::string(word) + "'").c_str());
    if (got != word) fail("expected '" + std::string(word) + "', found '" + quoted(got) + "'");
  }

  double number(const char* what) {
    std::string_view word = next(what);
    return parse_number(word, what, line_);
  }

  double parse_number(std::string_view word, const char* what, size_t line) const {
    double value = 0;
    const char* begin = word.data();
    const char* end = word.data() + word.size();
    if (begin != end && *begin == '+') ++begin;
    auto [ptr, ec] = std::from_chars(begin, end, value);
    if (ec != std::errc() || ptr != end)
      fail_at(line, "expected " + std::string(what) + " (a number), found '" + quoted(word) + "'");
    if (!std::isfinite(value)) fail_at(line, std::string(what) + " must be finite, found '" + quoted(word) + "'");
    return value;
  }

  size_t count(const char* what) {
    std::string_view word = next(what);
    size_t value = 0;
    auto [ptr, ec] = std::from_chars(word.data(), word.data() + word.size(), value);
    if (ec != std::errc() || ptr != word.data() + word.size())
      fail("expected " + std::string(what) + " (a whole number), found '" + quoted(word) + "'");
    return value;
  }

  // The rest of the current line (for frame rows), advancing past it.
  std::string_view rest_of_line() {
    size_t start = pos_;
    while (pos_ < text_.size() && text_[pos_] != '\n') ++pos_;
    std::string_view line = std::string_view(text_).substr(start, pos_ - start);
    if (pos_ < text_.size()) {
      ++pos_;
      ++line_;
    }
    return line;
  }

  // Skips blanks up to and including the next line break (ends a header line).
  void end_line() {
    while (pos_ < text_.size() && text_[pos_] != '\n') {
      if (!std::isspace(static_cast<unsigned char>(text_[pos_])))
        fail("unexpected '" + std::string(1, text_[pos_]) + "' at the end of the line");
      ++pos_;
    }
    if (pos_ < text_.size()) {
      ++pos_;
      ++line_;
    }
  }

  [[noreturn]] void fail(const std::string& what) const { fail_at(line_, what); }
  // What the file said, fit to quote in a message: printable, at most 40 characters.
  static std::string quoted(std::string_view word) {
    std::string out;
    for (char ch : word.substr(0, 40)) out += std::isprint(static_cast<unsigned char>(ch)) ? ch : '?';
    return word.size() > 40 ? out + "..." : out;
  }
  [[noreturn]] void fail_at(size_t line, const std::string& what) const {
    throw BvhError(source_ + ":" + std::to_string(line) + ": " + what);
  }

 private:
  void skip_space() {
    while (pos_ < text_.size() && std::isspace(static_cast<unsigned char>(text_[pos_]))) {
      if (text_[pos_] == '\n') ++line_;
      ++pos_;
    }
  }
  const std::string& text_;
  const std::string& source_;
  size_t pos_ = 0;
  size_t line_ = 1;
};

Channel parse_channel(Lexer& lex) {
  std::string_view word = lex.next("a channel name");
  for (int c = 0; c < 6; ++c)
    if (word == channel_name(static_cast<Channel>(c))) return static_cast<Channel>(c);
  lex.fail("unknown channel '" + Lexer::quoted(word) +
           "': expected Xposition, Yposition, Zposition, Xrotation, Yrotation or Zrotation");
}

glm::dvec3 parse_offset(Lexer& lex) {
  lex.expect("OFFSET");
  glm::dvec3 v;
  v.x = lex.number("an OFFSET x");
  v.y = lex.number("an OFFSET y");
  v.z = lex.number("an OFFSET z");
  return v;
}

// After the joint's name: { OFFSET, CHANNELS, children or End Site, }.
void parse_joint(Lexer& lex, Skeleton& skeleton, int parent, std::string name, size_t depth) {
  if (depth > 256) lex.fail("the hierarchy is nested more than 256 joints deep");
  lex.expect("{");
  Joint joint;
  joint.name = std::move(name);
  joint.parent = parent;
  joint.offset = parse_offset(lex);
  lex.expect("CHANNELS");
  size_t count = lex.count("the channel count");
  if (count > 6) lex.fail("a joint has at most 6 channels, found " + std::to_string(count));
  for (size_t i = 0; i < count; ++i) {
    Channel c = parse_channel(lex);
    for (Channel seen : joint.channels)
      if (seen == c) lex.fail(std::string("channel ") + channel_name(c) + " appears twice in one joint");
    joint.channels.push_back(c);
  }
  const int index = static_cast<int>(skeleton.joints.size());
  skeleton.joints.push_back(joint);
  while (true) {
    std::string_view word = lex.next("JOINT, End Site or '}'");
    if (word == "}") return;
    if (word == "JOINT") {
      std::string child(lex.next("a joint name"));
      parse_joint(lex, skeleton, index, child, depth + 1);
    } else if (word == "End") {
      lex.expect("Site");
      lex.expect("{");
      skeleton.joints[index].has_end_site = true;
      skeleton.joints[index].end_site = parse_offset(lex);
      lex.expect("}");
    } else {
      lex.fail("expected JOINT, End Site or '}', found '" + Lexer::quoted(word) + "'");
    }
  }
}

}  // namespace

Motion parse_bvh(const std::string& text, const std::string& source) {
  Lexer lex(text, source);
  Motion motion;
  lex.expect("HIERARCHY");
  std::string_view word = lex.next("ROOT");
  while (word == "ROOT") {
    std::string name(lex.next("a root name"));
    parse_joint(lex, motion.skeleton, -1, name, 0);
    word = lex.next("MOTION");
  }
  if (motion.skeleton.joints.empty()) lex.fail("expected ROOT, found '" + Lexer::quoted(word) + "'");
  if (word != "MOTION") lex.fail("expected MOTION or another ROOT, found '" + Lexer::quoted(word) + "'");
  size_t column = 0;
  for (Joint& j : motion.skeleton.joints) {
    j.first_channel = column;
    column += j.channels.size();
  }
  lex.expect("Frames:");
  motion.frame_count = lex.count("the frame count");
  lex.expect("Frame");
  lex.expect("Time:");
  motion.frame_time = lex.number("the frame time");
  if (!(motion.frame_time > 0)) lex.fail("the frame time must be positive");
  lex.end_line();
  const size_t channels = motion.skeleton.channel_count();
  if (motion.frame_count > text.size() / 2 + 1)
    lex.fail("Frames: " + std::to_string(motion.frame_count) + " is more than the file can hold");
  motion.values.reserve(motion.frame_count * channels);
  for (size_t f = 0; f < motion.frame_count; ++f) {
    const size_t line = lex.line();
    if (lex.at_end())
      lex.fail("expected " + std::to_string(motion.frame_count) + " frames (Frames:), found " + std::to_string(f));
    std::string_view row = lex.rest_of_line();
    size_t found = 0, pos = 0;
    while (true) {
      while (pos < row.size() && std::isspace(static_cast<unsigned char>(row[pos]))) ++pos;
      if (pos >= row.size()) break;
      size_t start = pos;
      while (pos < row.size() && !std::isspace(static_cast<unsigned char>(row[pos]))) ++pos;
      ++found;
      if (found > channels) continue;
      std::string what = "value " + std::to_string(found) + " of frame " + std::to_string(f);
      motion.values.push_back(lex.parse_number(row.substr(start, pos - start), what.c_str(), line));
    }
    if (found != channels)
      lex.fail_at(line, "frame " + std::to_string(f) + " has " + std::to_string(found) + " values, expected " +
                            std::to_string(channels) + " (one per channel)");
  }
  if (!lex.at_end()) lex.fail("unexpected text after the " + std::to_string(motion.frame_count) + " frames");
  return motion;
}

Motion read_bvh(const std::filesystem::path& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw BvhError(path.string() + ": cannot open the file");
  std::ostringstream buffer;
  buffer << in.rdbuf();
  return parse_bvh(buffer.str(), path.string());
}

namespace {
void append_number(std::string& out, double v) {
  char buf[32];
  auto [ptr, ec] = std::to_chars(buf, buf + sizeof(buf), v);  // shortest text that reads back exactly
  out.append(buf, ptr);
}

void append_vec(std::string& out, const glm::dvec3& v) {
  append_number(out, v.x);
  out += ' ';
  append_number(out, v.y);
  out += ' ';
  append_number(out, v.z);
}
}  // namespace

std::string format_bvh(const Motion& motion) {
  const auto& joints = motion.skeleton.joints;
  std::string out = "HIERARCHY\n";
  // Depth-first order is file order; close braces when the next joint is not a descendant.
  std::vector<int> open;
  auto indent = [&](size_t depth) { out.append(depth * 2, ' '); };
  // "<header>\n{\n  OFFSET x y z\n" at the depth of the open joints.
  auto open_block = [&](const std::string& header, const glm::dvec3& offset) {
    indent(open.size());
    out += header + "\n";
    indent(open.size());
    out += "{\n";
    indent(open.size() + 1);
    out += "OFFSET ";
    append_vec(out, offset);
    out += "\n";
  };
  auto close_until = [&](int parent) {
    while (!open.empty() && open.back() != parent) {
      const Joint& j = joints[open.back()];
      if (j.has_end_site) {
        open_block("End Site", j.end_site);
        indent(open.size());
        out += "}\n";
      }
      open.pop_back();
      indent(open.size());
      out += "}\n";
    }
  };
  for (size_t i = 0; i < joints.size(); ++i) {
    const Joint& j = joints[i];
    close_until(j.parent);
    open_block((j.parent < 0 ? "ROOT " : "JOINT ") + j.name, j.offset);
    indent(open.size() + 1);
    out += "CHANNELS " + std::to_string(j.channels.size());
    for (Channel c : j.channels) out += std::string(" ") + channel_name(c);
    out += "\n";
    open.push_back(static_cast<int>(i));
  }
  close_until(-1);
  out += "MOTION\nFrames: " + std::to_string(motion.frame_count) + "\nFrame Time: ";
  append_number(out, motion.frame_time);
  out += "\n";
  const size_t channels = motion.skeleton.channel_count();
  // Which joint and channel a frame column holds, for the error below.
  auto column_name = [&](size_t c) {
    for (const Joint& j : joints)
      if (c >= j.first_channel && c < j.first_channel + j.channels.size())
        return j.name + " " + channel_name(j.channels[c - j.first_channel]);
    return "column " + std::to_string(c + 1);
  };
  if (!std::isfinite(motion.frame_time) || motion.frame_time <= 0)
    throw BvhError("refusing to write a BVH whose frame time is " + std::to_string(motion.frame_time));
  for (size_t f = 0; f < motion.frame_count; ++f) {
    for (size_t c = 0; c < channels; ++c) {
      if (!std::isfinite(motion.values[f * channels + c]))
        throw BvhError("refusing to write a non-finite value (" + std::to_string(motion.values[f * channels + c]) +
                       ") into a BVH: frame " + std::to_string(f + 1) + ", " + column_name(c));
      if (c) out += ' ';
      append_number(out, motion.values[f * channels + c]);
    }
    out += "\n";
  }
  return out;
}

void write_bvh(const Motion& motion, const std::filesystem::path& path) {
  std::string text;
  try {
    text = format_bvh(motion);
  } catch (const BvhError& e) {
    throw BvhError(path.string() + ": " + e.what());
  }
  io::write_file_atomically(path, text);
}

}  // namespace emovae::motion
