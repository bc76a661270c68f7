#include "engine/analysis/calibration.hpp"

#include <chrono>
#include <cmath>
#include <cstdio>
#include <map>
#include <optional>
#include <stdexcept>

#include "engine/analysis/calibration_targets.hpp"
#include "engine/analysis/child_label.hpp"
#include "engine/analysis/number_text.hpp"
#include "engine/analysis/root_search.hpp"

namespace gmdem::analysis {

namespace {

using nlohmann::json;

double number_or(const json& obj, const char* key, double fallback) {
    if (obj.is_object() && obj.contains(key) && obj.at(key).is_number()) return obj.at(key).get<double>();
    return fallback;
}

json error_entry(double simulated, double target, bool fitted) {
    return {{"simulated", simulated},
            {"target", target},
            {"relative_error", simulated / target - 1.0},
            {"fitted", fitted}};
}

class Calibrator {
  public:
    Calibrator(const json& spec, const ChildPreparer& prepare, const ChildRunner& run,
               const CalibrationHooks& hooks)
        : spec_(spec),
          prepare_(prepare),
          run_(run),
          hooks_(hooks),
          start_(std::chrono::steady_clock::now()) {}

    json calibrate() {
        try {
            return calibrate_steps();
        } catch (const CalibrationFailed&) {
            throw;
        } catch (const io::JobCancelled&) {
            throw;
        } catch (const std::exception& e) {
            fail(e.what());
        }
    }

  private:
    json calibrate_steps() {
        read_spec();
        // The start point, also the first point of the E_i search.
        double E = e0_, C = c0_;
        json s = evaluate(E, C, "start");
        st_ = specimen_targets(targets_, summary_thickness_mm(s));
        notes_.push_back(st_->note);
        track_best(E, C, s);
        double e_exponent = 1.0, c_exponent = 1.0;
        int round = 0;
        while (true) {
            ++round;
            // E_i to the modulus, Cn = Cs held.
            {
                RootSearchOptions o;
                o.target = st_->modulus_MPa;
                o.relative_tolerance = tol_modulus_;
                o.max_evaluations = max_iter_ - e_runs_;
                o.prior_exponent = e_exponent;
                const std::string stage = "E_i search, round " + std::to_string(round);
                auto eval = [&](double e) { return response(evaluate(e, C, stage)).modulus_MPa; };
                const RootSearchResult r = root_search(eval, E, response(s).modulus_MPa, o);
                e_runs_ += r.evaluations;
                e_exponent = r.exponent;
                record_search("particle_modulus_Pa", "modulus_MPa", round, r, C);
                if (!r.converged) fail("E_i search (round " + std::to_string(round) + "): " + r.reason);
                E = r.best.parameter;
                s = evaluate(E, C, stage);  // cached
            }
            // Cn = Cs to the yield strength, E_i held.
            {
                RootSearchOptions o;
                o.target = st_->yield_strength_kN_per_m;
                o.relative_tolerance = tol_yield_;
                o.max_evaluations = max_iter_ - c_runs_;
                o.prior_exponent = c_exponent;
                const std::string stage = "Cn = Cs search, round " + std::to_string(round);
                auto eval = [&](double c) { return response(evaluate(E, c, stage)).yield_strength_kN_per_m; };
                const RootSearchResult r = root_search(eval, C, response(s).yield_strength_kN_per_m, o);
                c_runs_ += r.evaluations;
                c_exponent = r.exponent;
                record_search("cohesion_Pa", "yield_strength_kN_per_m", round, r, E);
                if (!r.converged) fail("Cn = Cs search (round " + std::to_string(round) + "): " + r.reason);
                C = r.best.parameter;
                s = evaluate(E, C, stage);
            }
            const double err = response(s).modulus_MPa / st_->modulus_MPa - 1.0;
            if (std::abs(err) <= tol_modulus_) break;
            notes_.push_back("round " + std::to_string(round) + ": Cn = Cs moved the modulus by " +
                             num(100 * err) + " % from its target; E_i searched again");
        }
        rounds_ = round;
        return finish(E, C, s);
    }
    const json& spec_;
    const ChildPreparer& prepare_;
    const ChildRunner& run_;
    const CalibrationHooks& hooks_;
    std::chrono::steady_clock::time_point start_;

    CalibrationTargets targets_;
    std::optional<SpecimenTargets> st_;
    json base_;    // the resolved tensile job
    json params_;  // the complete start parameters
    std::string stem_ = "calibration";
    double alpha_ = 0.3, e0_ = 0, c0_ = 0;
    double tol_modulus_ = 0.01, tol_yield_ = 0.01;
    int max_iter_ = 8;
    int e_runs_ = 0, c_runs_ = 0, runs_ = 0, rounds_ = 0;
    json children_ = json::array();
    json searches_ = json::array();
    std::vector<std::string> notes_;
    std::map<std::pair<double, double>, json> cache_;
    struct Best {
        bool set = false;
        double E = 0, C = 0, score = 0;
        json errors;
    } best_;

    void read_spec() {
        try {
            if (!spec_.is_object()) throw std::invalid_argument("a calibration must be an object");
            if (spec_.contains("label") && spec_["label"].is_string())
                stem_ = spec_["label"].get<std::string>();
            if (!spec_.contains("targets")) throw std::invalid_argument("/targets: required key is missing");
            targets_ = parse_calibration_targets(spec_["targets"]);
            if (!spec_.contains("base") || !spec_["base"].is_object() ||
                spec_["base"].value("kind", "") != "tensile")
                throw std::invalid_argument("/base: must be a tensile job");
            if (targets_.puncture_resistance_N && !spec_.contains("puncture"))
                throw std::invalid_argument(
                    "/puncture: a puncture target needs a puncture job to predict it with");
            if (spec_.contains("puncture") &&
                (!spec_["puncture"].is_object() || spec_["puncture"].value("kind", "") != "puncture"))
                throw std::invalid_argument("/puncture: must be a puncture job");
            alpha_ = number_or(spec_, "stiffness_ratio", 0.3);
            const json tol = spec_.value("tolerances", json::object());
            tol_modulus_ = number_or(tol, "modulus_relative", 0.01);
            tol_yield_ = number_or(tol, "yield_strength_relative", 0.01);
            max_iter_ = static_cast<int>(number_or(spec_, "max_iterations_per_parameter", 8));
            if (!(alpha_ > 0) || !(tol_modulus_ > 0) || !(tol_yield_ > 0) || max_iter_ < 1)
                throw std::invalid_argument(
                    "stiffness_ratio and tolerances must be > 0, max_iterations_per_parameter >= 1");
        } catch (const std::invalid_argument& e) {
            fail(std::string("bad calibration: ") + e.what());
        }
        try {
            base_ = prepare_(spec_["base"]);
        } catch (const io::JobError& e) {
            fail(std::string("/base: ") + e.what());
        }
        params_ = base_["parameters"]["inline"];
        base_["parameters"] = json::object();
        const json initial = spec_.value("initial", json::object());
        e0_ = number_or(initial, "particle_modulus_Pa", params_.value("particle_modulus_Pa", 0.0));
        c0_ = number_or(initial, "cohesion_Pa", params_.value("normal_cohesion_Pa", 0.0));
        if (!(e0_ > 0) || !(c0_ > 0))
            fail("the start point needs particle_modulus_Pa > 0 and cohesion_Pa > 0");
        if (std::abs(params_.value("shear_cohesion_Pa", c0_) - params_.value("normal_cohesion_Pa", c0_)) >
                0 &&
            !spec_.value("initial", json::object()).contains("cohesion_Pa"))
            notes_.push_back("the base set has Cs != Cn; the calibration holds Cs = Cn = " + num(c0_) +
                             " Pa from the start");
    }

    json parameters_at(double E, double C) const {
        json p = params_;
        p["particle_modulus_Pa"] = E;
        p["normal_cohesion_Pa"] = C;
        p["shear_cohesion_Pa"] = C;
        p["stiffness_ratio"] = alpha_;
        return p;
    }

    TensileResponse response(const json& summary) const {
        try {
            return tensile_response(summary, targets_, *st_);
        } catch (const std::invalid_argument& e) {
            throw io::JobError(e.what());
        }
    }

    json run_child(json job, const std::string& label) {
        job["label"] = child_label(label);
        json summary;
        try {
            summary = run_(job, label);
        } catch (const io::JobCancelled&) {
            throw;
        } catch (const std::exception& e) {
            children_.push_back({{"label", label}, {"job", job}, {"status", "failed"}, {"error", e.what()}});
            throw io::JobError("child '" + label + "' failed: " + e.what());
        }
        ++runs_;
        children_.push_back({{"label", label}, {"job", job}, {"status", "succeeded"}, {"summary", summary}});
        if (hooks_.on_child_done) hooks_.on_child_done(label, summary, runs_, 1 + 2 * max_iter_);
        return summary;
    }

    json evaluate(double E, double C, const std::string& stage) {
        const auto key = std::make_pair(E, C);
        if (auto it = cache_.find(key); it != cache_.end()) return it->second;
        json job = base_;
        job["parameters"] = {{"inline", parameters_at(E, C)}};
        const std::string label = stem_ + " [" + stage + ": E_i=" + num(E) + " Pa, Cn=Cs=" + num(C) + " Pa]";
        json s;
        try {
            s = run_child(std::move(job), label);
            if (st_) track_best(E, C, s);
        } catch (const io::JobError& e) {
            fail(e.what());
        }
        cache_[key] = s;
        return s;
    }

    void track_best(double E, double C, const json& s) {
        const TensileResponse r = response(s);
        const double em = r.modulus_MPa / st_->modulus_MPa - 1.0;
        const double ey = r.yield_strength_kN_per_m / st_->yield_strength_kN_per_m - 1.0;
        const double score = std::max(std::abs(em) / tol_modulus_, std::abs(ey) / tol_yield_);
        if (!best_.set || score < best_.score) {
            best_ = {true,
                     E,
                     C,
                     score,
                     {{"modulus_MPa", error_entry(r.modulus_MPa, st_->modulus_MPa, true)},
                      {"yield_strength_kN_per_m",
                       error_entry(r.yield_strength_kN_per_m, st_->yield_strength_kN_per_m, true)}}};
        }
    }

    void record_search(const char* parameter, const char* metric, int round, const RootSearchResult& r,
                       double held) {
        json points = json::array();
        for (const auto& p : r.points)
            points.push_back({{"parameter", p.parameter},
                              {"response", p.response},
                              {"relative_error", p.relative_error},
                              {"step", p.step}});
        searches_.push_back(
            {{"parameter", parameter},
             {"metric", metric},
             {"round", round},
             {"held",
              {{std::string(parameter) == "particle_modulus_Pa" ? "cohesion_Pa" : "particle_modulus_Pa",
                held}}},
             {"converged", r.converged},
             {"evaluations", r.evaluations},
             {"exponent", r.exponent},
             {"points", std::move(points)},
             {"reason", r.reason}});
    }

    json iterations() const {
        return {{"particle_modulus_Pa", e_runs_},
                {"cohesion_Pa", c_runs_},
                {"rounds", rounds_},
                {"runs", runs_},
                {"max_per_parameter", max_iter_}};
    }

    double wall() const {
        return std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count();
    }

    json targets_doc() const {
        json t = spec_.value("targets", json::object());
        return t;
    }

    json specimen_targets_doc() const {
        if (!st_) return nullptr;
        return {{"specimen_thickness_mm", st_->specimen_thickness_mm},
                {"sheet_thickness_mm", targets_.thickness_mm},
                {"thickness_scaling", targets_.thickness_scaling},
                {"thickness_factor", st_->thickness_factor},
                {"yield_strength_kN_per_m", st_->yield_strength_kN_per_m},
                {"elongation_at_yield", st_->elongation_at_yield},
                {"modulus_MPa", st_->modulus_MPa},
                {"modulus_metric", st_->modulus_metric},
                {"modulus_from_secant", st_->modulus_from_secant},
                {"strain_definition", targets_.strain_definition},
                {"note", st_->note}};
    }

    static json reference() {
        return {{"paper_table3",
                 {{"particle_modulus_Pa", 3.0e9},
                  {"normal_cohesion_Pa", 1.0e9},
                  {"shear_cohesion_Pa", 1.0e9},
                  {"stiffness_ratio", 0.3}}},
                {"note", "the paper's Table 3 values, for comparison only; the calibration never uses them"}};
    }

    [[noreturn]] void fail(const std::string& reason) {
        json doc = {{"status", "failed"},       {"reason", reason},
                    {"targets", targets_doc()}, {"specimen_targets", specimen_targets_doc()},
                    {"notes", notes_},          {"searches", searches_},
                    {"reference", reference()}};
        json final_errors = nullptr;
        if (best_.set) {
            doc["best"] = {{"particle_modulus_Pa", best_.E},
                           {"cohesion_Pa", best_.C},
                           {"errors", best_.errors},
                           {"parameters", parameters_at(best_.E, best_.C)}};
            final_errors = best_.errors;
        } else {
            doc["best"] = nullptr;
        }
        doc["provenance"] = {{"targets", targets_doc()},
                             {"children", children_},
                             {"iterations", iterations()},
                             {"final_errors", final_errors},
                             {"wall_seconds", wall()}};
        throw CalibrationFailed(reason, std::move(doc));
    }

    json run_puncture(const json& params) {
        if (!spec_.contains("puncture")) return nullptr;
        json job = spec_["puncture"];
        job["parameters"] = {{"inline", params}};
        const std::string label =
            stem_ + " [puncture prediction: E_i=" + num(params["particle_modulus_Pa"].get<double>()) +
            " Pa, Cn=Cs=" + num(params["normal_cohesion_Pa"].get<double>()) + " Pa]";
        json out = {{"fitted", false},
                    {"note", "a prediction with the calibrated set, not fitted (the paper's validation)"}};
        try {
            job = prepare_(job);
            const json s = run_child(job, label);
            const double predicted = s.value("puncture_resistance_N", 0.0);
            const double t = summary_thickness_mm(s);
            out["predicted_N"] = predicted;
            out["specimen_thickness_mm"] = t;
            if (const auto target = puncture_target_N(targets_, t)) {
                out["target_N"] = *target;
                out["sheet_target_N"] = *targets_.puncture_resistance_N;
                out["relative_error"] = predicted / *target - 1.0;
            }
            out["status"] = "succeeded";
        } catch (const io::JobCancelled&) {
            throw;
        } catch (const std::exception& e) {
            out["status"] = "failed";
            out["error"] = e.what();
        }
        return out;
    }

    json finish(double E, double C, const json& s) {
        // The yield strength is the peak only when the run broke: a run stopped by its travel or step limit
        // reports the last force, not a yield point.
        const std::string stop = s.value("stop_reason", std::string());
        if (stop == "travel limit" || stop == "step limit")
            fail("the calibrated point E_i = " + num(E) + " Pa, Cn = Cs = " + num(C) + " Pa stopped at its " +
                 stop + " before the peak (elongation " + num(s.value("elongation_at_yield", 0.0)) +
                 "): raise base.loading.max_strain (or numerics.max_steps)");
        const json params = parameters_at(E, C);
        const TensileResponse r = response(s);
        json final_errors = {
            {"modulus_MPa", error_entry(r.modulus_MPa, st_->modulus_MPa, true)},
            {"yield_strength_kN_per_m",
             error_entry(r.yield_strength_kN_per_m, st_->yield_strength_kN_per_m, true)},
            {"elongation_at_yield", error_entry(r.elongation_at_yield, st_->elongation_at_yield, false)}};
        const json puncture = run_puncture(params);
        if (puncture.is_object() && puncture.contains("relative_error"))
            final_errors["puncture_resistance_N"] =
                error_entry(puncture["predicted_N"].get<double>(), puncture["target_N"].get<double>(), false);

        const std::string name = spec_.value("output_set", std::string("calibrated"));
        std::string source =
            "gmdem calibration (Meidani et al. 2017, section 3): alpha fixed at " + num(alpha_) +
            ", E_i to the " +
            (st_->modulus_from_secant ? std::string("secant modulus ") : std::string("modulus ")) +
            num(st_->modulus_MPa) + " MPa, Cn = Cs to the yield strength " +
            num(st_->yield_strength_kN_per_m) + " kN/m on the " + num(st_->specimen_thickness_mm) +
            " mm specimen (sheet targets " + num(targets_.yield_strength_kN_per_m) + " kN/m, " +
            num(100 * targets_.elongation_at_yield) + " % at yield, " + num(targets_.thickness_mm) + " mm; " +
            targets_.strain_definition + " strain); " + std::to_string(runs_) + " runs.";
        json doc = {{"status", "converged"},
                    {"parameters", params},
                    {"parameter_set",
                     {{"name", name},
                      {"description", "Calibrated by gmdem against index-test targets: " + stem_},
                      {"source", source},
                      {"parameters", params}}},
                    {"targets", targets_doc()},
                    {"specimen_targets", specimen_targets_doc()},
                    {"notes", notes_},
                    {"searches", searches_},
                    {"final", final_errors},
                    {"puncture", puncture},
                    {"reference", reference()}};
        doc["provenance"] = {{"targets", targets_doc()},
                             {"children", children_},
                             {"iterations", iterations()},
                             {"final_errors", final_errors},
                             {"wall_seconds", wall()}};
        return doc;
    }
};

}  // namespace

json run_calibration(const json& spec, const ChildPreparer& prepare, const ChildRunner& run,
                     const CalibrationHooks& hooks) {
    Calibrator c(spec, prepare, run, hooks);
    return c.calibrate();
}

}  // namespace gmdem::analysis
