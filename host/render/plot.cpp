#include "host/render/plot.h"

#include <algorithm>
#include <cmath>
#include <fstream>
#include <sstream>
#include <stdexcept>

#include "host/render/figure.h"

namespace emovae::render {
namespace {

const Rgb kBlack{0, 0, 0}, kGrid{225, 225, 225}, kGrey{90, 90, 90};

// The plot area of a chart, and its mapping from data to points.
struct Frame {
  double left, top, width, height, x0, x1, y0, y1;
  bool log_y = false;
  double sx(double x) const { return left + (x - x0) / (x1 - x0) * width; }
  double sy(double y) const { return top + height - ((log_y ? std::log10(y) : y) - y0) / (y1 - y0) * height; }
};

// Grid lines, tick labels, axes and their titles.
void draw_axes(Figure& f, const Frame& a, const std::string& x_label, const std::string& y_label) {
  const auto xt = nice_ticks(a.x0, a.x1, 6);
  const double xstep = xt.size() > 1 ? xt[1] - xt[0] : 1;
  for (double t : xt) {
    f.line(a.sx(t), a.top, a.sx(t), a.top + a.height, kGrid);
    f.text(a.sx(t), a.top + a.height + 16, tick_label(t, xstep), 11, kBlack, Align::Centre);
  }
  if (a.log_y) {
    for (double p = a.y0; p <= a.y1 + 1e-9; ++p) {
      const double y = a.top + a.height - (p - a.y0) / (a.y1 - a.y0) * a.height;
      f.line(a.left, y, a.left + a.width, y, kGrid);
      char label[16];
      std::snprintf(label, sizeof label, "1e%+.0f", p);
      f.text(a.left - 6, y + 4, label, 11, kBlack, Align::Right);
    }
  } else {
    const auto yt = nice_ticks(a.y0, a.y1, 6);
    const double ystep = yt.size() > 1 ? yt[1] - yt[0] : 1;
    for (double t : yt) {
      f.line(a.left, a.sy(t), a.left + a.width, a.sy(t), kGrid);
      f.text(a.left - 6, a.sy(t) + 4, tick_label(t, ystep), 11, kBlack, Align::Right);
    }
  }
  f.line(a.left, a.top, a.left, a.top + a.height, kBlack);
  f.line(a.left, a.top + a.height, a.left + a.width, a.top + a.height, kBlack);
  f.text(a.left + a.width / 2, a.top + a.height + 38, x_label, 13, kBlack, Align::Centre);
  if (!y_label.empty()) f.text(a.left - 46, a.top + a.height / 2, y_label, 13, kBlack, Align::Centre, false, 90);
}

}  // namespace

void render_plot(const std::vector<Series>& series, const std::string& title, const std::string& x_label, bool log_y,
                 const std::filesystem::path& out) {
  Figure f(900, 560);
  Frame a{80, 50, 900 - 80 - 220, 560 - 50 - 60, 1e300, -1e300, 1e300, -1e300, log_y};
  for (const auto& s : series)
    for (size_t i = 0; i < s.x.size(); ++i) {
      if (log_y && !(s.y[i] > 0)) continue;
      a.x0 = std::min(a.x0, s.x[i]);
      a.x1 = std::max(a.x1, s.x[i]);
      const double y = log_y ? std::log10(s.y[i]) : s.y[i];
      a.y0 = std::min(a.y0, y);
      a.y1 = std::max(a.y1, y);
    }
  if (a.x0 > a.x1) throw std::invalid_argument("nothing to plot in " + out.string());
  if (a.x1 == a.x0) a.x1 = a.x0 + 1;
  if (log_y) {
    a.y0 = std::floor(a.y0);
    a.y1 = std::ceil(a.y1);
  }
  if (a.y1 == a.y0) a.y1 = a.y0 + 1;
  f.text(a.left, 28, title, 16, kBlack, Align::Left, true);
  draw_axes(f, a, x_label, "");
  for (size_t k = 0; k < series.size(); ++k) {
    const Series& s = series[k];
    std::vector<std::pair<double, double>> points;
    for (size_t i = 0; i < s.x.size(); ++i)
      if (!log_y || s.y[i] > 0) points.emplace_back(a.sx(s.x[i]), a.sy(s.y[i]));
    f.polyline(points, palette(k), 2);
    if (points.size() == 1) f.circle(points[0].first, points[0].second, 3, palette(k));
    const double ly = a.top + 10 + 22 * k;
    f.line(a.left + a.width + 15, ly, a.left + a.width + 40, ly, palette(k), 3);
    f.text(a.left + a.width + 48, ly + 4, s.name, 12, kBlack);
  }
  f.save(out);
}

void plot_loss_csv(const std::filesystem::path& csv, const std::filesystem::path& out) {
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
  render_plot(series, "training loss (" + csv.filename().string() + ")", "epoch", true, out);
}

void render_frontier(const std::vector<RangePoint>& points, const std::string& title, const std::string& x_label,
                     const std::string& y_label, const std::filesystem::path& out) {
  Figure f(820, 640);
  const Frame a{90, 60, 520, 500, 0, 100, 0, 100};
  f.text(a.left, 32, title, 16, kBlack, Align::Left, true);
  draw_axes(f, a, x_label, y_label);
  size_t model_index = 0;
  for (size_t k = 0; k < points.size(); ++k) {
    const RangePoint& p = points[k];
    const Rgb color = p.reference ? kGrey : palette(model_index++);
    const double x = a.sx(p.x), y = a.sy(p.y);
    f.line(a.sx(p.x_low), y, a.sx(p.x_high), y, color, 1.5);
    f.line(x, a.sy(p.y_low), x, a.sy(p.y_high), color, 1.5);
    if (p.reference) {
      f.line(x - 6, y, x, y - 6, color, 2);
      f.line(x, y - 6, x + 6, y, color, 2);
      f.line(x + 6, y, x, y + 6, color, 2);
      f.line(x, y + 6, x - 6, y, color, 2);
    } else {
      f.circle(x, y, 5, color);
    }
    // The legend names each point; the chart marks it with its number.
    const std::string number = std::to_string(k + 1);
    f.text(x + 7, y - 7, number, 11, color, Align::Left, true);
    const double ly = a.top + 14 + 20 * k;
    f.text(a.left + a.width + 20, ly, number + "  " + p.label, 11, color, Align::Left, !p.reference);
  }
  f.text(a.left + a.width + 20, a.top + 14 + 20 * points.size() + 10, "dots: models (bars: range over seeds)", 10, kGrey);
  f.text(a.left + a.width + 20, a.top + 14 + 20 * points.size() + 26, "diamonds: references", 10, kGrey);
  f.save(out);
}

}  // namespace emovae::render
