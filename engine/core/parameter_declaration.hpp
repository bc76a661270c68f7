#pragma once
// A micro-parameter declared once: its name (unit in the name), unit, default, range and description, and
// where its value goes in Material. material_from_json (engine/io/job_settings.cpp) reads, checks and stores
// every declared parameter; complete_parameters (engine/io/parameter_defaults.cpp) fills the shared ones'
// defaults; tests/unit/parameter_declarations_test.cpp checks the static schemas against the declarations.
// The shared parameters are in engine/core/shared_parameters.cpp; a bond law declares its own in its header
// as a static parameters() (engine/core/bond_law_elastoplastic.hpp) and the registration
// (engine/core/bond_law_registry.cpp) collects them.
#include <functional>
#include <optional>
#include <string>
#include <variant>
#include <vector>

#include "engine/core/material.hpp"

namespace gmdem {

// One end of an interval of numbers.
struct Limit {
    double value = 0;
    bool exclusive = false;  // true: the value itself is outside
};
inline Limit at_least(double v) {
    return {v, false};
}
inline Limit above(double v) {
    return {v, true};
}
inline Limit at_most(double v) {
    return {v, false};
}
inline Limit below(double v) {
    return {v, true};
}

struct Interval {
    std::optional<Limit> lower{}, upper{};  // none: unbounded on that side
    bool contains(double v) const {
        if (lower && !(lower->exclusive ? v > lower->value : v >= lower->value)) return false;
        if (upper && !(upper->exclusive ? v < upper->value : v <= upper->value)) return false;
        return true;
    }
};

using ParameterValue = std::variant<double, bool, std::string>;

// Written with designated initializers, naming only what differs from these member initializers (every
// member has one, so -Wmissing-field-initializers accepts the omissions).
struct ParameterDeclaration {
    enum class Type { Number, Boolean, Choice };
    std::string name{};
    Type type = Type::Number;
    // Number: the SI unit the name's suffix spells: "Pa" (_Pa), "kg/m^3" (_kg_m3), "deg" (_deg),
    // "1/s" (_per_s), "1/C" (_per_C), "C" (_C); "1" for a ratio (no suffix).
    std::string unit = "1";
    std::string description{};                      // the schema's description
    std::optional<ParameterValue> default_value{};  // none: the key is required
    // Number: what a parameter set may hold (the schema's minimum and maximum).
    Interval range{};
    // Number: what the law's formulas need, checked on every input, also on the parameters the analyses
    // build for their child runs, which no schema checks and which may leave `range`.
    Interval valid{};
    std::vector<std::string> choices{};  // Choice: the accepted strings
    // Puts the value into a Material; empty: a number kept by name in Material::law_parameters, which the
    // law reads with law_parameter().
    std::function<void(Material&, const ParameterValue&)> store{};
};

// store for a parameter held as it is in a Material field.
template <class T>
std::function<void(Material&, const ParameterValue&)> field(T Material::*member) {
    return [member](Material& m, const ParameterValue& v) { m.*member = std::get<T>(v); };
}

// The parameters of a wrapper: the wrapped law's, then the wrapper's own.
inline std::vector<ParameterDeclaration> joined(std::vector<ParameterDeclaration> base,
                                                const std::vector<ParameterDeclaration>& own) {
    base.insert(base.end(), own.begin(), own.end());
    return base;
}

// Law::parameters() where the law declares any, else none (the paper's law reads only the shared ones).
template <class Law>
std::vector<ParameterDeclaration> parameters_of() {
    if constexpr (requires { Law::parameters(); })
        return Law::parameters();
    else
        return {};
}

// A number a law declared without a Material field: its value in m, else its default.
inline double law_parameter(const Material& m, const ParameterDeclaration& d) {
    const auto it = m.law_parameters.find(d.name);
    if (it != m.law_parameters.end()) return it->second;
    return std::get<double>(d.default_value.value());
}

// The parameters every law reads (modulus, density, strengths, friction, stiffness ratio, bond_law, ...).
const std::vector<ParameterDeclaration>& shared_parameters();
// A registered law's own parameters (Law::parameters(); none for the paper's law).
const std::vector<ParameterDeclaration>& bond_law_parameters(const std::string& law);
// The shared parameters followed by each registered law's own, each name once (bond_law_registry.cpp).
const std::vector<ParameterDeclaration>& parameter_declarations();

}  // namespace gmdem
