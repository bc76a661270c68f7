#pragma once
#include <string>

namespace gmdem {
// Engine version recorded with every result (CMake project version).
std::string engine_version();
}  // namespace gmdem
