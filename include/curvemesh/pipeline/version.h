#pragma once

namespace curvemesh {

/// Version of the library and tools (kept equal to the CMake project version).
inline constexpr const char* kVersion = "0.1.0";

}  // namespace curvemesh
