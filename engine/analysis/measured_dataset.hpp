#pragma once
// Measured index-test data (schemas/dataset.schema.json) as the discrepancy analysis reads it: each test's
// conditions, its curve in the dataset's units (tensile: strain vs force per width [kN/m]; puncture:
// displacement [mm] vs force [N]) and/or its summary values, grouped into conditions (tests with identical
// kind, speed, temperature, direction and thickness are replicates).
#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "engine/analysis/curve_features.hpp"

namespace gmdem::analysis {

struct MeasuredTest {
    std::string id;
    std::string kind;  // "tensile" | "puncture"
    std::string standard;
    double speed_mm_min = 0;  // the lab's crosshead / probe speed
    double temperature_C = 23;
    std::string direction;       // "MD" | "XMD" | "" (not stated)
    double thickness_mm = 0;     // the test's own (override) or the material's
    std::optional<Curve> curve;  // x: strain or displacement [mm]; y: kN/m or N
    // Summary values (from the dataset's summary, or read off the curve when there is one).
    double peak = 0;        // yield strength [kN/m] or puncture resistance [N]
    double x_at_peak = 0;   // elongation at yield [-] or displacement at peak [mm]; 0 when unknown
    std::size_t group = 0;  // index into MeasuredDataset::groups
};

// One test condition; its tests are replicates.
struct ConditionGroup {
    std::string key;  // e.g. "tensile 50 mm/min 23 C MD 1.5 mm"
    std::string kind;
    double speed_mm_min = 0, temperature_C = 23, thickness_mm = 0;
    std::string direction;
    std::vector<std::size_t> tests;  // indices into MeasuredDataset::tests
};

struct MeasuredDataset {
    std::string name;
    double thickness_mm = 0;  // the material's
    std::vector<MeasuredTest> tests;
    std::vector<ConditionGroup> groups;
    std::size_t reference_group = 0;  // the tensile condition the baseline is calibrated on

    bool has_kind(const std::string& kind) const;
    // Distinct values of a condition among the tests of a kind ("" kind: all tests).
    std::vector<double> distinct_speeds(const std::string& kind = "") const;
    std::vector<double> distinct_temperatures(const std::string& kind = "") const;
    std::vector<std::string> distinct_directions(const std::string& kind = "") const;
};

// Reads a dataset document (already valid against dataset.schema.json, or an {"inline": {...}} wrapper).
// Throws std::invalid_argument naming the JSON pointer for what the analysis cannot use (a tensile test
// without a peak, a curve with fewer than 3 rows, no tensile test at all when `need_tensile`).
// Reference group: the tensile condition with the most tests; ties go to the one nearest D6693's
// standard conditions (50 mm/min, 23 C, MD).
MeasuredDataset parse_measured_dataset(const nlohmann::json& doc, bool need_tensile);

}  // namespace gmdem::analysis
