// resolve_parameters / resolve_job_parameters against schemas/parameter-sets/.
#include "engine/io/parameter_resolution.hpp"

#include <gtest/gtest.h>

#include <unistd.h>

#include <fstream>

#include "engine/io/job_runner.hpp"

namespace {

using namespace gmdem::io;
using nlohmann::json;

const std::filesystem::path kSchemas = std::filesystem::path(GMDEM_SOURCE_DIR) / "schemas";

const SchemaRegistry& registry() {
    static const SchemaRegistry r = SchemaRegistry::load(kSchemas);
    return r;
}

ParameterSetLookup shipped() {
    return directory_parameter_sets(kSchemas / "parameter-sets", &registry());
}

json table3() {
    std::ifstream in(kSchemas / "parameter-sets" / "meidani2017-hdpe.json");
    return json::parse(in)["parameters"];
}

std::string dump(const std::vector<ValidationError>& errors) {
    std::string s;
    for (const auto& e : errors) s += format_error(e) + "\n";
    return s;
}

TEST(ParameterResolution, ByName) {
    const auto r = resolve_parameters("meidani2017-hdpe", shipped(), &registry());
    ASSERT_TRUE(r.errors.empty()) << dump(r.errors);
    EXPECT_EQ(r.parameters["inline"], complete_parameters(table3()));
    EXPECT_EQ(r.parameters["resolved_from"], (json{{"set", "meidani2017-hdpe"}, {"revision", 1}}));
}

TEST(ParameterResolution, SetRevisionOverrides) {
    const json member = {
        {"set", "meidani2017-hdpe"}, {"revision", 1}, {"overrides", {{"normal_cohesion_Pa", 2e9}}}};
    const auto r = resolve_parameters(member, shipped(), &registry());
    ASSERT_TRUE(r.errors.empty()) << dump(r.errors);
    EXPECT_DOUBLE_EQ(r.parameters["inline"]["normal_cohesion_Pa"].get<double>(), 2e9);
    EXPECT_DOUBLE_EQ(r.parameters["inline"]["shear_cohesion_Pa"].get<double>(), 1e9);
    EXPECT_EQ(r.parameters["resolved_from"]["revision"], 1);
    EXPECT_EQ(r.parameters["resolved_from"]["overrides"], member["overrides"]);
}

TEST(ParameterResolution, InlineGetsDefaults) {
    const json member = {{"inline",
                          {{"particle_modulus_Pa", 3e9},
                           {"density_kg_m3", 940},
                           {"normal_cohesion_Pa", 1e9},
                           {"shear_cohesion_Pa", 1e9}}}};
    const auto r = resolve_parameters(member, shipped(), &registry());
    ASSERT_TRUE(r.errors.empty()) << dump(r.errors);
    EXPECT_FALSE(r.parameters.contains("resolved_from"));
    EXPECT_EQ(r.parameters["inline"]["bond_law"], "cohesive-brittle");
    EXPECT_EQ(r.parameters["inline"]["adhesion_area"], "yade");
    EXPECT_DOUBLE_EQ(r.parameters["inline"]["stiffness_ratio"].get<double>(), 0.3);
    EXPECT_EQ(r.parameters["inline"]["rotations"], false);
    EXPECT_TRUE(registry().validate("parameters", r.parameters["inline"]).empty());
}

TEST(ParameterResolution, ResolvedFormIsAFixedPoint) {
    const auto once = resolve_parameters("meidani2017-hdpe", shipped(), &registry());
    const auto twice = resolve_parameters(once.parameters, shipped(), &registry());
    ASSERT_TRUE(twice.errors.empty()) << dump(twice.errors);
    EXPECT_EQ(once.parameters, twice.parameters);
}

TEST(ParameterResolution, UnknownSet) {
    auto r = resolve_parameters("no-such-set", shipped(), &registry());
    ASSERT_EQ(r.errors.size(), 1u);
    EXPECT_EQ(format_error(r.errors[0]), "/parameters: unknown parameter set 'no-such-set'");
    r = resolve_parameters(json{{"set", "x"}}, shipped(), &registry());
    ASSERT_EQ(r.errors.size(), 1u);
    EXPECT_EQ(format_error(r.errors[0]), "/parameters/set: unknown parameter set 'x'");
    r = resolve_parameters("../../etc/passwd", shipped(), &registry());
    ASSERT_EQ(r.errors.size(), 1u);
    EXPECT_EQ(r.errors[0].pointer, "/parameters");
}

TEST(ParameterResolution, UnknownRevision) {
    const auto r =
        resolve_parameters(json{{"set", "meidani2017-hdpe"}, {"revision", 4}}, shipped(), &registry());
    ASSERT_EQ(r.errors.size(), 1u);
    EXPECT_EQ(r.errors[0].pointer, "/parameters/revision");
    EXPECT_NE(r.errors[0].message.find("no revision 4 (latest: 1)"), std::string::npos)
        << r.errors[0].message;
}

TEST(ParameterResolution, BadOverridePointsAtTheOverride) {
    const json member = {{"set", "meidani2017-hdpe"}, {"overrides", {{"stiffness_ratio", -1}}}};
    const auto r = resolve_parameters(member, shipped(), &registry());
    ASSERT_EQ(r.errors.size(), 1u) << dump(r.errors);
    EXPECT_EQ(r.errors[0].pointer, "/parameters/overrides/stiffness_ratio");
}

TEST(ParameterResolution, CustomLookupAndJob) {
    ParameterSetLookup lookup = [](const std::string& name,
                                   std::optional<int> rev) -> std::optional<ParameterSetRevision> {
        if (name != "mine") return std::nullopt;
        if (rev && *rev != 1 && *rev != 2) return std::nullopt;
        json p = table3();
        p["particle_modulus_Pa"] = rev.value_or(2) * 1e9;
        return ParameterSetRevision{p, rev.value_or(2)};
    };
    json job = {{"kind", "tensile"}, {"parameters", "mine"}, {"specimen", {{"shape", "rectangle"}}}};
    const auto r = resolve_job_parameters(job, lookup, &registry());
    ASSERT_TRUE(r.errors.empty()) << dump(r.errors);
    EXPECT_EQ(r.job["parameters"]["resolved_from"]["revision"], 2);
    EXPECT_DOUBLE_EQ(r.job["parameters"]["inline"]["particle_modulus_Pa"].get<double>(), 2e9);
    EXPECT_EQ(r.job["specimen"], job["specimen"]);
    EXPECT_TRUE(registry().validate("job", r.job).empty()) << dump(registry().validate("job", r.job));
}

TEST(ParameterResolution, BrokenSetFileIsNamed) {
    const auto dir = std::filesystem::temp_directory_path() / ("gmdem-sets-" + std::to_string(::getpid()));
    std::filesystem::create_directories(dir);
    std::ofstream(dir / "bad.json") << R"({"name": "bad", "parameters": {"density_kg_m3": 940}})";
    const auto r = resolve_parameters("bad", directory_parameter_sets(dir, &registry()), &registry());
    ASSERT_EQ(r.errors.size(), 1u);
    EXPECT_EQ(r.errors[0].pointer, "/parameters");
    EXPECT_NE(r.errors[0].message.find("bad.json"), std::string::npos) << r.errors[0].message;
    std::filesystem::remove_all(dir);
}

}  // namespace
