#pragma once
// Writes a recorded curve {"columns": [...], "rows": [[...], ...]} (RunOutcome::curve) as CSV: a header
// line of column names, then one line per row; numbers in shortest round-trip form.
#include <ostream>

#include <nlohmann/json.hpp>

namespace gmdem::cli {

// Throws std::invalid_argument when curve lacks "columns"/"rows" arrays or a row has the wrong length.
void write_curve_csv(const nlohmann::json& curve, std::ostream& out);

}  // namespace gmdem::cli
