#include "engine/io/dataset_checks.hpp"

#include <algorithm>
#include <cmath>
#include <map>

namespace gmdem::io {

namespace {

using nlohmann::json;

std::string quoted_list(const std::vector<std::string>& items) {
    std::string out = "[";
    for (std::size_t i = 0; i < items.size(); ++i) out += (i ? ", \"" : "\"") + items[i] + "\"";
    return out + "]";
}

}  // namespace

std::vector<std::string> dataset_curve_columns(const std::string& test_kind) {
    if (test_kind == "tensile") return {"strain", "force_per_width_kN_per_m"};
    if (test_kind == "puncture") return {"displacement_mm", "force_N"};
    return {};
}

const std::vector<std::string>& dataset_summary_keys(const std::string& test_kind) {
    static const std::vector<std::string> tensile = {"yield_strength_kN_per_m", "elongation_at_yield",
                                                     "break_strength_kN_per_m", "elongation_at_break",
                                                     "secant_modulus_MPa",      "initial_modulus_MPa"};
    static const std::vector<std::string> puncture = {"puncture_resistance_N", "displacement_at_peak_mm"};
    static const std::vector<std::string> none;
    if (test_kind == "tensile") return tensile;
    if (test_kind == "puncture") return puncture;
    return none;
}

std::vector<ValidationError> semantic_check_dataset(const json& dataset) {
    std::vector<ValidationError> errors;
    if (!dataset.is_object() || !dataset.contains("tests") || !dataset["tests"].is_array()) return errors;
    const json& tests = dataset["tests"];
    std::map<std::string, std::size_t> first_use;
    for (std::size_t i = 0; i < tests.size(); ++i) {
        const json& t = tests[i];
        if (!t.is_object()) continue;
        const std::string at = "/tests/" + std::to_string(i);
        const std::string kind = t.value("kind", "");
        if (t.contains("id") && t["id"].is_string()) {
            const std::string id = t["id"].get<std::string>();
            const auto [it, fresh] = first_use.emplace(id, i);
            if (!fresh)
                errors.push_back({at + "/id", "duplicate test id '" + id + "' (first used at /tests/" +
                                                  std::to_string(it->second) + "/id)"});
        }
        const bool has_curve = t.contains("curve");
        const bool has_summary = t.contains("summary");
        if (!has_curve && !has_summary) errors.push_back({at, "needs a curve, a summary or both"});
        if (has_curve && t["curve"].is_object()) {
            const json& curve = t["curve"];
            const auto want = dataset_curve_columns(kind);
            if (curve.contains("columns") && curve["columns"].is_array() && !want.empty()) {
                std::vector<std::string> got;
                for (const auto& c : curve["columns"])
                    if (c.is_string()) got.push_back(c.get<std::string>());
                if (got != want)
                    errors.push_back({at + "/curve/columns", "a " + kind + " curve's columns must be " +
                                                                 quoted_list(want) + ", not " +
                                                                 quoted_list(got)});
            }
            if (curve.contains("rows") && curve["rows"].is_array()) {
                const json& rows = curve["rows"];
                for (std::size_t r = 0; r < rows.size(); ++r) {
                    if (!rows[r].is_array()) continue;
                    for (std::size_t k = 0; k < rows[r].size(); ++k)
                        if (rows[r][k].is_number() && !std::isfinite(rows[r][k].get<double>())) {
                            errors.push_back(
                                {at + "/curve/rows/" + std::to_string(r) + "/" + std::to_string(k),
                                 "must be a finite number"});
                        }
                }
            }
        }
        if (has_summary && t["summary"].is_object() && !dataset_summary_keys(kind).empty()) {
            const auto& allowed = dataset_summary_keys(kind);
            for (const auto& [key, value] : t["summary"].items()) {
                if (std::find(allowed.begin(), allowed.end(), key) == allowed.end())
                    errors.push_back(
                        {at + "/summary/" + json_pointer_escape(key),
                         "not a " + kind + " result; a " + kind + " summary holds " + quoted_list(allowed)});
                else if (value.is_number() && !std::isfinite(value.get<double>()))
                    errors.push_back(
                        {at + "/summary/" + json_pointer_escape(key), "must be a finite number"});
            }
        }
    }
    return errors;
}

std::vector<ValidationError> check_dataset(const json& dataset, const SchemaRegistry& registry) {
    // Both passes always run (the semantic checks skip what has the wrong type), so one answer lists every
    // error; a field the schema already faults gets no second message.
    auto errors = registry.validate("dataset", dataset);
    for (auto& e : semantic_check_dataset(dataset)) {
        const bool seen = std::any_of(errors.begin(), errors.end(),
                                      [&](const ValidationError& x) { return x.pointer == e.pointer; });
        if (!seen) errors.push_back(std::move(e));
    }
    return errors;
}

std::vector<ValidationError> prefix_pointers(std::vector<ValidationError> errors, const std::string& prefix) {
    for (auto& e : errors) e.pointer = prefix + e.pointer;
    return errors;
}

}  // namespace gmdem::io
