#pragma once
// Line plots: the training loss curve, on a log scale.
#include <filesystem>
#include <string>
#include <vector>

namespace emovae::render {

struct Series {
  std::string name;
  std::vector<double> x, y;
};

void render_plot(const std::vector<Series>& series, const std::string& title, const std::string& x_label,
                 bool log_y, const std::filesystem::path& png);

// The loss CSV of emovae train (epoch, step, terms..., total, pairs_per_second, seconds) as a
// log-scale curve of every loss term and the total. Errors name the file and line.
void plot_loss_csv(const std::filesystem::path& csv, const std::filesystem::path& png);

}  // namespace emovae::render
