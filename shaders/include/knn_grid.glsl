// Shared by the knn_* shaders (kernels/knn_normals.h describes the op): the cloud's spatial
// structure. The image is cut into leaves of TILE x TILE pixels (TILE = 1 << TILE_SHIFT); each
// leaf's points (one per valid pixel, or one per copy of a sampled pixel) are stored together in
// `entries`, in raster order, as xyzw texels (w: the pixel index's bits). Above the leaves an
// implicit quadtree: node (l, x, y) of level l covers leaves [x 2^l, (x + 1) 2^l) x [y 2^l, ...);
// level l has ((leaves_x - 1) >> l) + 1 columns and ((leaves_y - 1) >> l) + 1 rows, and the top
// level is one node. `boxes` holds two texels per node, the bounding box of its points:
// (min xyz, first entry) and (max xyz, end entry), the entry words only at level 0, the float bits
// of ints; an empty node has min = +inf, max = -inf.
#ifndef PVN3D_KNN_GRID_GLSL
#define PVN3D_KNN_GRID_GLSL

const float kInf = 1.0 / 0.0;

int level_columns(int leaves_x, int level) {
  return ((leaves_x - 1) >> level) + 1;
}

#endif
