// Exclusive prefix sum, pass 2 of 3: one invocation turns the block sums into block offsets in
// place and writes the total after them. There are N / (4 x local size) blocks: a few hundred
// for a 640 x 480 image.
#version 450

layout(local_size_x = 1) in;

layout(binding = 0) buffer Sums { int sums[]; };  // [blocks + 1]

layout(push_constant) uniform Push {
  uint blocks;
} p;

void main() {
  int running = 0;
  for (uint b = 0; b < p.blocks; ++b) {
    const int s = sums[b];
    sums[b] = running;
    running += s;
  }
  sums[p.blocks] = running;
}
