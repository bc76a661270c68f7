#pragma once
// Schema versions of gmdem.sqlite. PRAGMA user_version holds the number of migrations applied; each
// migration runs once, in its own IMMEDIATE transaction. Append new migrations; never edit old ones.
#include "server/store/sqlite.hpp"

namespace gmdem::server {
int schema_version_latest();
void migrate(sql::Connection& db);  // throws StoreError if the file is newer than this binary
}  // namespace gmdem::server
