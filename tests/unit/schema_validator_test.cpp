// SchemaRegistry: every shipped file validates; each bad input yields one error naming the field.
#include "engine/io/schema_validator.hpp"

#include <gtest/gtest.h>

#include <unistd.h>

#include <atomic>
#include <cstdlib>
#include <fstream>
#include <sstream>
#include <thread>

namespace {

using gmdem::io::SchemaRegistry;
using gmdem::io::ValidationError;
using nlohmann::json;

const std::filesystem::path kSchemas = std::filesystem::path(GMDEM_SOURCE_DIR) / "schemas";

json read_json(const std::filesystem::path& p) {
    std::ifstream in(p);
    return json::parse(in);
}

const SchemaRegistry& registry() {
    static const SchemaRegistry r = SchemaRegistry::load(kSchemas);
    return r;
}

std::string dump(const std::vector<ValidationError>& errors) {
    std::string s;
    for (const auto& e : errors) s += gmdem::io::format_error(e) + "\n";
    return s;
}

json small_tensile() {
    return read_json(kSchemas / "examples" / "tensile-small.json");
}
json small_puncture() {
    return read_json(kSchemas / "examples" / "puncture-small.json");
}

// Exactly one error, at `pointer`, whose message contains `fragment`.
void expect_single_error(const json& doc, const std::string& pointer, const std::string& fragment,
                         const std::string& schema = "job") {
    const auto errors = registry().validate(schema, doc);
    ASSERT_EQ(errors.size(), 1u) << dump(errors);
    EXPECT_EQ(errors[0].pointer, pointer) << dump(errors);
    EXPECT_NE(errors[0].message.find(fragment), std::string::npos) << dump(errors);
}

TEST(SchemaRegistry, LoadsEverySchemaFile) {
    for (const char* name :
         {"job", "job-tensile", "job-puncture", "job-common", "parameters", "parameter-set"})
        EXPECT_TRUE(registry().has(name)) << name;
    EXPECT_FALSE(registry().has("nope"));
    EXPECT_EQ(registry().dir(), kSchemas);
    EXPECT_THROW(registry().validate("nope", json::object()), std::invalid_argument);
}

TEST(SchemaRegistry, EveryExampleJobValidates) {
    int n = 0;
    for (const auto& entry : std::filesystem::directory_iterator(kSchemas / "examples")) {
        if (entry.path().extension() != ".json") continue;
        ++n;
        const auto errors = registry().validate("job", read_json(entry.path()));
        EXPECT_TRUE(errors.empty()) << entry.path() << "\n" << dump(errors);
    }
    EXPECT_GE(n, 8);
}

TEST(SchemaRegistry, EveryShippedParameterSetValidates) {
    int n = 0;
    for (const auto& entry : std::filesystem::directory_iterator(kSchemas / "parameter-sets")) {
        if (entry.path().extension() != ".json") continue;
        ++n;
        const json set = read_json(entry.path());
        EXPECT_TRUE(registry().validate("parameter-set", set).empty()) << entry.path();
        EXPECT_TRUE(registry().validate("parameters", set["parameters"]).empty()) << entry.path();
        EXPECT_EQ(set["name"], entry.path().stem().string());
    }
    EXPECT_GE(n, 1);
}

TEST(SchemaRegistry, PaperTable3Values) {
    const json p = read_json(kSchemas / "parameter-sets" / "meidani2017-hdpe.json")["parameters"];
    EXPECT_DOUBLE_EQ(p["particle_modulus_Pa"].get<double>(), 3.0e9);
    EXPECT_DOUBLE_EQ(p["density_kg_m3"].get<double>(), 940);
    EXPECT_DOUBLE_EQ(p["friction_angle_deg"].get<double>(), 0);
    EXPECT_DOUBLE_EQ(p["stiffness_ratio"].get<double>(), 0.3);
    EXPECT_DOUBLE_EQ(p["normal_cohesion_Pa"].get<double>(), 1.0e9);
    EXPECT_DOUBLE_EQ(p["shear_cohesion_Pa"].get<double>(), 1.0e9);
    EXPECT_EQ(p["adhesion_area"], "yade");
    EXPECT_EQ(p["rotations"], false);
}

TEST(SchemaRegistry, UnknownKeyNamesTheKey) {
    json j = small_tensile();
    j["specimen"]["colour"] = "red";
    expect_single_error(j, "/specimen/colour", "unknown key");
}

TEST(SchemaRegistry, EveryUnknownKeyIsReported) {
    json j = small_tensile();
    j["specimen"]["colour"] = "red";
    j["specimen"]["layres"] = 2;
    const auto errors = registry().validate("job", j);
    ASSERT_EQ(errors.size(), 2u) << dump(errors);
    EXPECT_EQ(errors[0].pointer, "/specimen/colour");
    EXPECT_EQ(errors[1].pointer, "/specimen/layres");
    EXPECT_NE(errors[1].message.find("did you mean 'layers'"), std::string::npos) << dump(errors);
}

TEST(SchemaRegistry, UnknownTopLevelKey) {
    json j = small_tensile();
    j["prioirty"] = 3;
    expect_single_error(j, "/prioirty", "unknown key");
}

TEST(SchemaRegistry, NegativeSize) {
    json j = small_tensile();
    j["specimen"]["width_mm"] = -3;
    expect_single_error(j, "/specimen/width_mm", "must be > 0");
}

TEST(SchemaRegistry, ZeroSpeed) {
    json j = small_tensile();
    j["loading"]["numerical_speed_mm_s"] = 0;
    const auto errors = registry().validate("job", j);
    ASSERT_EQ(errors.size(), 1u) << dump(errors);
    EXPECT_EQ(gmdem::io::format_error(errors[0]), "/loading/numerical_speed_mm_s: must be > 0");
}

TEST(SchemaRegistry, WrongType) {
    json j = small_tensile();
    j["specimen"]["layers"] = "two";
    expect_single_error(j, "/specimen/layers", "must be an integer, not a string");
    j = small_tensile();
    j["loading"]["adaptive_speed"] = 1;
    expect_single_error(j, "/loading/adaptive_speed", "must be true or false");
}

TEST(SchemaRegistry, MissingKind) {
    json j = small_tensile();
    j.erase("kind");
    expect_single_error(j, "/kind", "required key is missing");
}

TEST(SchemaRegistry, UnknownKind) {
    json j = small_tensile();
    j["kind"] = "shear";
    expect_single_error(j, "/kind", "unknown kind 'shear'");
    j["kind"] = "common";  // job-common.schema.json exists but is no kind
    expect_single_error(j, "/kind", "unknown kind 'common'");
    j["kind"] = 7;
    expect_single_error(j, "/kind", "must be a string");
}

TEST(SchemaRegistry, MissingRequiredMembers) {
    json j = small_tensile();
    j.erase("parameters");
    expect_single_error(j, "/parameters", "required key is missing");
    j = small_tensile();
    j["specimen"].erase("shape");
    expect_single_error(j, "/specimen/shape", "required key is missing");
}

TEST(SchemaRegistry, KindDispatchGivesTheKindsErrorsOnly) {
    // A puncture-only member in a tensile job: one error, not a oneOf cascade.
    json j = small_tensile();
    j["probe"] = {{"diameter_mm", 8}};
    expect_single_error(j, "/probe", "unknown key");
    // A tensile-only numerics member in a puncture job.
    j = small_puncture();
    j["numerics"]["snapshot_strains"] = {0.1};
    expect_single_error(j, "/numerics/snapshot_strains", "unknown key");
}

TEST(SchemaRegistry, ShapeOfTheOtherKind) {
    json j = small_tensile();
    j["specimen"]["shape"] = "astm-d4833-disc";
    expect_single_error(j, "/specimen/shape", "must be one of");
}

TEST(SchemaRegistry, ArrayItemsArePointedAt) {
    json j = small_tensile();
    j["numerics"]["snapshot_strains"] = {0.1, -1, "a"};
    const auto errors = registry().validate("job", j);
    ASSERT_EQ(errors.size(), 2u) << dump(errors);
    EXPECT_EQ(errors[0].pointer, "/numerics/snapshot_strains/1");
    EXPECT_EQ(errors[1].pointer, "/numerics/snapshot_strains/2");
}

TEST(SchemaRegistry, StopFractionRange) {
    json j = small_puncture();
    j["loading"]["stop_force_fraction"] = 1;
    expect_single_error(j, "/loading/stop_force_fraction", "must be < 1");
}

TEST(SchemaRegistry, ParametersForms) {
    json j = small_tensile();
    j["parameters"] = {
        {"set", "meidani2017-hdpe"}, {"revision", 1}, {"overrides", {{"normal_cohesion_Pa", 2e9}}}};
    EXPECT_TRUE(registry().validate("job", j).empty());
    j["parameters"] = {
        {"inline", read_json(kSchemas / "parameter-sets" / "meidani2017-hdpe.json")["parameters"]}};
    EXPECT_TRUE(registry().validate("job", j).empty());
    j["parameters"]["resolved_from"] = {{"set", "meidani2017-hdpe"}, {"revision", 1}};
    EXPECT_TRUE(registry().validate("job", j).empty());

    j["parameters"] = 5;
    expect_single_error(j, "/parameters", "must be a string or an object");
    j["parameters"] = "Bad Name";
    expect_single_error(j, "/parameters", "must match the pattern");
    j["parameters"] = {{"set", "meidani2017-hdpe"}, {"revison", 1}};
    expect_single_error(j, "/parameters/revison", "unknown key");
    j["parameters"] = {{"set", "meidani2017-hdpe"}, {"overrides", {{"normal_cohesion_Pa", -1}}}};
    expect_single_error(j, "/parameters/overrides/normal_cohesion_Pa", "must be >= 0");
    j["parameters"] = {
        {"inline", {{"particle_modulus_Pa", 3e9}, {"density_kg_m3", 940}, {"normal_cohesion_Pa", 1e9}}}};
    expect_single_error(j, "/parameters/inline/shear_cohesion_Pa", "required key is missing");
}

TEST(SchemaRegistry, ParameterSetDocument) {
    json set = read_json(kSchemas / "parameter-sets" / "meidani2017-hdpe.json");
    set["name"] = "Has Spaces";
    expect_single_error(set, "/name", "must match the pattern", "parameter-set");
    set["name"] = "ok-name";
    set["parameters"]["adhesion_area"] = "square";
    expect_single_error(set, "/parameters/adhesion_area", "unknown value 'square'", "parameter-set");
}

TEST(SchemaRegistry, NotAnObject) {
    expect_single_error(json::array({1, 2}), "", "must be an object");
}

TEST(SchemaRegistry, ConcurrentValidation) {
    json bad = small_tensile();
    bad["loading"]["numerical_speed_mm_s"] = 0;
    std::vector<std::thread> threads;
    std::atomic<int> failures{0};
    for (int t = 0; t < 4; ++t)
        threads.emplace_back([&] {
            for (int i = 0; i < 50; ++i)
                if (registry().validate("job", bad).size() != 1 ||
                    !registry().validate("job", small_tensile()).empty())
                    ++failures;
        });
    for (auto& t : threads) t.join();
    EXPECT_EQ(failures.load(), 0);
}

TEST(SchemaRegistry, BadSchemaFileIsNamed) {
    const auto dir =
        std::filesystem::temp_directory_path() / ("gmdem-bad-schema-" + std::to_string(::getpid()));
    std::filesystem::create_directories(dir);
    std::ofstream(dir / "broken.schema.json") << "{ \"type\": ";
    try {
        SchemaRegistry::load(dir);
        ADD_FAILURE() << "no exception";
    } catch (const std::runtime_error& e) {
        EXPECT_NE(std::string(e.what()).find("broken.schema.json"), std::string::npos) << e.what();
    }
    std::ofstream(dir / "broken.schema.json") << R"({"$ref": "missing.schema.json"})";
    try {
        SchemaRegistry::load(dir);
        ADD_FAILURE() << "no exception";
    } catch (const std::runtime_error& e) {
        EXPECT_NE(std::string(e.what()).find("broken.schema.json"), std::string::npos) << e.what();
    }
    std::filesystem::remove_all(dir);
    EXPECT_THROW(SchemaRegistry::load(dir), std::runtime_error);
}

TEST(SchemaRegistry, DefaultSchemaDir) {
    ::setenv("GMDEM_SCHEMA_DIR", "/some/where", 1);
    EXPECT_EQ(gmdem::io::default_schema_dir(), std::filesystem::path("/some/where"));
    ::unsetenv("GMDEM_SCHEMA_DIR");
    EXPECT_EQ(gmdem::io::default_schema_dir(), std::filesystem::path(GMDEM_SCHEMA_DIR_DEFAULT));
}

TEST(SchemaRegistry, PointerEscaping) {
    EXPECT_EQ(gmdem::io::json_pointer_escape("a/b~c"), "a~1b~0c");
    json j = small_tensile();
    j["specimen"]["a/b"] = 1;
    expect_single_error(j, "/specimen/a~1b", "unknown key");
}

}  // namespace
