// emovae bench train: pairs per second of the whole training step (forward, losses, backward,
// Adam: one submit per batch) for batch 64, 256 and 1024 on each backend, in one run, as a
// table; with the fixed cost of the step's dispatches on the Vulkan backend. --profile adds the
// time of each op of the step at batch 256 (device time on Vulkan). --load N times every row a
// second time with N busy threads beside it (what another program on the cores does to us).
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <map>
#include <random>
#include <thread>

#include "host/cli/commands.h"
#include "host/model/vae.h"
#include "host/nn/allocations.h"

namespace emovae::cli {
namespace {

using Clock = std::chrono::steady_clock;

double median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  return v[v.size() / 2];
}

// An op label's share of the step: how often it runs per step and its mean time per step.
struct OpShare {
  std::string label;
  int per_step = 0;
  double ms = 0;
};

struct StepTiming {
  double wall_ms, device_ms;
  size_t dispatches, copies, barriers;
  uint64_t upload_bytes;     // host to device, per step
  std::vector<OpShare> ops;  // when profiling
};

// Adds one replay's op times, merged by label, to `shares` (in order of first appearance).
void add_profile(const std::vector<nn::OpTime>& replay, int replays, std::vector<OpShare>& shares) {
  std::map<std::string, size_t> index;
  for (size_t i = 0; i < shares.size(); ++i) index[shares[i].label] = i;
  std::map<std::string, int> seen;
  for (const nn::OpTime& op : replay) {
    auto [it, fresh] = index.try_emplace(op.label, shares.size());
    if (fresh) shares.push_back({op.label});
    OpShare& share = shares[it->second];
    share.ms += op.ms / replays;
    share.per_step = std::max(share.per_step, ++seen[op.label]);
  }
}

// A training step at batch `batch` on random frames, timed as the trainer runs it: one step
// queued behind the one running (the median over rounds of 8 steps). With profiling on, also
// each op's device time in the last replays.
StepTiming time_step(nn::Backend& backend, uint32_t batch, int repeats) {
  const model::ModelConfig config;
  model::Model model(backend, config);
  model.parameters().initialize(1);
  nn::Allocations memory(backend);
  const uint32_t frames = 4096;
  std::mt19937 rng(1);
  std::uniform_real_distribution<float> u(-1, 1);
  std::vector<float> values(size_t(frames) * config.features);
  for (auto& v : values) v = u(rng);
  const nn::Tensor table = memory.alloc(frames, config.features);
  backend.write(table, values);
  const nn::Tensor ring = memory.alloc(32, uint32_t(model::loss_names(config).size()), nn::HostAccess::Result);
  model::TrainingStep step(model, batch, table, ring);
  std::uniform_int_distribution<uint32_t> row(0, frames - 1);
  auto references = [&](uint32_t count) {
    std::vector<uint32_t> refs;
    for (uint32_t r = 0; r < count; ++r) refs.insert(refs.end(), {row(rng), 0, frames - 1});
    return refs;
  };
  for (int set = 0; set < 2; ++set) {
    auto& in = step.inputs(set);
    backend.write_indices(in.frames, references(in.frames.rows));
    backend.write(in.encoder_labels, std::vector<float>(in.encoder_labels.elements(), 1.0f));
    backend.write(in.decoder_labels, std::vector<float>(in.decoder_labels.elements(), 1.0f));
    backend.write_indices(in.mixed_targets, references(batch));
    backend.write(in.mixed_weights, std::vector<float>(batch, 1.0f));
    backend.write_control(in.control, {1, 0, 1e-4f, 0.1f, 0.001f});
  }
  for (int i = 0; i < 4; ++i) backend.run(step.plan(i % 2));  // warm-up: first touch of memory
  std::vector<double> per_step, device;
  std::vector<OpShare> ops;
  const int in_round = 8;
  for (int i = 0; i < repeats; ++i) {
    auto start = Clock::now();
    for (int k = 0; k < in_round; ++k) {
      backend.wait(step.plan(k % 2));
      backend.write_control(step.inputs(k % 2).control, {1, uint64_t(k), 1e-4f, 0.1f, 0.001f, uint32_t(k)});
      backend.submit(step.plan(k % 2));
    }
    backend.wait(step.plan(0));
    backend.wait(step.plan(1));
    per_step.push_back(std::chrono::duration<double, std::milli>(Clock::now() - start).count() / in_round);
    device.push_back(backend.stats(step.plan(1)).device_ms);
    add_profile(backend.profile(step.plan(1)), repeats, ops);
  }
  auto stats = backend.stats(step.plan(0));
  return {median(per_step), median(device), stats.dispatches, stats.copies, stats.barriers, stats.upload_bytes, std::move(ops)};
}

void print_profile(const std::string& kind, uint32_t batch, std::vector<OpShare> ops) {
  double total = 0;
  for (const OpShare& op : ops) total += op.ms;
  std::sort(ops.begin(), ops.end(), [](const OpShare& a, const OpShare& b) { return a.ms > b.ms; });
  std::printf("\nprofile: %s, batch %u, %.2f ms per step in ops\n\n| op (output shape) | per step | ms per step | share |\n"
              "|---|---|---|---|\n", kind.c_str(), batch, total);
  double reductions = 0;
  for (const OpShare& op : ops) {
    std::printf("| %s | %d | %.3f | %.1f%% |\n", op.label.c_str(), op.per_step, op.ms, 100 * op.ms / total);
    for (const char* name : {"adain ", "adain_backward ", "mse ", "segment_sums "})
      if (op.label.rfind(name, 0) == 0) reductions += op.ms;
  }
  std::printf("\nreductions (adain, adain_backward, mse, segment_sums): %.3f ms per step, %.1f%% of the ops' time\n",
              reductions, 100 * reductions / total);
}

// Device time of one trivial dispatch inside a command buffer, from a plan of many.
double dispatch_overhead_ms(nn::Backend& backend) {
  nn::Tensor v = backend.alloc(4, 1), o = backend.alloc(1, 1);
  backend.begin_plan();
  const int count = 200;
  for (int i = 0; i < count; ++i) backend.segment_sums(v.row_range(0, 1), 1, 1.0f, o);
  auto plan = backend.end_plan();
  std::vector<double> ms;
  for (int i = 0; i < 10; ++i) {
    backend.run(plan);
    ms.push_back(backend.stats(plan).device_ms / count);
  }
  return median(ms);
}

// N threads that keep a core busy each until destroyed: the load of other programs.
class BusyThreads {
 public:
  explicit BusyThreads(int count) {
    for (int i = 0; i < count; ++i)
      threads_.emplace_back([this, i] {
        volatile double x = 1.0 + i;
        while (!stop_.load(std::memory_order_relaxed)) x = x * 1.0000001 + 1e-9;
      });
  }
  ~BusyThreads() {
    stop_ = true;
    for (auto& t : threads_) t.join();
  }

 private:
  std::atomic<bool> stop_{false};
  std::vector<std::thread> threads_;
};

}  // namespace

void add_bench_command(CLI::App& app) {
  auto* bench = app.add_subcommand("bench", "Benchmarks");
  bench->require_subcommand(1);
  add_bench_generate(*bench);
  auto* train = bench->add_subcommand("train", "Pairs per second of the training step, both backends, batch 64/256/1024");
  auto options = std::make_shared<nn::BackendOptions>();
  auto repeats = std::make_shared<int>(15);
  auto profile = std::make_shared<bool>(false);
  auto load = std::make_shared<int>(0);
  auto kinds = std::make_shared<std::vector<std::string>>(std::vector<std::string>{"cpu", "vulkan"});
  // cpu first: lavapipe leaves worker threads behind that slow an Eigen run after it.
  train->add_option("--backends", *kinds, "backends to run, in order")->delimiter(',');
  train->add_option("--device", options->device, "Vulkan device index or name substring");
  train->add_option("--repeats", *repeats, "timed steps per row (the median is reported)");
  train->add_flag("--profile", *profile, "also time each op of the step at batch 256 (timing adds some cost)");
  train->add_option("--load", *load, "also time each row with this many busy threads beside it")
      ->check(CLI::Range(0, 64));
  train->callback([options, repeats, kinds, profile, load] {
    std::vector<std::pair<std::string, std::vector<OpShare>>> profiles;
    const std::string loaded = *load ? " | pairs/s, " + std::to_string(*load) + " busy thread(s) beside | kept" : "";
    std::printf("| backend | batch | pairs/s | step ms (median) | device ms | dispatches | copies | barriers | host to device "
                "per step | dispatch cost%s |\n|---|---|---|---|---|---|---|---|---|---|%s\n",
                loaded.c_str(), *load ? "---|---|" : "");
    for (const std::string& kind : *kinds) {
      nn::BackendOptions o = *options;
      o.kind = kind;
      auto backend = nn::make_backend(o);
      std::fprintf(stderr, "%s\n", backend->describe().c_str());
      backend->set_profiling(*profile);
      const double per_dispatch = kind == "vulkan" ? dispatch_overhead_ms(*backend) : 0.0;
      for (uint32_t batch : {64u, 256u, 1024u}) {
        StepTiming t = time_step(*backend, batch, *repeats);
        std::string cost = "-";
        if (kind == "vulkan") {
          char buf[64];
          std::snprintf(buf, sizeof buf, "%zu x %.3f ms = %.1f%% of the step", t.dispatches, per_dispatch,
                        100.0 * t.dispatches * per_dispatch / t.wall_ms);
          cost = buf;
        }
        std::string under_load;
        if (*load) {
          BusyThreads busy(*load);
          const double loaded_ms = time_step(*backend, batch, *repeats).wall_ms;
          char buf[64];
          std::snprintf(buf, sizeof buf, " | %.0f | %.0f%%", batch / loaded_ms * 1e3, 100.0 * t.wall_ms / loaded_ms);
          under_load = buf;
        }
        std::printf("| %s | %u | %.0f | %.2f | %.2f | %zu | %zu | %zu | %llu B | %s%s |\n", kind.c_str(), batch,
                    batch / t.wall_ms * 1e3, t.wall_ms, t.device_ms, t.dispatches, t.copies, t.barriers,
                    (unsigned long long)t.upload_bytes, cost.c_str(), under_load.c_str());
        std::fflush(stdout);
        if (batch == 256 && *profile) profiles.emplace_back(kind, std::move(t.ops));
      }
    }
    std::printf("\none submit per step (the whole step is one recorded command buffer), one step queued behind the one "
                "running; host to device: the step's row indices, labels, weights and control block (the frames stay on "
                "the device); copies: those uploads, where the device's memory is not mapped by the host; dispatch "
                "cost: device time of a trivial dispatch inside a command buffer, times the step's dispatches\n");
    for (auto& [kind, ops] : profiles) print_profile(kind, 256, std::move(ops));
  });
}

}  // namespace emovae::cli
