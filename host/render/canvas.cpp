#include "host/render/canvas.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "host/io/atomic_file.h"
#include "stb_easy_font.h"
#include "stb_image_write.h"

namespace emovae::render {

Canvas::Canvas(int width, int height, Rgb background) : width_(width), height_(height) {
  if (width <= 0 || height <= 0 || width > 32768 || height > 32768)
    throw std::invalid_argument("a picture of " + std::to_string(width) + "x" + std::to_string(height) + " pixels is not drawable");
  pixels_.resize(size_t(width) * height * 3);
  fill_rect(0, 0, width, height, background);
}

void Canvas::set(int x, int y, Rgb c) {
  if (x < 0 || y < 0 || x >= width_ || y >= height_) return;
  uint8_t* p = &pixels_[(size_t(y) * width_ + x) * 3];
  p[0] = c.r;
  p[1] = c.g;
  p[2] = c.b;
}

void Canvas::fill_rect(int x, int y, int w, int h, Rgb c) {
  for (int j = std::max(0, y); j < std::min(height_, y + h); ++j)
    for (int i = std::max(0, x); i < std::min(width_, x + w); ++i) set(i, j, c);
}

void Canvas::dot(float x, float y, float radius, Rgb c) {
  const int r = int(std::ceil(radius));
  for (int j = -r; j <= r; ++j)
    for (int i = -r; i <= r; ++i)
      if (float(i * i + j * j) <= radius * radius) set(int(std::lround(x)) + i, int(std::lround(y)) + j, c);
}

void Canvas::line(float x0, float y0, float x1, float y1, Rgb c, float thickness) {
  if (!std::isfinite(x0) || !std::isfinite(y0) || !std::isfinite(x1) || !std::isfinite(y1)) return;
  const float length = std::hypot(x1 - x0, y1 - y0);
  const int steps = std::max(1, int(std::ceil(length)));
  if (steps > 100000) return;  // far outside any picture: nothing to see
  for (int s = 0; s <= steps; ++s) {
    float t = float(s) / float(steps);
    dot(x0 + t * (x1 - x0), y0 + t * (y1 - y0), thickness / 2, c);
  }
}

void Canvas::text(float x, float y, const std::string& text, Rgb c, int scale) {
  static char buffer[200000];
  int quads = stb_easy_font_print(0, 0, const_cast<char*>(text.c_str()), nullptr, buffer, sizeof buffer);
  const float* v = reinterpret_cast<const float*>(buffer);  // 4 vertices of (x, y, z, rgba) per quad
  for (int q = 0; q < quads; ++q) {
    const float* quad = v + q * 16;
    int qx0 = int(quad[0]), qy0 = int(quad[1]), qx1 = int(quad[8]), qy1 = int(quad[9]);
    fill_rect(int(x) + qx0 * scale, int(y) + qy0 * scale, (qx1 - qx0) * scale, (qy1 - qy0) * scale, c);
  }
}

int Canvas::text_width(const std::string& text, int scale) {
  return stb_easy_font_width(const_cast<char*>(text.c_str())) * scale;
}

void Canvas::save_png(const std::filesystem::path& path) const {
  std::string bytes;
  auto append = [](void* context, void* data, int size) {
    static_cast<std::string*>(context)->append(static_cast<const char*>(data), size_t(size));
  };
  if (!stbi_write_png_to_func(append, &bytes, width_, height_, 3, pixels_.data(), width_ * 3))
    throw std::runtime_error(path.string() + ": PNG encoding failed");
  io::write_file_atomically(path, bytes);
}

Rgb palette(size_t index) {
  static const Rgb colors[] = {{31, 119, 180}, {214, 39, 40}, {44, 160, 44}, {255, 127, 14},
                               {148, 103, 189}, {140, 86, 75}, {227, 119, 194}, {23, 190, 207}};
  return colors[index % std::size(colors)];
}

}  // namespace emovae::render
