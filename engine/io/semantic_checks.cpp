#include "engine/io/semantic_checks.hpp"

#include <cmath>
#include <cstdio>
#include <numbers>
#include <regex>
#include <stdexcept>
#include <string>

#if __has_include("engine/specimen/build.hpp")
#include "engine/specimen/build.hpp"
#define GMDEM_HAVE_SPECIMEN_ESTIMATE 1
#else
#define GMDEM_HAVE_SPECIMEN_ESTIMATE 0
#endif

namespace gmdem::io {

namespace {

using nlohmann::json;

std::string num(double v) {
    char buf[64];
    std::snprintf(buf, sizeof buf, "%.6g", v);
    return buf;
}

double number_or(const json& obj, const char* key, double fallback) {
    if (!obj.is_object()) return fallback;
    const auto it = obj.find(key);
    return (it != obj.end() && it->is_number()) ? it->get<double>() : fallback;
}

std::string string_or(const json& obj, const char* key, const std::string& fallback) {
    if (!obj.is_object()) return fallback;
    const auto it = obj.find(key);
    return (it != obj.end() && it->is_string()) ? it->get<std::string>() : fallback;
}

const json& member(const json& obj, const char* key) {
    static const json empty = json::object();
    if (!obj.is_object()) return empty;
    const auto it = obj.find(key);
    return it != obj.end() ? *it : empty;
}

bool is_tensile_shape(const std::string& s) {
    return s == "astm-d6693-iv" || s == "paper-block-d6693" || s == "rectangle";
}
bool is_puncture_shape(const std::string& s) {
    return s == "astm-d4833-disc";
}

// Local estimate (used when engine/specimen/build.hpp is absent or its estimate throws): in-plane area / area
// per sphere of a hexagonal layer (sqrt(3)/2 d^2), times the layers. Good to a few per cent, which is all a
// limit needs.
std::size_t local_estimate(const std::string& kind, const json& spec) {
    const double d = number_or(spec, "sphere_diameter_mm", 0.3);
    const double scale = number_or(spec, "scale", 1.0);
    const double layers = number_or(spec, "layers", 1);
    const std::string shape = string_or(spec, "shape", "");
    if (!(d > 0) || !(scale > 0) || !(layers > 0)) return 0;
    const double cell_mm2 = std::sqrt(3.0) / 2.0 * d * d;
    double area_mm2 = 0;
    if (kind == "tensile" && shape == "rectangle") {
        area_mm2 = number_or(spec, "width_mm", 6) * number_or(spec, "length_mm", 40) * scale * scale;
    } else if (kind == "tensile" && shape == "paper-block-d6693") {
        // The paper's 28,564 spheres of 0.3 mm per layer.
        area_mm2 = 28564.0 * (std::sqrt(3.0) / 2.0 * 0.09) * scale * scale;
    } else if (kind == "tensile") {
        // D6693 type IV between the grips (65 mm: 33 mm x 6 mm narrow section, two 16 mm transitions to
        // 19 mm, ~12.5 mm mean width) plus the modelled part of each 19 mm wide grip.
        const double grip_mm = number_or(spec, "grip_length_modeled_mm", 2.5);
        area_mm2 = (33.0 * 6.0 + 2.0 * 16.0 * 12.5 + 2.0 * grip_mm * 19.0) * scale * scale;
    } else if (kind == "puncture") {
        const double r = number_or(spec, "diameter_mm", 50) * scale / 2.0;
        area_mm2 = std::numbers::pi * r * r;
    }
    return static_cast<std::size_t>(std::ceil(area_mm2 / cell_mm2 * layers));
}

}  // namespace

std::size_t estimate_job_particles(const json& job) {
    const std::string kind = string_or(job, "kind", "");
    if (kind != "tensile" && kind != "puncture") return 0;
    const json& spec = member(job, "specimen");
#if GMDEM_HAVE_SPECIMEN_ESTIMATE
    try {
        return gmdem::specimen::estimate_particle_count(kind, spec);
    } catch (const std::exception&) {
        return local_estimate(kind, spec);
    }
#else
    return local_estimate(kind, spec);
#endif
}

std::vector<ValidationError> semantic_check_job(const json& job, const JobLimits& limits) {
    std::vector<ValidationError> errors;
    auto error = [&](std::string pointer, std::string message) {
        errors.push_back({std::move(pointer), std::move(message)});
    };
    const std::string kind = string_or(job, "kind", "");
    if (kind != "tensile" && kind != "puncture") return errors;  // other kinds have their own checks
    const json& spec = member(job, "specimen");
    const json& loading = member(job, "loading");
    const json& numerics = member(job, "numerics");
    const std::string shape = string_or(spec, "shape", "");
    const double d_mm = number_or(spec, "sphere_diameter_mm", 0.3);
    const double scale = number_or(spec, "scale", 1.0);

    // Shape / kind.
    if (kind == "tensile" && is_puncture_shape(shape)) {
        error("/specimen/shape", "'" + shape +
                                     "' is a puncture shape; a tensile job takes astm-d6693-iv, "
                                     "paper-block-d6693 or rectangle");
        return errors;
    }
    if (kind == "puncture" && is_tensile_shape(shape)) {
        error("/specimen/shape", "'" + shape + "' is a tensile shape; a puncture job takes astm-d4833-disc");
        return errors;
    }

    // Size limit. The specimen builder's estimate also checks its input; its complaint names the field
    // as "specimen.KEY: reason".
    std::size_t estimate = 0;
#if GMDEM_HAVE_SPECIMEN_ESTIMATE
    try {
        estimate = gmdem::specimen::estimate_particle_count(kind, spec);
    } catch (const std::invalid_argument& e) {
        const std::string what = e.what();
        static const std::regex re(R"(^specimen\.([A-Za-z0-9_]+): (.*)$)");
        std::smatch m;
        if (std::regex_match(what, m, re))
            error("/specimen/" + m[1].str(), m[2].str());
        else
            error("/specimen", what);
        return errors;
    }
#else
    estimate = local_estimate(kind, spec);
#endif
    if (estimate > limits.max_particles)
        error("/specimen", "about " + std::to_string(estimate) + " spheres, over the limit of " +
                               std::to_string(limits.max_particles) +
                               " (use fewer layers, a smaller scale or larger spheres)");

    // Stop fraction (the schema says [0, 1) too; repeated for jobs that skipped it).
    if (loading.contains("stop_force_fraction")) {
        const double f = number_or(loading, "stop_force_fraction", 0.5);
        if (!(f >= 0.0 && f < 1.0))
            error("/loading/stop_force_fraction",
                  "must be in [0, 1): 0 never stops on force, " + num(f) + " would stop before the peak");
    }

    // Method 'fire': adaptive_speed does not apply, and the increments are ordered min <= increment <=
    // elastic (the schema bounds each one).
    if (string_or(loading, "method", "dynamic") == "fire" && loading.contains("adaptive_speed") &&
        loading["adaptive_speed"].is_boolean() && loading["adaptive_speed"].get<bool>())
        error("/loading/adaptive_speed",
              "applies to method 'dynamic' only (method 'fire' sets its own increments)");
    {
        const double inc = number_or(loading, "fire_increment_mm", 0.005);
        const double lo = number_or(loading, "fire_min_increment_mm", 1e-5);
        const double hi = number_or(loading, "fire_elastic_increment_mm", 0.5);
        if (lo > inc)
            error("/loading/fire_min_increment_mm",
                  "must be <= fire_increment_mm (" + num(inc) + "), not " + num(lo));
        if (hi < inc)
            error("/loading/fire_elastic_increment_mm",
                  "must be >= fire_increment_mm (" + num(inc) + "), not " + num(hi));
    }

    if (kind == "tensile") {
        if (shape != "rectangle")
            for (const char* key : {"width_mm", "length_mm", "grip_length_mm"})
                if (spec.contains(key))
                    error(std::string("/specimen/") + key,
                          "only the rectangle shape reads it (this specimen is '" + shape + "')");
        if (shape == "rectangle") {
            const double w = number_or(spec, "width_mm", 6) * scale;
            const double len = number_or(spec, "length_mm", 40) * scale;
            const double grip = number_or(spec, "grip_length_mm", 5) * scale;
            if (2.0 * grip >= len)
                error("/specimen/grip_length_mm", "the two grip zones (2 x " + num(grip) +
                                                      " mm) leave no free length in the " + num(len) +
                                                      " mm strip");
            if (w < 2.0 * d_mm)
                error("/specimen/width_mm",
                      "the strip (" + num(w) + " mm) is narrower than two spheres of " + num(d_mm) + " mm");
            if (spec.contains("grip_length_modeled_mm") &&
                number_or(spec, "grip_length_modeled_mm", 2.5) * scale > grip)
                error("/specimen/grip_length_modeled_mm",
                      "longer than the grip zone grip_length_mm (" + num(grip) + " mm)");
        } else {
            const double narrow_mm = 6.0 * scale;
            if (narrow_mm < 3.0 * d_mm)
                error("/specimen/sphere_diameter_mm", "spheres of " + num(d_mm) +
                                                          " mm leave fewer than 3 across the " +
                                                          num(narrow_mm) + " mm narrow section");
        }
        const double max_strain = number_or(loading, "max_strain", 0.6);
        if (const auto it = numerics.find("snapshot_strains"); it != numerics.end() && it->is_array())
            for (std::size_t i = 0; i < it->size(); ++i)
                if ((*it)[i].is_number() && (*it)[i].get<double>() > max_strain)
                    error("/numerics/snapshot_strains/" + std::to_string(i),
                          "strain " + num((*it)[i].get<double>()) + " is beyond loading.max_strain (" +
                              num(max_strain) + "); the snapshot would never be taken");
    } else {
        const double disc_mm = number_or(spec, "diameter_mm", 50) * scale;
        const double opening_mm = number_or(spec, "opening_diameter_mm", 45) * scale;
        if (opening_mm >= disc_mm)
            error("/specimen/opening_diameter_mm", "the opening (" + num(opening_mm) +
                                                       " mm) must be smaller than the disc (" + num(disc_mm) +
                                                       " mm): the clamp holds the ring outside it");
        const json& probe = member(job, "probe");
        const double probe_mm = number_or(probe, "diameter_mm", 8);
        const double chamfer_mm = number_or(probe, "chamfer_mm", 0.8);
        if (probe_mm >= opening_mm)
            error("/probe/diameter_mm", "the probe (" + num(probe_mm) +
                                            " mm) must be narrower than the opening (" + num(opening_mm) +
                                            " mm after scale)");
        if (chamfer_mm >= probe_mm / 2.0)
            error("/probe/chamfer_mm", "the chamfer (" + num(chamfer_mm) +
                                           " mm) must be smaller than the probe radius (" +
                                           num(probe_mm / 2.0) + " mm)");
        if (opening_mm < 4.0 * d_mm)
            error("/specimen/sphere_diameter_mm", "spheres of " + num(d_mm) +
                                                      " mm leave fewer than 4 across the " + num(opening_mm) +
                                                      " mm opening");
        const double max_disp = number_or(loading, "max_displacement_mm", 40);
        if (const auto it = numerics.find("snapshot_displacements_mm");
            it != numerics.end() && it->is_array())
            for (std::size_t i = 0; i < it->size(); ++i)
                if ((*it)[i].is_number() && (*it)[i].get<double>() > max_disp)
                    error("/numerics/snapshot_displacements_mm/" + std::to_string(i),
                          "travel " + num((*it)[i].get<double>()) +
                              " mm is beyond loading.max_displacement_mm (" + num(max_disp) +
                              " mm); the snapshot would never be taken");
    }
    return errors;
}

}  // namespace gmdem::io
