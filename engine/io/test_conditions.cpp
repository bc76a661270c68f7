#include "engine/io/test_conditions.hpp"

#include <numbers>
#include <string>

#include "engine/io/job_runner.hpp"

namespace gmdem::io {
namespace {

const nlohmann::json& member(const nlohmann::json& obj, const char* key) {
    static const nlohmann::json empty = nlohmann::json::object();
    return obj.is_object() && obj.contains(key) && obj[key].is_object() ? obj[key] : empty;
}

double number_or(const nlohmann::json& obj, const char* key, double fallback) {
    return obj.contains(key) && obj[key].is_number() ? obj[key].get<double>() : fallback;
}

}  // namespace

double physical_strain_rate_per_s(const nlohmann::json& job, double gauge_length_m) {
    const std::string kind = job.value("kind", "");
    const nlohmann::json& loading = member(job, "loading");
    const nlohmann::json& spec = member(job, "specimen");
    const double speed_mm_min =
        number_or(loading, "physical_speed_mm_min", kind == "puncture" ? 300.0 : 50.0);
    const double speed_m_s = speed_mm_min * 1e-3 / 60.0;
    if (kind == "puncture") {
        const double opening_mm = number_or(spec, "opening_diameter_mm", 45.0);
        const double probe_mm = number_or(member(job, "probe"), "diameter_mm", 8.0);
        const double span_m = 0.5 * (opening_mm - probe_mm) * 1e-3;  // free membrane between probe and ring
        if (!(span_m > 0)) throw JobError("/specimen/opening_diameter_mm: must exceed the probe diameter");
        return speed_m_s / span_m;
    }
    const double scale = number_or(spec, "scale", 1.0);
    if (!(gauge_length_m > 0) || !(scale > 0))
        throw JobError("apply_test_conditions: a tensile job needs the specimen's gauge length (> 0)");
    return speed_m_s / (gauge_length_m / scale);  // engineering strain rate of the full-size lab test
}

void apply_test_conditions(Material& m, const nlohmann::json& job, double gauge_length_m) {
    const nlohmann::json& cond = member(job, "conditions");
    m.conditions.physical_strain_rate_per_s = physical_strain_rate_per_s(job, gauge_length_m);
    m.conditions.temperature_C = number_or(cond, "temperature_C", 23.0);
    m.conditions.direction_known = false;
    m.conditions.machine_direction_rad = 0;
    m.conditions.pulled_along_x = job.value("kind", "") == "tensile";
    if (cond.contains("direction") && cond["direction"].is_string()) {
        const std::string d = cond["direction"].get<std::string>();
        if (d == "MD")
            m.conditions.machine_direction_rad = 0;
        else if (d == "XMD")
            m.conditions.machine_direction_rad = 0.5 * std::numbers::pi;
        else
            throw JobError("/conditions/direction: must be MD or XMD");
        m.conditions.direction_known = true;
    }
}

}  // namespace gmdem::io
