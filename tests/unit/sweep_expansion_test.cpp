// analysis sweeps: list and grid expansion (counts, order, dotted paths, the parameters.overrides rule),
// the table (a failing child fails alone) and its CSV.
#include "engine/analysis/sweep.hpp"

#include <gtest/gtest.h>

#include <fstream>
#include <sstream>

#include "calibration_test_support.hpp"
#include "engine/analysis/dotted_path.hpp"
#include "engine/analysis/table_csv.hpp"

namespace {

using namespace gmdem::analysis;
using nlohmann::json;

json small_base() {
    std::ifstream in(gmdem::testing::kSchemaDir / "examples" / "tensile-small.json");
    return json::parse(in);
}

TEST(DottedPath, SetsNestedKeysAndTurnsASetNameIntoOverrides) {
    json job = small_base();
    set_dotted_path(job, "loading.numerical_speed_mm_s", 1000);
    set_dotted_path(job, "numerics.new_block.value", 3);
    set_dotted_path(job, "parameters.overrides.normal_cohesion_Pa", 5e8);
    EXPECT_EQ(job["loading"]["numerical_speed_mm_s"], 1000);
    EXPECT_EQ(job["loading"]["max_strain"], 0.3);  // siblings kept
    EXPECT_EQ(job["numerics"]["new_block"]["value"], 3);
    EXPECT_EQ(job["parameters"],
              json({{"set", "meidani2017-hdpe"}, {"overrides", {{"normal_cohesion_Pa", 5e8}}}}));
    set_dotted_path(job, "parameters.overrides.shear_cohesion_Pa", 6e8);
    EXPECT_EQ(job["parameters"]["overrides"].size(), 2u);

    json inl = {
        {"parameters",
         {{"inline", {{"particle_modulus_Pa", 1e9}}}, {"resolved_from", {{"set", "x"}, {"revision", 1}}}}}};
    set_dotted_path(inl, "parameters.overrides.particle_modulus_Pa", 2e9);
    EXPECT_EQ(inl["parameters"]["inline"]["particle_modulus_Pa"], 2e9);
    EXPECT_FALSE(inl["parameters"].contains("overrides"));
    EXPECT_FALSE(inl["parameters"].contains("resolved_from"));

    EXPECT_THROW(set_dotted_path(job, "loading.max_strain.x", 1), std::invalid_argument);
    EXPECT_THROW(set_dotted_path(job, "a..b", 1), std::invalid_argument);
    EXPECT_THROW(set_dotted_path(job, "", 1), std::invalid_argument);
}

TEST(SweepExpansion, GridIsTheCartesianProductLastPathFastest) {
    json spec = {{"kind", "sweep"},
                 {"base", small_base()},
                 {"grid",
                  {{"parameters.overrides.particle_modulus_Pa", {1e9, 2e9, 3e9}},
                   {"specimen.lattice_angle_deg", {0, 30}}}}};
    const auto children = expand_sweep(spec);
    ASSERT_EQ(children.size(), 6u);
    EXPECT_EQ(
        sweep_override_paths(spec),
        (std::vector<std::string>{"parameters.overrides.particle_modulus_Pa", "specimen.lattice_angle_deg"}));
    EXPECT_EQ(children[0].point["specimen.lattice_angle_deg"], 0);
    EXPECT_EQ(children[1].point["specimen.lattice_angle_deg"], 30);
    EXPECT_EQ(children[1].point["parameters.overrides.particle_modulus_Pa"], 1e9);
    EXPECT_EQ(children[5].point["parameters.overrides.particle_modulus_Pa"], 3e9);
    EXPECT_EQ(children[5].job["parameters"]["overrides"]["particle_modulus_Pa"], 3e9);
    EXPECT_EQ(children[5].job["specimen"]["lattice_angle_deg"], 30);
    EXPECT_EQ(children[5].job["parameters"]["set"], "meidani2017-hdpe");
    EXPECT_NE(children[2].label.find("[sweep 3/6: "), std::string::npos) << children[2].label;
    EXPECT_EQ(children[2].job["label"], children[2].label);
    for (std::size_t i = 0; i < children.size(); ++i) EXPECT_EQ(children[i].index, i);
    // Every child still validates as an ordinary job.
    for (const auto& c : children)
        EXPECT_TRUE(gmdem::testing::schema_registry().validate("job", c.job).empty()) << c.job.dump();
}

TEST(SweepExpansion, ListGivesOneChildPerObject) {
    json spec = {
        {"kind", "sweep"},
        {"base", small_base()},
        {"overrides",
         {{{"parameters.overrides.normal_cohesion_Pa", 5e8}, {"parameters.overrides.shear_cohesion_Pa", 5e8}},
          {{"parameters.overrides.normal_cohesion_Pa", 1e9}, {"parameters.overrides.shear_cohesion_Pa", 1e9}},
          {{"loading.numerical_speed_mm_s", 250}}}}};
    const auto children = expand_sweep(spec);
    ASSERT_EQ(children.size(), 3u);
    EXPECT_EQ(sweep_override_paths(spec).size(), 3u);
    EXPECT_EQ(children[1].job["parameters"]["overrides"]["shear_cohesion_Pa"], 1e9);
    EXPECT_EQ(children[2].job["parameters"], "meidani2017-hdpe");
    EXPECT_EQ(children[2].job["loading"]["numerical_speed_mm_s"], 250);
}

TEST(SweepExpansion, BadSpecsAreRefused) {
    json base = small_base();
    EXPECT_THROW(expand_sweep(json{{"kind", "sweep"}, {"base", base}}), std::invalid_argument);
    EXPECT_THROW(expand_sweep(json{{"kind", "sweep"}, {"base", base}, {"overrides", json::array()}}),
                 std::invalid_argument);
    EXPECT_THROW(expand_sweep(json{{"kind", "sweep"}, {"base", base}, {"grid", {{"a", json::array()}}}}),
                 std::invalid_argument);
    EXPECT_THROW(expand_sweep(json{
                     {"kind", "sweep"}, {"base", base}, {"grid", {{"a", {1}}}}, {"overrides", {{{"a", 1}}}}}),
                 std::invalid_argument);
    EXPECT_THROW(
        expand_sweep(json{{"kind", "sweep"}, {"base", base}, {"grid", {{"loading.max_strain.x", {1}}}}}),
        std::invalid_argument);
    json huge = {{"kind", "sweep"}, {"base", base}, {"grid", json::object()}};
    for (const char* p : {"a", "b", "c", "d", "e"}) huge["grid"][p] = {1, 2, 3, 4, 5, 6, 7};
    EXPECT_THROW(expand_sweep(huge), std::invalid_argument);  // 16807 > kMaxSweepChildren
}

TEST(SweepRun, AFailingChildFailsAloneAndTheTableSaysWhy) {
    json spec = {{"kind", "sweep"},
                 {"base", small_base()},
                 {"grid", {{"parameters.overrides.particle_modulus_Pa", {1e9, -5.0, 3e9}}}}};
    gmdem::testing::AnalyticSheet sheet;
    auto inner = sheet.runner();
    int seen = 0;
    SweepHooks hooks;
    hooks.on_child_done = [&](std::size_t done, std::size_t all, const SweepChild&,
                              const SweepChildOutcome&) {
        EXPECT_EQ(all, 3u);
        seen = static_cast<int>(done);
    };
    const json r = run_sweep(spec, gmdem::testing::offline_preparer(), inner, hooks);
    EXPECT_EQ(seen, 3);
    EXPECT_EQ(sheet.runs, 2);  // the invalid child never ran
    EXPECT_EQ(r["succeeded"], 2);
    EXPECT_EQ(r["failed"], 1);
    const json& t = r["table"];
    ASSERT_EQ(t["rows"].size(), 3u);
    const auto& cols = t["columns"];
    EXPECT_EQ(cols[0], "parameters.overrides.particle_modulus_Pa");
    auto col = [&](const std::string& name) {
        for (std::size_t i = 0; i < cols.size(); ++i)
            if (cols[i] == name) return i;
        ADD_FAILURE() << "no column " << name;
        return std::size_t{0};
    };
    for (const char* m :
         {"peak_force_N", "yield_strength_kN_per_m", "elongation_at_yield", "secant_modulus_MPa",
          "initial_modulus_MPa", "puncture_resistance_N", "broken_bonds", "steps", "wall_seconds", "status"})
        col(m);
    EXPECT_EQ(t["rows"][0][col("status")], "succeeded");
    EXPECT_EQ(t["rows"][1][col("status")], "failed");
    EXPECT_NE(t["rows"][1][col("error")].get<std::string>().find("particle_modulus_Pa"), std::string::npos)
        << t["rows"][1][col("error")];
    EXPECT_TRUE(t["rows"][1][col("peak_force_N")].is_null());
    EXPECT_TRUE(t["rows"][0][col("puncture_resistance_N")].is_null());  // a tensile child has none
    EXPECT_GT(t["rows"][2][col("initial_modulus_MPa")].get<double>(),
              t["rows"][0][col("initial_modulus_MPa")].get<double>());
    // Children ran resolved.
    EXPECT_TRUE(r["children"][0]["job"]["parameters"].contains("inline"));

    std::ostringstream csv;
    write_table_csv(t, csv);
    std::istringstream lines(csv.str());
    std::string header, line;
    std::getline(lines, header);
    EXPECT_EQ(header.rfind("parameters.overrides.particle_modulus_Pa,peak_force_N,", 0), 0u) << header;
    int n = 0;
    while (std::getline(lines, line)) ++n;
    EXPECT_EQ(n, 3);
}

TEST(SweepRun, CancelStopsTheSweep) {
    json spec = {
        {"kind", "sweep"}, {"base", small_base()}, {"grid", {{"loading.numerical_speed_mm_s", {100, 200}}}}};
    ChildRunner cancelled = [](const json&, const std::string&) -> json { throw gmdem::io::JobCancelled(); };
    EXPECT_THROW(run_sweep(spec, gmdem::testing::offline_preparer(), cancelled), gmdem::io::JobCancelled);
}

TEST(TableCsv, QuotesAndNulls) {
    json t = {{"columns", {"a", "b,c"}}, {"rows", {{1.5, nullptr}, {"x\"y", "p,q"}}}};
    std::ostringstream out;
    write_table_csv(t, out);
    EXPECT_EQ(out.str(), "a,\"b,c\"\n1.5,\n\"x\"\"y\",\"p,q\"\n");
    EXPECT_THROW(write_table_csv(json{{"columns", {"a"}}, {"rows", {{1, 2}}}}, out), std::invalid_argument);
}

}  // namespace
