#include "host/render/plot.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <sstream>
#include <stdexcept>

#include "host/render/canvas.h"

namespace emovae::render {

void render_plot(const std::vector<Series>& series, const std::string& title, const std::string& x_label, bool log_y,
                 const std::filesystem::path& png) {
  const int W = 900, H = 560, left = 80, right = 220, top = 50, bottom = 60;
  Canvas canvas(W, H, {255, 255, 255});
  double x0 = 1e300, x1 = -1e300, y0 = 1e300, y1 = -1e300;
  auto ty = [&](double y) { return log_y ? std::log10(y) : y; };
  for (const auto& s : series)
    for (size_t i = 0; i < s.x.size(); ++i) {
      if (log_y && !(s.y[i] > 0)) continue;
      x0 = std::min(x0, s.x[i]);
      x1 = std::max(x1, s.x[i]);
      y0 = std::min(y0, ty(s.y[i]));
      y1 = std::max(y1, ty(s.y[i]));
    }
  if (x0 > x1) throw std::invalid_argument("nothing to plot in " + png.string());
  if (x1 == x0) x1 = x0 + 1;
  if (log_y) {
    y0 = std::floor(y0);
    y1 = std::ceil(y1);
  }
  if (y1 == y0) y1 = y0 + 1;
  const int pw = W - left - right, ph = H - top - bottom;
  auto sx = [&](double x) { return float(left + (x - x0) / (x1 - x0) * pw); };
  auto sy = [&](double y) { return float(top + ph - (ty(y) - y0) / (y1 - y0) * ph); };
  canvas.text(left, 15, title, {0, 0, 0}, 2);
  canvas.line(float(left), float(top), float(left), float(top + ph), {0, 0, 0});
  canvas.line(float(left), float(top + ph), float(left + pw), float(top + ph), {0, 0, 0});
  const int ticks = log_y ? int(y1 - y0) : 5;
  for (int t = 0; t <= ticks; ++t) {
    double v = y0 + (y1 - y0) * t / ticks;
    float y = float(top + ph - double(t) / ticks * ph);
    canvas.line(float(left - 4), y, float(left + pw), y, {225, 225, 225});
    char label[32];
    std::snprintf(label, sizeof label, log_y ? "1e%+.0f" : "%.3g", v);
    canvas.text(float(left - 8 - Canvas::text_width(label, 1)), y - 3, label, {0, 0, 0}, 1);
  }
  for (int t = 0; t <= 5; ++t) {
    double v = x0 + (x1 - x0) * t / 5;
    char label[32];
    std::snprintf(label, sizeof label, "%.4g", v);
    canvas.text(sx(v) - Canvas::text_width(label, 1) / 2.0f, float(top + ph + 8), label, {0, 0, 0}, 1);
  }
  canvas.text(float(left + pw / 2 - Canvas::text_width(x_label, 2) / 2), float(H - 28), x_label, {0, 0, 0}, 2);
  for (size_t k = 0; k < series.size(); ++k) {
    const Series& s = series[k];
    Rgb color = palette(k);
    for (size_t i = 1; i < s.x.size(); ++i)
      if (!log_y || (s.y[i - 1] > 0 && s.y[i] > 0)) canvas.line(sx(s.x[i - 1]), sy(s.y[i - 1]), sx(s.x[i]), sy(s.y[i]), color, 2);
    if (s.x.size() == 1) canvas.dot(sx(s.x[0]), sy(s.y[0]), 3, color);
    const float ly = float(top + 10 + 22 * k);
    canvas.line(float(W - right + 15), ly + 4, float(W - right + 40), ly + 4, color, 3);
    canvas.text(float(W - right + 48), ly, s.name, {0, 0, 0}, 2);
  }
  canvas.save_png(png);
}

void plot_loss_csv(const std::filesystem::path& csv, const std::filesystem::path& png) {
  std::ifstream in(csv);
  if (!in) throw std::runtime_error(csv.string() + ": cannot open the loss CSV");
  std::string line;
  if (!std::getline(in, line)) throw std::runtime_error(csv.string() + ":1: expected a header line");
  std::vector<std::string> header;
  {
    std::stringstream ss(line);
    std::string cell;
    while (std::getline(ss, cell, ',')) header.push_back(cell);
  }
  if (header.size() < 6 || header[0] != "epoch" || header[1] != "step" || header[header.size() - 3] != "total")
    throw std::runtime_error(csv.string() + ":1: expected the header of emovae train's --log (epoch,step,...,total,pairs_per_second,seconds)");
  const size_t terms = header.size() - 4;  // the loss terms and the total
  std::vector<Series> series(terms);
  for (size_t k = 0; k < terms; ++k) series[k].name = header[2 + k];
  for (size_t number = 2; std::getline(in, line); ++number) {
    if (line.empty()) continue;
    std::stringstream ss(line);
    std::string cell;
    std::vector<double> cells;
    while (std::getline(ss, cell, ',')) {
      try {
        cells.push_back(std::stod(cell));
      } catch (const std::exception&) {
        throw std::runtime_error(csv.string() + ":" + std::to_string(number) + ": expected numbers, found '" + cell + "'");
      }
    }
    if (cells.size() != header.size())
      throw std::runtime_error(csv.string() + ":" + std::to_string(number) + ": expected " + std::to_string(header.size()) +
                               " fields, found " + std::to_string(cells.size()));
    for (size_t k = 0; k < terms; ++k) {
      series[k].x.push_back(cells[0]);
      series[k].y.push_back(cells[2 + k]);
    }
  }
  if (series[0].x.empty()) throw std::runtime_error(csv.string() + ": no epochs to plot");
  render_plot(series, "training loss (" + csv.filename().string() + ")", "epoch", true, png);
}

}  // namespace emovae::render
