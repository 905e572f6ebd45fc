// A probe of a driver's loop budget (tests/conformance/loop_budget_test.cpp): lavapipe before
// Mesa 23 (gallivm's loop limiter) ends a SIMD group's loops once they have run 65535 iterations
// in all, silently. Each invocation runs `outer` iterations of one loop and writes how many it
// completed; MODE adds what else the group pays for inside that loop:
//   0: nothing (one iteration per outer iteration);
//   1: an inner loop of `inner` iterations inside a branch no invocation takes (gallivm does
//      not jump over a branch without active lanes: what does the loop in it cost?);
//   2: an inner loop whose trip count is the invocation's index in its SIMD group (do lanes
//      that loop different numbers of times share one count per group iteration?);
//   3: two inner loops of `inner` iterations, one in each arm of a branch on the lane's parity
//      (do both arms count?).
// Not used by any op: it documents and checks the cost model the shaders are written against
// (docs/developing.md, "The loop budget").
#version 450
#extension GL_GOOGLE_include_directive : require

layout(local_size_x_id = 0) in;
#include "common.glsl"
layout(constant_id = 1) const int MODE = 0;

layout(binding = 0) writeonly buffer Done { int done[]; };  // [invocations]
layout(binding = 1) readonly buffer Flags { int flags[]; };  // [invocations], all 0

layout(push_constant) uniform Push {
  int outer;
  int inner;
  uint count;
} p;

void main() {
  const uint i = flat_index();
  if (i >= p.count) return;
  const int lane = int(gl_LocalInvocationID.x % 8u);
  int completed = 0;
  int sink = 0;
  for (int t = 0; t < p.outer; ++t) {
    if (MODE == 1 && flags[i] != 0) {
      for (int j = 0; j < p.inner; ++j) sink += flags[j];
    }
    if (MODE == 2) {
      for (int j = 0; j < lane; ++j) sink += j;
    }
    if (MODE == 3) {
      if ((lane & 1) == 0) {
        for (int j = 0; j < p.inner; ++j) sink += j;
      } else {
        for (int j = 0; j < p.inner; ++j) sink -= j;
      }
    }
    ++completed;
  }
  done[i] = completed + (sink == 123456789 ? 1 : 0);
}
