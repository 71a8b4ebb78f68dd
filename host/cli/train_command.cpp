// emovae train / train-evaluator: train a model on the data set, with checkpoints and resume.
#include <csignal>
#include <optional>
#include <cstdio>
#include <unistd.h>

#include "host/cli/commands.h"
#include "host/eval/sweep.h"
#include "host/io/file_lock.h"
#include "host/motion/dataset.h"
#include "host/run/trainer.h"

namespace emovae::cli {
namespace {

struct TrainArgs {
  std::optional<std::string> data;
  std::string out;
  std::optional<std::string> resume, log;
  uint32_t epochs = 20, batch = 256, checkpoint_every = 5;
  uint64_t seed = 1;
  // The style-transfer model: a named variant, then any of its settings overridden.
  // Unset settings come from the checkpoint when resuming, else from the default variant.
  std::optional<std::string> variant;
  model::ModelOverrides overrides;
  std::vector<std::string> hold_out;
  StyleArgs styles;
  nn::BackendOptions backend;
};

std::string duration_text(double seconds) {
  char buf[32];
  if (seconds >= 3600) std::snprintf(buf, sizeof buf, "%dh%02dm", int(seconds / 3600), int(seconds / 60) % 60);
  else if (seconds >= 60) std::snprintf(buf, sizeof buf, "%dm%02ds", int(seconds / 60), int(seconds) % 60);
  else std::snprintf(buf, sizeof buf, "%.0fs", seconds);
  return buf;
}

void run_training(const TrainArgs& a, model::ModelKind kind) {
  a.overrides.check_ranges();  // before minutes of loading
  // Two runs writing one checkpoint would each replace the other's: the second is refused.
  const io::FileLock lock(a.out, "training into");
  auto root = motion::data_root(a.data);
  auto index = motion::scan_dataset(root);
  const std::optional<model::ModelConfig> stored =
      a.resume ? std::optional(run::checkpoint_config(*a.resume)) : std::nullopt;
  // A resumed style model keeps its own styles unless told others (which the trainer refuses).
  const bool stored_styles = stored && kind == model::ModelKind::StyleVae && !a.styles.given();
  run::TrainingData data =
      run::load_training_data(index, {stored_styles ? stored->styles : chosen_styles(a.styles, index), a.hold_out});
  auto backend = open_backend(a.backend);
  auto configure = [&](model::ModelConfig config) {
    if (a.variant) config = eval::parse_variants({*a.variant}).front().config;
    return a.overrides.applied_to(config);
  };
  model::ModelConfig config;
  if (stored) {
    // The checkpoint's configuration rules; flags that disagree are an error, not a silent override.
    const nlohmann::json asked = configure(*stored).to_json(), had = stored->to_json();
    for (const auto& [key, value] : asked.items())
      if (had.at(key) != value)
        throw std::runtime_error(*a.resume + ": the checkpoint's model has " + key + " " + had.at(key).dump() +
                                 ", the command line asks for " + value.dump());
    config = *stored;
  } else {
    config = run::conditioned_on(configure(kind == model::ModelKind::StyleVae
                                               ? eval::parse_variants({eval::kDefaultVariant}).front().config
                                               : model::ModelConfig::evaluator()),
                                 data);
  }
  model::Model model(*backend, config);
  run::TrainOptions options;
  options.epochs = a.epochs;
  options.batch = a.batch;
  options.seed = a.seed;
  options.out = a.out;
  if (a.resume) options.resume = *a.resume;
  if (a.log) options.log = *a.log;
  options.checkpoint_every = std::max(1u, a.checkpoint_every);
  run::Trainer trainer(model, data, options);
  std::fprintf(stderr, "%s on %s: %zu parameters, %llu pairs per epoch, batch %u, epochs %u..%u\n",
               model::to_string(config.kind).c_str(), backend->describe().c_str(), model.parameters().count(),
               (unsigned long long)run::pairs_per_epoch(data, config.kind), trainer.state().batch,
               trainer.state().epoch + 1, a.epochs);
  if (kind == model::ModelKind::StyleVae)
    std::fprintf(stderr, "conditioned on %s (neutral: %s)\n", data::styled_list(config.styles).c_str(), config.styles[0].c_str());
  if (const auto& critic = trainer.critic()) std::fprintf(stderr, "%s\n", run::critic_summary(*critic).c_str());

  const bool terminal = ::isatty(STDERR_FILENO);
  const uint64_t epoch_pairs = run::pairs_per_epoch(data, config.kind);
  trainer.on_progress = [&](uint32_t epoch, double fraction, double pairs_per_second, const std::vector<float>& terms) {
    if (!terminal) return;
    double remaining = ((a.epochs - epoch) + (1 - fraction)) * double(epoch_pairs) / pairs_per_second;
    std::fprintf(stderr, "\repoch %u/%u %3.0f%%  loss %.5f  %.0f pairs/s  ETA %s   ", epoch, a.epochs, fraction * 100,
                 model::total_loss(config, terms), pairs_per_second, duration_text(remaining).c_str());
  };
  const auto names = model::loss_names(config);
  trainer.on_epoch = [&](const run::EpochRecord& r) {
    std::string terms;
    for (size_t k = 0; k < names.size(); ++k) terms += " " + names[k] + " " + std::to_string(r.terms[k]);
    double remaining = (a.epochs - r.epoch) * r.seconds;
    std::fprintf(stderr, "%sepoch %u/%u  loss %.5f %s  %.0f pairs/s  %.1fs  ETA %s\n", terminal ? "\r" : "", r.epoch,
                 a.epochs, r.total, terms.c_str(), r.pairs_per_second, r.seconds, duration_text(remaining).c_str());
  };
  std::signal(SIGINT, [](int) { run::Trainer::request_stop(); });
  trainer.run();
  std::signal(SIGINT, SIG_DFL);
  if (trainer.interrupted())
    std::fprintf(stderr, "\ninterrupted at step %llu: checkpoint saved to %s; continue with --resume %s\n",
                 (unsigned long long)trainer.state().step, a.out.c_str(), a.out.c_str());
  else
    std::fprintf(stderr, "saved %s\n", a.out.c_str());
}

void add_train(CLI::App& app, const char* name, const char* description, model::ModelKind kind) {
  auto* command = app.add_subcommand(name, description);
  auto a = std::make_shared<TrainArgs>();
  command->add_option("--data", a->data, "data set folder (default: EMOVAE_DATA)");
  command->add_option("--out", a->out, "checkpoint to write (safetensors)")->required();
  command->add_option("--epochs", a->epochs, "train until this many epochs are complete")->capture_default_str();
  command->add_option("--batch", a->batch, "pairs per step")->capture_default_str()->check(CLI::Range(1u, 65536u));
  command->add_option("--seed", a->seed, "seed of initialisation, shuffling and sampling")->capture_default_str();
  command->add_option("--resume", a->resume, "continue from this checkpoint");
  command->add_option("--log", a->log, "loss terms per epoch (CSV)");
  command->add_option("--checkpoint-every", a->checkpoint_every, "epochs between checkpoints")->capture_default_str();
  // Unset, these come from the variant (or the checkpoint); the variants keep the paper's values.
  const model::ModelConfig paper;
  auto with_default = [](const char* what, float value) {
    char text[96];
    std::snprintf(text, sizeof text, "%s (default %g)", what, value);
    return std::string(text);
  };
  command->add_option("--lr", a->overrides.learning_rate, with_default("Adam learning rate", paper.learning_rate));
  command->add_option("--beta", a->overrides.beta, with_default("weight of the KL terms", paper.beta));
  if (kind == model::ModelKind::StyleVae) {
    // The ranges of these settings are checked by ModelOverrides::applied_to, for Python alike.
    command->add_option("--alpha", a->overrides.alpha, with_default("AdaIN blend in the mixed objective", paper.alpha));
    command->add_option("--variant", a->variant,
                        std::string("the model and objective, by the names of emovae sweep (default ") + eval::kDefaultVariant +
                            "; paper: the paper's)");
    command->add_option("--objective", a->overrides.objective,
                        "instead of the variant's: paper (the paper's mixed term), self (no mixed term) or weak-pairs")
        ->check(CLI::IsMember({"paper", "self", "weak-pairs"}));
    command->add_option("--mixed-weight", a->overrides.mixed_weight, "instead of the variant's: weight of the mixed term's content targets");
    command->add_option("--critic-weight", a->overrides.critic_weight,
                        "instead of the variant's: weight of the window critic's term (0: none; residual decoder, "
                        "docs/method.md; a style-code model: its adversary's term)");
    command->add_option("--critic-input", a->overrides.critic_input,
                        "instead of the variant's: what the critic reads, frames (generated frames), change (the "
                        "decoder's change, against the weak pairs' changes), velocities (frames beside their "
                        "frame-to-frame change) or pairs (the normal frame beside the frame that stands for it)")
        ->check(CLI::IsMember({"frames", "change", "velocities", "pairs"}));
    command->add_option("--critic-training", a->overrides.critic_training,
                        "instead of the variant's: frozen (trained before the model) or adversarial (also trained "
                        "beside it, every step, against the generated windows; frames, velocities or pairs)")
        ->check(CLI::IsMember({"frozen", "adversarial"}));
    command->add_option("--cycle-weight", a->overrides.cycle_weight,
                        "instead of the variant's (a temporal or style-code model): weight of the cycle term, the "
                        "stylised clip back in its own style");
    command->add_option("--smooth-weight", a->overrides.smooth_weight,
                        "instead of the variant's (a temporal or style-code model): weight of the smoothness term, "
                        "the frame-to-frame change of the change it adds");
    command->add_option("--penalty-gamma", a->overrides.penalty_gamma,
                        "instead of the variant's (a style-code model with its adversary): R1's weight, the penalty "
                        "on the critic's gradient at real windows (0: none)");
    command->add_flag_callback("--residual", [a] { a->overrides.residual = true; },
                               "instead of the variant's: the decoder adds a change to the content frames");
    command->add_flag_callback("--no-residual", [a] { a->overrides.residual = false; },
                               "instead of the variant's: the decoder outputs the frame itself");
    command->add_option("--hold-out", a->hold_out, "contents whose styled (Bandai-Namco-1: emotional) takes are left out of training")
        ->delimiter(',');
    add_style_options(*command, a->styles);
  }
  command->add_option("--window", a->overrides.window, "instead of the variant's: frames each encoder sees (odd; 1: the paper)")
      ->check([](const std::string& v) { return std::stoul(v) % 2 == 1 ? "" : "the window must be an odd count of frames"; });
  add_backend_options(*command, a->backend);
  command->callback([a, kind] { run_training(*a, kind); });
}

}  // namespace

void add_train_commands(CLI::App& app) {
  add_train(app, "train", "Train the style-transfer VAE", model::ModelKind::StyleVae);
  add_train(app, "train-evaluator", "Train the evaluator VAE (all frames of the data set)", model::ModelKind::Evaluator);
}

}  // namespace emovae::cli
