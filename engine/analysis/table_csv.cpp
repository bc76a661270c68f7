#include "engine/analysis/table_csv.hpp"

#include <stdexcept>

namespace gmdem::analysis {

namespace {

std::string field(const nlohmann::json& v) {
    if (v.is_null()) return "";
    std::string text = v.is_string() ? v.get<std::string>() : v.dump();
    if (text.find_first_of(",\"\r\n") == std::string::npos) return text;
    std::string quoted = "\"";
    for (char c : text) {
        if (c == '"') quoted += '"';
        quoted += c;
    }
    return quoted + "\"";
}

}  // namespace

void write_table_csv(const nlohmann::json& table, std::ostream& out) {
    if (!table.is_object() || !table.contains("columns") || !table["columns"].is_array() ||
        !table.contains("rows") || !table["rows"].is_array())
        throw std::invalid_argument("a table needs 'columns' and 'rows' arrays");
    const auto& columns = table["columns"];
    for (std::size_t i = 0; i < columns.size(); ++i) out << (i ? "," : "") << field(columns[i]);
    out << "\n";
    for (std::size_t r = 0; r < table["rows"].size(); ++r) {
        const auto& row = table["rows"][r];
        if (!row.is_array() || row.size() != columns.size())
            throw std::invalid_argument("table row " + std::to_string(r) +
                                        " does not have one value per column");
        for (std::size_t i = 0; i < row.size(); ++i) out << (i ? "," : "") << field(row[i]);
        out << "\n";
    }
}

}  // namespace gmdem::analysis
