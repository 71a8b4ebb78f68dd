#pragma once
// An RGB image to draw on: anti-aliasing-free thick lines, filled rectangles, text in
// stb_easy_font's bitmap face; saved as PNG (stb_image_write), written atomically.
#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

namespace emovae::render {

struct Rgb {
  uint8_t r, g, b;
};

class Canvas {
 public:
  Canvas(int width, int height, Rgb background);
  int width() const { return width_; }
  int height() const { return height_; }
  void fill_rect(int x, int y, int w, int h, Rgb color);
  void line(float x0, float y0, float x1, float y1, Rgb color, float thickness = 1.0f);
  void dot(float x, float y, float radius, Rgb color);
  // Top-left at (x, y); `scale` multiplies the 7-pixel-high face.
  void text(float x, float y, const std::string& text, Rgb color, int scale = 1);
  static int text_width(const std::string& text, int scale = 1);
  void save_png(const std::filesystem::path& path) const;

 private:
  void set(int x, int y, Rgb color);
  int width_, height_;
  std::vector<uint8_t> pixels_;
};

// A colour per series, distinguishable on white.
Rgb palette(size_t index);

}  // namespace emovae::render
