// Smallest useful kernel: proves the device compiles and runs code and returns the right answer.
__kernel void probe(__global uint* out, uint seed) {
  const uint i = get_global_id(0);
  out[i] = i * 2654435761u ^ seed;
}
