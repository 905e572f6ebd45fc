// knn_normals, first dispatch: clears the statistics the search accumulates and records how many
// search dispatches the op recorded.
#version 450

layout(local_size_x = 1) in;

layout(binding = 0) writeonly buffer Stats { int stats[]; };

layout(push_constant) uniform Push {
  int passes;
} p;

void main() {
  stats[0] = 0;
  stats[1] = 0;
  stats[2] = 0;
  stats[3] = p.passes;
}
