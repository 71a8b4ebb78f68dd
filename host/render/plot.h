#pragma once
// Charts: the training loss curve (log scale), and the frontier of emotion against content
// recognition, one point per model variant with its range over seeds.
#include <filesystem>
#include <string>
#include <vector>

namespace emovae::render {

struct Series {
  std::string name;
  std::vector<double> x, y;
};

void render_plot(const std::vector<Series>& series, const std::string& title, const std::string& x_label,
                 bool log_y, const std::filesystem::path& out);

// The loss CSV of emovae train (epoch, step, terms..., total, pairs_per_second, seconds) as a
// log-scale curve of every loss term and the total. Errors name the file and line.
void plot_loss_csv(const std::filesystem::path& csv, const std::filesystem::path& out);

// A point of a scatter chart: its mean, the range of its repetitions (seeds) on each axis, and
// whether it is a reference (drawn as a hollow diamond) rather than a model.
struct RangePoint {
  std::string label;
  double x, y, x_low, x_high, y_low, y_high;
  bool reference = false;
};

// Axes from 0 to 100 (percent), a point per entry with its range bars and label.
void render_frontier(const std::vector<RangePoint>& points, const std::string& title, const std::string& x_label,
                     const std::string& y_label, const std::filesystem::path& out);

}  // namespace emovae::render
