// `gmdem validate` and the input errors every subcommand shares (exit codes 0, 2, 3).
#include <gtest/gtest.h>

#include <functional>

#include "cli_test_support.hpp"

namespace {

using namespace gmdem_test;
using nlohmann::json;

json small_tensile() {
    return read_json(kExamples / "tensile-small.json");
}

TEST(CliValidate, EveryExamplePrintsOk) {
    ScratchDir scratch("validate-ok");
    for (const auto& entry : std::filesystem::directory_iterator(kExamples)) {
        if (entry.path().extension() != ".json") continue;
        const auto r = run_cli({"validate", entry.path().string()}, scratch.path);
        EXPECT_EQ(r.exit_code, 0) << entry.path() << "\n" << r.out << r.err;
        EXPECT_EQ(r.out, "ok\n") << entry.path();
    }
}

TEST(CliValidate, OneLinePerErrorAndExit2) {
    ScratchDir scratch("validate-bad");
    json j = small_tensile();
    j["loading"]["numerical_speed_mm_s"] = 0;
    j["specimen"]["colour"] = "red";
    const auto file = scratch.write_json("job.json", j);
    const auto r = run_cli({"validate", file.string()}, scratch.path);
    EXPECT_EQ(r.exit_code, 2);
    const auto l = lines(r.out);
    ASSERT_EQ(l.size(), 2u) << r.out;
    EXPECT_EQ(l[0], "/loading/numerical_speed_mm_s: must be > 0");
    EXPECT_EQ(l[1], "/specimen/colour: unknown key");
}

TEST(CliValidate, BadInputCases) {
    ScratchDir scratch("validate-cases");
    struct Case {
        const char* name;
        std::function<void(json&)> edit;
        const char* pointer;
    };
    const Case cases[] = {
        {"unknown key", [](json& j) { j["loading"]["sped"] = 1; }, "/loading/sped"},
        {"negative size", [](json& j) { j["specimen"]["length_mm"] = -1; }, "/specimen/length_mm"},
        {"zero speed", [](json& j) { j["loading"]["numerical_speed_mm_s"] = 0; },
         "/loading/numerical_speed_mm_s"},
        {"wrong type", [](json& j) { j["specimen"]["sphere_diameter_mm"] = "0.3"; },
         "/specimen/sphere_diameter_mm"},
        {"missing kind", [](json& j) { j.erase("kind"); }, "/kind"},
        {"unknown kind", [](json& j) { j["kind"] = "shear"; }, "/kind"},
        {"unknown parameter set", [](json& j) { j["parameters"] = "no-such-set"; }, "/parameters"},
        {"over the sphere limit",
         [](json& j) {
             j["specimen"]["layers"] = 64;
             j["specimen"]["width_mm"] = 900;
             j["specimen"]["length_mm"] = 900;
         },
         "/specimen"},
        {"probe wider than the opening",
         [](json& j) {
             j = read_json(kExamples / "puncture-small.json");
             j["probe"]["diameter_mm"] = 12;
         },
         "/probe/diameter_mm"},
    };
    for (const auto& c : cases) {
        json j = small_tensile();
        c.edit(j);
        const auto file = scratch.write_json("job.json", j);
        const auto r = run_cli({"validate", file.string()}, scratch.path);
        EXPECT_EQ(r.exit_code, 2) << c.name;
        const auto l = lines(r.out);
        ASSERT_EQ(l.size(), 1u) << c.name << ":\n" << r.out;
        EXPECT_EQ(l[0].rfind(std::string(c.pointer) + ": ", 0), 0u) << c.name << ": " << l[0];
    }
}

TEST(CliValidate, MaxParticlesOption) {
    ScratchDir scratch("validate-limit");
    const auto r = run_cli({"validate", (kExamples / "tensile-small.json").string(), "--max-particles", "50"},
                           scratch.path);
    EXPECT_EQ(r.exit_code, 2);
    EXPECT_NE(r.out.find("/specimen: about"), std::string::npos) << r.out;
}

TEST(CliValidate, UnreadableFileExits3) {
    ScratchDir scratch("validate-missing");
    const auto r = run_cli({"validate", (scratch.path / "nope.json").string()}, scratch.path);
    EXPECT_EQ(r.exit_code, 3);
    EXPECT_NE(r.err.find("nope.json: cannot be opened"), std::string::npos) << r.err;
}

TEST(CliValidate, InvalidJsonExits2) {
    ScratchDir scratch("validate-syntax");
    const auto file = scratch.write("job.json", "{\"kind\": \"tensile\",\n");
    const auto r = run_cli({"validate", file.string()}, scratch.path);
    EXPECT_EQ(r.exit_code, 2);
    EXPECT_NE(r.out.find("not valid JSON"), std::string::npos) << r.out;
}

TEST(CliValidate, BadSchemaDirExits3) {
    ScratchDir scratch("validate-schemadir");
    const auto r = run_cli({"validate", (kExamples / "tensile-small.json").string(), "--schema-dir",
                            (scratch.path / "none").string()},
                           scratch.path);
    EXPECT_EQ(r.exit_code, 3);
    EXPECT_NE(r.err.find("cannot load the schemas"), std::string::npos) << r.err;
}

TEST(CliValidate, RunRefusesBadInputWithOneLinePerErrorOnStderr) {
    ScratchDir scratch("run-bad");
    json j = small_tensile();
    j["loading"]["numerical_speed_mm_s"] = 0;
    j["specimen"]["layers"] = "two";
    const auto file = scratch.write_json("job.json", j);
    const auto out = scratch.path / "result";
    const auto r = run_cli({"run", file.string(), "--out", out.string()}, scratch.path);
    EXPECT_EQ(r.exit_code, 2);
    const auto l = lines(r.err);
    ASSERT_EQ(l.size(), 2u) << r.err;
    EXPECT_EQ(l[0], file.string() + ": /loading/numerical_speed_mm_s: must be > 0");
    EXPECT_EQ(l[1], file.string() + ": /specimen/layers: must be an integer, not a string");
    EXPECT_TRUE(r.out.empty()) << r.out;
    EXPECT_FALSE(std::filesystem::exists(out));
}

TEST(CliValidate, UsageErrorsExit2) {
    ScratchDir scratch("usage");
    EXPECT_EQ(run_cli({}, scratch.path).exit_code, 2);
    EXPECT_EQ(run_cli({"frobnicate"}, scratch.path).exit_code, 2);
    EXPECT_EQ(run_cli({"run", (kExamples / "tensile-small.json").string()}, scratch.path).exit_code,
              2);  // no --out
    EXPECT_EQ(run_cli({"--help"}, scratch.path).exit_code, 0);
}

TEST(CliVersion, PrintsTheVersion) {
    ScratchDir scratch("version");
    const auto r = run_cli({"version"}, scratch.path);
    EXPECT_EQ(r.exit_code, 0);
    EXPECT_EQ(r.out.rfind("gmdem ", 0), 0u) << r.out;
}

}  // namespace
