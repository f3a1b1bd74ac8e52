#pragma once
// The bounds of every string and sequence on aben's topics, checked by validate() on every
// sample a reader takes, so a peer cannot make a component hold or log unbounded data. They sit
// here rather than in the IDL: bounded strings map to fixed char arrays in Cyclone's C
// binding, which would make every sample as large as its bound (docs/reliability.md).
#include <cstddef>

namespace aben::msg::bounds {

inline constexpr std::size_t kId = 256;     // request, sample, instance, worker, model, backbone ids, host
inline constexpr std::size_t kText = 4096;  // an instruction, a reference, a description, an error
inline constexpr std::size_t kReferences = 64;  // references of one query
inline constexpr std::size_t kSteps = 512;      // tokens and attention rows/maps of one instruction
inline constexpr std::size_t kSceneGraph =
    1 << 20;                                      // bytes of a query's scene-graph JSON (real ones: a few KB)
inline constexpr std::size_t kFeature = 1 << 16;  // values of a pooled feature vector
inline constexpr std::size_t kGridValues = 1 << 24;  // values of a feature map or attention grids
inline constexpr std::size_t kAttended = 1 << 12;    // items of linguistic attention per step

}  // namespace aben::msg::bounds
