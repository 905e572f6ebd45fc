// Grouping for one scale of an SA level (PointNet++ QueryAndGroup with use_xyz): out is
// (3 + C) x npoint x nsample, rows 0..2 the neighbour's xyz minus its centre (relative, NOT
// divided by the radius), rows 3.. the neighbour's features: out[c, j, s] with neighbour
// k = idx[j * total + offset + s] (idx is ball_query's output, scale columns [offset, offset +
// nsample)).
//
// One invocation per (centre, neighbour) slot, looping over the channels: the index is read and
// decomposed once per slot instead of once per output (vector integer division is slow on CPU
// drivers), and consecutive invocations write consecutive outputs of each channel.
#version 450
#extension GL_GOOGLE_include_directive : require
#extension GL_EXT_samplerless_texture_functions : require
// pvn3d: fp16 variant
#include "precision.glsl"

layout(local_size_x_id = 0) in;
#include "common.glsl"

layout(binding = 0) uniform textureBuffer Xyz;       // 3 x N, r32f
layout(binding = 1) uniform textureBuffer Features;  // C x N, r32f (r16f in the fp16 variant)
layout(binding = 2) uniform textureBuffer Centres;   // 3 x npoint, r32f
layout(binding = 3) readonly buffer Idx { int idx[]; };  // npoint x total
layout(binding = 4) writeonly buffer Out { feature_t o[]; };  // (3 + C) x npoint x nsample

layout(push_constant) uniform Push {
  uint n;
  uint channels;  // C
  uint npoint;
  uint nsample;
  uint total;
  uint offset;
} p;

void main() {
  const uint e = flat_index();
  const uint slots = p.npoint * p.nsample;
  if (e >= slots) return;
  const uint j = e / p.nsample;
  const uint s = e - j * p.nsample;
  const int k = idx[j * p.total + p.offset + s];
  for (uint c = 0; c < 3; ++c)
    o[c * slots + e] = STORE(texelFetch(Xyz, int(c * p.n) + k).r - texelFetch(Centres, int(c * p.npoint + j)).r);
  for (uint c = 0; c < p.channels; ++c)
    o[(3 + c) * slots + e] = STORE(texelFetch(Features, int(c * p.n) + k).r);
}
