// schemas/job-sweep.schema.json through the kind dispatch of job.schema.json.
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

TEST(SweepSchema, ExampleValidatesAndBadSweepsAreRefused) {
    const json good = example("sweep-small.json");
    EXPECT_EQ(errors_of(good), "");

    json both = good;
    both["overrides"] = {{{"loading.numerical_speed_mm_s", 100}}};
    EXPECT_NE(errors_of(both), "");

    json neither = good;
    neither.erase("grid");
    EXPECT_NE(errors_of(neither), "");

    json bad_path = good;
    bad_path["grid"] = {{"loading..x", {1}}};
    EXPECT_NE(errors_of(bad_path), "");

    json empty_values = good;
    empty_values["grid"] = {{"loading.max_strain", json::array()}};
    EXPECT_NE(errors_of(empty_values), "");

    json bad_base = good;
    bad_base["base"]["specimen"]["colour"] = "red";
    EXPECT_NE(errors_of(bad_base).find("/base/specimen/colour"), std::string::npos) << errors_of(bad_base);

    json nested = good;
    nested["base"] = good;  // a sweep of sweeps is not a job kind a sweep can hold
    EXPECT_NE(errors_of(nested), "");

    json list = good;
    list.erase("grid");
    list["overrides"] = {{{"parameters.overrides.normal_cohesion_Pa", 5e8}},
                         {{"loading.numerical_speed_mm_s", 100}}};
    EXPECT_EQ(errors_of(list), "");
}

}  // namespace
