#include "host/eval/evaluation.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <functional>
#include <map>
#include <set>
#include <sstream>

#include "host/data/labels.h"
#include "host/eval/fid.h"
#include "host/io/atomic_file.h"
#include "host/model/generator.h"
#include "host/motion/features.h"
#include "host/render/figure.h"
#include "host/run/checkpoint.h"
#include "host/run/workloads.h"

namespace emovae::eval {
namespace fs = std::filesystem;

namespace {

// Evaluator latents (means) of several clips in one pass, as one Gaussian per clip.
std::vector<Gaussian> latent_gaussians(model::Model& evaluator, const std::vector<const motion::Motion*>& clips) {
  model::Clips all;
  for (const auto* m : clips) {
    auto f = motion::motion_features(*m, motion::feature_layout(m->skeleton));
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

// What is measured of a clip whatever its target: the recognizers' verdicts, closeness, its and
// its content clip's frame change, FID.
struct Measured {
  Verdict verdict;
  double closeness, frame_change, content_frame_change, skate, content_skate, fid;
};

std::vector<Measured> measure(const std::vector<const motion::Motion*>& clips,
                              const std::vector<const motion::Motion*>& contents, const Recognizers& recognizers,
                              model::Model& evaluator, bool align) {
  std::vector<const motion::Motion*> both = contents;
  both.insert(both.end(), clips.begin(), clips.end());
  const auto gaussians = latent_gaussians(evaluator, both);
  std::vector<Measured> out;
  for (size_t i = 0; i < clips.size(); ++i)
    out.push_back({recognizers.judge(describe(*clips[i])),
                   align ? aligned_closeness(*contents[i], *clips[i]) : closeness(*contents[i], *clips[i]),
                   frame_change(*clips[i]), frame_change(*contents[i]),
                   // A real take (align) has its own contacts; a generated clip is judged on its content's.
                   planted_skate(*clips[i], align ? *clips[i] : *contents[i]), planted_skate(*contents[i], *contents[i]),
                   frechet_distance(gaussians[i], gaussians[contents.size() + i])});
  return out;
}

ClipScore scored(const Measured& m, uint32_t target, int content_label) {
  ClipScore s;
  s.emotion = target;
  for (int r = 0; r < kRecognizers; ++r) {
    s.emotion_hit[r] = m.verdict.emotion[r] == int(target);
    s.content_hit[r] = m.verdict.content[r] == content_label;
  }
  s.closeness = m.closeness;
  s.frame_change = m.frame_change;
  s.content_frame_change = m.content_frame_change;
  s.skate = m.skate;
  s.content_skate = m.content_skate;
  s.fid = m.fid;
  return s;
}

}  // namespace

std::vector<ClipScore> score_clips(const std::vector<const motion::Motion*>& clips,
                                   const std::vector<const motion::Motion*>& contents,
                                   const std::vector<uint32_t>& targets, const std::vector<int>& content_labels,
                                   const Recognizers& recognizers, model::Model& evaluator, bool align) {
  const auto measured = measure(clips, contents, recognizers, evaluator, align);
  std::vector<ClipScore> out;
  for (size_t i = 0; i < clips.size(); ++i) out.push_back(scored(measured[i], targets[i], content_labels[i]));
  return out;
}

std::vector<ClipScore> generate_and_score(model::Model& generator, const std::string& skeleton, model::Model& evaluator,
                                          const RealClips& real, const std::vector<run::GenerationJob>& jobs,
                                          const Recognizers& recognizers, const run::GenerationChoice& choice) {
  const auto generated = run::generate(generator, jobs, run::evaluation_settings(skeleton, choice));
  std::vector<const motion::Motion*> clips, contents;
  std::vector<uint32_t> targets;
  std::vector<int> labels;
  for (size_t j = 0; j < jobs.size(); ++j) {
    const size_t c = real.find(jobs[j].content);
    clips.push_back(&generated[j]);
    contents.push_back(&real.motion(c));
    targets.push_back(jobs[j].emotion);
    labels.push_back(real.content(c));
  }
  return score_clips(clips, contents, targets, labels, recognizers, evaluator);
}

std::vector<std::string> contents_with_styled_takes(const motion::DatasetIndex& index, const data::StyleNames& styles) {
  std::vector<std::string> out;
  for (const auto& content : index.contents) {
    bool all = true;
    for (const auto& s : styles) all = all && !index.select({s}, {content}).empty();
    if (all) out.push_back(content);
  }
  return out;
}

EvaluationReport evaluate(model::Model& generator, const std::string& skeleton, model::Model& evaluator,
                          const RealClips& real, const Recognizers& recognizers, const EvaluationOptions& options) {
  if (evaluator.config().kind != model::ModelKind::Evaluator)
    throw std::runtime_error("the evaluator checkpoint is a " + model::to_string(evaluator.config().kind) +
                             " model; FID needs the evaluator VAE (emovae train-evaluator)");
  const data::StyleNames& styles = generator.config().styles;
  if (styles != real.styles())
    throw std::invalid_argument("evaluate: the recognizers tell apart " + data::styled_list(real.styles()) +
                                ", the model is conditioned on " + data::styled_list(styles));
  if (!options.clip_dir.empty()) fs::create_directories(options.clip_dir);
  const auto table = run::table_workload(real.index(), styles, options.clip_dir, options.alpha);
  std::vector<run::GenerationJob> jobs;
  for (const auto& t : table) jobs.push_back(t.job);
  const auto scores = generate_and_score(generator, skeleton, evaluator, real, jobs, recognizers, options.generation);

  EvaluationReport r;
  r.styles = styles;
  const size_t targets = styles.size() - 1;
  r.generated = summarize(scores, targets);
  const auto taught = contents_with_styled_takes(real.index(), styles);
  std::vector<ClipScore> untaught;
  for (size_t j = 0; j < table.size(); ++j) {
    const std::string& content = table[j].content.content;
    if (std::find(taught.begin(), taught.end(), content) != taught.end()) continue;
    untaught.push_back(scores[j]);
    if (std::find(r.untaught_contents.begin(), r.untaught_contents.end(), content) == r.untaught_contents.end())
      r.untaught_contents.push_back(content);
  }
  r.untaught = summarize(untaught, targets);
  r.fid.contents = run::table_contents(real.index(), styles);
  r.fid.cells.assign(r.fid.contents.size(), std::vector<double>(targets, 0.0));
  r.fid.average.assign(targets, 0.0);
  std::vector<std::vector<size_t>> counts(r.fid.contents.size(), std::vector<size_t>(targets, 0));
  for (size_t j = 0; j < table.size(); ++j) {
    const size_t row = std::find(r.fid.contents.begin(), r.fid.contents.end(), table[j].content.content) - r.fid.contents.begin();
    r.fid.cells[row][jobs[j].emotion - 1] += scores[j].fid;
    counts[row][jobs[j].emotion - 1] += 1;
  }
  for (size_t c = 0; c < r.fid.contents.size(); ++c)
    for (size_t e = 0; e < targets; ++e) {
      r.fid.cells[c][e] /= double(std::max<size_t>(1, counts[c][e]));
      r.fid.average[e] += r.fid.cells[c][e] / double(r.fid.contents.size());
    }
  // Skate per content: the mean over its clips that have planted frames.
  r.skate.assign(r.fid.contents.size(), 0.0);
  r.content_skate.assign(r.fid.contents.size(), NAN);
  std::vector<size_t> skated(r.fid.contents.size(), 0);
  for (size_t j = 0; j < table.size(); ++j) {
    const size_t row = std::find(r.fid.contents.begin(), r.fid.contents.end(), table[j].content.content) - r.fid.contents.begin();
    r.content_skate[row] = scores[j].content_skate;
    if (!std::isfinite(scores[j].skate)) continue;
    r.skate[row] += scores[j].skate;
    ++skated[row];
  }
  for (size_t c = 0; c < r.skate.size(); ++c) r.skate[c] = skated[c] ? r.skate[c] / double(skated[c]) : NAN;

  // Doing nothing: each content clip at alpha 0 decoded as neutral (one clip per content, the
  // style does not matter), scored against every target of the workload.
  std::vector<run::GenerationJob> still;
  std::map<fs::path, size_t> still_of;
  for (const auto& job : jobs)
    if (still_of.emplace(job.content, still.size()).second) still.push_back({job.content, job.style, 0, 0.0f, {}});
  const auto reconstructed =
      run::generate(generator, still, run::evaluation_settings(skeleton, {{}, options.generation.foot_contact}));
  std::vector<const motion::Motion*> clips, contents;
  for (size_t i = 0; i < still.size(); ++i) {
    clips.push_back(&reconstructed[i]);
    contents.push_back(&real.motion(real.find(still[i].content)));
  }
  const auto measured = measure(clips, contents, recognizers, evaluator, false);
  std::vector<ClipScore> nothing;
  for (const auto& job : jobs)
    nothing.push_back(scored(measured[still_of[job.content]], job.emotion, real.content(real.find(job.content))));
  r.reconstruction = summarize(nothing, targets);
  return r;
}

std::vector<ClipScore> real_take_scores(const RealClips& real, model::Model& evaluator,
                                        const std::vector<std::string>& only) {
  const auto& index = real.index();
  const data::StyleNames& styles = real.styles();
  const std::vector<std::string> contents = only.empty() ? contents_with_styled_takes(index, styles) : only;
  std::vector<size_t> takes, normals;  // clip indices: each styled take and its content's first neutral take
  for (const auto& content : contents) {
    const auto normal = index.select({styles.at(0)}, {content});
    if (normal.empty()) continue;
    for (const auto& take : index.select(data::styled(styles), {content})) {
      takes.push_back(real.find(take.bvh));
      normals.push_back(real.find(normal.front().bvh));
    }
  }
  std::vector<const motion::Motion*> clips;  // the normal takes, then the emotional ones
  for (size_t i : normals) clips.push_back(&real.motion(i));
  for (size_t i : takes) clips.push_back(&real.motion(i));
  const auto gaussians = latent_gaussians(evaluator, clips);
  // Recognizers that never saw a take's content (for its emotion) or its style (for its content).
  std::map<int, Recognizers> without_content, without_style;
  auto trained = [&](std::map<int, Recognizers>& cache, int key, const std::function<bool(size_t)>& keep) -> const Recognizers& {
    auto it = cache.find(key);
    if (it == cache.end()) it = cache.emplace(key, real.recognizers(keep)).first;
    return it->second;
  };
  std::vector<ClipScore> out;
  for (size_t i = 0; i < takes.size(); ++i) {
    const size_t t = takes[i];
    const int content = real.content(t), emotion = real.emotion(t);
    const std::string& style = real.entry(t).style;
    const Verdict by_emotion =
        trained(without_content, content, [&](size_t k) { return real.content(k) != content; }).judge(real.descriptors(t));
    const Verdict by_content =
        trained(without_style, emotion, [&](size_t k) { return real.entry(k).style != style; }).judge(real.descriptors(t));
    const Measured m{{by_emotion.emotion, by_content.content},
                     aligned_closeness(real.motion(normals[i]), real.motion(t)),
                     frame_change(real.motion(t)), frame_change(real.motion(normals[i])),
                     planted_skate(real.motion(t), real.motion(t)), planted_skate(real.motion(normals[i]), real.motion(normals[i])),
                     frechet_distance(gaussians[i], gaussians[takes.size() + i])};
    out.push_back(scored(m, uint32_t(emotion), content));
  }
  return out;
}

namespace {

std::string formatted(const char* format, double v) {
  char b[48];
  std::snprintf(b, sizeof b, format, v);
  return b;
}

std::string percent(double v) { return formatted("%.1f%%", 100 * v); }


void write_heat_map(const FidTable& t, const data::StyleNames& styles, const fs::path& out) {
  const auto columns = data::styled(styles);
  const double cell_w = 110, cell_h = 26, left = 120, top = 70;
  const size_t rows = t.contents.size() + 1;
  render::Figure f(left + columns.size() * cell_w + 20, top + rows * cell_h + 50);
  f.text(12, 26, "FID to the content clip (evaluator latent space)", 15, {0, 0, 0}, render::Align::Left, true);
  double high = 1e-9;
  for (const auto& row : t.cells)
    for (double v : row) high = std::max(high, v);
  for (size_t e = 0; e < columns.size(); ++e)
    f.text(left + e * cell_w + cell_w / 2, top - 10, columns[e], 12, {0, 0, 0}, render::Align::Centre, true);
  for (size_t r = 0; r < rows; ++r) {
    const bool average = r == t.contents.size();
    const double y = top + r * cell_h + (average ? 6 : 0);
    f.text(12, y + 17, average ? "average" : t.contents[r], 12, {0, 0, 0}, render::Align::Left, average);
    for (size_t e = 0; e < columns.size(); ++e) {
      const double v = average ? t.average[e] : t.cells[r][e];
      const double k = std::min(1.0, v / high);
      f.rect(left + e * cell_w, y, cell_w - 2, cell_h - 2, {255, uint8_t(255 - 200 * k), uint8_t(255 - 220 * k)});
      f.text(left + e * cell_w + cell_w / 2, y + 17, formatted("%.3f", v), 12, {0, 0, 0}, render::Align::Centre);
    }
  }
  if (data::are_paper_styles(styles)) {
    std::string paper = "paper's averages:";
    for (size_t e = 0; e < columns.size(); ++e)
      paper += (e ? ", " : " ") + columns[e] + " " + formatted("%.3f", data::paper_table3().average[e]);
    f.text(12, top + rows * cell_h + 34, paper, 11, {80, 80, 80});
  }
  f.save(out);
}

}  // namespace

std::string write_reports(const fs::path& dir, const std::vector<EvaluationReport>& seeds, const Figures& real_takes,
                          const RealClips::Accuracy& accuracy, const std::string& format) {
  if (seeds.empty()) throw std::invalid_argument("write_reports: no evaluated model");
  fs::create_directories(dir);
  const size_t n = seeds.size();
  const data::StyleNames& styles = seeds[0].styles;
  const auto columns = data::styled(styles);
  const size_t targets = columns.size();
  // The paper's table sits beside ours where the model has the paper's labels and the workload
  // is the paper's (Bandai-Namco-1).
  const bool paper_labels = data::are_paper_styles(styles) && seeds[0].fid.contents == data::paper_table3().contents;
  const std::string target = data::target_word(styles), styled_takes = data::takes_words(styles);
  // The FID table, means over seeds.
  FidTable fid = seeds[0].fid;
  for (size_t c = 0; c < fid.contents.size(); ++c)
    for (size_t e = 0; e < targets; ++e) {
      fid.cells[c][e] = 0;
      for (const auto& s : seeds) fid.cells[c][e] += s.fid.cells[c][e] / double(n);
    }
  for (size_t e = 0; e < targets; ++e) {
    fid.average[e] = 0;
    for (const auto& s : seeds) fid.average[e] += s.fid.average[e] / double(n);
  }
  // Ours beside the paper's (data/table3.csv), cell by cell.
  const data::PaperTable& paper = data::paper_table3();
  std::ostringstream fid_csv, fid_md;
  fid_csv << "content";
  for (const auto& c : columns) fid_csv << "," << c;
  if (paper_labels)
    for (const auto& c : columns) fid_csv << ",paper " << c;
  fid_csv << "\n";
  fid_md << "| content";
  for (const auto& c : columns) fid_md << " | " << c << (paper_labels ? " (paper)" : "");
  fid_md << " |\n|---|";
  for (size_t e = 0; e < targets; ++e) fid_md << "---|";
  fid_md << "\n";
  auto fid_row = [&](const std::string& name, const std::vector<double>& v, const std::array<double, 4>* theirs,
                     const std::vector<Spread>* range) {
    fid_csv << name;
    fid_md << "| " << name;
    for (size_t e = 0; e < targets; ++e) {
      fid_csv << "," << formatted("%.4f", v[e]);
      fid_md << " | " << (range ? spread_text((*range)[e], false) : formatted("%.3f", v[e]))
             << (theirs ? " (" + formatted("%.3f", (*theirs)[e]) + ")" : "");
    }
    if (paper_labels)
      for (size_t e = 0; e < targets; ++e) fid_csv << "," << (theirs ? formatted("%.4f", (*theirs)[e]) : "");
    fid_csv << "\n";
    fid_md << " |\n";
  };
  for (size_t c = 0; c < fid.contents.size(); ++c)
    fid_row(fid.contents[c], fid.cells[c], paper_labels ? paper.row(fid.contents[c]) : nullptr, nullptr);
  std::vector<Spread> average_range;
  for (size_t e = 0; e < targets; ++e) {
    std::vector<double> v;
    for (const auto& s : seeds) v.push_back(s.fid.average[e]);
    average_range.push_back(spread(v));
  }
  fid_row("average", fid.average, paper_labels ? &paper.average : nullptr, &average_range);
  io::write_table_atomically(dir / "fid.csv", fid_csv.str());
  io::write_table_atomically(dir / "fid.md", fid_md.str());
  write_heat_map(fid, styles, dir / ("fid." + render::checked_format(format)));

  // Skate per content: the generated clips' mean and range over seeds, the content clip's own.
  std::ostringstream skate_csv, skate_md;
  skate_csv << "content,generated mean,generated low,generated high,content clip\n";
  skate_md << "| content | generated (cm/s) | its content clip (cm/s) |\n|---|---|---|\n";
  for (size_t c = 0; c < seeds[0].skate.size(); ++c) {
    std::vector<double> v;
    for (const auto& s : seeds)
      if (std::isfinite(s.skate[c])) v.push_back(s.skate[c]);
    const Spread sp = spread(v);
    const double own = seeds[0].content_skate[c];
    // Empty cells where nothing is planted (no figure).
    auto cell = [](double v) { return std::isfinite(v) ? formatted("%.4f", v) : std::string(); };
    skate_csv << seeds[0].fid.contents[c] << "," << cell(sp.mean) << "," << cell(sp.low) << "," << cell(sp.high) << ","
              << cell(own) << "\n";
    skate_md << "| " << seeds[0].fid.contents[c] << " | " << (v.empty() ? "-" : spread_text(sp, false, "%.1f")) << " | "
             << (std::isfinite(own) ? formatted("%.1f", own) : "-") << " |\n";
  }
  io::write_table_atomically(dir / "skate.csv", skate_csv.str());
  io::write_table_atomically(dir / "skate.md", skate_md.str());

  // The results table: the model and the references, each figure's mean and range over seeds.
  const auto names = figure_names(target);
  std::ostringstream csv, md;
  csv << "row,seeds";
  md << "| | seeds";
  for (const auto& name : names) {
    csv << "," << name << " mean," << name << " low," << name << " high";
    md << " | " << name;
  }
  csv << "\n";
  md << " |\n|---|---|";
  for (size_t i = 0; i < names.size(); ++i) md << "---|";
  md << "\n";
  auto result_row = [&](const std::string& name, const std::vector<Figures>& per_seed) {
    csv << name << "," << per_seed.size();
    md << "| " << name << " | " << per_seed.size();
    const auto spreads = figure_spreads(per_seed);
    for (size_t k = 0; k < spreads.size(); ++k) {
      const Spread& sp = spreads[k];
      csv << "," << formatted("%.4f", sp.mean) << "," << formatted("%.4f", sp.low) << "," << formatted("%.4f", sp.high);
      md << " | " << figure_text(k, sp);
    }
    csv << "\n";
    md << " |\n";
  };
  std::vector<Figures> generated, untaught, nothing;
  for (const auto& s : seeds) {
    generated.push_back(s.generated);
    untaught.push_back(s.untaught);
    nothing.push_back(s.reconstruction);
  }
  result_row("generated", generated);
  if (!seeds[0].untaught_contents.empty()) {
    std::string names;
    for (const auto& c : seeds[0].untaught_contents) names += (names.empty() ? "" : "/") + c;  // no comma: a CSV cell
    result_row("generated: contents without " + styled_takes + " (" + names + ")", untaught);
  }
  result_row("reference: real " + styled_takes, {real_takes});
  result_row("reference: alpha 0, decoded as " + styles[0], nothing);
  io::write_table_atomically(dir / "results.csv", csv.str());
  io::write_table_atomically(dir / "results.md", md.str());

  // Per target, means over seeds.
  std::ostringstream rcsv, rmd;
  rcsv << "measure";
  for (const auto& c : columns) rcsv << "," << c;
  rcsv << "\n";
  rmd << "| generated clips (mean over " << n << " seed" << (n > 1 ? "s" : "") << ")";
  for (const auto& c : columns) rmd << " | " << c;
  rmd << " |\n|---|";
  for (size_t e = 0; e < targets; ++e) rmd << "---|";
  rmd << "\n";
  auto per_target = [&](const std::string& name, auto get) {
    rcsv << name;
    rmd << "| " << name;
    for (size_t e = 0; e < targets; ++e) {
      double v = 0;
      for (const auto& s : seeds) v += get(s.generated)[e] / double(n);
      rcsv << "," << formatted("%.4f", v);
      rmd << " | " << percent(v);
    }
    rcsv << "\n";
    rmd << " |\n";
  };
  for (int r = 0; r < kRecognizers; ++r) {
    const std::string who = std::string(" (") + recognizer_name(r) + ")";
    per_target("target " + target + " recognised" + who, [r](const Figures& f) { return f.emotion[r]; });
    per_target("content recognised" + who, [r](const Figures& f) { return f.content[r]; });
    per_target("both" + who, [r](const Figures& f) { return f.both[r]; });
  }
  std::ostringstream acc;
  acc << "Recognizers on real clips they were not trained on (chance: " << formatted("%.0f", 100.0 / double(accuracy.emotion_classes))
      << "% for " << target << ", " << formatted("%.0f", 100.0 / double(accuracy.content_classes)) << "% for content):\n\n"
      << "| recognizer | " << target << ", one content left out at a time | content, one style left out at a time |\n"
      << "|---|---|---|\n";
  for (int r = 0; r < kRecognizers; ++r)
    acc << "| " << recognizer_name(r) << " | " << percent(accuracy.emotion[r].clip_accuracy) << " of "
        << accuracy.emotion[r].clips << " clips | " << percent(accuracy.content[r].clip_accuracy) << " of "
        << accuracy.content[r].clips << " clips |\n";
  io::write_table_atomically(dir / "recognition.csv", rcsv.str());
  io::write_table_atomically(dir / "recognition.md", rmd.str() + "\n" + acc.str());
  const std::string over = paper_labels ? "the four emotions" : "the " + std::to_string(targets) + " styles";
  const std::string report = "# Results (" + std::to_string(n) + " seed" + (n > 1 ? "s" : "") +
                             ": mean, and the range over seeds in brackets)\n\n" + md.str() + "\n" + target +
                             ", content: shares of clips in which the recognizer finds the target " + target +
                             ", the content; both: the two in the same clip; closeness: mean absolute joint-angle "
                             "difference to the content clip; frame change: mean absolute change of the joint "
                             "angles from one frame to the next, of the clips and of their content clips; skate: mean "
                             "horizontal speed of a foot over the frames where the content clip has it planted (a real "
                             "take: where it has), of the clips and of their content clips; FID: to the content clip, in the evaluator's latent "
                             "space (means over " + over + ").\n\n# Recognition per target " + target + "\n\n" +
                             rmd.str() + "\n" + acc.str() + "\n# FID" +
                             (paper_labels ? " (the paper's Table 3)" : " per content and style") + "\n\n" + fid_md.str() +
                             "\n# Planted-foot skate per content (mean over its clips)\n\n" + skate_md.str();
  io::write_table_atomically(dir / "report.md", report);
  return report;
}

// Evaluates each model on the table workload and writes the reports; the references once.
std::string evaluate_checkpoints(nn::Backend& backend, const motion::DatasetIndex& index, const std::vector<fs::path>& models,
                                 const fs::path& evaluator_path, float alpha, const run::GenerationChoice& generation, const fs::path& dir,
                                 const fs::path& clip_dir, const std::string& format,
                                 const std::function<void(const std::string&)>& progress) {
  auto say = [&](const std::string& line) {
    if (progress) progress(line);
    else std::fprintf(stderr, "%s\n", line.c_str());
  };
  auto evaluator = run::load_model(backend, evaluator_path).model;
  if (evaluator->config().kind != model::ModelKind::Evaluator)
    throw std::runtime_error(evaluator_path.string() + ": is a " + model::to_string(evaluator->config().kind) +
                             " checkpoint; --evaluator takes the evaluator VAE (emovae train-evaluator)");
  say("reading and describing the real clips");
  if (models.empty()) throw std::invalid_argument("evaluate: no model to evaluate");
  const data::StyleNames styles = run::checkpoint_config(models.front()).styles;
  const RealClips real(index, styles);
  const Recognizers recognizers = real.recognizers([](size_t) { return true; });
  std::vector<EvaluationReport> reports;
  for (const fs::path& path : models) {
    say("generating and scoring the table workload of " + path.string());
    auto [model, state] = run::load_model(backend, path);
    if (!model->config().is_stylizer())
      throw std::runtime_error(path.string() + ": is an " + model::to_string(model->config().kind) +
                               " checkpoint; --model takes the style-transfer model");
    reports.push_back(evaluate(*model, state.skeleton, *evaluator, real, recognizers,
                               {alpha, generation, reports.empty() ? clip_dir : fs::path()}));
  }
  say("references: real takes in the model's styles, and the recognizers' held-out accuracy");
  const Figures real_takes = summarize(real_take_scores(real, *evaluator), styles.size() - 1);
  return write_reports(dir, reports, real_takes, real.cross_validate(), format);
}

}  // namespace emovae::eval
