// The micro-parameters' declarations (engine/core/parameter_declaration.hpp) against everything that repeats
// them: the static schemas (schemas/parameters.schema.json, parameter_overrides in
// schemas/job-common.schema.json), the bond_law enum, Material's initializers, complete_parameters, the
// parameters block of schemas/README.md; and material_from_json's errors, which name the field and the
// reason.
#include "engine/core/parameter_declaration.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <map>
#include <regex>
#include <set>
#include <sstream>
#include <variant>

#include "engine/core/simulation.hpp"
#include "engine/io/job_runner.hpp"
#include "engine/io/job_settings.hpp"
#include "engine/io/parameter_schema.hpp"

namespace {

using gmdem::Interval;
using gmdem::Material;
using gmdem::parameter_declarations;
using gmdem::ParameterDeclaration;
using nlohmann::json;

const std::filesystem::path kSchemas = std::filesystem::path(GMDEM_SOURCE_DIR) / "schemas";

json read_json(const std::filesystem::path& p) {
    std::ifstream in(p);
    return json::parse(in);
}

json plain(const nlohmann::ordered_json& j) {
    return json::parse(j.dump());
}

std::set<std::string> declared_names() {
    std::set<std::string> out;
    for (const ParameterDeclaration& d : parameter_declarations()) out.insert(d.name);
    return out;
}

json required_only() {
    return {{"particle_modulus_Pa", 3e9},
            {"density_kg_m3", 940},
            {"normal_cohesion_Pa", 1e9},
            {"shear_cohesion_Pa", 1e9}};
}

// The JobError material_from_json throws for p, "" if none.
std::string error_of(const json& p) {
    try {
        gmdem::io::material_from_json(p);
    } catch (const gmdem::io::JobError& e) {
        return e.what();
    }
    return "";
}

json with(json p, const std::string& key, json value) {
    p[key] = std::move(value);
    return p;
}

// Whether every number inside `inner` lies inside `outer`.
bool inside(const Interval& inner, const Interval& outer) {
    if (outer.lower) {
        if (!inner.lower) return false;
        if (inner.lower->value < outer.lower->value) return false;
        if (inner.lower->value == outer.lower->value && outer.lower->exclusive && !inner.lower->exclusive)
            return false;
    }
    if (outer.upper) {
        if (!inner.upper) return false;
        if (inner.upper->value > outer.upper->value) return false;
        if (inner.upper->value == outer.upper->value && outer.upper->exclusive && !inner.upper->exclusive)
            return false;
    }
    return true;
}

TEST(ParameterDeclarations, TheParametersSchemaHoldsEachDeclaredParameterAsDeclared) {
    const json properties = read_json(kSchemas / "parameters.schema.json")["properties"];
    for (const ParameterDeclaration& d : parameter_declarations()) {
        const json expected = plain(gmdem::io::parameter_schema_property(d));
        ASSERT_TRUE(properties.contains(d.name))
            << "schemas/parameters.schema.json lacks \"" << d.name << "\": " << expected.dump(2);
        EXPECT_EQ(properties[d.name], expected)
            << "schemas/parameters.schema.json \"" << d.name << "\" should be "
            << gmdem::io::parameter_schema_property(d).dump(2);
    }
}

TEST(ParameterDeclarations, TheParametersSchemaHoldsNoUndeclaredParameter) {
    const json schema = read_json(kSchemas / "parameters.schema.json");
    EXPECT_EQ(schema["additionalProperties"], false);
    const std::set<std::string> declared = declared_names();
    for (const auto& [key, value] : schema["properties"].items())
        EXPECT_TRUE(declared.count(key)) << key << " is in the schema but declared nowhere";
}

TEST(ParameterDeclarations, TheRequiredKeysAreTheParametersWithoutADefault) {
    const json schema = read_json(kSchemas / "parameters.schema.json");
    const auto required = schema["required"].get<std::set<std::string>>();
    EXPECT_EQ(required, plain(gmdem::io::parameter_schema_required()).get<std::set<std::string>>());
}

TEST(ParameterDeclarations, TheBondLawEnumIsTheRegisteredLawsChosenByName) {
    const json bond_law = read_json(kSchemas / "parameters.schema.json")["properties"]["bond_law"];
    EXPECT_EQ(bond_law["enum"].get<std::vector<std::string>>(), gmdem::bond_law_choices());
    const std::vector<std::string> names = gmdem::bond_law_names();
    for (const std::string& choice : gmdem::bond_law_choices())
        EXPECT_TRUE(std::count(names.begin(), names.end(), choice)) << choice;
    EXPECT_EQ(bond_law["description"], gmdem::bond_law_description());
}

TEST(ParameterDeclarations, ParameterOverridesRefersToEachDeclaredParameter) {
    const json overrides =
        read_json(kSchemas / "job-common.schema.json")["definitions"]["parameter_overrides"];
    EXPECT_EQ(overrides["additionalProperties"], false);
    EXPECT_EQ(overrides["properties"], plain(gmdem::io::parameter_overrides_properties()))
        << "schemas/job-common.schema.json definitions.parameter_overrides.properties should be "
        << gmdem::io::parameter_overrides_properties().dump(2);
}

TEST(ParameterDeclarations, EachUnitIsTheOneItsNameSpells) {
    const std::vector<std::pair<std::string, std::string>> suffixes = {
        {"_per_s", "1/s"}, {"_per_C", "1/C"}, {"_kg_m3", "kg/m^3"},
        {"_Pa", "Pa"},     {"_deg", "deg"},   {"_C", "C"}};
    for (const ParameterDeclaration& d : parameter_declarations()) {
        if (d.type != ParameterDeclaration::Type::Number) continue;
        std::string spelled = "1";
        for (const auto& [suffix, unit] : suffixes)
            if (d.name.size() > suffix.size() && d.name.ends_with(suffix)) {
                spelled = unit;
                break;
            }
        EXPECT_EQ(d.unit, spelled) << d.name;
    }
}

TEST(ParameterDeclarations, EachDefaultLiesInItsRangeAndEachRangeInsideWhatTheLawAccepts) {
    for (const ParameterDeclaration& d : parameter_declarations()) {
        if (d.type == ParameterDeclaration::Type::Number) {
            EXPECT_TRUE(inside(d.range, d.valid)) << d.name;
            if (d.default_value) {
                EXPECT_TRUE(d.range.contains(std::get<double>(*d.default_value))) << d.name;
                EXPECT_TRUE(d.valid.contains(std::get<double>(*d.default_value))) << d.name;
            }
        }
        if (d.type == ParameterDeclaration::Type::Choice && d.default_value) {
            const std::string& v = std::get<std::string>(*d.default_value);
            EXPECT_TRUE(std::count(d.choices.begin(), d.choices.end(), v)) << d.name;
        }
        EXPECT_FALSE(d.description.empty()) << d.name;
        // Material::law_parameters holds numbers only.
        if (!d.store) {
            EXPECT_EQ(d.type, ParameterDeclaration::Type::Number) << d.name;
        }
    }
}

TEST(ParameterDeclarations, ALawDeclaresEachOfItsParametersAsTheOtherLawsDo) {
    std::set<std::string> shared;
    for (const ParameterDeclaration& d : gmdem::shared_parameters()) shared.insert(d.name);
    for (const std::string& law : gmdem::bond_law_names()) {
        for (const ParameterDeclaration& d : gmdem::bond_law_parameters(law)) {
            EXPECT_FALSE(shared.count(d.name)) << law << " declares the shared parameter " << d.name;
            const auto& all = parameter_declarations();
            const auto it =
                std::find_if(all.begin(), all.end(), [&](const auto& e) { return e.name == d.name; });
            ASSERT_NE(it, all.end()) << d.name;
            EXPECT_EQ(gmdem::io::parameter_schema_property(d), gmdem::io::parameter_schema_property(*it))
                << law << ": " << d.name;
            EXPECT_EQ(d.unit, it->unit) << law << ": " << d.name;
            EXPECT_TRUE(inside(d.valid, it->valid) && inside(it->valid, d.valid)) << law << ": " << d.name;
        }
    }
}

TEST(ParameterDeclarations, MaterialStartsAtTheDeclaredDefaults) {
    Material expected;
    expected.particle_modulus_Pa = 3e9;
    expected.density_kg_m3 = 940;
    expected.normal_cohesion_Pa = 1e9;
    expected.shear_cohesion_Pa = 1e9;
    for (const ParameterDeclaration& d : parameter_declarations())
        if (!d.store) expected.law_parameters[d.name] = std::get<double>(d.default_value.value());
    EXPECT_TRUE(gmdem::io::material_from_json(required_only()) == expected)
        << "an initializer in engine/core/material.hpp differs from its declared default";
}

TEST(ParameterDeclarations, CompletedParametersHoldEachSharedDefaultAndNoLawsOwn) {
    json expected = required_only();
    for (const ParameterDeclaration& d : gmdem::shared_parameters())
        if (d.default_value) std::visit([&](const auto& v) { expected[d.name] = v; }, *d.default_value);
    EXPECT_EQ(gmdem::io::complete_parameters(required_only()), expected);
}

TEST(ParameterDeclarations, TheSchemasReadmeListsEachParameterWithItsDefault) {
    std::ifstream in(kSchemas / "README.md");
    std::stringstream text;
    text << in.rdbuf();
    const std::string readme = text.str();
    const auto start = readme.find("## Parameters");
    ASSERT_NE(start, std::string::npos);
    const auto open = readme.find("```json", start), close = readme.find("```", open + 7);
    ASSERT_NE(close, std::string::npos);
    std::istringstream block(readme.substr(open + 7, close - open - 7));
    const std::regex entry(R"re(^\s*"(\w+)":\s*([^,]+?)\s*,?\s*(//.*)?$)re");
    std::map<std::string, json> listed;
    for (std::string line; std::getline(block, line);) {
        std::smatch m;
        if (std::regex_match(line, m, entry)) listed[m[1]] = json::parse(m[2].str());
    }
    for (const ParameterDeclaration& d : parameter_declarations()) {
        ASSERT_TRUE(listed.count(d.name)) << "schemas/README.md's parameters block lacks " << d.name;
        if (d.default_value)
            std::visit([&](const auto& v) { EXPECT_EQ(listed[d.name], json(v)) << d.name; },
                       *d.default_value);
    }
    EXPECT_EQ(listed.size(), parameter_declarations().size());
}

TEST(ParameterDeclarations, ABadValueNamesTheFieldAndTheReason) {
    const json p = required_only();
    EXPECT_EQ(error_of(p), "");
    json missing = p;
    missing.erase("density_kg_m3");
    EXPECT_EQ(error_of(missing), "/parameters/density_kg_m3: required number missing");
    EXPECT_EQ(error_of(with(p, "particle_modulus_Pa", 0)), "/parameters/particle_modulus_Pa: must be > 0");
    EXPECT_EQ(error_of(with(p, "yield_fraction", 0)), "/parameters/yield_fraction: must be in (0, 1]");
    EXPECT_EQ(error_of(with(p, "hardening_ratio", 1)), "/parameters/hardening_ratio: must be < 1");
    EXPECT_EQ(error_of(with(p, "ultimate_plastic_strain", -1)),
              "/parameters/ultimate_plastic_strain: must be >= 0");
    EXPECT_EQ(error_of(with(p, "anisotropy_strength", 1)),
              "/parameters/anisotropy_strength: must be in (-1, 1)");
    EXPECT_EQ(error_of(with(p, "stiffness_ratio", "x")), "/parameters/stiffness_ratio: must be a number");
    EXPECT_EQ(error_of(with(p, "rotations", 1)), "/parameters/rotations: must be true or false");
    EXPECT_EQ(error_of(with(p, "adhesion_area", "round")),
              "/parameters/adhesion_area: must be 'yade' or 'paper'");
    EXPECT_EQ(error_of(with(p, "bond_law", "plastic"))
                  .rfind("/parameters/bond_law: must be 'cohesive-brittle', ", 0),
              0u);
}

TEST(ParameterDeclarations, AnAnalysisMayGoBeyondTheSchemaRangeButNotBeyondTheLaw) {
    // The discrepancy analysis fits rate exponents below the schema's 0
    // (engine/analysis/model_extension.cpp).
    const Material m = gmdem::io::material_from_json(with(required_only(), "rate_exponent_strength", -0.05));
    EXPECT_EQ(m.rate_exponent_strength, -0.05);
    EXPECT_NE(error_of(with(required_only(), "nonlinearity_exponent", 0.5)), "");
}

TEST(ParameterDeclarations, ALawParameterWithoutAFieldIsReadByName) {
    const ParameterDeclaration d{.name = "creep_exponent", .description = "x", .default_value = 0.5};
    Material m;
    EXPECT_EQ(gmdem::law_parameter(m, d), 0.5);
    m.law_parameters["creep_exponent"] = 2;
    EXPECT_EQ(gmdem::law_parameter(m, d), 2);
}

}  // namespace
