#version 450
// GEMM with 4x4 register blocks: see gemm.glsl.
#extension GL_GOOGLE_include_directive : require
#define TM 4
#define TN 4
#define SHARED_TILES 0
#include "gemm.glsl"
