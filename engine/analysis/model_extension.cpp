#include "engine/analysis/model_extension.hpp"

#include <algorithm>
#include <stdexcept>

namespace gmdem::analysis {

using nlohmann::json;

const char* effect_name(Effect e) {
    switch (e) {
        case Effect::PreYieldNonlinearity:
            return "pre_yield_nonlinearity";
        case Effect::PostYieldDuctility:
            return "post_yield_ductility";
        case Effect::RateDependence:
            return "rate_dependence";
        case Effect::TemperatureDependence:
            return "temperature_dependence";
        case Effect::Anisotropy:
            return "anisotropy";
    }
    return "?";
}

const std::vector<Effect>& all_effects() {
    static const std::vector<Effect> all = {Effect::PreYieldNonlinearity, Effect::PostYieldDuctility,
                                            Effect::RateDependence, Effect::TemperatureDependence,
                                            Effect::Anisotropy};
    return all;
}

std::optional<Effect> effect_from_name(const std::string& name) {
    for (const Effect e : all_effects())
        if (name == effect_name(e)) return e;
    return std::nullopt;
}

Extension extension_for(Effect e, double hint, const ExtensionContext& ctx) {
    Extension x;
    x.effect = e;
    auto clampi = [](double v, double lo, double hi) { return std::clamp(v, lo, hi); };
    switch (e) {
        case Effect::PreYieldNonlinearity:
            x.law_component = "elastoplastic";
            x.description =
                "elastoplastic bond with a curved pre-yield branch F = Fy (1 - (1 - e/u_y)^n) (Jeon & Yoo "
                "1997), "
                "its elongation at the strength u_y scaled by yield_elongation_factor (through E)";
            // The branch ends with a zero tangent at the bond strength, so on a specimen whose strain is not
            // uniform (the D6693 dog bone) its most strained bonds plateau first and the peak comes earlier;
            // the elongation at the strength (u_y = Fy / Kn, moved by E alone, the strengths kept) lets the
            // fit put the peak back where the data have it.
            x.parameters = {{"nonlinearity_exponent", "-", 1.0, 8.0, clampi(hint, 1.2, 6.0)},
                            {"yield_elongation_factor", "-", 0.7, 1.6, 1.0}};
            break;
        case Effect::PostYieldDuctility:
            x.law_component = "elastoplastic";
            x.description =
                "elastoplastic bond: yields at yield_fraction x Cn A, then follows hardening_ratio x Kn "
                "(< 0 softens) until its ultimate plastic elongation";
            x.parameters = {{"yield_fraction", "-", 0.4, 1.0, clampi(hint, 0.5, 0.95)},
                            {"hardening_ratio", "-", -0.5, 0.3, -0.05}};
            // Softening strong enough to drop after yield, and a yield at the peak that softens to the draw.
            x.alternative_starts = {{clampi(hint, 0.5, 0.95), -0.2}, {1.0, -0.3}};
            if (ctx.necking) {
                // Yield, neck to the draw force, draw, harden late (bond_law_elastoplastic.hpp): the draw
                // carries the post-peak plateau that a softening slope can only cross.
                x.description =
                    "elastoplastic bond: yields at yield_fraction x Cn A, necks to draw_fraction x Fy over "
                    "yield_drop_strain, draws, then hardens with hardening_ratio x Kn from hardening_onset "
                    "(a "
                    "fraction of the ultimate plastic elongation)";
                // Starts with some hardening inside the measured range (an onset of 0.5 is its end): at a
                // zero slope the onset moves nothing, and past the range the slope moves nothing.
                const double draw = clampi(ctx.draw_start, 0.2, 0.95);
                x.parameters = {{"yield_fraction", "-", 0.4, 1.0, clampi(hint, 0.5, 0.95)},
                                {"hardening_ratio", "-", -0.2, 0.3, 0.02},
                                {"draw_fraction", "-", 0.1, 1.0, draw},
                                {"hardening_onset", "-", 0.0, 1.0, 0.25}};
                x.alternative_starts = {{1.0, 0.02, draw, 0.25},
                                        {clampi(hint, 0.5, 0.95), 0.05, 0.5 * draw, 0.1}};
            }
            break;
        case Effect::RateDependence:
            x.law_component = "rate-dependent";
            x.description =
                "bond strength and stiffness x (rate / rate_ref)^m at the physical lab strain rate "
                "(power-law form of the Eyring law)";
            x.parameters = {{"rate_exponent", "-", -0.1, 0.3, clampi(hint, -0.09, 0.25)}};
            break;
        case Effect::TemperatureDependence:
            x.law_component = "rate-dependent";
            x.description =
                "bond strength and stiffness x (1 + c (T - T_ref)), the linear shift of HDPE's yield "
                "stress near room temperature";
            x.parameters = {
                {"temperature_coefficient_per_C", "1/C", -0.03, 0.03, clampi(hint, -0.025, 0.025)}};
            break;
        case Effect::Anisotropy:
            x.law_component = "anisotropic";
            // The specimen form: every bond of an MD test x (1 + a), of an XMD test x (1 - a), so a reads as
            // the tests' contrast on any lattice; the bond form's contrast averages out where bonds yield
            // (engine/core/bond_law_anisotropic.hpp).
            x.description =
                "bond strength and stiffness x (1 + a) in MD tests and x (1 - a) in XMD tests "
                "(the anisotropic law's specimen form: XMD/MD = (1 - a) / (1 + a))";
            x.parameters = {{"anisotropy", "-", -0.6, 0.6, clampi(hint, -0.5, 0.5)}};
            break;
    }
    return x;
}

Extension joint_extension(const std::vector<Extension>& parts) {
    if (parts.empty()) throw std::invalid_argument("joint_extension: no parts");
    if (parts.size() == 1) return parts[0];
    Extension j;
    j.effect = parts[0].effect;
    for (const Extension& x : parts) {
        j.law_component += (j.law_component.empty() ? "" : "+") + x.law_component;
        j.description += (j.description.empty() ? "" : "; ") + x.description;
        j.parameters.insert(j.parameters.end(), x.parameters.begin(), x.parameters.end());
        j.parts.emplace_back(x.effect, x.parameters.size());
    }
    return j;
}

std::vector<Effect> effects_of(const Extension& x) {
    if (x.parts.empty()) return {x.effect};
    std::vector<Effect> out;
    for (const auto& [e, n] : x.parts) out.push_back(e);
    return out;
}

std::vector<AppliedExtension> split_values(const Extension& x, const std::vector<double>& values) {
    if (x.parts.empty()) return {{x.effect, values}};
    std::vector<AppliedExtension> out;
    std::size_t at = 0;
    for (const auto& [e, n] : x.parts) {
        if (at + n > values.size()) throw std::invalid_argument("split_values: too few values");
        out.push_back({e, std::vector<double>(values.begin() + static_cast<std::ptrdiff_t>(at),
                                              values.begin() + static_cast<std::ptrdiff_t>(at + n))});
        at += n;
    }
    return out;
}

json apply_extensions(json p, const std::vector<AppliedExtension>& extensions, const ExtensionContext& ctx,
                      double level) {
    bool elastoplastic = false, rate = false, aniso = false;
    for (const auto& x : extensions) {
        const auto& v = x.values;
        auto need = [&](std::size_t n) {
            if (v.size() != n)
                throw std::invalid_argument(std::string("extension ") + effect_name(x.effect) + " takes " +
                                            std::to_string(n) + " values");
        };
        switch (x.effect) {
            case Effect::PreYieldNonlinearity:
                need(2);
                elastoplastic = true;
                p["nonlinearity_exponent"] = v[0];
                p["particle_modulus_Pa"] =
                    p.value("particle_modulus_Pa", 0.0) / v[1];  // u_y = Fy / Kn x v[1]
                break;
            case Effect::PostYieldDuctility:
                if (!is_neck_form(x)) need(2);
                elastoplastic = true;
                p["yield_fraction"] = v[0];
                p["hardening_ratio"] = v[1];
                p["ultimate_plastic_strain"] = ctx.plastic_elongation_limit;
                if (is_neck_form(x)) {
                    p["draw_fraction"] = v[2];
                    p["yield_drop_strain"] = ctx.yield_drop_strain;
                    p["hardening_onset_strain"] = v[3] * ctx.plastic_elongation_limit;
                }
                break;
            case Effect::RateDependence:
                need(1);
                rate = true;
                p["rate_exponent_strength"] = v[0];
                p["rate_exponent_stiffness"] = v[0];
                p["reference_strain_rate_per_s"] = ctx.reference_strain_rate_per_s;
                break;
            case Effect::TemperatureDependence:
                need(1);
                rate = true;
                p["temperature_coefficient_strength_per_C"] = v[0];
                p["temperature_coefficient_stiffness_per_C"] = v[0];
                p["reference_temperature_C"] = ctx.reference_temperature_C;
                if (!p.contains("reference_strain_rate_per_s") ||
                    !(p["reference_strain_rate_per_s"].get<double>() > 0))
                    p["reference_strain_rate_per_s"] = ctx.reference_strain_rate_per_s;
                break;
            case Effect::Anisotropy:
                need(1);
                aniso = true;
                p["anisotropy_strength"] = v[0];
                p["anisotropy_stiffness"] = v[0];
                p["anisotropy_form"] = "specimen";
                break;
        }
    }
    std::string law;
    for (const auto& [on, name] : {std::pair{elastoplastic, "elastoplastic"},
                                   std::pair{rate, "rate-dependent"}, std::pair{aniso, "anisotropic"}})
        if (on) law += (law.empty() ? "" : "+") + std::string(name);
    p["bond_law"] = law.empty() ? "cohesive-brittle" : law;
    if (ctx.mass_follows_bond_stiffness) p["mass_follows_bond_stiffness"] = true;
    if (level != 1.0) {
        for (const char* k : {"particle_modulus_Pa", "normal_cohesion_Pa", "shear_cohesion_Pa"})
            p[k] = p.value(k, 0.0) * level;
        if (ctx.mass_follows_bond_stiffness && p.contains("density_kg_m3"))
            p["density_kg_m3"] = p["density_kg_m3"].get<double>() * level;
    }
    return p;
}

}  // namespace gmdem::analysis
