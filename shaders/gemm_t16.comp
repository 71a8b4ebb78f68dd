#version 450
// GEMM with 16x16 register blocks: see gemm.glsl.
#extension GL_GOOGLE_include_directive : require
#define TM 16
#define TN 16
#define SHARED_TILES 0
#include "gemm.glsl"
