#include "engine/cli/curve_csv.hpp"

#include <stdexcept>
#include <string>

namespace gmdem::cli {

namespace {

std::string csv_field(const nlohmann::json& v) {
    if (v.is_number() || v.is_boolean()) return v.dump();
    if (v.is_null()) return "";
    const std::string s = v.is_string() ? v.get<std::string>() : v.dump();
    if (s.find_first_of(",\"\n") == std::string::npos) return s;
    std::string q = "\"";
    for (char c : s) q += (c == '"') ? std::string("\"\"") : std::string(1, c);
    return q + "\"";
}

}  // namespace

void write_curve_csv(const nlohmann::json& curve, std::ostream& out) {
    if (!curve.is_object() || !curve.contains("columns") || !curve["columns"].is_array())
        throw std::invalid_argument("curve: no \"columns\" array");
    const auto& columns = curve["columns"];
    for (std::size_t i = 0; i < columns.size(); ++i) out << (i ? "," : "") << csv_field(columns[i]);
    out << "\n";
    if (!curve.contains("rows")) return;
    if (!curve["rows"].is_array()) throw std::invalid_argument("curve: \"rows\" is not an array");
    std::size_t r = 0;
    for (const auto& row : curve["rows"]) {
        if (!row.is_array() || row.size() != columns.size())
            throw std::invalid_argument("curve: row " + std::to_string(r) + " does not have " +
                                        std::to_string(columns.size()) + " values");
        for (std::size_t i = 0; i < row.size(); ++i) out << (i ? "," : "") << csv_field(row[i]);
        out << "\n";
        ++r;
    }
}

}  // namespace gmdem::cli
