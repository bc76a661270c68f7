// Reading and checking the "specimen" object (schemas/job-tensile.schema.json, job-puncture.schema.json).
#include "engine/specimen/specimen_input.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <sstream>
#include <stdexcept>
#include <string_view>

#include "engine/specimen/outline_d6693.hpp"

namespace gmdem::specimen {

namespace {

[[noreturn]] void fail(std::string_view field, const std::string& why) {
    throw std::invalid_argument("specimen." + std::string(field) + ": " + why);
}

std::string num(double v) {
    std::ostringstream o;
    o << v;
    return o.str();
}

// A number in (lo, hi] (lo_open) or [lo, hi]; absent: the default `fallback`.
double number(const nlohmann::json& j, std::string_view key, double fallback, double lo, double hi,
              bool lo_open) {
    const auto it = j.find(std::string(key));
    if (it == j.end()) return fallback;
    if (!it->is_number()) fail(key, "must be a number, got " + std::string(it->type_name()));
    const double v = it->get<double>();
    const bool low_ok = lo_open ? v > lo : v >= lo;
    if (!std::isfinite(v) || !low_ok || v > hi)
        fail(key, num(v) + " is out of range " + (lo_open ? "(" : "[") + num(lo) + ", " + num(hi) + "]");
    return v;
}

constexpr std::array<std::string_view, 7> kCommonKeys{"shape",
                                                      "sphere_diameter_mm",
                                                      "layers",
                                                      "lattice_angle_deg",
                                                      "scale",
                                                      "nominal_thickness_mm",
                                                      "grip_length_modeled_mm"};
constexpr std::array<std::string_view, 3> kTensileKeys{"width_mm", "length_mm", "grip_length_mm"};
constexpr std::array<std::string_view, 2> kPunctureKeys{"diameter_mm", "opening_diameter_mm"};

bool in(std::string_view k, auto const& keys) {
    return std::find(keys.begin(), keys.end(), k) != keys.end();
}

}  // namespace

SpecimenInput parse_specimen_input(const std::string& job_kind, const nlohmann::json& j) {
    SpecimenInput in_;
    if (job_kind != "tensile" && job_kind != "puncture")
        throw std::invalid_argument("kind: '" + job_kind + "' is not a specimen kind (tensile | puncture)");
    in_.kind = job_kind;
    const bool tensile = job_kind == "tensile";
    if (!j.is_object()) throw std::invalid_argument("specimen: must be an object");

    for (const auto& [key, value] : j.items()) {
        const bool known = (in(key, kCommonKeys) && (tensile || key != "grip_length_modeled_mm")) ||
                           (tensile ? in(key, kTensileKeys) : in(key, kPunctureKeys));
        if (!known) fail(key, "unknown key for a " + job_kind + " specimen");
    }

    const auto shape = j.find("shape");
    if (shape == j.end()) fail("shape", "is required");
    if (!shape->is_string()) fail("shape", "must be a string");
    in_.shape = shape->get<std::string>();
    const bool tensile_shape =
        in_.shape == "astm-d6693-iv" || in_.shape == "paper-block-d6693" || in_.shape == "rectangle";
    const bool puncture_shape = in_.shape == "astm-d4833-disc";
    if (!tensile_shape && !puncture_shape)
        fail("shape", "'" + in_.shape +
                          "' is not a shape (astm-d6693-iv, paper-block-d6693, rectangle, astm-d4833-disc)");
    if (tensile && puncture_shape) fail("shape", "'" + in_.shape + "' is a puncture specimen");
    if (!tensile && tensile_shape) fail("shape", "'" + in_.shape + "' is a tensile specimen");

    in_.sphere_diameter_mm = number(j, "sphere_diameter_mm", 0.3, 0, 10, true);
    if (const auto it = j.find("layers"); it != j.end()) {
        if (!it->is_number_integer()) fail("layers", "must be an integer");
        const auto v = it->get<long long>();
        if (v < 1 || v > 64) fail("layers", std::to_string(v) + " is out of range [1, 64]");
        in_.layers = static_cast<int>(v);
    }
    in_.lattice_angle_deg = number(j, "lattice_angle_deg", 0, -180, 180, false);
    in_.scale = number(j, "scale", 1.0, 0, 10, true);
    if (j.contains("nominal_thickness_mm"))
        in_.nominal_thickness_mm = number(j, "nominal_thickness_mm", 0, 0, 100, true);

    if (tensile) {
        in_.grip_length_modeled_mm = number(j, "grip_length_modeled_mm", 2.5, 0, 1000, true);
        in_.width_mm = number(j, "width_mm", 6, 0, 1000, true);
        in_.length_mm = number(j, "length_mm", 40, 0, 10000, true);
        in_.grip_length_mm = number(j, "grip_length_mm", 5, 0, 1000, true);
        if (in_.shape == "rectangle" && !(2 * in_.grip_length_mm < in_.length_mm))
            fail("grip_length_mm", "two grips of " + num(in_.grip_length_mm) +
                                       " mm leave nothing of length_mm " + num(in_.length_mm) +
                                       " mm between them");
        if (in_.shape == "astm-d6693-iv") {
            const TypeIVDimsMm iv;
            const double max_grip_mm = (iv.overall_length - iv.grip_separation) / 2;  // 25.5 mm
            if (in_.grip_length_modeled_mm > max_grip_mm)
                fail("grip_length_modeled_mm", num(in_.grip_length_modeled_mm) +
                                                   " mm is longer than the Type IV grip (" +
                                                   num(max_grip_mm) + " mm)");
        }
    } else {
        in_.diameter_mm = number(j, "diameter_mm", 50, 0, 10000, true);
        in_.opening_diameter_mm = number(j, "opening_diameter_mm", 45, 0, 10000, true);
        if (!(in_.opening_diameter_mm < in_.diameter_mm))
            fail("opening_diameter_mm", num(in_.opening_diameter_mm) +
                                            " mm must be smaller than diameter_mm (" + num(in_.diameter_mm) +
                                            " mm), or nothing is clamped");
    }
    return in_;
}

}  // namespace gmdem::specimen
