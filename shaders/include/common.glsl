// Helpers shared by all shaders. Include this after the shader's local-size layout: glslang
// resolves gl_WorkGroupSize where a function uses it, and before the layout it is still 1x1x1.
#ifndef PVN3D_COMMON_GLSL
#define PVN3D_COMMON_GLSL

// Flat index of this invocation in a 1-D dispatch that the host spread over x and y because x
// alone would pass maxComputeWorkGroupCount[0] (see grid_1d in runtime/op.h).
uint flat_index() {
  return (gl_WorkGroupID.y * gl_NumWorkGroups.x + gl_WorkGroupID.x) * gl_WorkGroupSize.x +
         gl_LocalInvocationID.x;
}

#endif
