// Launch latency: a single work-item that stores the token it was given, so the launch does
// (almost) nothing yet proves it ran.
__kernel void launch_token(__global uint* out, const uint token) {
  if (get_global_id(0) == 0) out[0] = token;
}
