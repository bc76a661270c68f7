#pragma once
// Writes a result table {"columns": [...], "rows": [[...], ...]} (a sweep's table) as CSV (RFC 4180): a
// header of column names, one line per row; numbers in shortest round-trip form, null as an empty field,
// strings quoted when they hold a comma, quote or line break.
#include <ostream>

#include <nlohmann/json.hpp>

namespace gmdem::analysis {

// Throws std::invalid_argument when table lacks "columns"/"rows" arrays or a row has the wrong length.
void write_table_csv(const nlohmann::json& table, std::ostream& out);

}  // namespace gmdem::analysis
