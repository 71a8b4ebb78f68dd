// emovae generate: one content/style pair, a batch plan CSV, or the paper's table workload.
// emovae bench generate: generated frames per second per backend.
#include <chrono>
#include <cstdio>
#include <fstream>
#include <random>
#include <sstream>

#include "host/cli/commands.h"
#include "host/eval/sweep.h"
#include "host/io/atomic_file.h"
#include "host/io/input_file.h"
#include "host/run/checkpoint.h"
#include "host/run/batch_plan.h"
#include "host/run/emotion_track.h"
#include "host/run/workloads.h"

namespace emovae::cli {
namespace fs = std::filesystem;

namespace {

struct GenerateArgs {
  std::string model_path, content, style, emotion, out, plan, out_dir, clips_dir, joint_map;
  std::optional<std::string> data;
  bool table = false, sample = false, no_foot_contact = false;
  float alpha = 0.3f;
  std::optional<float> gain;  // unset: the model's own
  uint64_t seed = 1;
  nn::BackendOptions backend;
};

void write_index(const fs::path& out_dir, const std::vector<run::GenerationJob>& jobs,
                 const std::vector<motion::Motion>& motions, const data::StyleNames& styles) {
  std::ostringstream csv;
  csv << "content,style,emotion,alpha,frames,file\n";
  for (size_t i = 0; i < jobs.size(); ++i)
    csv << jobs[i].content.string() << "," << jobs[i].style.string() << "," << styles[jobs[i].emotion] << ","
        << jobs[i].alpha << "," << motions[i].frame_count << "," << jobs[i].out.filename().string() << "\n";
  io::write_table_atomically(out_dir / "index.csv", csv.str());
}

// The model of a checkpoint, refusing one that is not a style-transfer model.
// Its skeleton and rig go into `settings`.
std::unique_ptr<model::Model> load_generator_model(nn::Backend& backend, const std::string& path,
                                                   run::GenerationSettings& settings) {
  auto [model, state] = run::load_model(backend, path);
  if (!model->config().is_stylizer())
    throw std::runtime_error(path + ": is an " + model::to_string(model->config().kind) +
                             " checkpoint; generation needs a style-transfer model (emovae train)");
  settings.skeleton = state.skeleton;
  settings.rig = state.rig;
  settings.style_statistics = state.style_statistics;
  return std::move(model);
}

// The one job of `generate --content --out`: one emotion, or one along the clip (--emotion
// "normal@0,sad@1.5", or style clips --style a.bvh@0,b.bvh@2 with their emotions from their
// names or --emotion).
run::GenerationJob single_job(const GenerateArgs& a, bool style_track, const data::StyleNames& styles) {
  run::GenerationJob job{a.content, a.style, 0, a.alpha, a.out};
  const bool emotion_track = run::is_track(a.emotion);
  if (emotion_track && !a.style.empty())
    throw std::runtime_error("--emotion: a track of emotions takes the styles the model stores, not --style; give style "
                             "clips along the clip as --style a.bvh@0,b.bvh@2");
  if (emotion_track) {
    const auto keys = run::parse_track(a.emotion, "--emotion");
    const auto emotions = run::key_emotions(keys, styles, "--emotion");
    for (size_t k = 0; k < keys.size(); ++k) job.track.push_back({keys[k].seconds, {}, emotions[k], keys[k].intensity});
  } else if (style_track) {
    job.style.clear();
    for (const auto& key : run::parse_track(a.style, "--style")) {
      io::require_file(key.name, "--style", "a BVH file");
      job.track.push_back({key.seconds, key.name, run::style_emotion(key.name, a.emotion, "--style", styles), key.intensity});
    }
  } else {
    job.emotion = run::style_emotion(a.style, a.emotion, a.style.empty() ? "--emotion" : "--style", styles);
  }
  return job;
}

void run_generate(const GenerateArgs& a) {
  // Missing inputs first, before anything is read or inferred from their names.
  struct Input {
    const char* flag;
    const std::string* file;
    const char* expected;
  };
  // --style a.bvh@0,b.bvh@2: style clips along the clip (a file of that name is one clip; the
  // track's files are checked as its keys are read).
  const bool style_track = !a.style.empty() && !fs::exists(a.style) && run::is_track(a.style);
  const std::string no_file;
  for (const Input& in : {Input{"--model", &a.model_path, "a checkpoint"}, {"--content", &a.content, "a BVH file"},
                          {"--style", style_track ? &no_file : &a.style, "a BVH file"},
                          {"--batch-plan", &a.plan, "a CSV batch plan"},
                          {"--joint-map", &a.joint_map, "a JSON joint map"}})
    if (!in.file->empty()) io::require_file(*in.file, in.flag, in.expected);
  auto backend = open_backend(a.backend);
  run::GenerationSettings settings{a.sample, a.seed, "", a.gain};
  auto model = load_generator_model(*backend, a.model_path, settings);
  settings.joint_map = a.joint_map;
  settings.foot_contact = !a.no_foot_contact;
  settings.tell = [](const std::string& text) { std::fprintf(stderr, "%s", text.c_str()); };
  std::vector<run::GenerationJob> jobs;
  fs::path out_dir;
  if (a.table || !a.plan.empty()) {
    if (a.out_dir.empty()) throw std::runtime_error("--batch-plan and --table write into --out-dir DIR");
    out_dir = a.out_dir;
    fs::create_directories(out_dir);
    if (a.table) {
      const auto index = motion::scan_dataset(motion::data_root(a.data));
      for (auto& t : run::table_workload(index, model->config().styles, out_dir, a.alpha)) jobs.push_back(t.job);
    } else {
      jobs = run::read_batch_plan(a.plan, out_dir, a.alpha, a.emotion, model->config().styles, a.clips_dir);
    }
  } else {
    // --emotion without --style: the style the model stores for that emotion, no clip needed.
    if (a.content.empty() || (a.style.empty() && a.emotion.empty()) || a.out.empty())
      throw std::runtime_error("give --content, --out and --style or --emotion (or --batch-plan / --table with --out-dir)");
    jobs.push_back(single_job(a, style_track, model->config().styles));
  }
  auto start = std::chrono::steady_clock::now();
  auto motions = run::generate(*model, jobs, settings);
  double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  size_t frames = 0;
  for (const auto& m : motions) frames += m.frame_count;
  if (!out_dir.empty()) write_index(out_dir, jobs, motions, model->config().styles);
  std::fprintf(stderr, "%zu clip(s), %zu frames generated in %.2f s on %s%s\n", motions.size(), frames, seconds,
               backend->describe().c_str(), out_dir.empty() ? "" : (", index: " + (out_dir / "index.csv").string()).c_str());
}

}  // namespace

void add_generate_command(CLI::App& app) {
  auto* command = app.add_subcommand("generate", "Give a content motion the emotion of a style motion");
  auto a = std::make_shared<GenerateArgs>();
  command->add_option("--model", a->model_path, "style-transfer checkpoint (emovae train)")->required();
  command->add_option("--content", a->content, "the motion to keep (BVH)");
  command->add_option("--style", a->style, "an example of the emotion (BVH; without it, --emotion takes the style the model stores for that emotion); "
                      "style clips along the clip: a.bvh@0,b.bvh@2 (keys at seconds, a.bvh*0.5@0 for an intensity, "
                      "linear between keys)");
  command->add_option("--emotion", a->emotion,
                      "the style's label, one of the model's styles (Bandai-Namco-1: its emotions; default: from the "
                      "style file's name); or emotions along the clip without --style: \"normal@0,sad@1.5,happy*0.5@4\" "
                      "(keys at seconds, each an emotion and an intensity *g, default --gain; linear between keys, held "
                      "before the first and after the last; normal: the content as it is)");
  // Alpha and gain are checked where generation starts (run::generate), for Python alike.
  command->add_option("--alpha", a->alpha, "AdaIN blend in [0, 1]: 0 keeps the content's latents, 1 takes the style's statistics")
      ->capture_default_str();
  command->add_option("--gain", a->gain,
                      "a residual model's change, added this many times, in [0, 10] (default: the model's own; 1: as trained)");
  command->add_option("--joint-map", a->joint_map,
                      "clips on another skeleton than the model's are retargeted onto it and back by a joint map, built in "
                      "(Mixamo, CMU, mocapbank, Bandai-Namco) or guessed from the names, and printed; this JSON file gives "
                      "it instead, for every clip not on the model's skeleton (style clips too): an object from the "
                      "model's joint names to the clip's, null for a joint the clip lacks");
  command->add_flag("--no-foot-contact", a->no_foot_contact,
                    "keep the content's root path as it is: by default the hips follow the generated legs and IK holds "
                    "each foot where the content plants it");
  command->add_flag("--sample", a->sample, "sample the latents (mu + sigma eps) instead of taking the means");
  command->add_option("--seed", a->seed, "seed of --sample")->capture_default_str();
  command->add_option("--out", a->out, "output BVH (single pair)");
  command->add_option("--batch-plan", a->plan,
                     "CSV of pairs with a header: content,style[,emotion][,alpha][,out] (empty fields take the flags' values)");
  command->add_option("--clips-dir", a->clips_dir, "where the batch plan's relative paths start (default: the plan's folder)");
  command->add_flag("--table", a->table, "the data set's table workload: on Bandai-Namco-1 the paper's Table 3 (14 contents x every "
                    "angry/happy/sad/tired motion), elsewhere each content's first neutral take x every take in the model's styles");
  command->add_option("--data", a->data, "data set folder, for --table (default: EMOVAE_DATA)");
  command->add_option("--out-dir", a->out_dir, "output folder for --batch-plan / --table (BVH files and index.csv)");
  add_backend_options(*command, a->backend);
  command->callback([a] { run_generate(*a); });
}

void add_bench_generate(CLI::App& bench) {
  auto* command = bench.add_subcommand("generate", "Generated frames per second, both backends, 1k/10k/100k frames");
  auto options = std::make_shared<nn::BackendOptions>();
  auto sizes = std::make_shared<std::vector<uint32_t>>(std::vector<uint32_t>{1000, 10000, 100000});
  auto kinds = std::make_shared<std::vector<std::string>>(std::vector<std::string>{"cpu", "vulkan"});
  auto variant = std::make_shared<std::string>("paper");
  command->add_option("--device", options->device, "Vulkan device index or name substring");
  command->add_option("--threads", options->threads, "threads of the cpu backend (default: all cores)");
  command->add_option("--frames", *sizes, "content clip lengths to time")->delimiter(',');
  command->add_option("--backends", *kinds, "backends to run, in order")->delimiter(',');
  command->add_option("--variant", *variant, "the model variant to time (emovae sweep's names; the temporal model: temporal)");
  command->callback([options, sizes, kinds, variant] {
    const model::ModelConfig config = eval::parse_variants({*variant}).front().config;
    std::printf("%s (%s)\n\n| backend | frames | seconds (median of 3) | frames/s |\n|---|---|---|---|\n", variant->c_str(),
                model::to_string(config.kind).c_str());
    for (const std::string& kind : *kinds) {
      nn::BackendOptions o = *options;
      o.kind = kind;
      auto backend = nn::make_backend(o);
      std::fprintf(stderr, "%s\n", backend->describe().c_str());
      model::Model model(*backend, config);
      model.parameters().initialize(1);
      model::Generator generator(model);
      for (uint32_t frames : *sizes) {
        // One content clip of `frames` frames and a style clip of 300 (the temporal model: its
        // label alone; the style-code model: the style clip's code), the whole pipeline.
        std::mt19937 rng(frames);
        std::uniform_real_distribution<float> u(-1, 1);
        const size_t features = model.config().features;
        std::vector<float> content(size_t(frames) * features), style(300 * features);
        for (auto& v : content) v = u(rng);
        for (auto& v : style) v = u(rng);
        std::vector<double> times;
        for (int r = 0; r < 3; ++r) {
          auto start = std::chrono::steady_clock::now();
          if (config.kind == model::ModelKind::Temporal) {
            generator.stylize({content, {frames}}, model::one_hot(std::vector<uint32_t>(frames, 2), config.labels),
                              std::vector<float>(frames, 1.0f));
          } else if (config.kind == model::ModelKind::StyleCode) {
            const std::vector<float> code = generator.style_codes({style, {300}});
            std::vector<float> frame_codes;
            for (uint32_t f = 0; f < frames; ++f) frame_codes.insert(frame_codes.end(), code.begin(), code.end());
            generator.stylize_with_codes({content, {frames}}, frame_codes, std::vector<float>(frames, 1.0f));
          } else {
            std::vector<uint32_t> rows(frames);
            for (uint32_t f = 0; f < frames; ++f) rows[f] = f;
            const model::Clips base{content, {frames}};
            auto zc = generator.encode(base, 0, std::vector<uint32_t>(frames, 0));
            auto zs = generator.encode({style, {300}}, 1, std::vector<uint32_t>(300, 2));
            auto mixed = generator.mix(zc, zs, {{0, frames, 0, 300, 0.3f}});
            generator.decode(mixed, model::one_hot(std::vector<uint32_t>(frames, 2), config.labels), config.residual ? &base : nullptr,
                             config.residual ? &rows : nullptr);
          }
          times.push_back(std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count());
        }
        std::sort(times.begin(), times.end());
        std::printf("| %s | %u | %.3f | %.0f |\n", kind.c_str(), frames, times[1], frames / times[1]);
        std::fflush(stdout);
      }
    }
  });
}

}  // namespace emovae::cli
