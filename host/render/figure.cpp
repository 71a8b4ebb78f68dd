#include "host/render/figure.h"

#include <cairo-svg.h>
#include <cairo.h>

#include <cmath>
#include <cstdio>
#include <stdexcept>

#include "host/io/atomic_file.h"

namespace emovae::render {
namespace {
void set_color(cairo_t* cr, Rgb c) { cairo_set_source_rgb(cr, c.r / 255.0, c.g / 255.0, c.b / 255.0); }

void set_font(cairo_t* cr, double size, bool bold) {
  cairo_select_font_face(cr, "DejaVu Sans", CAIRO_FONT_SLANT_NORMAL, bold ? CAIRO_FONT_WEIGHT_BOLD : CAIRO_FONT_WEIGHT_NORMAL);
  cairo_set_font_size(cr, size);
}
}  // namespace

Rgb palette(size_t index) {
  static const Rgb colors[] = {{31, 119, 180}, {214, 39, 40},  {44, 160, 44},  {255, 127, 14}, {148, 103, 189},
                               {140, 86, 75},  {227, 119, 194}, {127, 127, 127}, {188, 189, 34}, {23, 190, 207}};
  return colors[index % (sizeof colors / sizeof colors[0])];
}

Figure::Figure(double width, double height) : width_(width), height_(height) {
  if (!(width > 0 && height > 0 && width <= 32768 && height <= 32768))
    throw std::invalid_argument("a picture of " + std::to_string(width) + "x" + std::to_string(height) + " points is not drawable");
  cairo_rectangle_t extents{0, 0, width, height};
  recording_ = cairo_recording_surface_create(CAIRO_CONTENT_COLOR_ALPHA, &extents);
  cr_ = cairo_create(recording_);
  cairo_set_line_cap(cr_, CAIRO_LINE_CAP_ROUND);
  cairo_set_line_join(cr_, CAIRO_LINE_JOIN_ROUND);
  rect(0, 0, width, height, {255, 255, 255});
}

Figure::~Figure() {
  cairo_destroy(cr_);
  cairo_surface_destroy(recording_);
}

void Figure::rect(double x, double y, double w, double h, Rgb fill) {
  set_color(cr_, fill);
  cairo_rectangle(cr_, x, y, w, h);
  cairo_fill(cr_);
}

void Figure::line(double x0, double y0, double x1, double y1, Rgb color, double thickness, bool dashed) {
  set_color(cr_, color);
  cairo_set_line_width(cr_, thickness);
  const double dash[] = {4.0, 3.0};
  cairo_set_dash(cr_, dash, dashed ? 2 : 0, 0);
  cairo_move_to(cr_, x0, y0);
  cairo_line_to(cr_, x1, y1);
  cairo_stroke(cr_);
  cairo_set_dash(cr_, dash, 0, 0);
}

void Figure::polyline(const std::vector<std::pair<double, double>>& points, Rgb color, double thickness) {
  if (points.size() < 2) return;
  set_color(cr_, color);
  cairo_set_line_width(cr_, thickness);
  cairo_move_to(cr_, points[0].first, points[0].second);
  for (size_t i = 1; i < points.size(); ++i) cairo_line_to(cr_, points[i].first, points[i].second);
  cairo_stroke(cr_);
}

void Figure::circle(double x, double y, double radius, Rgb fill) {
  set_color(cr_, fill);
  cairo_arc(cr_, x, y, radius, 0, 2 * M_PI);
  cairo_fill(cr_);
}

double Figure::text_width(const std::string& text, double size, bool bold) const {
  set_font(cr_, size, bold);
  cairo_text_extents_t e;
  cairo_text_extents(cr_, text.c_str(), &e);
  return e.x_advance;
}

void Figure::text(double x, double y, const std::string& text, double size, Rgb color, Align align, bool bold,
                  double angle) {
  const double w = text_width(text, size, bold);
  const double shift = align == Align::Left ? 0 : align == Align::Centre ? w / 2 : w;
  cairo_save(cr_);
  cairo_translate(cr_, x, y);
  cairo_rotate(cr_, -angle * M_PI / 180);
  set_color(cr_, color);
  cairo_move_to(cr_, -shift, 0);
  cairo_show_text(cr_, text.c_str());
  cairo_restore(cr_);
}

void Figure::save(const std::filesystem::path& path) const {
  const std::string ext = path.extension().string();
  if (ext != ".png" && ext != ".svg")
    throw std::invalid_argument(path.string() + ": pictures are written as .png or .svg, not '" + ext + "'");
  io::write_atomically_with(path, [&](const std::filesystem::path& temporary) {
    cairo_surface_t* target =
        ext == ".png" ? cairo_image_surface_create(CAIRO_FORMAT_RGB24, int(std::ceil(width_)), int(std::ceil(height_)))
                      : cairo_svg_surface_create(temporary.c_str(), width_, height_);
    cairo_t* cr = cairo_create(target);
    cairo_set_source_surface(cr, recording_, 0, 0);
    cairo_paint(cr);
    cairo_destroy(cr);
    cairo_status_t status = ext == ".png" ? cairo_surface_write_to_png(target, temporary.c_str()) : CAIRO_STATUS_SUCCESS;
    cairo_surface_finish(target);
    if (status == CAIRO_STATUS_SUCCESS) status = cairo_surface_status(target);
    cairo_surface_destroy(target);
    return status == CAIRO_STATUS_SUCCESS;
  });
}

std::vector<double> nice_ticks(double low, double high, int count) {
  if (!(high > low)) return {low};
  const double raw = (high - low) / std::max(1, count);
  const double power = std::pow(10.0, std::floor(std::log10(raw)));
  double step = power;
  for (double m : {1.0, 2.0, 5.0, 10.0})
    if (m * power >= raw) {
      step = m * power;
      break;
    }
  std::vector<double> ticks;
  for (double t = std::ceil(low / step - 1e-9) * step; t <= high + step * 1e-9; t += step)
    ticks.push_back(std::abs(t) < step * 1e-9 ? 0.0 : t);
  return ticks;
}

std::string tick_label(double value, double step) {
  const int decimals = step >= 1 ? 0 : std::min(6, int(std::ceil(-std::log10(step) - 1e-9)));
  char b[32];
  std::snprintf(b, sizeof b, "%.*f", decimals, value);
  return b;
}

std::string checked_format(const std::string& format) {
  if (format != "png" && format != "svg")
    throw std::invalid_argument("--format takes png or svg, not '" + format + "'");
  return format;
}

}  // namespace emovae::render
