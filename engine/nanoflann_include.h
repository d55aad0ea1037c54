#pragma once
// nanoflann, included the one way: its 1.4 dynamic index leaves root_bbox unset until its
// first build, which GCC's -Wmaybe-uninitialized sees through the inlining (the library's
// code, not ours; the build treats warnings as errors).
#if defined(__GNUC__) && !defined(__clang__)
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wmaybe-uninitialized"
#endif
#include <nanoflann.hpp>
#if defined(__GNUC__) && !defined(__clang__)
#pragma GCC diagnostic pop
#endif
