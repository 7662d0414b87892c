#pragma once
// SIMD lanes of bodies: the tree cut into unbranched chains, run four at a time (see LaneSlot in
// dynamics.hpp). The schedule is laneSchedule(); the passes that use it are in kinematics.cpp and
// aba.cpp.
#include "simplan/dynamics.hpp"

namespace simplan::detail {

// Four doubles, one per lane: GCC's vector extension, one AVX register or two SSE ones. may_alias,
// as for the intrinsics' own __m256d, lets it view the slots' double arrays in place.
typedef double Lane __attribute__((vector_size(kLanes * sizeof(double)), may_alias));

inline Lane* lanes(double (*x)[kLanes]) { return reinterpret_cast<Lane*>(x); }
inline const Lane* lanes(const double (*x)[kLanes]) { return reinterpret_cast<const Lane*>(x); }
inline Lane& lane(double* x) { return *reinterpret_cast<Lane*>(x); }
inline const Lane& lane(const double* x) { return *reinterpret_cast<const Lane*>(x); }
inline Lane splat(double s) { return Lane{s, s, s, s}; }

constexpr int sym(int i, int j) { return i >= j ? i * (i + 1) / 2 + j : j * (j + 1) / 2 + i; }

}  // namespace simplan::detail
