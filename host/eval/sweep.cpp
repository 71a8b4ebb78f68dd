#include "host/eval/sweep.h"

#include "host/model/style_code.h"
#include "host/model/temporal.h"

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <fstream>
#include <map>
#include <optional>
#include <set>
#include <nlohmann/json.hpp>
#include <sstream>

#include "host/eval/evaluation.h"
#include "host/eval/protocol.h"
#include "host/eval/report.h"
#include "host/io/atomic_file.h"
#include "host/model/style_code.h"
#include "host/model/temporal.h"
#include "host/render/figure.h"
#include "host/render/plot.h"
#include "host/run/checkpoint.h"
#include "host/run/safetensors.h"
#include "host/run/step_timing.h"
#include "host/run/trainer.h"
#include "host/run/workloads.h"

namespace emovae::eval {
namespace fs = std::filesystem;

const std::vector<Variant>& builtin_variants() {
  static const std::vector<Variant> variants = [] {
    using model::Objective;
    auto make = [](std::string name, Objective objective, float weight, uint32_t window, bool residual) {
      model::ModelConfig c;
      c.objective = objective;
      c.mixed_weight = weight;
      c.window = window;
      c.residual = residual;
      return Variant{std::move(name), c};
    };
    const Variant residual = make("residual-weak-0", Objective::WeakPairs, 0.0f, 1, true);
    const Variant residual_01 = make("residual-weak-0.1", Objective::WeakPairs, 0.1f, 1, true);
    // Residual models generating with another gain: trained once, under the base variant's name.
    auto with_gain = [](const Variant& base, float gain) {
      char name[64];
      std::snprintf(name, sizeof name, "%s-gain%g", base.name.c_str(), gain);
      Variant v{name, base.config, base.name};
      v.config.gain = gain;
      return v;
    };
    return std::vector<Variant>{
        make("paper", Objective::Paper, 1.0f, 1, false),
        make("self", Objective::Self, 1.0f, 1, false),
        make("weak-0.1", Objective::WeakPairs, 0.1f, 1, false),
        residual,
        with_gain(residual, 1.25f),
        with_gain(residual, 1.5f),
        with_gain(residual, 2.0f),
        residual_01,
        with_gain(residual_01, 1.25f),
        make("residual-weak-0-w9", Objective::WeakPairs, 0.0f, 9, true),
        Variant{"temporal", model::ModelConfig::temporal()},
        Variant{"style-code", model::ModelConfig::style_code(), "", true, 32 * model::kStyleCodeClip},
    };
  }();
  return variants;
}

// The keys of a NAME:KEY=VALUE variant, for the messages that list them.
const std::string kVariantKeys =
    "kind (first: style-vae, temporal or style-code), objective, mixed_weight, window, residual, latent, hidden, alpha, gain, critic, critic_input, "
    "critic_training, cycle, smooth, gamma, lr, batch, feet, from";

std::vector<Variant> parse_variants(const std::vector<std::string>& specs) {
  std::vector<Variant> out;
  for (const std::string& spec : specs) {
    const auto colon = spec.find(':');
    if (colon == std::string::npos) {
      const auto& known = builtin_variants();
      auto it = std::find_if(known.begin(), known.end(), [&](const Variant& v) { return v.name == spec; });
      if (it == known.end()) {
        std::string names;
        for (const auto& v : known) names += (names.empty() ? "" : ", ") + v.name;
        throw std::invalid_argument("unknown variant '" + spec + "': expected one of " + names +
                                    ", or NAME:KEY=VALUE,... (" + kVariantKeys + ")");
      }
      out.push_back(*it);
      continue;
    }
    Variant v{spec.substr(0, colon), {}};
    if (v.name.empty() || v.name.find_first_of("/\\ ") != std::string::npos)
      throw std::invalid_argument("variant '" + spec + "': the name must be a non-empty word (it names a folder)");
    std::stringstream fields(spec.substr(colon + 1));
    std::string field;
    while (std::getline(fields, field, ',')) {
      const auto eq = field.find('=');
      const std::string key = field.substr(0, eq), value = eq == std::string::npos ? "" : field.substr(eq + 1);
      try {
        if (key == "kind") {
          const model::ModelKind kind = model::model_kind_from_string(value);
          if (kind == model::ModelKind::Evaluator) throw std::invalid_argument("the evaluator is not a style model");
          v.config = kind == model::ModelKind::Temporal    ? model::ModelConfig::temporal()
                     : kind == model::ModelKind::StyleCode ? model::ModelConfig::style_code()
                                                           : model::ModelConfig{};
          if (kind == model::ModelKind::StyleCode) v.batch = 32 * model::kStyleCodeClip;
        } else if (key == "objective") v.config.objective = model::objective_from_string(value);
        else if (key == "mixed_weight") v.config.mixed_weight = std::stof(value);
        else if (key == "window") v.config.window = uint32_t(std::stoul(value));
        else if (key == "residual") v.config.residual = value == "1" || value == "true";
        else if (key == "latent") v.config.latent = uint32_t(std::stoul(value));
        else if (key == "hidden") v.config.hidden = {uint32_t(std::stoul(value))};
        else if (key == "lr") v.config.learning_rate = std::stof(value);
        else if (key == "cycle") v.config.cycle_weight = std::stof(value);
        else if (key == "smooth") v.config.smooth_weight = std::stof(value);
        else if (key == "gamma") {
          v.config.penalty_gamma = std::stof(value);
          if (!(v.config.penalty_gamma >= 0.0f && v.config.penalty_gamma <= 100.0f))
            throw std::invalid_argument("expected an R1 weight in [0, 100]");
        }
        else if (key == "alpha") v.config.alpha = std::stof(value);
        else if (key == "gain") v.config.gain = std::stof(value);
        else if (key == "batch") v.batch = uint32_t(std::stoul(value));
        else if (key == "feet") {
          if (value != "on" && value != "off") throw std::invalid_argument("expected on or off");
          v.foot_contact = value == "on";
        }
        else if (key == "critic") v.config.critic_weight = std::stof(value);
        else if (key == "critic_input") v.config.critic_input = model::critic_input_from_string(value);
        else if (key == "critic_training") v.config.critic_training = model::critic_training_from_string(value);
        else if (key == "from") {
          const Variant source = parse_variants({value}).front();
          v.config = source.config;
          v.trained_as = source.trained_under();
        } else throw std::invalid_argument("unknown key");
      } catch (const std::exception& e) {
        throw std::invalid_argument("variant '" + spec + "': field '" + field + "': " + e.what() +
                                    " (keys: " + kVariantKeys + ")");
      }
    }
    if (v.config.window % 2 == 0) throw std::invalid_argument("variant '" + spec + "': the window must be odd");
    if (v.config.gain != 1.0f && !v.config.residual)
      throw std::invalid_argument("variant '" + spec + "': a gain other than 1 needs a residual model");
    const std::string problem = v.config.kind == model::ModelKind::Temporal    ? model::temporal_problem(v.config)
                                : v.config.kind == model::ModelKind::StyleCode ? model::style_code_problem(v.config)
                                                                               : v.config.critic_problem();
    if (!problem.empty()) throw std::invalid_argument("variant '" + spec + "': " + problem);
    out.push_back(v);
  }
  return out;
}

namespace {

// A figure a clip may lack: null in the file.
nlohmann::json optional_number(double v) { return std::isfinite(v) ? nlohmann::json(v) : nlohmann::json(); }
double optional_number(const nlohmann::json& row, size_t k) {
  return k < row.size() && !row.at(k).is_null() ? row.at(k).get<double>() : NAN;
}

nlohmann::json to_json(const std::vector<ClipScore>& clips) {
  nlohmann::json rows = nlohmann::json::array();
  for (const ClipScore& c : clips)
    rows.push_back({c.emotion, c.emotion_hit[0], c.emotion_hit[1], c.content_hit[0], c.content_hit[1], c.closeness,
                    optional_number(c.fid), optional_number(c.frame_change), optional_number(c.content_frame_change),
                    optional_number(c.skate), optional_number(c.content_skate)});
  return {{"clips", rows}};
}

std::vector<ClipScore> scores_from(const fs::path& path) {
  std::ifstream in(path);
  nlohmann::json j;
  try {
    j = nlohmann::json::parse(in);
    std::vector<ClipScore> out;
    for (const auto& row : j.at("clips")) {
      ClipScore c;
      c.emotion = row.at(0).get<uint32_t>();
      c.emotion_hit = {row.at(1).get<bool>(), row.at(2).get<bool>()};
      c.content_hit = {row.at(3).get<bool>(), row.at(4).get<bool>()};
      c.closeness = row.at(5).get<double>();
      c.fid = optional_number(row, 6);
      // Score files of sweeps before the frame changes were measured have 7 fields.
      c.frame_change = optional_number(row, 7);
      c.content_frame_change = optional_number(row, 8);
      // And before the skates were, 9.
      c.skate = optional_number(row, 9);
      c.content_skate = optional_number(row, 10);
      out.push_back(c);
    }
    return out;
  } catch (const nlohmann::json::exception& e) {
    throw std::runtime_error(path.string() + ": not a sweep score file (" + e.what() + "); delete it to score again");
  }
}

void save_scores(const fs::path& path, const std::vector<ClipScore>& clips) {
  io::write_file_atomically(path, to_json(clips).dump() + "\n");
}

std::string duration(double seconds) {
  char b[32];
  if (seconds >= 3600) std::snprintf(b, sizeof b, "%d h %02d min", int(seconds / 3600), int(seconds / 60) % 60);
  else std::snprintf(b, sizeof b, "%d min", int(std::ceil(seconds / 60)));
  return b;
}

// Epochs a checkpoint already holds (0 where there is none).
uint32_t epochs_done(const fs::path& checkpoint) {
  if (!fs::exists(checkpoint)) return 0;
  auto file = run::read_safetensors(checkpoint);
  return nlohmann::json::parse(file.metadata.at("training")).at("epoch").get<uint32_t>();
}

// One model to train and score: a variant and seed, on a fold (held out) or on all data (table).
struct Job {
  size_t variant;
  uint32_t seed;
  int fold;  // -1: the table workload, trained on all data
  fs::path checkpoint, log, scores;
};

}  // namespace

SweepResult run_sweep(nn::Backend& backend, const motion::DatasetIndex& index, const SweepOptions& o) {
  if (o.variants.empty()) throw std::invalid_argument("sweep: no variants");
  fs::create_directories(o.out_dir);
  const data::StyleNames styles = o.styles.empty() ? motion::choose_styles(index) : o.styles;
  const size_t targets = styles.size() - 1;
  const bool paper_labels = data::are_paper_styles(styles);
  const std::string target = data::target_word(styles), styled_takes = data::takes_words(styles);
  const auto folds = held_out_folds(index, styles, o.folds);
  // Every take's training data, read only where a step needs it (the time estimate, the
  // evaluator, the table's models): --list-jobs, --report and a fold's job never do.
  std::optional<run::TrainingData> all_data;
  auto all = [&]() -> const run::TrainingData& {
    if (!all_data) all_data = run::load_training_data(index, {styles, {}});
    return *all_data;
  };

  // A variant's name stands for its configuration: a changed configuration under an old name
  // is refused rather than mixed with the old runs.
  for (const Variant& v : o.variants) {
    fs::create_directories(o.out_dir / v.name);
    const fs::path config = o.out_dir / v.trained_under() / "config.json";
    fs::create_directories(config.parent_path());
    // A variant that generates with another's models is checked against that one's configuration.
    // Both as the trainer conditions them on the data's styles; a stored configuration from
    // before styles were stored reads as the paper's.
    model::ModelConfig trained = v.trained_as.empty() ? v.config : parse_variants({v.trained_as}).front().config;
    trained.set_styles(styles);
    const std::string text = trained.to_json().dump();
    if (fs::exists(config)) {
      std::ifstream in(config);
      std::string stored((std::istreambuf_iterator<char>(in)), {});
      if (model::ModelConfig::from_json(nlohmann::json::parse(stored)).to_json().dump() != text)
        throw std::runtime_error(config.string() + ": variant '" + v.name + "' would train with another configuration than (" +
                                 stored + "); give the new one another name, or delete that folder");
    } else {
      io::write_file_atomically(config, text);
    }
  }

  std::vector<Job> jobs;
  for (size_t v = 0; v < o.variants.size(); ++v)
    for (uint32_t s = 1; s <= o.seeds; ++s) {
      const std::string seed = "seed" + std::to_string(s);
      const Variant& variant = o.variants[v];
      const fs::path dir = o.out_dir / variant.name / seed;  // scores
      const fs::path models = o.out_dir / variant.trained_under() / seed;
      fs::create_directories(dir);
      fs::create_directories(models);
      if (o.table) jobs.push_back({v, s, -1, models / "full.safetensors", models / "full_loss.csv", dir / "table.json"});
      for (const Fold& f : folds) {
        const std::string k = "fold" + std::to_string(f.number);
        jobs.push_back({v, s, int(f.number), models / (k + ".safetensors"), models / (k + "_loss.csv"), dir / (k + ".json")});
      }
    }

  if (o.step == SweepStep::ListJobs) {
    std::printf("# %zu jobs: job 0 first (the evaluator and the references), then jobs 1..%zu in any order, then the report\n",
                jobs.size() + 1, jobs.size());
    std::printf("%s --job 0\n", o.command.c_str());
    for (size_t i = 0; i < jobs.size(); ++i)
      std::printf("%s --job %zu   # %s seed %u, %s\n", o.command.c_str(), i + 1, o.variants[jobs[i].variant].name.c_str(),
                  jobs[i].seed, jobs[i].fold < 0 ? "table workload" : ("fold " + std::to_string(jobs[i].fold)).c_str());
    std::printf("%s --report\n", o.command.c_str());
    return {};
  }
  if (o.step == SweepStep::Job && o.job > jobs.size())
    throw std::invalid_argument("--job " + std::to_string(o.job) + ": this sweep has jobs 0.." + std::to_string(jobs.size()) +
                                " (--list-jobs lists them)");
  const bool prepare = o.step == SweepStep::All || (o.step == SweepStep::Job && o.job == 0);
  auto scheduled = [&](size_t i) { return o.step == SweepStep::All || (o.step == SweepStep::Job && o.job == i + 1); };

  // How long the rest takes: each variant's step speed, measured now, times the pairs left.
  auto pairs_of_fold = [&](int fold) {
    uint64_t pairs = 0;
    for (const run::Clip& clip : all().clips) {
      const bool styled = data::style_position(styles, clip.style) > 0;
      const bool held = fold >= 0 && std::count(folds[fold].contents.begin(), folds[fold].contents.end(), clip.content);
      if (styled && !held) pairs += clip.count;
    }
    return pairs;
  };
  std::map<size_t, double> pairs_per_second;
  double seconds = 0;
  size_t left = 0;
  std::set<fs::path> trained;
  for (size_t i = 0; i < jobs.size() && o.step == SweepStep::All; ++i) {
    const Job& j = jobs[i];
    if (fs::exists(j.scores)) continue;
    ++left;
    if (!pairs_per_second.count(j.variant))
      pairs_per_second[j.variant] = o.variants[j.variant].batch_or(o.batch) * 1e3 /
                                    run::time_training_step(backend, o.variants[j.variant].config,
                                                            o.variants[j.variant].batch_or(o.batch), 3).wall_ms;
    // Variants that share trained models (another gain) train each one once.
    const uint32_t done = trained.insert(j.checkpoint).second ? std::min(o.epochs, epochs_done(j.checkpoint)) : o.epochs;
    seconds += double(o.epochs - done) * double(pairs_of_fold(j.fold)) / pairs_per_second[j.variant] + 15.0;
  }
  if (o.step == SweepStep::All) {
    if (epochs_done(o.out_dir / "evaluator.safetensors") < o.evaluator_epochs)
      seconds += double(o.evaluator_epochs) * double(all().frame_count()) /
                 (o.batch * 1e3 / run::time_training_step(backend, model::ModelConfig::evaluator(), o.batch, 3).wall_ms);
    std::fprintf(stderr,
                 "sweep: %zu variants x %u seeds x (%zu held-out folds%s), %u epochs each: %zu of %zu models left, about %s on %s\n",
                 o.variants.size(), o.seeds, folds.size(), o.table ? " + the table workload" : "", o.epochs, left, jobs.size(),
                 duration(seconds).c_str(), backend.describe().c_str());
  }
  const auto start = std::chrono::steady_clock::now();
  auto say = [](const std::string& line) { std::fprintf(stderr, "  %s\n", line.c_str()); };

  const fs::path evaluator_path = o.out_dir / "evaluator.safetensors", references = o.out_dir / "references.json";
  if (prepare)
    run::train_or_resume(backend, all(), model::ModelConfig::evaluator(), o.evaluator_epochs, o.batch, kEvaluatorSeed,
                         evaluator_path, o.out_dir / "evaluator_loss.csv", say);
  else if (epochs_done(evaluator_path) < o.evaluator_epochs || !fs::exists(references))
    throw std::runtime_error(o.out_dir.string() + ": job 0 (the evaluator and the references) is not done: run it first (" +
                             o.command + " --job 0)");
  // The jobs themselves; the report alone needs none of their inputs (evaluator, real clips).
  if (o.step != SweepStep::Report) {
    auto evaluator = run::load_model(backend, evaluator_path).model;
    std::fprintf(stderr, "reading and describing the real clips\n");
    const RealClips real(index, styles);
    if (!fs::exists(references)) save_scores(references, real_take_scores(real, *evaluator));

    std::map<int, std::unique_ptr<Recognizers>> recognizers;  // by fold (-1: every clip)
    std::map<int, std::unique_ptr<run::TrainingData>> data;
    for (size_t i = 0; i < jobs.size(); ++i) {
      const Job& j = jobs[i];
      if (!scheduled(i)) continue;
      if (fs::exists(j.scores)) {
        if (o.step == SweepStep::Job) std::fprintf(stderr, "job %zu is done already (%s)\n", i + 1, j.scores.c_str());
        continue;
      }
      const Variant& v = o.variants[j.variant];
      std::fprintf(stderr, "[%zu/%zu] %s seed %u, %s\n", i + 1, jobs.size(), v.name.c_str(), j.seed,
                   j.fold < 0 ? "all data (table workload)" : ("fold " + std::to_string(j.fold)).c_str());
      if (!data[j.fold])
        data[j.fold] = std::make_unique<run::TrainingData>(
            j.fold < 0 ? all() : run::load_training_data(index, {styles, folds[j.fold].contents}));
      run::train_or_resume(backend, *data[j.fold], v.config, o.epochs, v.batch_or(o.batch), j.seed, j.checkpoint, j.log, say);
      auto [model, state] = run::load_model(backend, j.checkpoint);
      if (!recognizers[j.fold])
        recognizers[j.fold] = std::make_unique<Recognizers>(
            j.fold < 0 ? real.recognizers([](size_t) { return true; })
                       : real.recognizers([&](size_t k) { return !withheld(real, k, folds[j.fold]); }));
      std::vector<run::GenerationJob> work;
      if (j.fold < 0)
        for (const auto& t : run::table_workload(index, styles, {}, o.alpha)) work.push_back(t.job);
      else
        work = held_out_jobs(index, styles, folds[j.fold], o.alpha);
      save_scores(j.scores, generate_and_score(*model, state.skeleton, *evaluator, real, work, *recognizers[j.fold], v.generation()));
    }
    if (left)
      std::fprintf(stderr, "sweep: %zu models in %s\n", left,
                   duration(std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count()).c_str());
  }
  SweepResult result;
  result.real_takes_held_out = result.real_takes_table = summarize(scores_from(references), targets);
  if (o.step == SweepStep::Job) return result;
  size_t done = 0;
  for (const Job& j : jobs) done += fs::exists(j.scores);

  // Figures per variant and seed: the held-out folds' clips together, and the table's.
  for (size_t v = 0; v < o.variants.size(); ++v) {
    VariantResult r{o.variants[v].name, {}, {}};
    for (uint32_t s = 1; s <= o.seeds; ++s) {
      // A seed counts where all its jobs are done: a held-out figure needs every fold.
      std::vector<ClipScore> held, table;
      bool held_done = true, table_done = true;
      for (const Job& j : jobs)
        if (j.variant == v && j.seed == s) {
          bool& complete = j.fold < 0 ? table_done : held_done;
          std::vector<ClipScore>& into = j.fold < 0 ? table : held;
          if (!fs::exists(j.scores)) {
            complete = false;
            continue;
          }
          const auto scores = scores_from(j.scores);
          into.insert(into.end(), scores.begin(), scores.end());
        }
      if (held_done) r.held_out.push_back(summarize(held, targets));
      if (o.table && table_done) r.table.push_back(summarize(table, targets));
    }
    result.variants.push_back(std::move(r));
  }

  // frontier.csv, the frontier pictures, report.md.
  const auto names = figure_names(target);
  std::ostringstream csv, md;
  csv << "variant,workload,seeds";
  for (const auto& n : names) csv << "," << n << " mean," << n << " low," << n << " high";
  csv << "\n";
  auto csv_row = [&](const std::string& name, const std::string& workload, const std::vector<Figures>& seeds) {
    csv << name << "," << workload << "," << seeds.size();
    for (const Spread& s : figure_spreads(seeds)) csv << "," << s.mean << "," << s.low << "," << s.high;
    csv << "\n";
  };
  auto md_table = [&](const std::string& title, bool held_out) {
    md << "\n## " << title << "\n\n| variant | seeds";
    for (const auto& n : names) md << " | " << n;
    md << " |\n|---|---|";
    for (size_t k = 0; k < names.size(); ++k) md << "---|";
    md << "\n";
    auto row = [&](const std::string& name, const std::vector<Figures>& seeds) {
      md << "| " << name << " | " << seeds.size();
      const auto sp = figure_spreads(seeds);
      for (size_t k = 0; k < sp.size(); ++k) md << " | " << figure_text(k, sp[k]);
      md << " |\n";
    };
    for (const auto& r : result.variants)
      if (!(held_out ? r.held_out : r.table).empty()) row(r.name, held_out ? r.held_out : r.table);
    row("reference: real " + styled_takes, {held_out ? result.real_takes_held_out : result.real_takes_table});
  };
  for (const auto& r : result.variants) {
    if (!r.held_out.empty()) csv_row(r.name, "held-out", r.held_out);
    if (o.table && !r.table.empty()) csv_row(r.name, "table", r.table);
  }
  csv_row("reference: real " + styled_takes, "held-out", {result.real_takes_held_out});
  io::write_table_atomically(o.out_dir / "frontier.csv", csv.str());

  const std::string format = render::checked_format(o.format);
  for (int rec = 0; rec < kRecognizers; ++rec) {
    std::vector<render::RangePoint> points;
    for (const auto& r : result.variants) {
      if (r.held_out.empty()) continue;
      std::vector<double> e, c;
      for (const auto& f : r.held_out) {
        e.push_back(100 * mean_of(f.emotion[rec]));
        c.push_back(100 * mean_of(f.content[rec]));
      }
      const Spread se = spread(e), sc = spread(c);
      points.push_back({r.name, sc.mean, se.mean, sc.low, sc.high, se.low, se.high, false});
    }
    const Figures& t = result.real_takes_held_out;
    points.push_back({"real " + styled_takes, 100 * mean_of(t.content[rec]), 100 * mean_of(t.emotion[rec]),
                      100 * mean_of(t.content[rec]), 100 * mean_of(t.content[rec]), 100 * mean_of(t.emotion[rec]),
                      100 * mean_of(t.emotion[rec]), true});
    render::render_frontier(points,
                            "held-out contents: " + target + " against content (" + recognizer_name(rec) + " recognizer)",
                            "content recognised (%)", "target " + target + " recognised (%)",
                            o.out_dir / ("frontier_" + std::string(recognizer_name(rec)) + "." + format));
  }
  md << "# Sweep: " << o.variants.size() << " variants, " << o.seeds << " seeds, " << o.epochs << " epochs, "
     << folds.size() << " held-out folds\n\nFolds (contents whose " << styled_takes << " each model never saw):";
  for (const Fold& f : folds) {
    md << " {";
    for (size_t k = 0; k < f.contents.size(); ++k) md << (k ? ", " : "") << f.contents[k];
    md << "}";
  }
  md << ".\nEach figure: mean over seeds, range in brackets; shares are means over the "
     << (paper_labels ? "four target emotions" : std::to_string(targets) + " target styles") << ".\n";
  if (done < jobs.size())
    md << "\nPartial: " << done << " of " << jobs.size() << " model jobs done; a seed's figures count once all its jobs are.\n";
  md_table("Held-out contents (the figures that choose a model)", true);
  if (o.table)
    md_table(paper_labels ? "The paper's table workload (in-sample for the 10 contents with emotional takes)"
                          : "The table workload (in-sample)",
             false);
  // The choice: the most held-out "both" (mean of the two recognizers) among the variants whose
  // held-out FID stays below the real takes'.
  const double fid_bar = figure_values(result.real_takes_held_out).back();
  std::string best;
  double best_both = -1;
  for (const auto& r : result.variants) {
    if (r.held_out.empty()) continue;
    const auto sp = figure_spreads(r.held_out);
    const double both = (sp[2].mean + sp[5].mean) / 2, fid = sp.back().mean;
    if (fid < fid_bar && both > best_both) {
      best_both = both;
      best = r.name;
    }
  }
  char choice[160];
  std::snprintf(choice, sizeof choice, "%s (%.1f%%)", best.c_str(), 100 * best_both);
  md << "\nChosen by the rule (most held-out 'both', mean of the two recognizers, with FID below the real takes' "
     << fid_bar << "): " << (best.empty() ? "none qualifies" : choice) << "\n";
  io::write_table_atomically(o.out_dir / "report.md", md.str());

  // report.html: the tables, the frontier pictures, and what the chosen variant's seed-1 model
  // (trained on all data where the table workload ran, else without the first fold) does on the
  // contents that have no emotional take.
  const Variant& shown = *std::find_if(o.variants.begin(), o.variants.end(), [&](const Variant& v) {
    return v.name == best || (best.empty() && &v == &o.variants.front());
  });
  const fs::path shown_model = o.out_dir / shown.trained_under() / "seed1" / (o.table ? "full.safetensors" : "fold0.safetensors");
  std::vector<render::ReportPicture> pictures;
  for (int rec = 0; rec < kRecognizers; ++rec)
    pictures.push_back({"held-out contents: " + target + " against content, " + recognizer_name(rec) +
                            " recognizer (means over seeds, ranges as bars)",
                        o.out_dir / ("frontier_" + std::string(recognizer_name(rec)) + "." + format)});
  if (fs::exists(shown_model)) {
    auto [model, state] = run::load_model(backend, shown_model);
    const auto sheets = draw_change_sheets(*model, state.skeleton, index, o.out_dir, format, shown.generation());
    pictures.insert(pictures.begin(), sheets.begin(), sheets.end());
    write_report_html(o.out_dir / "report.html", "emovae sweep (clips: " + shown.name + ", seed 1)", md.str(), pictures, *model,
                      state.skeleton, index, shown.generation());
  } else {
    render::write_report_page(o.out_dir / "report.html", "emovae sweep", md.str(), pictures, {});  // its job is not done yet
  }
  return result;
}

}  // namespace emovae::eval
