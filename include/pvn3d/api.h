/* PVN3D_API marks the functions and classes a shared libpvn3d exports. The library is compiled with
 * -fvisibility=hidden, so everything else in it stays internal to it. Plain C, so that the C API
 * (pvn3d.h) can use it too. */
#ifndef PVN3D_API_H
#define PVN3D_API_H

#if defined(__GNUC__) || defined(__clang__)
#define PVN3D_API __attribute__((visibility("default")))
#else
#define PVN3D_API
#endif

#endif /* PVN3D_API_H */
