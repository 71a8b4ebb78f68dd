#pragma once
// A BLAS of the system for the CPU backend's matrix products: OpenBLAS (Debian's
// libopenblas0-pthread, set to run each call on its caller's thread: its serial build is not
// safe to call from two threads), loaded at run time in a link namespace of its own, so that
// emovae builds and runs without it (Eigen's own products then, the reference) and a copy the
// process loaded already (numpy's) keeps its own settings. The backend's fixed blocks give the
// parallelism, as with Eigen, so results stay the same for a thread count.
//
// OpenBLAS picks its kernels when it loads, by the CPU or by OPENBLAS_CORETYPE. An environment
// that forces a kernel set without AVX-512 on a CPU with it (these machines set Haswell, for
// older OpenBLAS builds) is not taken for emovae's copy: OpenBLAS reads the CPU, as it does by
// default, and describe() says so. EMOVAE_BLAS_CORETYPE names a set outright.
#include <string>

namespace emovae::nn {

struct Blas {
  // cblas_sgemm: C = alpha op(A) op(B) + beta C.
  using Sgemm = void (*)(int layout, int trans_a, int trans_b, int m, int n, int k, float alpha, const float* a, int lda,
                         const float* b, int ldb, float beta, float* c, int ldc);
  Sgemm sgemm = nullptr;
  std::string describe;  // e.g. "OpenBLAS 0.3.21, Cooperlake kernels (OPENBLAS_CORETYPE=Haswell not taken: ...)"
};
constexpr int kCblasColMajor = 102, kCblasNoTrans = 111, kCblasTrans = 112;

// The BLAS the CPU backend takes: by EMOVAE_BLAS, "eigen" for none, "openblas" (the default)
// for OpenBLAS where it is found. Loaded once; null where none is used.
const Blas* system_blas();

}  // namespace emovae::nn
