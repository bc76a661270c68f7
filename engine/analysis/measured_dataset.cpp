#include "engine/analysis/measured_dataset.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <map>
#include <set>
#include <stdexcept>

namespace gmdem::analysis {

namespace {

using nlohmann::json;

std::string fmt(double v) {
    char buf[32];
    std::snprintf(buf, sizeof buf, "%g", v);
    return buf;
}

double number_at(const json& obj, const char* key, double fallback) {
    return obj.contains(key) && obj[key].is_number() ? obj[key].get<double>() : fallback;
}

// How far a tensile condition is from D6693's standard one (50 mm/min, 23 C, MD): the tie-breaker.
double distance_from_standard(const ConditionGroup& g) {
    return std::abs(std::log10(g.speed_mm_min / 50.0)) + std::abs(g.temperature_C - 23.0) / 10.0 +
           (g.direction == "XMD" ? 1.0 : 0.0);
}

}  // namespace

bool MeasuredDataset::has_kind(const std::string& kind) const {
    return std::any_of(tests.begin(), tests.end(), [&](const MeasuredTest& t) { return t.kind == kind; });
}

std::vector<double> MeasuredDataset::distinct_speeds(const std::string& kind) const {
    std::set<double> s;
    for (const auto& t : tests)
        if (kind.empty() || t.kind == kind) s.insert(t.speed_mm_min);
    return {s.begin(), s.end()};
}

std::vector<double> MeasuredDataset::distinct_temperatures(const std::string& kind) const {
    std::set<double> s;
    for (const auto& t : tests)
        if (kind.empty() || t.kind == kind) s.insert(t.temperature_C);
    return {s.begin(), s.end()};
}

std::vector<std::string> MeasuredDataset::distinct_directions(const std::string& kind) const {
    std::set<std::string> s;
    for (const auto& t : tests)
        if (kind.empty() || t.kind == kind) s.insert(t.direction);
    return {s.begin(), s.end()};
}

MeasuredDataset parse_measured_dataset(const json& input, bool need_tensile) {
    const json& doc = input.is_object() && input.contains("inline") ? input["inline"] : input;
    if (!doc.is_object()) throw std::invalid_argument("/dataset: must be an object");
    MeasuredDataset d;
    d.name = doc.value("name", std::string("inline"));
    if (!doc.contains("material") || !doc["material"].is_object())
        throw std::invalid_argument("/dataset/material: required object is missing");
    d.thickness_mm = number_at(doc["material"], "thickness_mm", 0);
    if (!(d.thickness_mm > 0))
        throw std::invalid_argument("/dataset/material/thickness_mm: must be a number > 0");
    if (!doc.contains("tests") || !doc["tests"].is_array() || doc["tests"].empty())
        throw std::invalid_argument("/dataset/tests: must be a non-empty list");
    std::map<std::string, std::size_t> group_of;
    std::set<std::string> ids;
    for (std::size_t i = 0; i < doc["tests"].size(); ++i) {
        const json& t = doc["tests"][i];
        const std::string ptr = "/dataset/tests/" + std::to_string(i);
        if (!t.is_object()) throw std::invalid_argument(ptr + ": must be an object");
        MeasuredTest m;
        m.id = t.value("id", "test-" + std::to_string(i + 1));
        if (!ids.insert(m.id).second) throw std::invalid_argument(ptr + "/id: '" + m.id + "' is not unique");
        m.kind = t.value("kind", std::string());
        if (m.kind != "tensile" && m.kind != "puncture")
            throw std::invalid_argument(ptr + "/kind: must be \"tensile\" or \"puncture\"");
        m.standard = t.value("standard", std::string());
        m.speed_mm_min = number_at(t, "speed_mm_min", 0);
        if (!(m.speed_mm_min > 0)) throw std::invalid_argument(ptr + "/speed_mm_min: must be a number > 0");
        m.temperature_C = number_at(t, "temperature_C", 23);
        m.direction = t.value("direction", std::string());
        if (!m.direction.empty() && m.direction != "MD" && m.direction != "XMD")
            throw std::invalid_argument(ptr + "/direction: must be \"MD\" or \"XMD\"");
        m.thickness_mm = number_at(t, "thickness_mm", d.thickness_mm);
        if (!(m.thickness_mm > 0)) throw std::invalid_argument(ptr + "/thickness_mm: must be a number > 0");
        if (t.contains("curve")) {
            m.curve = curve_from_rows(t["curve"].value("rows", json()), ptr + "/curve/rows");
            const CurveFeatures f = curve_features(*m.curve);
            m.peak = f.peak;
            m.x_at_peak = f.x_at_peak;
        } else if (t.contains("summary") && t["summary"].is_object()) {
            const json& s = t["summary"];
            if (m.kind == "tensile") {
                m.peak = number_at(s, "yield_strength_kN_per_m", 0);
                m.x_at_peak = number_at(s, "elongation_at_yield", 0);
            } else {
                m.peak = number_at(s, "puncture_resistance_N", 0);
                m.x_at_peak = number_at(s, "displacement_at_peak_mm", 0);
            }
        }
        if (!(m.peak > 0))
            throw std::invalid_argument(
                ptr + ": needs a curve or a summary with " +
                (m.kind == "tensile" ? "yield_strength_kN_per_m" : "puncture_resistance_N") + " > 0");
        const std::string key = m.kind + " " + fmt(m.speed_mm_min) + " mm/min " + fmt(m.temperature_C) +
                                " C" + (m.direction.empty() ? "" : " " + m.direction) + " " +
                                fmt(m.thickness_mm) + " mm";
        auto [it, inserted] = group_of.try_emplace(key, d.groups.size());
        if (inserted) {
            ConditionGroup g;
            g.key = key;
            g.kind = m.kind;
            g.speed_mm_min = m.speed_mm_min;
            g.temperature_C = m.temperature_C;
            g.direction = m.direction;
            g.thickness_mm = m.thickness_mm;
            d.groups.push_back(g);
        }
        m.group = it->second;
        d.groups[m.group].tests.push_back(d.tests.size());
        d.tests.push_back(std::move(m));
    }
    bool found = false;
    for (std::size_t g = 0; g < d.groups.size(); ++g) {
        if (d.groups[g].kind != "tensile") continue;
        if (!found) {
            d.reference_group = g;
            found = true;
            continue;
        }
        const auto& a = d.groups[g];
        const auto& b = d.groups[d.reference_group];
        if (a.tests.size() > b.tests.size() ||
            (a.tests.size() == b.tests.size() && distance_from_standard(a) < distance_from_standard(b)))
            d.reference_group = g;
    }
    if (need_tensile && !found)
        throw std::invalid_argument(
            "/dataset/tests: the baseline is calibrated on tensile tests and the dataset has none "
            "(give \"start\": a parameter-set name to skip the calibration)");
    return d;
}

}  // namespace gmdem::analysis
