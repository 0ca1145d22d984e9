// Force-included (-include) first into every translation unit GCC 12 compiles (CMakeLists.txt),
// for two false positives of GCC 12 that point into system headers, not into our code:
//
// - AVX-512 intrinsics build their "undefined" vectors as `__m512 __Y = __Y;`; once Eigen's
//   packet code is inlined into ours, -W(maybe-)uninitialized reports that line (GCC bug
//   105593; GCC 13 puts these same pragmas into avx512fintrin.h).
// - `"literal" + std::string&&` inlines to a memcpy that -Wrestrict believes may overlap
//   (GCC bug 105329, fixed in GCC 13).
//
// GCC decides whether to show a warning by the pragma state at the line it points to. Those
// headers are included here first, under the pragmas, so only their own lines are silenced:
// the same warnings stay on for every line of ours. Other compilers do not get this file.
#pragma once
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wuninitialized"
#pragma GCC diagnostic ignored "-Wmaybe-uninitialized"
#include <immintrin.h>
#pragma GCC diagnostic pop
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wrestrict"
#include <string>
#pragma GCC diagnostic pop
