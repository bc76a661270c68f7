// schemas/job-calibration.schema.json through the kind dispatch of job.schema.json.
#include <gtest/gtest.h>

#include <fstream>

#include "calibration_test_support.hpp"

namespace {

using nlohmann::json;

json example(const char* name) {
    std::ifstream in(gmdem::testing::kSchemaDir / "examples" / name);
    return json::parse(in);
}

std::string errors_of(const json& doc) {
    std::string s;
    for (const auto& e : gmdem::testing::schema_registry().validate("job", doc))
        s += gmdem::io::format_error(e) + "\n";
    return s;
}

TEST(CalibrationSchema, ExamplesValidate) {
    EXPECT_EQ(errors_of(example("calibration-small.json")), "");
    EXPECT_EQ(errors_of(example("calibration-paper-table2.json")), "");
}

TEST(CalibrationSchema, BadCalibrationsAreRefused) {
    const json good = example("calibration-small.json");
    json j = good;
    j["targets"].erase("thickness_mm");
    EXPECT_NE(errors_of(j).find("/targets"), std::string::npos) << errors_of(j);

    j = good;
    j["targets"]["yield_strength_MPa"] = 3;  // misspelt unit
    EXPECT_NE(errors_of(j).find("/targets/yield_strength_MPa"), std::string::npos) << errors_of(j);

    j = good;
    j["targets"]["strain_definition"] = "crosshead";
    EXPECT_NE(errors_of(j).find("/targets/strain_definition"), std::string::npos) << errors_of(j);

    j = good;
    j["targets"]["puncture_resistance_N"] = 480;  // a puncture target needs a puncture job
    EXPECT_NE(errors_of(j), "");
    j["puncture"] = example("puncture-small.json");
    EXPECT_EQ(errors_of(j), "");

    j = good;
    j["base"] = example("puncture-small.json");  // the base is a tensile job
    EXPECT_NE(errors_of(j), "");

    j = good;
    j["max_iterations_per_parameter"] = 0;
    EXPECT_NE(errors_of(j).find("/max_iterations_per_parameter"), std::string::npos) << errors_of(j);

    j = good;
    j["tolerances"]["modulus_relative"] = 0;
    EXPECT_NE(errors_of(j).find("/tolerances/modulus_relative"), std::string::npos) << errors_of(j);
}

}  // namespace
