// Reading the job's "specimen" object: defaults, and bad input rejected with the field named.
#include <gtest/gtest.h>

#include <stdexcept>
#include <string>

#include <nlohmann/json.hpp>

#include "engine/specimen/build.hpp"
#include "engine/specimen/specimen_input.hpp"

namespace gs = gmdem::specimen;
using nlohmann::json;

namespace {

// The message of the std::invalid_argument that building throws ("" if none).
std::string error_of(const std::string& kind, const json& j) {
    try {
        (void)gs::build_specimen(kind, j);
    } catch (const std::invalid_argument& e) {
        return e.what();
    }
    return "";
}

}  // namespace

TEST(SpecimenInput, DefaultsAreThoseOfTheJobFormat) {
    const auto t = gs::parse_specimen_input("tensile", json{{"shape", "astm-d6693-iv"}});
    EXPECT_DOUBLE_EQ(t.sphere_diameter_mm, 0.3);
    EXPECT_EQ(t.layers, 1);
    EXPECT_DOUBLE_EQ(t.lattice_angle_deg, 0);
    EXPECT_DOUBLE_EQ(t.scale, 1.0);
    EXPECT_FALSE(t.nominal_thickness_mm.has_value());
    EXPECT_DOUBLE_EQ(t.grip_length_modeled_mm, 2.5);
    EXPECT_DOUBLE_EQ(t.width_mm, 6);
    EXPECT_DOUBLE_EQ(t.length_mm, 40);
    EXPECT_DOUBLE_EQ(t.grip_length_mm, 5);
    const auto p = gs::parse_specimen_input("puncture", json{{"shape", "astm-d4833-disc"}});
    EXPECT_DOUBLE_EQ(p.diameter_mm, 50);
    EXPECT_DOUBLE_EQ(p.opening_diameter_mm, 45);
}

TEST(SpecimenInput, ShapeOfTheOtherKindIsRejected) {
    EXPECT_EQ(error_of("tensile", {{"shape", "astm-d4833-disc"}}),
              "specimen.shape: 'astm-d4833-disc' is a puncture specimen");
    EXPECT_EQ(error_of("puncture", {{"shape", "astm-d6693-iv"}}),
              "specimen.shape: 'astm-d6693-iv' is a tensile specimen");
    EXPECT_NE(error_of("tensile", {{"shape", "dogbone"}}).find("specimen.shape: 'dogbone' is not a shape"),
              std::string::npos);
    EXPECT_NE(error_of("tensile", json::object()).find("specimen.shape"), std::string::npos);
    EXPECT_NE(error_of("tensile", {{"shape", 3}}).find("specimen.shape"), std::string::npos);
    EXPECT_NE(error_of("sweep", {{"shape", "rectangle"}}).find("kind"), std::string::npos);
    EXPECT_NE(error_of("tensile", json::array()).find("specimen"), std::string::npos);
}

TEST(SpecimenInput, BadValuesNameTheirField) {
    const std::pair<json, std::string> cases[] = {
        {{{"shape", "rectangle"}, {"sphere_diameter_mm", 0}}, "specimen.sphere_diameter_mm"},
        {{{"shape", "rectangle"}, {"sphere_diameter_mm", "0.3"}}, "specimen.sphere_diameter_mm"},
        {{{"shape", "rectangle"}, {"layers", 0}}, "specimen.layers"},
        {{{"shape", "rectangle"}, {"layers", 65}}, "specimen.layers"},
        {{{"shape", "rectangle"}, {"layers", 1.5}}, "specimen.layers"},
        {{{"shape", "rectangle"}, {"lattice_angle_deg", 200}}, "specimen.lattice_angle_deg"},
        {{{"shape", "rectangle"}, {"scale", -1}}, "specimen.scale"},
        {{{"shape", "rectangle"}, {"nominal_thickness_mm", 0}}, "specimen.nominal_thickness_mm"},
        {{{"shape", "rectangle"}, {"width_mm", -3}}, "specimen.width_mm"},
        {{{"shape", "rectangle"}, {"length_mm", 10}, {"grip_length_mm", 5}}, "specimen.grip_length_mm"},
        {{{"shape", "rectangle"}, {"widht_mm", 3}}, "specimen.widht_mm: unknown key"},
        {{{"shape", "astm-d6693-iv"}, {"grip_length_modeled_mm", 30}}, "specimen.grip_length_modeled_mm"},
        {{{"shape", "astm-d6693-iv"}, {"scale", 0.001}}, "specimen.scale"},
    };
    for (const auto& [j, field] : cases) {
        const std::string e = error_of("tensile", j);
        EXPECT_EQ(e.rfind(field, 0), 0u) << j.dump() << " -> '" << e << "'";
    }
    const std::pair<json, std::string> punct[] = {
        {{{"shape", "astm-d4833-disc"}, {"opening_diameter_mm", 60}}, "specimen.opening_diameter_mm"},
        {{{"shape", "astm-d4833-disc"}, {"diameter_mm", 0}}, "specimen.diameter_mm"},
        {{{"shape", "astm-d4833-disc"}, {"width_mm", 6}}, "specimen.width_mm: unknown key"},
        {{{"shape", "astm-d4833-disc"}, {"grip_length_modeled_mm", 2.5}}, "specimen.grip_length_modeled_mm"},
    };
    for (const auto& [j, field] : punct) {
        const std::string e = error_of("puncture", j);
        EXPECT_EQ(e.rfind(field, 0), 0u) << j.dump() << " -> '" << e << "'";
    }
}

TEST(SpecimenInput, EstimateIsCheapAreaOverCellAndValidates) {
    const json disc{{"shape", "astm-d4833-disc"}, {"layers", 6}};
    EXPECT_NEAR(static_cast<double>(gs::estimate_particle_count("puncture", disc)), 151188.0, 0.005 * 151188);
    EXPECT_EQ(gs::estimate_particle_count("tensile", {{"shape", "paper-block-d6693"}}), 28564u);
    EXPECT_THROW((void)gs::estimate_particle_count("tensile", {{"shape", "astm-d4833-disc"}}),
                 std::invalid_argument);
    // A huge request is estimated without building it.
    const json big{{"shape", "astm-d4833-disc"}, {"scale", 10}, {"layers", 64}};
    EXPECT_GT(gs::estimate_particle_count("puncture", big), 100'000'000u);
}
