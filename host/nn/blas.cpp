#include "host/nn/blas.h"

#include <dlfcn.h>  // dlmopen: glibc (_GNU_SOURCE, which g++ defines)

#include <cstdlib>
#include <mutex>
#include <optional>
#include <stdexcept>

namespace emovae::nn {
namespace {

// OpenBLAS's kernel sets that use AVX-512, and what the CPU needs for them.
bool cpu_runs_avx512_kernels() {
  __builtin_cpu_init();
  return __builtin_cpu_supports("avx512f") && __builtin_cpu_supports("avx512bw") &&
         __builtin_cpu_supports("avx512dq") && __builtin_cpu_supports("avx512vl");
}
bool is_avx512_coretype(const std::string& name) {
  for (const char* set : {"SkylakeX", "CooperLake", "SapphireRapids"})
    if (name == set) return true;
  return false;
}

// Sets OPENBLAS_CORETYPE while OpenBLAS loads (it reads it once, then), "" unset, and puts it back.
class CoretypeWhileLoading {
 public:
  explicit CoretypeWhileLoading(const std::optional<std::string>& coretype) {
    if (const char* v = std::getenv("OPENBLAS_CORETYPE")) before_ = v;
    if (coretype && coretype->empty()) unsetenv("OPENBLAS_CORETYPE");
    else if (coretype) setenv("OPENBLAS_CORETYPE", coretype->c_str(), 1);
  }
  ~CoretypeWhileLoading() {
    if (before_) setenv("OPENBLAS_CORETYPE", before_->c_str(), 1);
    else unsetenv("OPENBLAS_CORETYPE");
  }

 private:
  std::optional<std::string> before_;
};

std::optional<Blas> load_openblas() {
  // Which kernels, and why: EMOVAE_BLAS_CORETYPE outright; a forced set without AVX-512 on a
  // CPU with it is dropped, and OpenBLAS reads the CPU as it does by default (on a CPU it does
  // not know, it falls back to a set the CPU's flags allow); else OpenBLAS's own choice.
  std::optional<std::string> coretype;
  std::string why;
  const char* forced = std::getenv("OPENBLAS_CORETYPE");
  if (const char* chosen = std::getenv("EMOVAE_BLAS_CORETYPE")) {
    coretype = chosen;
    why = std::string("EMOVAE_BLAS_CORETYPE=") + chosen;
  } else if (forced && !is_avx512_coretype(forced) && cpu_runs_avx512_kernels()) {
    coretype = "";
    why = std::string("OPENBLAS_CORETYPE=") + forced + " not taken: this CPU has AVX-512, so OpenBLAS reads it";
  } else if (forced) {
    why = std::string("OPENBLAS_CORETYPE=") + forced;
  }
  void* library = nullptr;
  {
    const CoretypeWhileLoading set(coretype);
    // The pthread build, told to run each call on its caller's thread: it may be called from
    // several threads at once. (Debian's serial build shares its work buffers between callers:
    // two threads calling it gave wrong products in training.)
    // A namespace of its own (dlmopen): a copy of OpenBLAS that the process loaded already
    // (numpy's, through libblas.so.3) chose its kernels by the environment; this one chooses as above.
    for (const char* name : {"/usr/lib/x86_64-linux-gnu/openblas-pthread/libopenblas.so.0", "libopenblas.so.0"})
      if ((library = dlmopen(LM_ID_NEWLM, name, RTLD_NOW | RTLD_LOCAL))) break;
  }
  if (!library) return std::nullopt;
  Blas blas;
  blas.sgemm = reinterpret_cast<Blas::Sgemm>(dlsym(library, "cblas_sgemm"));
  auto set_threads = reinterpret_cast<void (*)(int)>(dlsym(library, "openblas_set_num_threads"));
  auto core = reinterpret_cast<char* (*)()>(dlsym(library, "openblas_get_corename"));
  auto config = reinterpret_cast<char* (*)()>(dlsym(library, "openblas_get_config"));
  if (!blas.sgemm) return std::nullopt;
  if (!set_threads) return std::nullopt;  // not OpenBLAS's pthread build: no way to keep it to its caller's thread
  set_threads(1);  // one thread per call: the backend's blocks are the threads
  std::string version = config ? config() : "OpenBLAS";
  if (const size_t space = version.find(' ', version.find(' ') + 1); space != std::string::npos) version.resize(space);
  blas.describe = version + ", " + (core ? std::string(core()) : std::string("?")) + " kernels" +
                  (why.empty() ? "" : " (" + why + ")");
  return blas;
}

}  // namespace

const Blas* system_blas() {
  static std::once_flag once;
  static std::optional<Blas> blas;
  std::call_once(once, [] {
    const std::string choice = std::getenv("EMOVAE_BLAS") ? std::getenv("EMOVAE_BLAS") : "";
    if (choice == "eigen") return;
    if (!choice.empty() && choice != "openblas")
      throw std::invalid_argument("EMOVAE_BLAS=" + choice + ": expected eigen or openblas");
    blas = load_openblas();
    if (!blas && !choice.empty())
      throw std::runtime_error("EMOVAE_BLAS=openblas: OpenBLAS is not installed (apt-get install libopenblas0-pthread)");
  });
  return blas ? &*blas : nullptr;
}

}  // namespace emovae::nn
