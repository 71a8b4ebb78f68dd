#include "host/eval/evaluation.h"

#include <cstdio>
#include <map>
#include <sstream>

#include "host/eval/fid.h"
#include "host/model/generator.h"
#include "host/motion/features.h"
#include "host/render/canvas.h"
#include "host/io/atomic_file.h"
#include "host/run/workloads.h"

namespace emovae::eval {
namespace fs = std::filesystem;

namespace {

std::vector<float> features_of(const motion::Motion& m) { return motion::motion_features(m, motion::feature_layout(m.skeleton)); }

// Evaluator latents (means) of several clips in one pass, split back per clip.
std::vector<Gaussian> latent_gaussians(model::Model& evaluator, const std::vector<const motion::Motion*>& clips) {
  model::Clips all;
  for (const auto* m : clips) {
    auto f = features_of(*m);
    all.features.insert(all.features.end(), f.begin(), f.end());
    all.frames.push_back(uint32_t(m->frame_count));
  }
  model::Generator encoder(evaluator);
  auto z = encoder.encode(all, 0, std::vector<uint32_t>(all.features.size() / evaluator.config().features, 0));
  std::vector<Gaussian> out;
  size_t row = 0;
  const uint32_t latent = evaluator.config().latent;
  for (const auto* m : clips) {
    out.push_back(fit_gaussian(z.data() + row * latent, m->frame_count, latent));
    row += m->frame_count;
  }
  return out;
}

std::string formatted(const char* format, double v) {
  char b[32];
  std::snprintf(b, sizeof b, format, v);
  return b;
}

void write_heat_map(const EvaluationReport& r, const fs::path& png) {
  const int cell_w = 110, cell_h = 28, left = 120, top = 60;
  const int rows = int(r.contents.size()) + 1;
  render::Canvas canvas(left + 4 * cell_w + 20, top + rows * cell_h + 40, {255, 255, 255});
  canvas.text(10, 12, "FID to the content clip (evaluator latent space)", {0, 0, 0}, 2);
  double high = 1e-9;
  for (const auto& row : r.fid)
    for (double v : row) high = std::max(high, v);
  for (int e = 0; e < 4; ++e) {
    const std::string& name = model::emotion_names()[e + 1];
    canvas.text(float(left + e * cell_w + cell_w / 2 - render::Canvas::text_width(name, 2) / 2), top - 22, name, {0, 0, 0}, 2);
  }
  for (int r_i = 0; r_i < rows; ++r_i) {
    const bool average = r_i == int(r.contents.size());
    const std::string label = average ? "average" : r.contents[r_i];
    canvas.text(10, float(top + r_i * cell_h + 8), label, {0, 0, 0}, 2);
    for (int e = 0; e < 4; ++e) {
      double v = average ? r.fid_average[e] : r.fid[r_i][e];
      double t = std::min(1.0, v / high);
      render::Rgb color{255, uint8_t(255 - 200 * t), uint8_t(255 - 220 * t)};
      canvas.fill_rect(left + e * cell_w, top + r_i * cell_h + (average ? 6 : 0), cell_w - 2, cell_h - 2, color);
      char text[32];
      std::snprintf(text, sizeof text, "%.3f", v);
      canvas.text(float(left + e * cell_w + 30), float(top + r_i * cell_h + 8 + (average ? 6 : 0)), text, {0, 0, 0}, 2);
    }
  }
  std::string paper = "paper's averages:";
  for (int e = 0; e < 4; ++e)
    paper += (e ? ", " : " ") + model::emotion_names()[e + 1] + " " + formatted("%.3f", kPaperFidAverages[e]);
  canvas.text(10, float(top + rows * cell_h + 16), paper, {80, 80, 80}, 1);
  canvas.save_png(png);
}

std::string percent(double v) { return formatted("%.1f%%", 100 * v); }

// A table with one value per emotion column, as CSV and as Markdown at once.
struct EmotionTable {
  std::ostringstream csv, md;
  EmotionTable(const std::string& first_column, const std::string& markdown_title) {
    csv << first_column << ",angry,happy,sad,tired\n";
    md << "| " << markdown_title << " | angry | happy | sad | tired |\n|---|---|---|---|---|\n";
  }
  void row(const std::string& name, const std::array<double, 4>& values, const char* csv_format,
           std::string (*markdown)(double)) {
    csv << name;
    md << "| " << name;
    for (double x : values) {
      csv << "," << formatted(csv_format, x);
      md << " | " << markdown(x);
    }
    csv << "\n";
    md << " |\n";
  }
};

std::string four_digits(double v) { return formatted("%.4f", v); }

void write_outputs(const EvaluationReport& r, const fs::path& dir) {
  fs::create_directories(dir);
  EmotionTable fid("content", "content");
  for (size_t c = 0; c < r.contents.size(); ++c) fid.row(r.contents[c], r.fid[c], "%.4f", four_digits);
  fid.row("average", r.fid_average, "%.4f", four_digits);
  fid.row("paper (average)", kPaperFidAverages, "%.4f", four_digits);
  io::write_file_atomically(dir / "fid.csv", fid.csv.str());
  io::write_file_atomically(dir / "fid.md", fid.md.str());
  write_heat_map(r, dir / "fid.png");

  EmotionTable shares("measure", "generated clips");
  auto share_row = [&](const std::string& name, const std::array<double, 4>& v) { shares.row(name, v, "%.4f", percent); };
  share_row("recognised as the target emotion", r.emotion_recognised);
  share_row("recognised as normal", r.classified_normal);
  share_row("recognised as their content", r.content_recognised);
  std::ostringstream& rmd = shares.md;
  rmd << "\nClassifiers on real clips, held out by motion: emotion (normal/angry/happy/sad/tired, leave one content "
         "out, "
      << r.emotion_classifier.folds << " folds) " << percent(r.emotion_classifier.clip_accuracy) << " of "
      << r.emotion_classifier.clips << " clips; content (" << r.content_classifier.folds
      << " folds, leave one style out) " << percent(r.content_classifier.clip_accuracy) << " of "
      << r.content_classifier.clips << " clips. Chance: 20% for emotion.\n";
  io::write_file_atomically(dir / "recognition.csv", shares.csv.str());
  io::write_file_atomically(dir / "recognition.md", rmd.str());
  io::write_file_atomically(dir / "report.md",
                             "# FID (paper's Table 3)\n\n" + fid.md.str() + "\n# Recognition\n\n" + rmd.str());
}

}  // namespace

EvaluationReport evaluate(model::Model& generator, const std::string& skeleton, model::Model& evaluator,
                          const motion::DatasetIndex& index, const EvaluationOptions& options) {
  if (evaluator.config().kind != model::ModelKind::Evaluator)
    throw std::runtime_error("the evaluator checkpoint is a " + model::to_string(evaluator.config().kind) +
                             " model; FID needs the evaluator VAE (emovae train-evaluator)");
  EvaluationReport r;
  r.contents = run::table_contents();
  const fs::path clip_dir = options.write_clips ? options.out_dir / "clips" : fs::path();
  if (!clip_dir.empty()) fs::create_directories(clip_dir);
  auto table = run::table_workload(index, clip_dir, options.alpha);
  std::vector<run::GenerationJob> jobs;
  for (const auto& t : table) jobs.push_back(t.job);
  auto generated = run::generate(generator, jobs, {false, 1, skeleton});

  // Every real clip, read once: the content clips of the table and the classifiers' data.
  auto motions = motion::load_motions(index.motions);
  std::map<fs::path, const motion::Motion*> by_path;
  for (size_t i = 0; i < motions.size(); ++i) by_path[index.motions[i].bvh] = &motions[i];

  // FID of each generated clip to its content clip.
  std::map<fs::path, size_t> content_slot;
  std::vector<const motion::Motion*> clips;  // the content clips, then the generated ones
  for (const auto& t : table)
    if (!content_slot.count(t.content.bvh)) {
      content_slot[t.content.bvh] = clips.size();
      clips.push_back(by_path.at(t.content.bvh));
    }
  const size_t content_count = clips.size();
  for (const auto& m : generated) clips.push_back(&m);
  auto gaussians = latent_gaussians(evaluator, clips);
  r.fid.assign(r.contents.size(), {0, 0, 0, 0});
  std::vector<std::array<size_t, 4>> counts(r.contents.size(), {0, 0, 0, 0});
  for (size_t j = 0; j < table.size(); ++j) {
    size_t row = std::find(r.contents.begin(), r.contents.end(), table[j].content.content) - r.contents.begin();
    size_t e = jobs[j].emotion - 1;
    r.fid[row][e] += frechet_distance(gaussians[content_slot[table[j].content.bvh]], gaussians[content_count + j]);
    counts[row][e] += 1;
  }
  for (size_t c = 0; c < r.contents.size(); ++c)
    for (size_t e = 0; e < 4; ++e) {
      r.fid[c][e] /= double(std::max<size_t>(1, counts[c][e]));
      r.fid_average[e] += r.fid[c][e] / double(r.contents.size());
    }

  // Classifiers trained on the real clips.
  const uint32_t features = generator.config().features;
  std::vector<Eigen::MatrixXd> descriptors;
  for (const auto& m : motions) descriptors.push_back(window_descriptors(features_of(m), m.frame_count, features));
  auto position = [](const std::vector<std::string>& list, const std::string& name) {
    return int(std::find(list.begin(), list.end(), name) - list.begin());
  };
  const auto& emotions = model::emotion_names();
  std::vector<Eigen::MatrixXd> emotion_clips;
  std::vector<int> emotion_labels, emotion_groups, content_labels, content_groups;
  for (size_t i = 0; i < motions.size(); ++i) {
    int e = position(emotions, index.motions[i].style);
    if (e < int(emotions.size())) {
      emotion_clips.push_back(descriptors[i]);
      emotion_labels.push_back(e);
      emotion_groups.push_back(position(index.contents, index.motions[i].content));
    }
    content_labels.push_back(position(index.contents, index.motions[i].content));
    content_groups.push_back(position(index.styles, index.motions[i].style));
  }
  r.emotion_classifier = cross_validate(emotion_clips, emotion_labels, emotion_groups, int(emotions.size()));
  r.content_classifier = cross_validate(descriptors, content_labels, content_groups, int(index.contents.size()));
  ClipClassifier emotion_classifier, content_classifier;
  emotion_classifier.fit(emotion_clips, emotion_labels, int(emotions.size()));
  content_classifier.fit(descriptors, content_labels, int(index.contents.size()));
  for (size_t j = 0; j < table.size(); ++j) {
    const size_t e = jobs[j].emotion - 1;
    auto d = window_descriptors(features_of(generated[j]), generated[j].frame_count, features);
    const int predicted = emotion_classifier.predict(d);
    r.emotion_recognised[e] += predicted == int(jobs[j].emotion);
    r.classified_normal[e] += predicted == 0;
    r.content_recognised[e] += content_classifier.predict(d) == position(index.contents, table[j].content.content);
    r.clips[e] += 1;
  }
  for (size_t e = 0; e < 4; ++e) {
    r.emotion_recognised[e] /= double(std::max<size_t>(1, r.clips[e]));
    r.classified_normal[e] /= double(std::max<size_t>(1, r.clips[e]));
    r.content_recognised[e] /= double(std::max<size_t>(1, r.clips[e]));
  }
  if (!options.out_dir.empty()) write_outputs(r, options.out_dir);
  return r;
}

}  // namespace emovae::eval
