// knn_normals, first dispatch: clears the statistics the search accumulates.
#version 450

layout(local_size_x = 1) in;

layout(binding = 0) writeonly buffer Stats { int stats[]; };

void main() {
  stats[0] = 0;
  stats[1] = 0;
  stats[2] = 0;
  stats[3] = 0;
}
