// The one place that decides how a shader stores features (activations and weights).
//
// A shader that includes this file and carries the line `// pvn3d: fp16 variant` is compiled
// twice (cmake/shaders.cmake): as itself, with fp32 storage, and as <name>_fp16 with
// PVN3D_FP16 defined, where feature buffers hold IEEE half values. Arithmetic is fp32 in both:
// loads widen with float(...), stores round once with STORE(...), so an fp16 plan differs from an
// fp32 one only by the rounding of what is stored (relative 2^-11 per stored value), never by
// accumulating in half precision. Coordinates, distances, indices and everything the geometry
// ops (sampling, ball query, voting) touch stay fp32 in every variant.
//
//   feature_t    the stored scalar: float or float16_t
//   feature4_t   the stored 4-vector: vec4 or f16vec4
//   STORE(v)     a float value as feature_t (STORE4 for a vec4)
//
// Texel-buffer operands need nothing here: an rgba16f / r16f uniform texel buffer returns vec4
// from texelFetch like an rgba32f one; the host picks the format by the tensor's dtype.
#ifndef PVN3D_PRECISION_GLSL
#define PVN3D_PRECISION_GLSL

#ifdef PVN3D_FP16
#extension GL_EXT_shader_16bit_storage : require
#define feature_t float16_t
#define feature4_t f16vec4
#define STORE(v) float16_t(v)
#define STORE4(v) f16vec4(v)
#else
#define feature_t float
#define feature4_t vec4
#define STORE(v) (v)
#define STORE4(v) (v)
#endif

#endif
