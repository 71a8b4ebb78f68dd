// emovae evaluate: the FID table and recognition shares of a trained model.
// emovae study: the whole pipeline of the paper in one command.
#include <chrono>
#include <csignal>
#include <cstdio>

#include "host/cli/commands.h"
#include "host/eval/evaluation.h"
#include "host/motion/dataset.h"
#include "host/render/contact_sheet.h"
#include "host/render/plot.h"
#include "host/run/checkpoint.h"
#include "host/run/trainer.h"
#include "host/run/workloads.h"

namespace emovae::cli {
namespace fs = std::filesystem;

namespace {

void print_report(const eval::EvaluationReport& r, const fs::path& dir) {
  const auto& paper = eval::kPaperFidAverages;
  std::printf("FID (average over the 14 contents): angry %.3f, happy %.3f, sad %.3f, tired %.3f "
              "(paper: %.3f, %.3f, %.3f, %.3f)\n",
              r.fid_average[0], r.fid_average[1], r.fid_average[2], r.fid_average[3], paper[0], paper[1], paper[2],
              paper[3]);
  std::printf("emotion classifier, held out by content: %.1f%% of %zu real clips; content classifier, held out by "
              "style: %.1f%% of %zu\n",
              100 * r.emotion_classifier.clip_accuracy, r.emotion_classifier.clips, 100 * r.content_classifier.clip_accuracy,
              r.content_classifier.clips);
  std::printf("generated clips recognised as the target emotion: angry %.1f%%, happy %.1f%%, sad %.1f%%, tired %.1f%%\n",
              100 * r.emotion_recognised[0], 100 * r.emotion_recognised[1], 100 * r.emotion_recognised[2],
              100 * r.emotion_recognised[3]);
  std::printf("generated clips recognised as their content: angry %.1f%%, happy %.1f%%, sad %.1f%%, tired %.1f%%\n",
              100 * r.content_recognised[0], 100 * r.content_recognised[1], 100 * r.content_recognised[2],
              100 * r.content_recognised[3]);
  std::printf("tables and heat map in %s (report.md, fid.csv/md/png, recognition.csv/md)\n", dir.c_str());
}

// Trains (or resumes, or keeps) the checkpoint at `out` to `epochs` epochs.
void train_to(nn::Backend& backend, const run::TrainingData& data, model::ModelConfig config, uint32_t epochs,
              const fs::path& out, const fs::path& log, uint64_t seed) {
  run::TrainOptions options;
  options.epochs = epochs;
  options.seed = seed;
  options.out = out;
  options.log = log;
  options.checkpoint_every = std::max(1u, epochs / 10);
  if (fs::exists(out)) options.resume = out;
  model::Model model(backend, config);
  run::Trainer trainer(model, data, options);
  if (trainer.state().epoch >= epochs) {
    std::fprintf(stderr, "%s already has %u epochs: kept\n", out.c_str(), trainer.state().epoch);
    return;
  }
  auto start = std::chrono::steady_clock::now();
  trainer.on_epoch = [&](const run::EpochRecord& r) {
    if (r.epoch % std::max(1u, epochs / 20) == 0 || r.epoch == epochs)
      std::fprintf(stderr, "  %s epoch %u/%u  loss %.5f  recon %.5f  %.0f pairs/s\n", model::to_string(config.kind).c_str(),
                   r.epoch, epochs, r.total, r.terms[0], r.pairs_per_second);
  };
  std::signal(SIGINT, [](int) { run::Trainer::request_stop(); });
  trainer.run();
  std::signal(SIGINT, SIG_DFL);
  if (trainer.interrupted()) throw std::runtime_error("interrupted: " + out.string() + " saved; run the study again to resume");
  std::fprintf(stderr, "  trained %s in %.0f s\n", out.c_str(),
               std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count());
  render::plot_loss_csv(log, fs::path(log).replace_extension(".png"));
}

void kick_sheets(model::Model& model, const std::string& skeleton, const motion::DatasetIndex& index, const fs::path& dir) {
  auto kick = index.select({"normal"}, {"kick"});
  if (kick.empty()) return;
  motion::Motion content = motion::read_bvh(kick[0].bvh);
  for (const char* emotion : {"happy", "sad"}) {
    auto styles = index.select({emotion}, {"walk"});
    if (styles.empty()) styles = index.select({emotion});
    run::GenerationJob job{kick[0].bvh, styles[0].bvh, model::emotion_index(emotion), 0.3f,
                           dir / ("kick_" + std::string(emotion) + ".bvh")};
    auto generated = run::generate(model, {job}, {false, 1, skeleton});
    render::render_contact_sheet({{kick[0].name() + " (content)", &content},
                                  {"kick + " + styles[0].name() + " (generated)", &generated[0]}},
                                 {8, 0.5, 0.0, 150}, dir / ("kick_" + std::string(emotion) + ".png"));
  }
}

}  // namespace

void add_study_commands(CLI::App& app) {
  auto* evaluate = app.add_subcommand("evaluate", "The paper's FID table, and emotion/content recognition of generated clips");
  struct EvaluateArgs {
    std::string model, evaluator, out_dir = "evaluation";
    std::optional<std::string> data;
    float alpha = 0.3f;
    bool clips = false;
    nn::BackendOptions backend;
  };
  auto e = std::make_shared<EvaluateArgs>();
  evaluate->add_option("--model", e->model, "style-transfer checkpoint")->required();
  evaluate->add_option("--evaluator", e->evaluator, "evaluator checkpoint (emovae train-evaluator)")->required();
  evaluate->add_option("--data", e->data, "data set folder (default: EMOVAE_DATA)");
  evaluate->add_option("--out-dir", e->out_dir, "where the tables go")->capture_default_str();
  evaluate->add_option("--alpha", e->alpha, "AdaIN blend")->capture_default_str()->check(CLI::Range(0.0f, 1.0f));
  evaluate->add_flag("--write-clips", e->clips, "also write the generated BVH files (out-dir/clips)");
  add_backend_options(*evaluate, e->backend);
  evaluate->callback([e] {
    auto backend = nn::make_backend(e->backend);
    auto index = motion::scan_dataset(motion::data_root(e->data));
    auto [model, state] = run::load_model(*backend, e->model);
    if (model->config().kind != model::ModelKind::StyleVae)
      throw std::runtime_error(e->model + ": is an " + model::to_string(model->config().kind) + " checkpoint; --model takes the style-transfer model");
    auto evaluator = run::load_model(*backend, e->evaluator).model;
    auto report = eval::evaluate(*model, state.skeleton, *evaluator, index, {e->alpha, e->out_dir, e->clips});
    print_report(report, e->out_dir);
  });

  auto* study = app.add_subcommand("study", "The whole study: train the model and the evaluator, generate the table "
                                            "workload, evaluate, draw the kick sheets");
  struct StudyArgs {
    std::optional<std::string> data;
    uint32_t epochs = 400, evaluator_epochs = 0;
    std::string out_dir = "study";
    uint64_t seed = 1;
    nn::BackendOptions backend{"auto"};
  };
  auto s = std::make_shared<StudyArgs>();
  study->add_option("--data", s->data, "data set folder (default: EMOVAE_DATA)");
  study->add_option("--epochs", s->epochs, "epochs of the style-transfer model (the paper: 7000)")->capture_default_str();
  study->add_option("--evaluator-epochs", s->evaluator_epochs, "epochs of the evaluator (default: half of --epochs)");
  study->add_option("--out-dir", s->out_dir, "output folder; an existing one is resumed")->capture_default_str();
  study->add_option("--seed", s->seed, "seed")->capture_default_str();
  add_backend_options(*study, s->backend);
  study->callback([s] {
    auto start = std::chrono::steady_clock::now();
    const fs::path dir = s->out_dir;
    fs::create_directories(dir);
    auto backend = nn::make_backend(s->backend);
    auto index = motion::scan_dataset(motion::data_root(s->data));
    std::fprintf(stderr, "study on %s: %zu motions, output in %s\n", backend->describe().c_str(), index.motions.size(),
                 dir.c_str());
    auto data = run::load_training_data(index);
    const uint32_t evaluator_epochs = s->evaluator_epochs ? s->evaluator_epochs : std::max(1u, s->epochs / 2);
    std::fprintf(stderr, "1/4 style-transfer VAE, %u epochs\n", s->epochs);
    train_to(*backend, data, model::ModelConfig{}, s->epochs, dir / "model.safetensors", dir / "model_loss.csv", s->seed);
    std::fprintf(stderr, "2/4 evaluator VAE, %u epochs\n", evaluator_epochs);
    train_to(*backend, data, model::ModelConfig::evaluator(), evaluator_epochs, dir / "evaluator.safetensors",
             dir / "evaluator_loss.csv", s->seed + 1);
    std::fprintf(stderr, "3/4 generating the table workload and evaluating\n");
    auto [model, state] = run::load_model(*backend, dir / "model.safetensors");
    auto evaluator = run::load_model(*backend, dir / "evaluator.safetensors").model;
    auto report = eval::evaluate(*model, state.skeleton, *evaluator, index, {0.3f, dir, false});
    std::fprintf(stderr, "4/4 kick sheets\n");
    kick_sheets(*model, state.skeleton, index, dir);
    print_report(report, dir);
    std::printf("kick sheets: %s, %s; study took %.0f s\n", (dir / "kick_happy.png").c_str(), (dir / "kick_sad.png").c_str(),
                std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count());
  });
}

}  // namespace emovae::cli
