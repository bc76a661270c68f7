#include "engine/core/bond_kernel.hpp"

#include <cstdlib>
#include <stdexcept>

namespace gmdem {

const char* bond_kernel_name(BondKernel k) {
    switch (k) {
        case BondKernel::Auto:
            return "auto";
        case BondKernel::Reference:
            return "reference";
        case BondKernel::Scalar:
            return "scalar";
        case BondKernel::Simd:
            return "simd";
    }
    return "auto";
}

BondKernel parse_bond_kernel(const std::string& name) {
    if (name == "auto") return BondKernel::Auto;
    if (name == "reference") return BondKernel::Reference;
    if (name == "scalar") return BondKernel::Scalar;
    if (name == "simd") return BondKernel::Simd;
    throw std::invalid_argument("unknown bond kernel '" + name + "' (auto, reference, scalar, simd)");
}

BondKernel resolve_bond_kernel(BondKernel requested) {
    if (requested != BondKernel::Auto) return requested;
    if (const char* env = std::getenv("GMDEM_KERNEL"); env != nullptr && *env != '\0') {
        const BondKernel k = parse_bond_kernel(env);
        if (k != BondKernel::Auto) return k;
    }
    return BondKernel::Simd;
}

}  // namespace gmdem
