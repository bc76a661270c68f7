#pragma once
#include <cstdint>

namespace gmdem {

// Every bond law's state carries one of these; the model and the output read it.
enum class BondStatus : std::uint8_t {
    Bonded = 0,     // cohesive
    Touching = 1,   // broken, spheres in contact: frictional
    Separated = 2,  // broken, spheres apart: no interaction (YADE erased it)
};

}  // namespace gmdem
