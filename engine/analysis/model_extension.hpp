#pragma once
// The named effects the discrepancy analysis can find, and for each the bond-law extension that carries its
// physics (engine/core/bond_law_*.hpp) and the few parameters a fit adjusts:
//   pre_yield_nonlinearity   elastoplastic bond: Jeon & Yoo pre-yield exponent n (initial tangent n x secant)
//   post_yield_ductility     elastoplastic bond: yield force below breakage (yield_fraction) and post-yield
//                            slope (hardening_ratio, < 0 softens); the ultimate plastic elongation is set
//                            long enough to carry the measured range (stated in the result). Where the
//                            measured tensile curves neck (curve_features.hpp, yield_drop), also the draw
//                            force (draw_fraction) and where hardening starts (hardening_onset, a fraction
//                            of that elongation), the drop's span taken from the data
//   rate_dependence          rate-dependent bond: strength and stiffness x (rate / rate_ref)^m, the PHYSICAL
//                            lab rate
//   temperature_dependence   rate-dependent bond: strength and stiffness x (1 + c (T - T_ref))
//   anisotropy               anisotropic bond: strength and stiffness x (1 + a cos 2 theta) to the machine
//                            direction
// The references (rate_ref, T_ref) are the reference condition's, where the baseline was calibrated, so each
// extension leaves the calibrated condition where it was.
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include <nlohmann/json.hpp>

namespace gmdem::analysis {

enum class Effect {
    PreYieldNonlinearity,
    PostYieldDuctility,
    RateDependence,
    TemperatureDependence,
    Anisotropy
};

const char* effect_name(Effect e);
std::optional<Effect> effect_from_name(const std::string& name);
const std::vector<Effect>& all_effects();

// The effects on a curve's shape (the rest act through the test's conditions).
inline bool is_curve_shape(Effect e) {
    return e == Effect::PreYieldNonlinearity || e == Effect::PostYieldDuctility;
}

struct ExtensionParameter {
    std::string name;  // e.g. "nonlinearity_exponent"
    std::string unit;  // "-", "1/C"
    double lo = 0, hi = 0;
    double initial = 0;
};

struct Extension {
    Effect effect{};
    std::string law_component;  // "elastoplastic", "rate-dependent", "anisotropic"
    std::string description;
    std::vector<ExtensionParameter> parameters;
    std::vector<std::vector<double>> alternative_starts;  // other start points a fit also tries first
    // A joint extension (joint_extension) lists its parts' effects and parameter counts; empty for one.
    std::vector<std::pair<Effect, std::size_t>> parts;
};

// What the extensions need to know of the reference condition and the specimen.
struct ExtensionContext {
    double reference_strain_rate_per_s = 0;  // the reference condition's physical strain rate
    double reference_temperature_C = 23;
    double plastic_elongation_limit = 10;  // ultimate_plastic_strain for post_yield_ductility [-, of rA + rB]
    // The measured tensile curves neck: post_yield_ductility fits the neck, drawing and hardening.
    bool necking = false;
    double yield_drop_strain = 0;  // the bond's drop span [-, of rA + rB], from the measured drop
    double draw_start = 1;         // the fit's start for draw_fraction
    // The runs' masses follow the bond stiffness scale (the conditions' factor, and the level through
    // density_kg_m3), so a scaled model runs as the unscaled one with its forces scaled.
    bool mass_follows_bond_stiffness = true;
};

// The extension for an effect, with its parameters' bounds and a start value from the evidence
// (`start_hint`: the effect's size as the diagnosis measured it, in the parameter's terms).
Extension extension_for(Effect e, double start_hint, const ExtensionContext& ctx = {});

// One fitted extension: its effect and its parameter values (same order as Extension::parameters).
struct AppliedExtension {
    Effect effect{};
    std::vector<double> values;
};

// Several extensions fitted as one: their parameters concatenated in the parts' order, `effect` the first
// part's. Joint model selection (discrepancy.cpp) fits each subset of the condition effects this way.
Extension joint_extension(const std::vector<Extension>& parts);

// The effects an extension carries: its parts', or its own.
std::vector<Effect> effects_of(const Extension& x);

// A (joint) extension's values as one AppliedExtension per part.
std::vector<AppliedExtension> split_values(const Extension& x, const std::vector<double>& values);

// The post-yield extension in its neck form: the four values of extension_for with ExtensionContext::necking
// (the bilinear form has two).
inline bool is_neck_form(const AppliedExtension& a) {
    return a.effect == Effect::PostYieldDuctility && a.values.size() == 4;
}

// Returns `parameters` with the extensions applied: the composed bond law name
// ("elastoplastic+rate-dependent+anisotropic" and its subsets, "cohesive-brittle" when none) and the
// extension parameters, and E_i, Cn and Cs multiplied by `level` (an overall force scale, re-fitted with each
// extension because a changed bond law moves the calibrated peak).
nlohmann::json apply_extensions(nlohmann::json parameters, const std::vector<AppliedExtension>& extensions,
                                const ExtensionContext& ctx, double level = 1.0);

}  // namespace gmdem::analysis
