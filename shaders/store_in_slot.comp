#version 450
// ring[slot, k] = values[k] with slot = control word 7 (the host's choice for this replay);
// a slot past the ring stores nothing.
layout(local_size_x_id = 0) in;
layout(binding = 0) readonly buffer V { float values[]; };
layout(binding = 1) readonly buffer C { uint control[]; };
layout(binding = 2) writeonly buffer R { float ring[]; };
layout(push_constant) uniform P { uint v_off, v_ld, c_off, r_off, r_ld, slots, count; } p;
void main() {
  const uint k = gl_GlobalInvocationID.x, slot = control[p.c_off + 7];
  if (k >= p.count || slot >= p.slots) return;
  ring[p.r_off + slot * p.r_ld + k] = values[p.v_off + k * p.v_ld];
}
