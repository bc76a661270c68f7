#include "server/store/storage_full.hpp"

#include <cerrno>
#include <system_error>

#include "server/store/sqlite.hpp"

namespace gmdem::server {

bool is_storage_full(const std::exception& e) {
    if (const auto* s = dynamic_cast<const sql::StoreError*>(&e)) return s->storage_full();
    if (const auto* s = dynamic_cast<const std::system_error*>(&e)) {
        const auto& code = s->code();
        return code.category() == std::generic_category() || code.category() == std::system_category()
                   ? code.value() == ENOSPC || code.value() == EDQUOT
                   : false;
    }
    return false;
}

}  // namespace gmdem::server
