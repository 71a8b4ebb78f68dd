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
#include <sys/resource.h>
#include <thread>

#include "host/cli/commands.h"
#include "host/eval/sweep.h"
#include "host/motion/dataset.h"
#include "host/run/step_timing.h"

namespace emovae::cli {
namespace {

using Clock = std::chrono::steady_clock;

void print_profile(const std::string& kind, uint32_t batch, std::vector<run::OpShare> ops) {
  double total = 0;
  for (const run::OpShare& op : ops) total += op.ms;
  std::sort(ops.begin(), ops.end(), [](const run::OpShare& a, const run::OpShare& b) { return a.ms > b.ms; });
  std::printf("\nprofile: %s, batch %u, %.2f ms per step in ops\n\n| op (output shape) | per step | ms per step | share |\n"
              "|---|---|---|---|\n", kind.c_str(), batch, total);
  double reductions = 0;
  for (const run::OpShare& op : ops) {
    std::printf("| %s | %d | %.3f | %.1f%% |\n", op.label.c_str(), op.per_step, op.ms, 100 * op.ms / total);
    for (const char* name : {"adain ", "adain_backward ", "mse ", "segment_sums "})
      if (op.label.rfind(name, 0) == 0) reductions += op.ms;
  }
  std::printf("\nreductions (adain, adain_backward, mse, segment_sums): %.3f ms per step, %.1f%% of the ops' time\n",
              reductions, 100 * reductions / total);
}

// Device time of one trivial dispatch inside a command buffer, from a plan of many (each with
// its own output: no barriers between them).
double median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  return v[v.size() / 2];
}

double dispatch_overhead_ms(nn::Backend& backend) {
  const int count = 200;
  nn::Tensor v = backend.alloc(4, 1), o = backend.alloc(count, 1);
  backend.begin_plan();
  for (int i = 0; i < count; ++i) backend.segment_sums(v.row_range(0, 1), 1, 1.0f, o.row_range(i, 1));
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

// emovae bench load: reading and parsing a whole data set (what every command that trains or
// evaluates does first), median of a few runs, and the process's peak memory after it.
void add_bench_load(CLI::App& bench) {
  auto* command = bench.add_subcommand("load", "Seconds to read and parse every BVH file of a data set (median of 3)");
  auto data = std::make_shared<std::optional<std::string>>();
  auto repeats = std::make_shared<int>(3);
  command->add_option("--data", *data, "data set folder (default: EMOVAE_DATA)");
  command->add_option("--repeats", *repeats, "timed loads (the median is reported)")->capture_default_str()->check(CLI::Range(1, 100));
  command->callback([data, repeats] {
    const auto index = motion::scan_dataset(motion::data_root(*data));
    uintmax_t bytes = 0;
    for (const auto& m : index.motions) bytes += std::filesystem::file_size(m.bvh);
    std::vector<double> seconds;
    size_t frames = 0;
    for (int r = 0; r < *repeats; ++r) {
      const auto start = std::chrono::steady_clock::now();
      const auto motions = motion::load_motions(index.motions);
      seconds.push_back(std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count());
      frames = 0;
      for (const auto& m : motions) frames += m.frame_count;
    }
    std::sort(seconds.begin(), seconds.end());
    const double median = seconds[seconds.size() / 2];
    rusage usage{};
    getrusage(RUSAGE_SELF, &usage);
    std::printf("| data set | files | MB | frames | threads | seconds (median of %d) | MB/s | peak resident MB |\n"
                "|---|---|---|---|---|---|---|---|\n| %s | %zu | %.1f | %zu | %u | %.3f | %.0f | %.0f |\n",
                *repeats, index.root.c_str(), index.motions.size(), double(bytes) / 1e6, frames,
                std::max(1u, std::thread::hardware_concurrency()), median, double(bytes) / 1e6 / median,
                double(usage.ru_maxrss) / 1024.0);
  });
}

void add_bench_command(CLI::App& app) {
  auto* bench = app.add_subcommand("bench", "Benchmarks");
  bench->require_subcommand(1);
  add_bench_generate(*bench);
  add_bench_load(*bench);
  auto* train = bench->add_subcommand("train", "Pairs per second of the training step, both backends, batch 64/256/1024");
  auto options = std::make_shared<nn::BackendOptions>();
  auto repeats = std::make_shared<int>(15);
  auto profile = std::make_shared<bool>(false);
  auto load = std::make_shared<int>(0);
  auto variant = std::make_shared<std::string>("paper");
  auto kinds = std::make_shared<std::vector<std::string>>(std::vector<std::string>{"cpu", "vulkan"});
  train->add_option("--variant", *variant, "the model variant to time (emovae sweep's names; the temporal model: temporal)");
  // cpu first: lavapipe leaves worker threads behind that slow an Eigen run after it.
  train->add_option("--backends", *kinds, "backends to run, in order")->delimiter(',');
  train->add_option("--device", options->device, "Vulkan device index or name substring");
  train->add_option("--threads", options->threads, "threads of the cpu backend (default: all cores)");
  train->add_option("--repeats", *repeats, "timed steps per row (the median is reported)");
  train->add_flag("--profile", *profile, "also time each op of the step at batch 256 (timing adds some cost)");
  train->add_option("--load", *load, "also time each row with this many busy threads beside it")
      ->check(CLI::Range(0, 64));
  train->callback([options, repeats, kinds, profile, load, variant] {
    const model::ModelConfig config = eval::parse_variants({*variant}).front().config;
    const double flops = run::training_flops_per_pair(config);
    std::printf("%s (%s): %.3g FLOPs per %s in the step's matrix products (the paper's model: %.3g per pair)\n\n",
                variant->c_str(), model::to_string(config.kind).c_str(), flops,
                config.kind == model::ModelKind::StyleVae ? "pair" : "frame",
                run::training_flops_per_pair(model::ModelConfig{}));
    std::vector<std::pair<std::string, std::vector<run::OpShare>>> profiles;
    const std::string loaded = *load ? " | pairs/s, " + std::to_string(*load) + " busy thread(s) beside | kept" : "";
    // GFLOP/s: the products' FLOPs per pair times pairs/s (what the step's products sustain, the
    // rest of its ops counted as time): comparable between model kinds on one machine.
    std::printf("| backend | batch | pairs/s | GFLOP/s | step ms (median) | device ms | dispatches | copies | barriers | "
                "host to device per step | dispatch cost%s |\n|---|---|---|---|---|---|---|---|---|---|---|%s\n",
                loaded.c_str(), *load ? "---|---|" : "");
    for (const std::string& kind : *kinds) {
      nn::BackendOptions o = *options;
      o.kind = kind;
      auto backend = nn::make_backend(o);
      std::fprintf(stderr, "%s\n", backend->describe().c_str());
      backend->set_profiling(*profile);
      const double per_dispatch = kind == "vulkan" ? dispatch_overhead_ms(*backend) : 0.0;
      for (uint32_t batch : {64u, 256u, 1024u}) {
        run::StepTiming t = run::time_training_step(*backend, config, batch, *repeats);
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
          const double loaded_ms = run::time_training_step(*backend, config, batch, *repeats).wall_ms;
          char buf[64];
          std::snprintf(buf, sizeof buf, " | %.0f | %.0f%%", batch / loaded_ms * 1e3, 100.0 * t.wall_ms / loaded_ms);
          under_load = buf;
        }
        std::printf("| %s | %u | %.0f | %.1f | %.2f | %.2f | %zu | %zu | %zu | %llu B | %s%s |\n", kind.c_str(), batch,
                    batch / t.wall_ms * 1e3, flops * batch / t.wall_ms * 1e-6, t.wall_ms, t.device_ms, t.dispatches, t.copies, t.barriers,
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
