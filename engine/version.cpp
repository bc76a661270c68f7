#include "engine/version.hpp"

namespace gmdem {
std::string engine_version() {
    return GMDEM_VERSION_STRING;
}
}  // namespace gmdem
