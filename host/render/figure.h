#pragma once
// A picture drawn with cairo: antialiased lines and shapes, text in a real font (DejaVu Sans
// through fontconfig), saved as PNG or SVG by the file's extension (--format names it where a
// command writes several), always written to a temporary file and renamed. Coordinates are in
// points with y down; PNG renders one pixel per point.
#include <cstdint>
#include <filesystem>
#include <memory>
#include <string>
#include <vector>

typedef struct _cairo cairo_t;
typedef struct _cairo_surface cairo_surface_t;

namespace emovae::render {

struct Rgb {
  uint8_t r, g, b;
};

// A colour per series, distinguishable on white (and in grey scale by lightness).
Rgb palette(size_t index);

enum class Align { Left, Centre, Right };

class Figure {
 public:
  Figure(double width, double height);
  ~Figure();
  Figure(const Figure&) = delete;
  Figure& operator=(const Figure&) = delete;
  double width() const { return width_; }
  double height() const { return height_; }

  void rect(double x, double y, double w, double h, Rgb fill);
  void line(double x0, double y0, double x1, double y1, Rgb color, double thickness = 1.0, bool dashed = false);
  void polyline(const std::vector<std::pair<double, double>>& points, Rgb color, double thickness = 1.5);
  void circle(double x, double y, double radius, Rgb fill);
  // Text whose baseline starts (Left), is centred on (Centre) or ends at (Right) x; `size` in
  // points. `angle` in degrees (90: bottom to top, for a y-axis label).
  void text(double x, double y, const std::string& text, double size, Rgb color, Align align = Align::Left,
            bool bold = false, double angle = 0);
  double text_width(const std::string& text, double size, bool bold = false) const;

  // .png or .svg; anything else is refused, naming the path.
  void save(const std::filesystem::path& path) const;

 private:
  double width_, height_;
  cairo_surface_t* recording_;
  cairo_t* cr_;
};

// Axis ticks at round numbers (1, 2 or 5 times a power of ten) covering [low, high], about
// `count` of them; for a log axis, the powers of ten.
std::vector<double> nice_ticks(double low, double high, int count = 5);
// A tick's label with as many decimals as the step between ticks needs.
std::string tick_label(double value, double step);

// The image formats commands write: "png" or "svg", checked; the extension for a file stem.
std::string checked_format(const std::string& format);

}  // namespace emovae::render
