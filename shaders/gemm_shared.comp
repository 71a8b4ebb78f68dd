#version 450
// GEMM for GPUs: 4x4 outputs per invocation, operands staged in shared memory (see gemm.glsl).
#extension GL_GOOGLE_include_directive : require
#define TM 4
#define TN 4
#define SHARED_TILES 1
#include "gemm.glsl"
