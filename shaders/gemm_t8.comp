#version 450
// GEMM with 8x8 register blocks: see gemm.glsl.
#extension GL_GOOGLE_include_directive : require
#define TM 8
#define TN 8
#define SHARED_TILES 0
#include "gemm.glsl"
