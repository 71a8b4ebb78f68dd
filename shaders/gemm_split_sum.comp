#version 450
// The second pass of a GEMM split along r (gemm.glsl, SPLITS): C[g](i, j) is the sum of the
// slices' partial blocks P[g * splits + s](i, j) in slice order, and the bias gradient db[g](i)
// likewise: the same additions on every run. x over the columns of C, y over its rows, z over
// groups.
layout(local_size_x_id = 0) in;
layout(binding = 0) readonly buffer Pb { float partial[]; };
layout(binding = 1) writeonly buffer Cb { float c[]; };
layout(binding = 2) readonly buffer PDb { float partial_db[]; };
layout(binding = 3) writeonly buffer DBb { float db[]; };
layout(push_constant) uniform P {
  uint p_off, p_ld, p_gs, c_off, c_ld, c_gs, pdb_off, pdb_gs, db_off, db_gs, cols, splits;
} p;
void main() {
  const uint j = gl_GlobalInvocationID.x, i = gl_WorkGroupID.y, g = gl_WorkGroupID.z;
  if (j < p.cols) {
    float sum = 0.0;
    for (uint s = 0; s < p.splits; ++s) sum += partial[p.p_off + (g * p.splits + s) * p.p_gs + i * p.p_ld + j];
    c[p.c_off + g * p.c_gs + i * p.c_ld + j] = sum;
  }
  if (j == 0) {
    float sum = 0.0;
    for (uint s = 0; s < p.splits; ++s) sum += partial_db[p.pdb_off + (g * p.splits + s) * p.pdb_gs + i];
    db[p.db_off + g * p.db_gs + i] = sum;
  }
}
