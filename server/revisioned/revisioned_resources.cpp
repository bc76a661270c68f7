#include "server/revisioned/revisioned_resource.hpp"

namespace gmdem::server {

// A resource listed here is seeded at first start (server/main.cpp).
const std::vector<const RevisionedResource*>& revisioned_resources() {
    static const std::vector<const RevisionedResource*> all = {&parameter_sets_resource(),
                                                               &datasets_resource()};
    return all;
}

}  // namespace gmdem::server
