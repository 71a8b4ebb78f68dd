// emovae evaluate: the table workload's figures for trained models (one per seed).
// emovae study: train, generate, evaluate and draw, in one go, over seeds.
// emovae sweep: variants x seeds on the held-out protocol, and the frontier picture.
#include <chrono>
#include <cstdio>

#include "host/cli/commands.h"
#include "host/eval/evaluation.h"
#include "host/eval/report.h"
#include "host/eval/sweep.h"
#include "host/motion/dataset.h"
#include "host/render/figure.h"
#include "host/render/plot.h"
#include "host/run/checkpoint.h"
#include "host/run/trainer.h"
#include "host/run/workloads.h"

namespace emovae::cli {
namespace fs = std::filesystem;

namespace {

void print_summary(const std::string& report) {
  // The results table of report.md: its first lines after the title.
  std::printf("%s", report.substr(0, report.find("\n# Recognition")).c_str());
}

struct SweepArgs {
  std::optional<std::string> data;
  std::vector<std::string> variants;
  eval::SweepOptions options;
  std::string out_dir = "sweep";
  bool no_table = false, list_jobs = false, report_only = false;
  std::optional<size_t> job;
  StyleArgs styles;
  nn::BackendOptions backend;
};

// The sweep's own command line (this binary, absolute paths, every setting spelled out), to
// which --list-jobs appends --job N and --report: each line runs anywhere the folder is shared.
std::string sweep_command(const SweepArgs& w) {
  auto quoted = [](const std::string& s) {
    std::string q = "'";
    for (char c : s) q += c == '\'' ? std::string("'\\''") : std::string(1, c);
    return q + "'";
  };
  std::string c = quoted(fs::read_symlink("/proc/self/exe").string()) + " sweep --variants";
  for (const auto& v : w.variants) c += " " + quoted(v);
  const eval::SweepOptions& o = w.options;
  c += " --seeds " + std::to_string(o.seeds) + " --epochs " + std::to_string(o.epochs) + " --evaluator-epochs " +
       std::to_string(o.evaluator_epochs) + " --folds " + std::to_string(o.folds) + (w.no_table ? " --no-table" : "") +
       " --format " + o.format + " --out-dir " + quoted(fs::absolute(w.out_dir).string()) + " --data " +
       quoted(fs::absolute(motion::data_root(w.data)).string()) + " --backend " + w.backend.kind;
  if (!w.styles.styles.empty()) {
    c += " --styles ";
    for (size_t i = 0; i < w.styles.styles.size(); ++i) c += (i ? "," : "") + quoted(w.styles.styles[i]);
  }
  if (w.styles.neutral != "normal") c += " --neutral " + quoted(w.styles.neutral);
  if (!w.backend.device.empty()) c += " --device " + quoted(w.backend.device);
  if (w.backend.threads) c += " --threads " + std::to_string(w.backend.threads);
  return c;
}

}  // namespace

void add_study_commands(CLI::App& app) {
  auto* evaluate = app.add_subcommand("evaluate", "The paper's FID table, emotion and content recognition of generated "
                                                  "clips, and the references; over several models (seeds)");
  struct EvaluateArgs {
    std::vector<std::string> models;
    std::string evaluator, out_dir = "evaluation", format = "png";
    std::optional<std::string> data;
    float alpha = 0.3f;
    std::optional<float> gain;  // unset: each model's own
    bool clips = false, no_foot_contact = false;
    nn::BackendOptions backend;
  };
  auto e = std::make_shared<EvaluateArgs>();
  evaluate->add_option("--model", e->models, "style-transfer checkpoint (repeat for seeds: figures get their range)")->required();
  evaluate->add_option("--evaluator", e->evaluator, "evaluator checkpoint (emovae train-evaluator)")->required();
  evaluate->add_option("--data", e->data, "data set folder (default: EMOVAE_DATA)");
  evaluate->add_option("--out-dir", e->out_dir, "where the tables go")->capture_default_str();
  evaluate->add_option("--alpha", e->alpha, "AdaIN blend")->capture_default_str()->check(CLI::Range(0.0f, 1.0f));
  evaluate->add_option("--gain", e->gain, "a residual model's change, added this many times (default: the model's own)")
      ->check(CLI::Range(0.0f, 10.0f));
  evaluate->add_flag("--no-foot-contact", e->no_foot_contact, "generate on the content's root path as it is (emovae generate --no-foot-contact)");
  evaluate->add_option("--format", e->format, "pictures: png or svg")->capture_default_str()->check(CLI::IsMember({"png", "svg"}));
  evaluate->add_flag("--write-clips", e->clips, "also write the first model's generated BVH files (out-dir/clips)");
  add_backend_options(*evaluate, e->backend);
  evaluate->callback([e] {
    auto backend = open_backend(e->backend);
    auto index = motion::scan_dataset(motion::data_root(e->data));
    std::vector<fs::path> models(e->models.begin(), e->models.end());
    print_summary(eval::evaluate_checkpoints(*backend, index, models, e->evaluator, e->alpha,
                                             {e->gain, !e->no_foot_contact}, e->out_dir,
                                  e->clips ? fs::path(e->out_dir) / "clips" : fs::path(), e->format));
    std::printf("\ntables and pictures in %s (report.md, results, recognition, fid)\n", e->out_dir.c_str());
  });

  auto* study = app.add_subcommand("study", "The whole study: train the model (over seeds) and the evaluator, generate "
                                            "the table workload, evaluate, draw the change sheets (kick on Bandai-Namco-1)");
  struct StudyArgs {
    std::optional<std::string> data;
    uint32_t epochs = 200, evaluator_epochs = 200, seeds = 3;
    std::string out_dir = "study", variant = eval::kDefaultVariant, format = "png";
    bool retrain = false;
    StyleArgs styles;
    nn::BackendOptions backend;
  };
  auto s = std::make_shared<StudyArgs>();
  study->add_option("--data", s->data, "data set folder (default: EMOVAE_DATA)");
  study->add_option("--epochs", s->epochs, "epochs of the style-transfer model (the paper: 7000)")->capture_default_str();
  study->add_option("--evaluator-epochs", s->evaluator_epochs, "epochs of the evaluator")
      ->capture_default_str()
      ->check(CLI::Range(1u, 1000000u));
  study->add_option("--seeds", s->seeds, "models trained from seeds 1..N: figures are their mean and range")
      ->capture_default_str()
      ->check(CLI::Range(1u, 100u));
  study->add_option("--variant", s->variant, "the model and objective (emovae sweep's names, e.g. paper: the paper's)")
      ->capture_default_str();
  study->add_option("--out-dir", s->out_dir, "output folder; an existing one is resumed")->capture_default_str();
  study->add_flag("--retrain", s->retrain, "train every model of the folder again from scratch (its checkpoints and logs replaced)");
  study->add_option("--format", s->format, "pictures: png or svg")->capture_default_str()->check(CLI::IsMember({"png", "svg"}));
  add_style_options(*study, s->styles);
  add_backend_options(*study, s->backend);
  study->callback([s] {
    auto start = std::chrono::steady_clock::now();
    const fs::path dir = s->out_dir;
    fs::create_directories(dir);
    const eval::Variant variant = eval::parse_variants({s->variant}).front();
    auto backend = open_backend(s->backend);
    auto index = motion::scan_dataset(motion::data_root(s->data));
    std::fprintf(stderr, "study of '%s' on %s: %zu motions, %u seed(s), output in %s\n", variant.name.c_str(),
                 backend->describe().c_str(), index.motions.size(), s->seeds, dir.c_str());
    auto data = run::load_training_data(index, {chosen_styles(s->styles, index), {}});
    auto say = [](const std::string& line) { std::fprintf(stderr, "  %s\n", line.c_str()); };
    // --retrain: the folder's checkpoints and logs go before their training starts again.
    auto fresh = [&](const fs::path& checkpoint, const fs::path& log) {
      if (!s->retrain) return;
      fs::remove(checkpoint);
      fs::remove(log);
    };
    const std::string retrain_hint = "emovae study --retrain trains every model of its folder again";
    std::vector<fs::path> models;
    for (uint32_t seed = 1; seed <= s->seeds; ++seed) {
      const std::string stem = s->seeds == 1 ? "model" : "model_seed" + std::to_string(seed);
      models.push_back(dir / (stem + ".safetensors"));
      std::fprintf(stderr, "1/4 style-transfer VAE '%s', seed %u, %u epochs\n", variant.name.c_str(), seed, s->epochs);
      fresh(models.back(), dir / (stem + "_loss.csv"));
      if (run::train_or_resume(*backend, data, variant.config, s->epochs, 256, seed, models.back(),
                               dir / (stem + "_loss.csv"), say, retrain_hint))
        render::plot_loss_csv(dir / (stem + "_loss.csv"), dir / (stem + "_loss." + s->format));
    }
    std::fprintf(stderr, "2/4 evaluator VAE, %u epochs\n", s->evaluator_epochs);
    fresh(dir / "evaluator.safetensors", dir / "evaluator_loss.csv");
    if (run::train_or_resume(*backend, data, model::ModelConfig::evaluator(), s->evaluator_epochs, 256, eval::kEvaluatorSeed,
                             dir / "evaluator.safetensors", dir / "evaluator_loss.csv", say, retrain_hint))
      render::plot_loss_csv(dir / "evaluator_loss.csv", dir / ("evaluator_loss." + s->format));
    std::fprintf(stderr, "3/4 generating the table workload and evaluating\n");
    const std::string report =
        eval::evaluate_checkpoints(*backend, index, models, dir / "evaluator.safetensors", 0.3f, {}, dir, {}, s->format);
    std::fprintf(stderr, "4/4 change sheets and report.html\n");
    auto [model, state] = run::load_model(*backend, models.front());
    std::vector<render::ReportPicture> pictures = eval::draw_change_sheets(*model, state.skeleton, index, dir, s->format);
    std::string sheets;
    for (const auto& p : pictures) sheets += (sheets.empty() ? "; change sheets: " : ", ") + p.file.string();
    pictures.push_back({data::are_paper_styles(data.styles) ? "FID per content and emotion (the paper's Table 3), means over seeds"
                                                            : "FID per content and style, means over seeds",
                        dir / ("fid." + s->format)});
    pictures.push_back({"training loss, seed 1", dir / (models.front().stem().string() + "_loss." + s->format)});
    eval::write_report_html(dir / "report.html", "emovae study: " + variant.name, report, pictures, *model, state.skeleton,
                            index);
    print_summary(report);
    std::printf("\nreport: %s (and report.html)%s; study took %.0f s\n", (dir / "report.md").c_str(), sheets.c_str(),
                std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count());
  });

  auto* sweep = app.add_subcommand("sweep", "Model variants x seeds on the held-out protocol and the table workload, and "
                                            "the frontier of emotion against content; resumes when interrupted");
  auto w = std::make_shared<SweepArgs>();
  std::string names;
  for (const auto& v : eval::builtin_variants()) names += (names.empty() ? "" : ", ") + v.name;
  sweep->add_option("--variants", w->variants, "variants: " + names + ", or NAME:KEY=VALUE,... (see docs/method.md)")
      ->required();
  sweep->add_option("--data", w->data, "data set folder (default: EMOVAE_DATA)");
  sweep->add_option("--seeds", w->options.seeds, "seeds per variant")->capture_default_str()->check(CLI::Range(1u, 100u));
  sweep->add_option("--epochs", w->options.epochs, "epochs of each model")->capture_default_str();
  sweep->add_option("--evaluator-epochs", w->options.evaluator_epochs, "epochs of the evaluator")->capture_default_str();
  sweep->add_option("--folds", w->options.folds, "held-out folds of the contents with emotional takes")->capture_default_str();
  sweep->add_flag("--no-table", w->no_table, "only the held-out protocol (no model trained on all data)");
  sweep->add_option("--out-dir", w->out_dir, "output folder; an existing one is resumed")->capture_default_str();
  sweep->add_option("--format", w->options.format, "pictures: png or svg")->capture_default_str()->check(CLI::IsMember({"png", "svg"}));
  auto* list = sweep->add_flag("--list-jobs", w->list_jobs,
                               "print one command line per job (job 0, then 1..N in any order, on any machine sharing "
                               "--out-dir) and the report's, and exit");
  auto* job = sweep->add_option("--job", w->job, "run only this job (0: the evaluator and the references; --list-jobs)");
  auto* report = sweep->add_flag("--report", w->report_only, "only build the report, from the jobs done");
  list->excludes(job)->excludes(report);
  job->excludes(report);
  add_style_options(*sweep, w->styles);
  add_backend_options(*sweep, w->backend);
  sweep->callback([w] {
    eval::SweepOptions o = w->options;
    o.variants = eval::parse_variants(w->variants);
    o.out_dir = w->out_dir;
    o.table = !w->no_table;
    o.step = w->list_jobs ? eval::SweepStep::ListJobs
             : w->job     ? eval::SweepStep::Job
             : w->report_only ? eval::SweepStep::Report
                              : eval::SweepStep::All;
    o.job = w->job.value_or(0);
    o.command = sweep_command(*w);
    auto backend = open_backend(w->backend);
    auto index = motion::scan_dataset(motion::data_root(w->data));
    o.styles = chosen_styles(w->styles, index);
    eval::run_sweep(*backend, index, o);
    if (o.step == eval::SweepStep::All || o.step == eval::SweepStep::Report)
      std::printf("frontier: %s; report: %s (and report.html)\n", (o.out_dir / ("frontier_angles." + o.format)).c_str(),
                  (o.out_dir / "report.md").c_str());
  });
}

}  // namespace emovae::cli
