#include "engine/analysis/discrepancy.hpp"

#include <algorithm>
#include <array>
#include <bit>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <functional>
#include <mutex>
#include <set>

#include <boost/math/distributions/students_t.hpp>

#include "engine/analysis/calibration.hpp"
#include "engine/analysis/discrepancy_diagnosis.hpp"
#include "engine/analysis/extension_fit.hpp"
#include "engine/analysis/keep_rule.hpp"
#include "engine/analysis/measured_dataset.hpp"
#include "engine/analysis/model_extension.hpp"
#include "engine/analysis/number_text.hpp"
#include "engine/analysis/test_comparison.hpp"
#include "engine/io/test_conditions.hpp"

namespace gmdem::analysis {

// The largest relative miss of a calibrated target the analysis accepts as its baseline (the calibration's
// own tolerance is 1 %).
constexpr double kBaselineMissLimit = 0.10;

using nlohmann::json;

json default_discrepancy_templates() {
    // The paper's 1-layer specimens (schemas/examples/paper-tensile-1layer.json, paper-puncture-1layer.json),
    // loaded quasi-statically: a dynamic run's initial slope and peak depend on the numerical speed, which
    // would pass for a material effect (docs/discrepancy.md, "Loading").
    return json::parse(R"({
      "tensile": {
        "specimen": {"shape": "astm-d6693-iv", "sphere_diameter_mm": 0.3, "layers": 1, "lattice_angle_deg": 0,
                     "scale": 1.0, "nominal_thickness_mm": 0.3, "grip_length_modeled_mm": 2.5},
        "loading": {"method": "fire", "numerical_speed_mm_s": 4000, "stop_force_fraction": 0.3, "max_strain": 0.6},
        "numerics": {"local_damping": 0.2, "timestep_safety": 0.5}
      },
      "puncture": {
        "specimen": {"shape": "astm-d4833-disc", "sphere_diameter_mm": 0.3, "layers": 1, "lattice_angle_deg": 0,
                     "scale": 1.0, "nominal_thickness_mm": 0.3, "diameter_mm": 50, "opening_diameter_mm": 45},
        "loading": {"method": "fire", "numerical_speed_mm_s": 4000, "stop_force_fraction": 0.3,
                    "max_displacement_mm": 40},
        "probe": {"diameter_mm": 8, "chamfer_mm": 0.8, "friction_angle_deg": 0, "stiffness_factor": 2.0},
        "numerics": {"local_damping": 0.2, "timestep_safety": 0.5}
      }
    })");
}

namespace {
// base with patch merged over it, except that a specimen of another shape replaces base's specimen: the
// keys of one shape (a Type IV's grip_length_modeled_mm) mean nothing, or something else, for another.
json merged_block(json base, const json& patch) {
    if (!patch.is_object()) return base;
    const json* given =
        patch.contains("specimen") && patch["specimen"].is_object() ? &patch["specimen"] : nullptr;
    if (given && given->contains("shape") && base.contains("specimen") && base["specimen"].is_object() &&
        base["specimen"].value("shape", json()) != (*given)["shape"])
        base.erase("specimen");
    base.merge_patch(patch);
    return base;
}
}  // namespace

json discrepancy_spec_with_defaults(const json& spec) {
    json out = spec;
    if (!out.is_object()) return out;
    const json defaults = default_discrepancy_templates();
    for (const char* k : {"tensile", "puncture"}) {
        json block = merged_block(defaults[k], spec.contains(k) ? spec[k] : json());
        const std::string fk = std::string("fit_") + k;
        if (spec.contains(fk) && spec[fk].is_object()) out[fk] = merged_block(block, spec[fk]);
        out[k] = std::move(block);
    }
    return out;
}

namespace {

// The root mean square of the tests' errors (TestComparison::error), 0 for none: the report's error_rms.
double error_rms(const std::vector<TestComparison>& v) {
    double s = 0;
    for (const TestComparison& c : v) s += c.error * c.error;
    return v.empty() ? 0.0 : std::sqrt(s / static_cast<double>(v.size()));
}

// A change error's figures (ChangeError in engine/analysis/extension_fit.hpp); null where not measured.
json change_json(const ChangeError& c) {
    const auto value = [&](double v) { return c.tests ? json(v) : json(nullptr); };
    return {{"tests", c.tests},
            {"error_before", value(c.before)},
            {"error_after", value(c.after)},
            {"beyond_noise_before", value(c.before_beyond_noise)},
            {"beyond_noise_after", value(c.after_beyond_noise)},
            {"noise", value(c.noise)}};
}

double option(const json& o, const char* key, double fallback) {
    return o.is_object() && o.contains(key) && o[key].is_number() ? o[key].get<double>() : fallback;
}

std::string sanitized_set_name(const std::string& s) {
    std::string out;
    for (char c : s) {
        const char l = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
        out += (std::isalnum(static_cast<unsigned char>(l)) || l == '.' || l == '_' || l == '-') ? l : '-';
    }
    if (out.empty() || !std::isalnum(static_cast<unsigned char>(out[0]))) out = "d" + out;
    return out.substr(0, 51) + "-discrepancy";
}

class Analysis {
  public:
    Analysis(const json& spec, const ChildPreparer& prepare, const CurveRunner& run,
             const DiscrepancyHooks& hooks)
        : spec_(spec), prepare_(prepare), hooks_(hooks), start_(std::chrono::steady_clock::now()) {
        run_ = [this, &run](const json& job, const std::string& label) {
            io::RunOutcome out = run(job, label);
            const std::lock_guard<std::mutex> lock(run_mutex_);  // prefetch() runs several at once
            ++runs_;
            if (hooks_.on_run) hooks_.on_run(label, runs_, phase_);
            return out;
        };
    }

    DiscrepancyOutcome analyse() {
        read_spec();
        baseline_ = establish_baseline();
        TestSimulator sim(templates_, prepare_, run_);
        TestSimulator fit_sim(fit_templates_, prepare_, run_);
        sim.set_parallel_runs(parallel_runs_);
        fit_sim.set_parallel_runs(parallel_runs_);
        TestSimulator* fitter = &sim;

        phase_ = "baseline";
        std::vector<std::size_t> all(data_.tests.size());
        for (std::size_t i = 0; i < all.size(); ++i) all[i] = i;
        const auto base_cmp = evaluate_model(data_, sim, baseline_, all, "discrepancy baseline");
        if (has_fit_templates_) fitter = choose_fit_simulator(sim, fit_sim);
        const auto base_cmp_fit =
            fitter == &sim ? base_cmp
                           : evaluate_model(data_, *fitter, baseline_, all, "discrepancy baseline (reduced)");

        const NoiseFloor noise = noise_floor(data_);
        ExtensionContext ctx = extension_context(sim);
        const Diagnosis diag = diagnose(data_, base_cmp, noise, dopts_, allowed_);

        ModelChoice chosen = choose_model(*fitter, base_cmp_fit, diag, noise, ctx, all);
        json selected =
            apply_extensions(baseline_, chosen.applied, ctx, chosen.applied.empty() ? 1.0 : chosen.level);
        // The reduced specimens were checked at the baseline; the fitted values carry over only if they still
        // stand for the full ones at the model selected. Where they do not, the selected extensions are
        // refitted on the full specimens from those values (the selection itself stays the reduced one's).
        if (fitter != &sim && !chosen.applied.empty()) {
            phase_ = "selected-model check";
            bool ok = true;
            const json at_baseline = reduced_note_["checks"];
            reduced_note_["selected_model_checks"] =
                specimen_checks(sim, *fitter, selected, "selected model", ok, &at_baseline);
            reduced_note_["selected_model_passed"] = ok;
            if (!ok) {
                reduced_note_["note"] =
                    "the reduced specimens reproduce the full ones at the baseline but not at the model the "
                    "fits on them selected: its extensions were refitted on the full specimens from the "
                    "values found (selected_refit_on_full); the findings' held-out errors are the reduced "
                    "specimens'";
                json on_reduced = json::array();
                for (const AppliedExtension& a : chosen.applied)
                    on_reduced.push_back({effect_name(a.effect), a.values});
                phase_ = "selected (full specimens)";
                // The check above ran every condition on the full specimens at the reduced values, so their
                // error costs no run; the refit stands where its model, run, fits no worse (as the joint
                // refit's, for the same reason: the polish scores its trials with the level on the curves).
                const double before =
                    model_error(sim, chosen.applied, chosen.level, ctx, all,
                                "discrepancy selected model (values on the reduced specimens)");
                const FitResult r = polish(fit_setup(sim, noise, ctx), chosen.applied, all);
                const double after =
                    model_error(sim, r.applied, r.level, ctx, all, "discrepancy selected model");
                const bool kept = after <= before;
                reduced_note_["selected_refit_on_full"] = {
                    {"values_on_reduced", on_reduced}, {"objective", r.objective},
                    {"evaluations", r.evaluations},    {"error_with_values_on_reduced", before},
                    {"error_refitted", after},         {"kept", kept}};
                if (kept) {
                    chosen.applied = r.applied;
                    chosen.level = r.level;
                    selected = apply_extensions(baseline_, chosen.applied, ctx, chosen.level);
                } else {
                    notes_.push_back(
                        "the refit of the selected extensions on the full specimens was not kept: "
                        "its model fits the tests worse (error " +
                        num(after) + ") than the values found on the reduced specimens (" + num(before) +
                        ")");
                }
            }
        }
        const json& findings = chosen.findings;
        const std::vector<AppliedExtension>& applied = chosen.applied;
        phase_ = "selected";
        const auto final_cmp = applied.empty()
                                   ? base_cmp
                                   : evaluate_model(data_, sim, selected, all, "discrepancy selected model");
        const json unexplained = unexplained_structure(data_, final_cmp, noise, dopts_);

        DiscrepancyOutcome out;
        out.result =
            report(diag, noise, findings, unexplained, base_cmp, final_cmp, selected, applied, ctx, sim);
        if (has_fit_templates_) out.result["fit_specimen"] = reduced_note_;
        if (!selection_.is_null()) out.result["model_selection"] = selection_;
        out.overlays = overlays(sim, selected, applied.empty());
        out.table = table(base_cmp, final_cmp);
        return out;
    }

  private:
    struct ModelChoice {
        json findings = json::array();
        std::vector<AppliedExtension> applied;  // the selected model's extensions
        double level = 1.0;
    };

    // Fits, validates and selects the extensions of the diagnosed candidates on `fitter`'s specimens;
    // base_cmp: the baseline's comparison on them.
    ModelChoice choose_model(TestSimulator& fitter, const std::vector<TestComparison>& base_cmp,
                             const Diagnosis& diag, const NoiseFloor& noise, const ExtensionContext& ctx,
                             const std::vector<std::size_t>& all) {
        FitSetup setup = fit_setup(fitter, noise, ctx);

        // The curve-shape effects first, by forward selection (they change what a peak means): each is
        // fitted on top of those kept before it and judged against that model's held-out error. The
        // condition effects then by joint selection (select_conditions) on top of the shape effects kept.
        std::vector<Candidate> shapes, conditions;
        for (const Candidate& c : diag.candidates)
            (is_curve_shape(c.effect) ? shapes : conditions).push_back(c);
        // On necking curves the post-yield effect has two forms, the neck-draw-harden backbone and the
        // bilinear one. Each is carried through the rest of the shape selection (a better post-yield fit can
        // leave less for the pre-yield branch to gain), and the data choose the form whose shape model ends
        // with the lower held-out error.
        const bool two_forms =
            ctx.necking && std::any_of(shapes.begin(), shapes.end(), [](const Candidate& c) {
                return c.effect == Effect::PostYieldDuctility;
            });
        ShapeSelection shape = select_shapes(setup, shapes, base_cmp, ctx, all, true);
        if (two_forms) {
            ShapeSelection bilinear = select_shapes(setup, shapes, base_cmp, ctx, all, false);
            const bool bilinear_better = bilinear.heldout_after < shape.heldout_after;
            ShapeSelection& won = bilinear_better ? bilinear : shape;
            const ShapeSelection& lost = bilinear_better ? shape : bilinear;
            for (json& f : won.findings)
                if (f.value("effect", "") == effect_name(Effect::PostYieldDuctility))
                    f["extension"]["other_form"] = {
                        {"form", bilinear_better ? "neck" : "bilinear"},
                        {"heldout_error_after", lost.post_yield_heldout_after},
                        {"objective_after", lost.post_yield_objective},
                        {"shape_model_heldout_error", lost.heldout_after},
                        {"shape_model_heldout_error_this_form", won.heldout_after}};
            if (bilinear_better) shape = std::move(bilinear);
        }
        json findings = std::move(shape.findings);
        std::vector<Kept> kept = std::move(shape.kept);
        std::vector<TestComparison> current_cmp = std::move(shape.cmp);
        json compared_with = std::move(shape.compared_with);

        setup.fixed.clear();
        for (const auto& k : kept) setup.fixed.push_back(k.extension);
        const ConditionSelection chosen =
            select_conditions(setup, conditions, current_cmp, compared_with, findings);
        for (const AppliedExtension& a : chosen.applied) kept.push_back({a.effect, a, chosen.level});
        const std::size_t kept_before_revisit = kept.size();
        if (!chosen.applied.empty()) revisit_shapes(setup, shapes, ctx, all, shape.neck_form, kept, findings);
        if (kept.size() > kept_before_revisit)
            reselect_conditions(setup, conditions, all, chosen.applied, kept, findings);

        // The selected model: every kept extension, refitted jointly from the values found above.
        std::vector<AppliedExtension> applied;
        const double last_level = kept.empty() ? 1.0 : kept.back().level;  // the last step's, for all
        double level = 1.0;
        std::sort(kept.begin(), kept.end(), [](const Kept& a, const Kept& b) { return a.effect < b.effect; });
        for (const auto& k : kept) applied.push_back(k.extension);
        if (kept.size() == 1) level = kept[0].level;
        if (kept.size() > 1) {
            phase_ = "selected";
            const FitResult r = polish(setup, applied, all);
            // The polish scores its trials with the force level applied to the curves, the model runs with it
            // applied to E_i, Cn and Cs: the same only where the response scales with them (a dynamic run of
            // a softening bond need not). So the polish stands where its model, run, fits no worse than the
            // model it started from.
            const double before = model_error(fitter, applied, last_level, ctx, all,
                                              "discrepancy model before the joint refit");
            const double after =
                model_error(fitter, r.applied, r.level, ctx, all, "discrepancy jointly refitted model");
            if (after <= before) {
                applied = r.applied;
                level = r.level;
            } else {
                level = last_level;
                notes_.push_back(
                    "the joint refit of the selected extensions was not kept: its model, run, fits "
                    "the tests worse (error " +
                    num(after) + ") than the model it started from (" + num(before) + ")");
            }
        }
        ModelChoice out;
        out.findings = std::move(findings);
        out.applied = std::move(applied);
        out.level = level;
        return out;
    }

    // The curve-shape effects kept by forward selection, the post-yield one in its neck form (neck_form, on
    // necking curves) or the bilinear one.
    struct Kept {
        Effect effect;
        AppliedExtension extension;
        double level;
    };
    struct ShapeSelection {
        json findings = json::array();
        std::vector<Kept> kept;
        std::vector<TestComparison> cmp;  // the comparison of the model with the kept effects
        json compared_with = json::array();
        double heldout_after = 0;  // the held-out error of that model (the baseline's if none is kept)
        double post_yield_heldout_after = 0, post_yield_objective = 0;  // the post-yield fit's own
        bool neck_form = true;  // the post-yield effect's form this selection fitted (on necking curves)
    };
    // The context a curve-shape effect is fitted in: on necking curves the post-yield effect takes the form
    // (neck or bilinear) the shape selection carries.
    static ExtensionContext shape_form_context(Effect e, const ExtensionContext& ctx, bool neck_form) {
        ExtensionContext form_ctx = ctx;
        if (e == Effect::PostYieldDuctility) form_ctx.necking = ctx.necking && neck_form;
        return form_ctx;
    }
    ShapeSelection select_shapes(FitSetup setup, const std::vector<Candidate>& shapes,
                                 const std::vector<TestComparison>& base_cmp, const ExtensionContext& ctx,
                                 const std::vector<std::size_t>& all, bool neck_form) {
        ShapeSelection out;
        out.cmp = base_cmp;
        out.neck_form = neck_form;
        for (const Candidate& c : shapes) {
            const ExtensionContext form_ctx = shape_form_context(c.effect, ctx, neck_form);
            const Extension x = extension_for(c.effect, c.start_hint, form_ctx);
            const std::string form = c.effect == Effect::PostYieldDuctility && ctx.necking
                                         ? (neck_form ? " (neck)" : " (bilinear)")
                                         : "";
            setup.fixed.clear();
            for (const auto& k : out.kept) setup.fixed.push_back(k.extension);
            phase_ = std::string("fit ") + effect_name(c.effect) + form;
            const FitResult full = fit_extension(setup, x, all);
            phase_ = std::string("held-out ") + effect_name(c.effect) + form;
            const HeldOut ho = leave_one_condition_out(setup, x, full, out.cmp);
            if (out.findings.empty()) out.heldout_after = ho.before;  // the baseline's, until one is kept
            if (c.effect == Effect::PostYieldDuctility) {
                out.post_yield_heldout_after = ho.after;
                out.post_yield_objective = full.objective;
            }
            const auto [keep, why] = keep_decision(keep_rule_, ho, full.aic_change, false);
            json f = finding_json(c, x, full, 0, full.aic_change, ho, keep, why, form_ctx);
            f["compared_with"] = out.compared_with;
            out.findings.push_back(f);
            if (keep) {
                out.heldout_after = ho.after;
                out.kept.push_back({c.effect, full.extension, full.level});
                out.compared_with.push_back(effect_name(c.effect));
                out.cmp = evaluate_model(data_, *setup.simulator, fitted_parameters(setup, full), all,
                                         "discrepancy model with " + out.compared_with.dump());
            }
        }
        return out;
    }

    // A curve-shape effect dropped before the condition effects were fitted is tried again on top of all that
    // was kept: what it failed to generalise across may be a condition effect (a curve whose shape changes
    // with the rate). It is judged as in select_shapes, against the model with the condition effects. Its
    // finding records the second decision (`on_top_of_conditions`); one kept then takes the second fit and
    // keeps the first decision as `first_decision`.
    void revisit_shapes(FitSetup setup, const std::vector<Candidate>& shapes, const ExtensionContext& ctx,
                        const std::vector<std::size_t>& all, bool neck_form, std::vector<Kept>& kept,
                        json& findings) {
        for (const Candidate& c : shapes) {
            json* f = nullptr;
            for (json& g : findings)
                if (g.value("effect", "") == effect_name(c.effect) && !g.value("kept", false)) f = &g;
            if (f == nullptr) continue;
            const ExtensionContext form_ctx = shape_form_context(c.effect, ctx, neck_form);
            const Extension x = extension_for(c.effect, c.start_hint, form_ctx);
            setup.fixed.clear();
            json with = json::array();
            for (const auto& k : kept) {
                setup.fixed.push_back(k.extension);
                with.push_back(effect_name(k.effect));
            }
            // The model the effect would join, on the fits' specimens (the condition fit ran it: cached).
            const auto current = evaluate_model(data_, *setup.simulator,
                                                apply_extensions(baseline_, setup.fixed, setup.context,
                                                                 kept.empty() ? 1.0 : kept.back().level),
                                                all, "discrepancy model with " + with.dump());
            // A local search from the values the first fit found (no fixed starts, no global stage): the
            // question is whether the condition effects let that branch generalise, not a new search.
            std::vector<double> first;
            for (const json& p : (*f)["parameters"]) first.push_back(p["value"].get<double>());
            phase_ = std::string("fit ") + effect_name(c.effect) + " (on top of the condition effects)";
            const FitResult full =
                fit_extension(setup, x, all, first.size() == x.parameters.size() ? &first : nullptr);
            phase_ = std::string("held-out ") + effect_name(c.effect) + " (on top of the condition effects)";
            const HeldOut ho = leave_one_condition_out(setup, x, full, current);
            const auto [keep, why] = keep_decision(keep_rule_, ho, full.aic_change, false);
            json again = finding_json(c, x, full, 0, full.aic_change, ho, keep, why, form_ctx);
            again["compared_with"] = with;
            (*f)["on_top_of_conditions"] = {{"compared_with", with},
                                            {"decision", again["decision"]},
                                            {"heldout_error_before", again["heldout_error_before"]},
                                            {"heldout_error_after", again["heldout_error_after"]},
                                            {"kept", keep}};
            if (keep) {
                again["first_decision"] = (*f)["decision"];
                again["on_top_of_conditions"] = (*f)["on_top_of_conditions"];
                *f = std::move(again);
                kept.push_back({c.effect, full.extension, full.level});
            }
        }
    }

    // A curve-shape effect kept on its second try changes the model the condition effects were judged
    // against: their first selection ran without it (and its held-out errors carry its absence). So the
    // shape effects kept are refitted together without the condition effects, and the condition effects
    // selected again on top of them, each from the values its first selection found. The second selection
    // stands where its model, run, fits the tests no worse than the first's (a search on a rugged DEM
    // objective can lose an effect); the findings keep the other selection as `first_pass` or
    // `second_pass`, `model_selection` likewise. One more pass only: the shapes are not revisited again.
    void reselect_conditions(FitSetup setup, const std::vector<Candidate>& conditions,
                             const std::vector<std::size_t>& all, const std::vector<AppliedExtension>& first,
                             std::vector<Kept>& kept, json& findings) {
        const auto is_condition = [&](const json& f) {
            return std::any_of(conditions.begin(), conditions.end(), [&](const Candidate& c) {
                return f.value("effect", "") == effect_name(c.effect);
            });
        };
        std::vector<AppliedExtension> shapes;
        json shape_names = json::array();
        for (const Kept& k : kept)
            if (is_curve_shape(k.effect)) {
                shapes.push_back(k.extension);
                shape_names.push_back(effect_name(k.effect));
            }
        phase_ = "fit the curve-shape effects without the condition effects";
        const FitResult shape_fit = polish(setup, shapes, all);
        setup.fixed = shape_fit.applied;
        const auto shape_cmp = evaluate_model(
            data_, *setup.simulator, apply_extensions(baseline_, setup.fixed, setup.context, shape_fit.level),
            all, "discrepancy model with " + shape_names.dump());
        json second = json::array();
        for (const json& f : findings)
            if (!is_condition(f)) second.push_back(f);
        const json first_selection = selection_;
        const ConditionSelection again =
            select_conditions(setup, conditions, shape_cmp, shape_names, second, first);
        std::vector<Kept> next;
        for (const AppliedExtension& a : shape_fit.applied) next.push_back({a.effect, a, shape_fit.level});
        for (const AppliedExtension& a : again.applied) next.push_back({a.effect, a, again.level});

        const auto extensions = [](const std::vector<Kept>& v) {
            std::vector<AppliedExtension> out;
            for (const Kept& k : v) out.push_back(k.extension);
            return out;
        };
        const double error_first = model_error(*setup.simulator, extensions(kept), kept.back().level,
                                               setup.context, all, "discrepancy model, first selection");
        const double error_second = model_error(*setup.simulator, extensions(next), next.back().level,
                                                setup.context, all, "discrepancy model, second selection");
        const bool second_stands = error_second <= error_first;
        const auto summary = [](const json& f) {
            return json{{"compared_with", f["compared_with"]},
                        {"decision", f["decision"]},
                        {"heldout_error_before", f["heldout_error_before"]},
                        {"heldout_error_after", f["heldout_error_after"]},
                        {"kept", f["kept"]}};
        };
        json& stands = second_stands ? second : findings;
        const json& other = second_stands ? findings : second;
        for (json& f : stands)
            if (is_condition(f))
                for (const json& g : other)
                    if (g.value("effect", "") == f.value("effect", ""))
                        f[second_stands ? "first_pass" : "second_pass"] = summary(g);
        const json second_selection = selection_;
        selection_ = second_stands ? second_selection : first_selection;
        selection_[second_stands ? "first_pass" : "second_pass"] =
            second_stands ? first_selection : second_selection;
        selection_["passes"] = {
            {"error_first", error_first}, {"error_second", error_second}, {"second_stands", second_stands}};
        if (!second_stands)
            notes_.push_back("the condition effects selected again on top of " + shape_names.dump() +
                             " fitted the tests worse (error " + num(error_second) + ") than their first " +
                             "selection (" + num(error_first) + "): the first selection stands");
        if (second_stands) {
            findings = std::move(second);
            kept = std::move(next);
        }
    }

    // The error (error_rms) of the baseline with `applied` at `level`, run on `sim`'s specimens.
    double model_error(TestSimulator& sim, const std::vector<AppliedExtension>& applied, double level,
                       const ExtensionContext& ctx, const std::vector<std::size_t>& all,
                       const std::string& label) {
        return error_rms(
            evaluate_model(data_, sim, apply_extensions(baseline_, applied, ctx, level), all, label));
    }

    FitSetup fit_setup(TestSimulator& sim, const NoiseFloor& noise, const ExtensionContext& ctx) const {
        FitSetup setup;
        setup.data = &data_;
        setup.simulator = &sim;
        setup.baseline = baseline_;
        setup.context = ctx;
        setup.curve_points = curve_points_;
        setup.max_iterations = max_iterations_;
        setup.method = fit_method_;
        setup.global_points_per_parameter = global_points_;
        for (const MeasuredTest& m : data_.tests)
            setup.noise_variance.push_back(error_noise_variance(m, noise));
        setup.peak_noise_variance = noise.assumed ? 0.0 : noise.peak_log_sd * noise.peak_log_sd;
        return setup;
    }

    // The extensions `applied` refitted jointly from their values on `setup`'s specimens, in the form the
    // data chose, with the held-out folds' budget (a polish, not a new search).
    FitResult polish(const FitSetup& setup, const std::vector<AppliedExtension>& applied,
                     const std::vector<std::size_t>& all) {
        std::vector<Extension> parts;
        std::vector<double> start;
        for (const AppliedExtension& a : applied) {
            ExtensionContext form_ctx = setup.context;
            form_ctx.necking = is_neck_form(a);
            parts.push_back(extension_for(a.effect, 0, form_ctx));
            start.insert(start.end(), a.values.begin(), a.values.end());
        }
        FitSetup s = setup;
        s.fixed.clear();
        s.max_iterations = std::min(setup.max_iterations, 3);
        return fit_extension(s, joint_extension(parts), all, &start);
    }

    // One finding of the report: the effect's evidence, its extension's parameters (x's, at `offset` in
    // fit's values: a joint fit holds several), the fit and the held-out validation.
    json finding_json(const Candidate& c, const Extension& x, const FitResult& fit, std::size_t offset,
                      double aic_change, const HeldOut& ho, bool keep, const std::string& why,
                      const ExtensionContext& ctx) const {
        json params = json::array();
        // A 95 % interval from the standard error: Student's t on the fit's degrees of freedom (tests less
        // the fitted parameters and the level).
        const double dof = std::max(
            1.0, static_cast<double>(data_.tests.size()) - static_cast<double>(fit.sigma.size()) - 1.0);
        const double t95 =
            boost::math::quantile(boost::math::complement(boost::math::students_t(dof), 0.025));
        const auto first = fit.extension.values.begin() + static_cast<std::ptrdiff_t>(offset);
        const AppliedExtension own{
            c.effect, std::vector<double>(first, first + static_cast<std::ptrdiff_t>(x.parameters.size()))};
        for (std::size_t j = 0; j < x.parameters.size(); ++j) {
            const double v = own.values[j], se = fit.sigma[offset + j];
            params.push_back(
                {{"name", x.parameters[j].name},
                 {"value", v},
                 {"standard_error", std::isfinite(se) ? json(se) : json(nullptr)},
                 {"interval_95", std::isfinite(se) ? json({v - t95 * se, v + t95 * se}) : json(nullptr)},
                 {"unit", x.parameters[j].unit},
                 {"bounds", {x.parameters[j].lo, x.parameters[j].hi}}});
        }
        json f = {{"effect", effect_name(c.effect)},
                  {"evidence", c.evidence},
                  {"extension", {{"law_component", x.law_component}, {"description", x.description}}},
                  {"parameters", params},
                  {"level", fit.level},
                  {"fit",
                   {{"objective_before", fit.baseline_objective},
                    {"objective_after", fit.objective},
                    {"evaluations", fit.evaluations},
                    {"start", fit.start},
                    {"converged", fit.converged},
                    {"information_criterion_change", aic_change},
                    {"notes", fit.notes}}},
                  {"heldout_error_before", ho.folds ? json(ho.before) : json(nullptr)},
                  {"heldout_error_after", ho.folds ? json(ho.after) : json(nullptr)},
                  {"gain", ho.folds && ho.before > 0 ? json(1.0 - ho.after / ho.before) : json(nullptr)},
                  {"heldout_beyond_noise",
                   {{"error_before", ho.folds ? json(ho.before_beyond_noise) : json(nullptr)},
                    {"error_after", ho.folds ? json(ho.after_beyond_noise) : json(nullptr)},
                    {"noise", ho.folds ? json(ho.noise) : json(nullptr)}}},
                  {"heldout_peak_change", change_json(ho.peak_change)},
                  {"heldout_curve_change", change_json(ho.curve_change)},
                  {"heldout_folds", ho.folds},
                  {"heldout_elsewhere",
                   {{"folds", ho.other_folds},
                    {"error_before", ho.other_folds ? json(ho.other_before) : json(nullptr)},
                    {"error_after", ho.other_folds ? json(ho.other_after) : json(nullptr)}}},
                  {"heldout_skipped", ho.skipped},
                  {"heldout_detail", ho.detail},
                  {"kept", keep},
                  {"decision", why}};
        if (c.effect == Effect::PostYieldDuctility) {
            f["extension"]["ultimate_plastic_strain"] = ctx.plastic_elongation_limit;
            const bool neck = is_neck_form(own);
            f["extension"]["form"] = neck ? "neck" : "bilinear";
            if (neck) f["extension"]["yield_drop_strain"] = ctx.yield_drop_strain;
        }
        return f;
    }

    struct ConditionSelection {
        std::vector<AppliedExtension> applied;  // the selected condition effects' extensions
        double level = 1;
    };

    // Joint model selection over the condition effects the diagnosis found (at most three): every subset is
    // fitted jointly on top of `setup.fixed` (the curve-shape effects kept) and cross-validated on the same
    // folds. A model is admissible when taking out any one of its effects raises the held-out error where
    // that effect acts by min_gain (with no like rise elsewhere), or, with nothing to hold out, the
    // information criterion by 10; of the admissible models the lowest held-out error over every fold wins.
    // Each effect's finding compares the selected model with and without it.
    ConditionSelection select_conditions(const FitSetup& setup, const std::vector<Candidate>& conds,
                                         const std::vector<TestComparison>& base_cmp, const json& shape_kept,
                                         json& findings,
                                         const std::vector<AppliedExtension>& single_starts = {}) {
        ConditionSelection out;
        if (conds.empty()) return out;
        const std::size_t k = conds.size();
        const unsigned n_models = 1u << k;
        std::vector<Effect> design;
        std::vector<Extension> singles;
        for (const Candidate& c : conds) {
            design.push_back(c.effect);
            singles.push_back(extension_for(c.effect, c.start_hint, setup.context));
        }
        const auto members = [&](unsigned m) {
            std::vector<std::size_t> v;
            for (std::size_t i = 0; i < k; ++i)
                if (m & (1u << i)) v.push_back(i);
            return v;
        };
        const auto names = [&](unsigned m) {
            json v = json::array();
            for (const std::size_t i : members(m)) v.push_back(effect_name(conds[i].effect));
            return v;
        };
        struct Model {
            Extension x;
            FitResult fit;
            HeldOut ho;
            bool admissible = false;
        };
        std::vector<Model> models(n_models);
        std::vector<unsigned> by_size;
        for (unsigned m = 1; m < n_models; ++m) by_size.push_back(m);
        std::stable_sort(by_size.begin(), by_size.end(),
                         [](unsigned a, unsigned b) { return std::popcount(a) < std::popcount(b); });
        std::vector<std::size_t> all(data_.tests.size());
        for (std::size_t i = 0; i < all.size(); ++i) all[i] = i;
        for (const unsigned m : by_size) {
            std::vector<Extension> parts;
            std::vector<double> start;
            for (const std::size_t i : members(m)) {
                parts.push_back(singles[i]);
                const auto& v = models[1u << i].fit.extension.values;  // a larger model starts at its singles
                start.insert(start.end(), v.begin(), v.end());
            }
            Model& mod = models[m];
            mod.x = joint_extension(parts);
            std::string label;
            for (const auto& n : names(m)) label += (label.empty() ? "" : "+") + n.get<std::string>();
            phase_ = "fit " + label;
            // A single effect with a start given (its earlier selection's values) searches locally from it.
            const std::vector<double>* given = std::popcount(m) > 1 ? &start : nullptr;
            for (const AppliedExtension& a : single_starts)
                if (std::popcount(m) == 1 && a.effect == conds[members(m)[0]].effect) given = &a.values;
            mod.fit = fit_extension(setup, mod.x, all, given);
            phase_ = "held-out " + label;
            mod.ho = leave_one_condition_out(setup, mod.x, mod.fit, base_cmp, design);
        }
        // Every model has the same folds (one design), in the same order.
        const std::vector<HeldOutFold>& folds = models[1].ho.fold_list;
        const ConditionGroup& ref = data_.groups[data_.reference_group];
        // Model m's folds; model 0 (none of them) is the given model every fold compares with, read from any
        // model's folds as their errors before (refitted: m != 0).
        const auto folds_of = [&](unsigned m) -> const std::vector<HeldOutFold>& {
            return models[m == 0 ? 1 : m].ho.fold_list;
        };
        const auto objective = [&](unsigned m) {
            return m == 0 ? models[1].fit.baseline_objective : models[m].fit.objective;
        };
        // Effect i judged in model `with` against `with` without it: the evidence a finding reports.
        const auto judged = [&](std::size_t i, unsigned with) {
            const unsigned without = with & ~(1u << i);
            const Effect e = conds[i].effect;
            const auto acts = [&](const ConditionGroup& g) { return acts_on(e, g, ref); };
            HeldOut h;
            summarise_heldout(h, data_, folds_of(without), without != 0, folds_of(with), acts);
            h.skipped = models[with].ho.skipped;
            h.detail = models[with].ho.detail;
            const double n = static_cast<double>(data_.tests.size());
            const double aic =
                n * std::log(std::max(objective(with), 1e-12) / std::max(objective(without), 1e-12)) +
                2.0 * static_cast<double>(singles[i].parameters.size());
            return std::make_pair(h, aic);
        };
        for (unsigned m = 1; m < n_models; ++m) {
            models[m].admissible = true;
            for (const std::size_t i : members(m)) {
                const auto [h, aic] = judged(i, m);
                models[m].admissible = models[m].admissible && keep_decision(keep_rule_, h, aic, true).keep;
            }
        }
        const auto everywhere = [](const ConditionGroup&) { return true; };
        const auto score = [&](unsigned m) {
            return folds.empty() ? objective(m) : heldout_rms(data_, folds_of(m), everywhere, m != 0);
        };
        unsigned best = 0;
        for (unsigned m = 1; m < n_models; ++m)
            if (models[m].admissible && score(m) < score(best)) best = m;

        json candidates = json::array();
        for (unsigned m = 0; m < n_models; ++m)
            candidates.push_back({{"effects", names(m)},
                                  {"heldout_error", folds.empty() ? json(nullptr) : json(score(m))},
                                  {"objective", objective(m)},
                                  {"admissible", m == 0 || models[m].admissible},
                                  {"selected", m == best}});
        selection_ = {{"method",
                       "joint: every subset of the condition effects found, fitted jointly on top of the "
                       "curve-shape effects kept and cross-validated on the same folds; admissible when each "
                       "effect in it earns its place (the keep rule, judged with the others present); the "
                       "admissible model with the lowest held-out error over every fold is selected"},
                      {"folds", folds.size()},
                      {"models", candidates},
                      {"selected", names(best)}};

        for (std::size_t i = 0; i < k; ++i) {
            const bool in = best & (1u << i);
            const unsigned with = best | (1u << i);
            const auto [h, aic] = judged(i, with);
            auto [keep, why] = keep_decision(keep_rule_, h, aic, true);
            if (!in && keep) {
                keep = false;
                why += "; but the model with it is not the selected one (held-out error over every fold " +
                       num(score(with)) + " against " + num(score(best)) +
                       (models[with].admissible ? "" : ", or another effect in it does not earn its place") +
                       ")";
            }
            if (std::popcount(with) > 1) why += "; judged jointly with " + names(with & ~(1u << i)).dump();
            std::size_t offset = 0;
            for (const std::size_t j : members(with)) {
                if (j == i) break;
                offset += singles[j].parameters.size();
            }
            json f = finding_json(conds[i], singles[i], models[with].fit, offset, aic, h, keep, why,
                                  setup.context);
            json compared = shape_kept;
            for (const auto& n : names(with & ~(1u << i))) compared.push_back(n);
            f["compared_with"] = compared;
            findings.push_back(f);
        }
        if (best != 0) {
            out.applied = models[best].fit.applied;
            out.level = models[best].fit.level;
        }
        return out;
    }

    const json& spec_;
    const ChildPreparer& prepare_;
    const DiscrepancyHooks& hooks_;
    std::chrono::steady_clock::time_point start_;
    CurveRunner run_;
    std::mutex run_mutex_;
    int runs_ = 0;
    int parallel_runs_ = 1;
    std::string phase_ = "calibration";

    MeasuredDataset data_;
    json dataset_ref_ = nullptr;
    json templates_, fit_templates_;
    bool has_fit_templates_ = false;
    bool automatic_fit_specimen_ = false;  // fit_tensile is the half-scale copy read_spec() made
    std::string start_set_ = "calibrate";
    json start_parameters_ = "meidani2017-hdpe";
    std::set<Effect> allowed_;
    DiagnosisOptions dopts_;
    double reduced_tolerance_ = 0.05, stiffness_ratio_ = 0.3;
    KeepRule keep_rule_;  // options.min_gain, gain_measure, condition_gain_measure
    // options.condition_gain_measure: the enum indexes its names, so parse, message and report share one list
    static constexpr std::array<const char*, 3> condition_gain_measure_names_{"peak_change", "curve_change",
                                                                              "curve"};
    bool mass_follows_bond_stiffness_ = true;  // options.mass_follows_bond_stiffness
    std::size_t curve_points_ = 40;
    int max_iterations_ = 8;
    FitMethod fit_method_ = FitMethod::LevenbergMarquardt;
    int global_points_ = 4;  // options.global_search_points_per_parameter
    std::string output_set_;
    json baseline_;
    json baseline_source_;
    json reduced_note_;
    json selection_ = nullptr;  // the joint model selection's candidates (select_conditions)
    std::vector<std::string> notes_;

    void read_spec() {
        try {
            if (!spec_.is_object()) throw std::invalid_argument("a discrepancy job must be an object");
            if (!spec_.contains("dataset")) throw std::invalid_argument("/dataset: required key is missing");
            const json& ds = spec_["dataset"];
            if (ds.is_object() && ds.contains("resolved_from")) dataset_ref_ = ds["resolved_from"];
            if (ds.is_string())
                throw std::invalid_argument(
                    "/dataset: names a stored dataset; it must be resolved to "
                    "{\"inline\": ...} before the analysis runs (the server and CLI do so)");
            start_set_ = spec_.value("start", std::string("calibrate"));
            data_ = parse_measured_dataset(ds, start_set_ == "calibrate");
            if (spec_.contains("parameters")) start_parameters_ = spec_["parameters"];
            // A block changes the defaults, it does not replace them: {"loading": {"method": "fire"}} keeps
            // the default specimen.
            const json completed = discrepancy_spec_with_defaults(spec_);
            for (const char* k : {"tensile", "puncture"}) {
                templates_[k] = completed[k];
                const std::string fk = std::string("fit_") + k;
                fit_templates_[k] = completed.contains(fk) ? completed[fk] : templates_[k];
                has_fit_templates_ = has_fit_templates_ || spec_.contains(fk);
            }
            const json o = spec_.value("options", json::object());
            // Without a fit_tensile, a full-size D6693 dog bone offers its half-scale copy (a quarter of the
            // spheres, the same strain field) to the fits; the usual check at the baseline decides.
            const json& ts = templates_["tensile"]["specimen"];
            if (!spec_.contains("fit_tensile") && o.value("automatic_fit_specimen", true) &&
                ts.value("shape", std::string()) == "astm-d6693-iv" && ts.value("scale", 1.0) == 1.0) {
                fit_templates_["tensile"]["specimen"]["scale"] = 0.5;
                has_fit_templates_ = true;
                automatic_fit_specimen_ = true;
            }
            if (o.contains("effects")) {
                for (const auto& e : o["effects"]) {
                    const auto eff = e.is_string() ? effect_from_name(e.get<std::string>()) : std::nullopt;
                    if (!eff) throw std::invalid_argument("/options/effects: unknown effect " + e.dump());
                    allowed_.insert(*eff);
                }
            } else {
                allowed_.insert(all_effects().begin(), all_effects().end());
            }
            dopts_.t_critical = option(o, "t_critical", dopts_.t_critical);
            dopts_.false_alarm_rate = option(o, "false_alarm_rate", dopts_.false_alarm_rate);
            dopts_.false_alarm_rate_without_replicates =
                option(o, "false_alarm_rate_without_replicates", dopts_.false_alarm_rate_without_replicates);
            keep_rule_.min_gain = option(o, "min_gain", keep_rule_.min_gain);
            const std::string measure = o.value("gain_measure", std::string("beyond_noise"));
            if (measure != "total" && measure != "beyond_noise")
                throw std::invalid_argument("/options/gain_measure: must be total or beyond_noise");
            keep_rule_.beyond_noise = measure == "beyond_noise";
            const std::string cmeasure = o.value("condition_gain_measure", std::string("peak_change"));
            const auto* named = std::find(condition_gain_measure_names_.begin(),
                                          condition_gain_measure_names_.end(), cmeasure);
            if (named == condition_gain_measure_names_.end())
                throw std::invalid_argument(std::string("/options/condition_gain_measure: must be ") +
                                            condition_gain_measure_names_[0] + ", " +
                                            condition_gain_measure_names_[1] + " or " +
                                            condition_gain_measure_names_[2]);
            keep_rule_.condition_measure =
                static_cast<ConditionGainMeasure>(named - condition_gain_measure_names_.begin());
            mass_follows_bond_stiffness_ = o.value("mass_follows_bond_stiffness", true);
            curve_points_ = static_cast<std::size_t>(option(o, "curve_points", 40));
            max_iterations_ = static_cast<int>(option(o, "max_fit_iterations", 8));
            const std::string method = o.value("fit_method", std::string("levenberg-marquardt"));
            if (method != "bobyqa" && method != "levenberg-marquardt")
                throw std::invalid_argument("/options/fit_method: must be bobyqa or levenberg-marquardt");
            fit_method_ = method == "bobyqa" ? FitMethod::Bobyqa : FitMethod::LevenbergMarquardt;
            global_points_ =
                static_cast<int>(option(o, "global_search_points_per_parameter", global_points_));
            reduced_tolerance_ = option(o, "reduced_tolerance", reduced_tolerance_);
            parallel_runs_ = static_cast<int>(option(o, "parallel_runs", 1));
            stiffness_ratio_ = option(spec_, "stiffness_ratio", 0.3);
            if (!(dopts_.t_critical > 0) ||
                !(dopts_.false_alarm_rate > 0 && dopts_.false_alarm_rate <= 0.5) ||
                !(dopts_.false_alarm_rate_without_replicates > 0 &&
                  dopts_.false_alarm_rate_without_replicates <= 0.5) ||
                !(keep_rule_.min_gain >= 0 && keep_rule_.min_gain < 1) || curve_points_ < 5 ||
                max_iterations_ < 1 || !(reduced_tolerance_ > 0) || parallel_runs_ < 1 || global_points_ < 0)
                throw std::invalid_argument(
                    "/options: t_critical > 0, 0 < false_alarm_rate (and _without_replicates) <= 0.5, "
                    "0 <= min_gain < 1, "
                    "curve_points >= 5, max_fit_iterations >= 1, reduced_tolerance > 0, parallel_runs >= 1, "
                    "global_search_points_per_parameter >= 0");
            output_set_ = spec_.value("output_set", sanitized_set_name(data_.name));
        } catch (const std::invalid_argument& e) {
            throw io::JobError(std::string("bad discrepancy job: ") + e.what());
        }
    }

    json tensile_job_at(const ConditionGroup& g, const json& parameters) const {
        json job = templates_["tensile"];
        job["kind"] = "tensile";
        job["parameters"] = parameters;
        job["loading"]["physical_speed_mm_min"] = g.speed_mm_min;
        json cond = job.value("conditions", json::object());
        cond["temperature_C"] = g.temperature_C;
        if (!g.direction.empty()) cond["direction"] = g.direction;
        job["conditions"] = cond;
        return job;
    }

    json establish_baseline() {
        const ConditionGroup& ref = data_.groups[data_.reference_group];
        if (start_set_ != "calibrate") {
            json job = tensile_job_at(ref, start_set_);
            json prepared;
            try {
                prepared = prepare_(job);
            } catch (const io::JobError& e) {
                throw io::JobError(std::string("/start: ") + e.what());
            }
            baseline_source_ = {{"kind", "parameter set"}, {"set", start_set_}};
            if (prepared["parameters"].contains("resolved_from"))
                baseline_source_["resolved_from"] = prepared["parameters"]["resolved_from"];
            return prepared["parameters"]["inline"];
        }
        double peak = 0, x = 0;
        for (const std::size_t t : ref.tests) {
            peak += data_.tests[t].peak;
            x += data_.tests[t].x_at_peak;
            if (!(data_.tests[t].x_at_peak > 0))
                throw io::JobError("/dataset/tests: reference test '" + data_.tests[t].id +
                                   "' gives no elongation at yield, which the calibration needs");
        }
        peak /= static_cast<double>(ref.tests.size());
        x /= static_cast<double>(ref.tests.size());
        json base = tensile_job_at(ref, start_parameters_);
        double x_end = 0;
        for (const std::size_t t : ref.tests)
            x_end = std::max(
                x_end, data_.tests[t].curve ? data_.tests[t].curve->x_end() : 1.5 * data_.tests[t].x_at_peak);
        // The calibration's trial points may break far beyond the measured range: room to break; its brittle
        // runs need only their peak, so they stop once the force has halved.
        base["loading"]["max_strain"] =
            std::max({base["loading"].value("max_strain", 0.0), 1.05 * x_end, 1.0});
        base["loading"]["stop_force_fraction"] =
            std::max(base["loading"].value("stop_force_fraction", 0.0), 0.5);
        base["label"] = "discrepancy baseline calibration";
        const json cal = {{"kind", "calibration"},
                          {"label", "discrepancy " + data_.name + ": baseline"},
                          {"base", base},
                          {"targets",
                           {{"yield_strength_kN_per_m", peak},
                            {"elongation_at_yield", x},
                            {"thickness_mm", ref.thickness_mm},
                            {"strain_definition", "d6693-grip"},
                            {"thickness_scaling", "proportional"}}},
                          {"stiffness_ratio", stiffness_ratio_},
                          {"tolerances", {{"modulus_relative", 0.01}, {"yield_strength_relative", 0.01}}},
                          {"max_iterations_per_parameter", 8}};
        json result;
        try {
            result = run_calibration(cal, prepare_, summary_runner(run_));
        } catch (const CalibrationFailed& e) {
            // A missed tolerance does not end the analysis: it goes on from the calibration's best point and
            // the report says by how much the baseline misses its targets.
            // A best point far from the targets (over kBaselineMissLimit) is no baseline: that still fails.
            const json& best = e.result.value("best", json());
            double worst = double(INFINITY);
            if (best.is_object() && best.contains("parameters") && best["errors"].is_object()) {
                worst = 0;
                for (const auto& [name, err] : best["errors"].items())
                    if (err.value("fitted", false))
                        worst = std::max(worst, std::abs(err.value("relative_error", double(INFINITY))));
            }
            if (!(worst <= kBaselineMissLimit))
                throw io::JobError(std::string("the baseline calibration failed: ") + e.what());
            baseline_source_ = {
                {"kind", "calibration"},
                {"reference_condition", ref.key},
                {"targets", cal["targets"]},
                {"missed", e.what()},
                {"best_errors", best.value("errors", json())},
                {"runs",
                 e.result.value("provenance", json::object()).value("children", json::array()).size()},
                {"note",
                 "the calibration missed its 1 % tolerance but its best point is within 10 % of "
                 "every target; the analysis goes on from it, and the baseline's errors include "
                 "that miss"}};
            json p = best["parameters"];
            p["bond_law"] = "cohesive-brittle";
            return p;
        }
        baseline_source_ = {{"kind", "calibration"},
                            {"reference_condition", ref.key},
                            {"targets", cal["targets"]},
                            {"final", result.value("final", json())},
                            {"notes", result.value("notes", json::array())},
                            {"runs", result["provenance"]["children"].size()}};
        json p = result["parameters"];
        p["bond_law"] = "cohesive-brittle";
        return p;
    }

    // The reduced specimens against the full ones with `params`: the curves' nRMSE (force / peak, the larger
    // of each against the other) and the peak within reduced_tolerance, at the first condition of each test
    // kind (the baseline reads no condition), or with `at_baseline` (the baseline's checks) at every
    // condition, the peak's difference then within the tolerance of the baseline's for its kind (the fitted
    // level absorbs a common offset), so the extensions move both specimens alike. `ok` false when one
    // misses.
    json specimen_checks(TestSimulator& full, TestSimulator& reduced, const json& params,
                         const std::string& what, bool& ok, const json* at_baseline = nullptr) {
        json checks = json::array();
        for (const auto& g : data_.groups) {
            bool first_of_kind = true;
            for (const auto& c : checks)
                if (c["kind"] == g.kind) first_of_kind = false;
            if (!first_of_kind && !at_baseline) continue;
            double base_peak = 0;
            if (at_baseline)
                for (const auto& c : *at_baseline)
                    if (c["kind"] == g.kind) base_peak = c["peak_difference"].get<double>();
            const SimulatedTest a =
                full.simulate(data_, g, params, "discrepancy full-specimen check (" + what + ") @ " + g.key);
            const SimulatedTest b = reduced.simulate(
                data_, g, params, "discrepancy reduced-specimen check (" + what + ") @ " + g.key);
            // Each over the other's loaded range, so one that still carries force where the other has broken
            // counts.
            const double err = std::max(normalised_rmse(b.curve, a.curve, b.broke),
                                        normalised_rmse(a.curve, b.curve, a.broke));
            const double peak = b.peak() / a.peak() - 1.0;
            const bool pass = err <= reduced_tolerance_ && std::abs(peak - base_peak) <= reduced_tolerance_;
            ok = ok && pass;
            checks.push_back({{"kind", g.kind},
                              {"condition", g.key},
                              {"curve_nrmse", err},
                              {"peak_difference", peak},
                              {"passed", pass}});
        }
        return checks;
    }

    // Uses the reduced specimens for the fits when, at the baseline and the reference condition, their curve
    // matches the full specimen's within reduced_tolerance (nRMSE of force / peak, and the peak).
    TestSimulator* choose_fit_simulator(TestSimulator& full, TestSimulator& reduced) {
        bool ok = true;
        const json checks = specimen_checks(full, reduced, baseline_, "baseline", ok);
        reduced_note_ = {
            {"automatic", automatic_fit_specimen_},
            {"tolerance", reduced_tolerance_},
            {"checks", checks},
            {"used_for_fits", ok},
            {"note", ok ? "the reduced specimens reproduce the full ones within the tolerance at the "
                          "baseline: fits ran on them; an extended model they select is checked again "
                          "(selected_model_checks), and its errors are the full specimens'"
                        : "the reduced specimens differ from the full ones by more than the tolerance: "
                          "every fit ran on the full specimens"}};
        return ok ? &reduced : &full;
    }

    ExtensionContext extension_context(TestSimulator& sim) {
        ExtensionContext ctx;
        ctx.mass_follows_bond_stiffness = mass_follows_bond_stiffness_;
        const ConditionGroup& ref = data_.groups[data_.reference_group];
        const SimulatedTest s = sim.simulate(data_, ref, baseline_, "discrepancy baseline @ " + ref.key);
        const json& spec = s.summary.at("specimen");
        const double gauge_mm = spec.value("gauge_length_mm", 0.0);
        ctx.reference_strain_rate_per_s =
            io::physical_strain_rate_per_s(sim.job_for(data_, ref, baseline_), gauge_mm * 1e-3);
        ctx.reference_temperature_C = ref.temperature_C;
        // A yielded row of bonds carries the whole post-peak elongation (localisation), so its plastic
        // elongation must reach (strain range after the peak) x gauge / sphere diameter; twice that, at
        // least 1.
        double range = 0;
        for (const auto& t : data_.tests)
            if (t.kind == "tensile" && t.curve) range = std::max(range, t.curve->x_end() - t.x_at_peak);
        const double d_mm = spec.value("sphere_diameter_mm", 0.3);
        ctx.plastic_elongation_limit = std::max(1.0, 2.0 * range * gauge_mm / d_mm);
        // Necking when at least half the tensile curves drop after yield and then draw. The bond's drop span
        // is the measured strain span: scaled by gauge / sphere diameter (the drop held in one row of bonds)
        // it is 4 to 5 x gentler than the softening the bilinear fit finds on the Eyring family. A bond's
        // drop must be deeper than the specimen's (the rest unloads elastically): the fit starts at twice it.
        std::vector<double> spans, drops;
        std::size_t curves = 0;
        for (const auto& t : data_.tests) {
            if (t.kind != "tensile" || !t.curve) continue;
            ++curves;
            const YieldDrop y = yield_drop(*t.curve);
            if (!y.found) continue;
            spans.push_back(y.x_lower - y.x_upper);
            drops.push_back(y.drop_fraction);
        }
        if (curves > 0 && 2 * spans.size() >= curves) {
            auto median = [](std::vector<double> v) {
                std::sort(v.begin(), v.end());
                const std::size_t n = v.size();
                return n % 2 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
            };
            ctx.necking = true;
            ctx.yield_drop_strain = std::max(0.01, median(spans));
            ctx.draw_start = 1.0 - 2.0 * median(drops);
        }
        return ctx;
    }

    json report(const Diagnosis& diag, const NoiseFloor& noise, const json& findings, const json& unexplained,
                const std::vector<TestComparison>& base_cmp, const std::vector<TestComparison>& final_cmp,
                const json& selected, const std::vector<AppliedExtension>& applied,
                const ExtensionContext& ctx, const TestSimulator& sim) const {
        json tests = json::array();
        for (std::size_t i = 0; i < data_.tests.size(); ++i) {
            const MeasuredTest& m = data_.tests[i];
            const ConditionGroup& g = data_.groups[m.group];
            json conditions = {{"kind", m.kind},
                               {"speed_mm_min", m.speed_mm_min},
                               {"temperature_C", m.temperature_C},
                               {"thickness_mm", m.thickness_mm}};
            if (!m.direction.empty()) conditions["direction"] = m.direction;
            tests.push_back({{"id", m.id},
                             {"condition", g.key},
                             {"conditions", conditions},
                             {"reference", m.group == data_.reference_group},
                             {"baseline", comparison_json(base_cmp[i], m)},
                             {"selected", comparison_json(final_cmp[i], m)}});
        }
        json names = json::array();
        for (const auto& a : applied) names.push_back(effect_name(a.effect));
        json kept_findings = json::array(), all = findings;
        for (const auto& f : findings)
            if (f["kept"].get<bool>()) kept_findings.push_back(f);
        const ConditionGroup& ref = data_.groups[data_.reference_group];
        json r = {
            {"status", "completed"},
            {"kind", "discrepancy"},
            {"dataset",
             {{"name", data_.name}, {"tests", data_.tests.size()}, {"conditions", data_.groups.size()}}},
            {"reference_condition", ref.key},
            {"baseline", {{"parameters", baseline_}, {"source", baseline_source_}}},
            {"noise_floor", noise_json(noise)},
            {"diagnosis", diag.tested},
            {"findings", kept_findings},
            {"candidates", all},
            {"unexplained", unexplained},
            {"data_support", data_support(data_, noise)},
            {"tests", tests},
            {"error_rms", {{"baseline", error_rms(base_cmp)}, {"selected", error_rms(final_cmp)}}},
            {"selected",
             {{"effects", names},
              {"bond_law", selected.value("bond_law", std::string())},
              {"parameters", selected},
              {"reference_strain_rate_per_s", ctx.reference_strain_rate_per_s},
              {"reference_temperature_C", ctx.reference_temperature_C}}},
            {"parameter_set",
             {{"name", output_set_},
              {"description",
               "selected by a discrepancy analysis of dataset '" + data_.name + "': baseline " +
                   (start_set_ == "calibrate" ? std::string("calibrated on ") + ref.key
                                              : "set " + start_set_) +
                   (names.empty() ? std::string(", no extension kept") : ", extended with " + names.dump())},
              {"source", "gmdem discrepancy job"},
              {"parameters", selected}}},
            {"provenance",
             {{"dataset", dataset_ref_},
              {"runs", runs_},
              {"cache_hits", sim.cache_hits()},
              {"wall_seconds",
               std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count()},
              {"rules",
               {{"t_critical", dopts_.t_critical},
                {"false_alarm_rate", dopts_.false_alarm_rate},
                {"false_alarm_rate_without_replicates", dopts_.false_alarm_rate_without_replicates},
                {"min_gain", keep_rule_.min_gain},
                {"gain_measure", keep_rule_.beyond_noise ? "beyond_noise" : "total"},
                {"condition_gain_measure",
                 condition_gain_measure_names_[static_cast<std::size_t>(keep_rule_.condition_measure)]},
                {"keep_rule",
                 std::string("held-out error (leave one condition out, the reference condition never held "
                             "out)") +
                     (keep_rule_.beyond_noise
                          ? " beyond the noise (the whole error where the noise estimate reaches it)"
                          : "") +
                     " reduced by at least min_gain where the effect acts, raised by less than min_gain "
                     "elsewhere" +
                     (keep_rule_.condition_measure == ConditionGainMeasure::PeakChange
                          ? "; for a condition effect the reduction is of the peak change error (each "
                            "held-out peak's error less the reference condition's in the same model) and "
                            "the error where it acts rises by less than min_gain"
                      : keep_rule_.condition_measure == ConditionGainMeasure::CurveChange
                          ? "; for a condition effect the reduction is of the curve change error (each "
                            "held-out curve's residual less the reference condition's at the same abscissa "
                            "in the same model) and the error where it acts rises by less than min_gain"
                          : "") +
                     "; where no condition can be held out, information criterion change <= -10"}}}}},
            {"notes", notes_}};
        if (findings.empty() && unexplained.empty())
            r["summary"] = "the baseline matches every test within the noise floor: no finding";
        else
            r["summary"] = std::to_string(kept_findings.size()) + " finding(s) kept of " +
                           std::to_string(findings.size()) + " candidate(s); " +
                           std::to_string(unexplained.size()) + " unexplained pattern(s)";
        return r;
    }

    json overlays(TestSimulator& sim, const json& selected, bool same) const {
        json tests = json::array();
        for (const auto& m : data_.tests) {
            const ConditionGroup& g = data_.groups[m.group];
            const SimulatedTest b = sim.simulate(data_, g, baseline_, "discrepancy baseline @ " + g.key);
            const SimulatedTest e =
                same ? b : sim.simulate(data_, g, selected, "discrepancy selected model @ " + g.key);
            json mx = json::array(), my = json::array();
            double x_end = m.x_at_peak * 1.5;
            if (m.curve) {
                const Curve& c = *m.curve;
                const std::size_t stride = c.size() / 200 + 1;
                for (std::size_t k = 0; k < c.size(); k += stride) {
                    mx.push_back(c.x[k]);
                    my.push_back(c.y[k]);
                }
                x_end = m.curve->x_end();
            } else {
                mx.push_back(m.x_at_peak);
                my.push_back(m.peak);
            }
            x_end = std::max({x_end, b.curve.x_end(), e.curve.x_end()});
            json gx = json::array(), gb = json::array(), ge = json::array();
            for (int k = 0; k <= 80; ++k) {
                const double xx = x_end * k / 80.0;
                gx.push_back(xx);
                gb.push_back(b.curve.at(xx, b.broke));
                ge.push_back(e.curve.at(xx, e.broke));
            }
            tests.push_back({{"id", m.id},
                             {"condition", g.key},
                             {"x_label", m.kind == "tensile" ? "strain" : "displacement_mm"},
                             {"y_label", m.kind == "tensile" ? "force_per_width_kN_per_m" : "force_N"},
                             {"measured", {{"x", mx}, {"y", my}}},
                             {"model_x", gx},
                             {"baseline", gb},
                             {"extended", ge}});
        }
        return {{"dataset", data_.name}, {"tests", tests}};
    }

    json table(const std::vector<TestComparison>& base_cmp,
               const std::vector<TestComparison>& final_cmp) const {
        json rows = json::array();
        for (std::size_t i = 0; i < data_.tests.size(); ++i) {
            const MeasuredTest& m = data_.tests[i];
            rows.push_back({static_cast<double>(i + 1), static_cast<double>(m.group + 1), m.speed_mm_min,
                            m.temperature_C, m.direction == "XMD" ? 1.0 : 0.0, base_cmp[i].error,
                            final_cmp[i].error, std::exp(-base_cmp[i].peak_log_ratio) - 1.0,
                            std::exp(-final_cmp[i].peak_log_ratio) - 1.0});
        }
        return {{"columns",
                 {"test", "condition", "speed_mm_min", "temperature_C", "xmd", "baseline_error",
                  "selected_error", "baseline_peak_error", "selected_peak_error"}},
                {"rows", rows}};
    }
};

}  // namespace

DiscrepancyOutcome run_discrepancy(const json& spec, const ChildPreparer& prepare, const CurveRunner& run,
                                   const DiscrepancyHooks& hooks) {
    Analysis a(spec, prepare, run, hooks);
    try {
        return a.analyse();
    } catch (const io::JobError&) {
        throw;
    } catch (const io::JobCancelled&) {
        throw;
    } catch (const std::invalid_argument& e) {
        throw io::JobError(std::string("discrepancy: ") + e.what());
    }
}

}  // namespace gmdem::analysis
