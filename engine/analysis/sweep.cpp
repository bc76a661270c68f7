#include "engine/analysis/sweep.hpp"

#include <algorithm>
#include <atomic>
#include <chrono>
#include <exception>
#include <mutex>
#include <stdexcept>
#include <thread>

#include "engine/analysis/child_label.hpp"
#include "engine/analysis/dotted_path.hpp"
#include "engine/io/job_runner.hpp"

namespace gmdem::analysis {

namespace {

using nlohmann::json;

std::string value_text(const json& v) {
    if (v.is_string()) return v.get<std::string>();
    return v.dump();
}

std::string point_text(const std::vector<std::string>& paths, const json& point) {
    std::string out;
    for (const auto& p : paths) {
        if (!point.contains(p)) continue;
        if (!out.empty()) out += " ";
        out += p + "=" + value_text(point.at(p));
    }
    return out;
}

void check_spec(const json& spec) {
    if (!spec.is_object()) throw std::invalid_argument("a sweep must be an object");
    if (!spec.contains("base") || !spec["base"].is_object())
        throw std::invalid_argument("/base: must be a job object");
    const bool has_list = spec.contains("overrides");
    const bool has_grid = spec.contains("grid");
    if (has_list == has_grid)
        throw std::invalid_argument("a sweep needs exactly one of 'overrides' (a list) and 'grid'");
    if (has_list) {
        if (!spec["overrides"].is_array() || spec["overrides"].empty())
            throw std::invalid_argument("/overrides: must be a non-empty list of {path: value} objects");
        for (std::size_t i = 0; i < spec["overrides"].size(); ++i)
            if (!spec["overrides"][i].is_object() || spec["overrides"][i].empty())
                throw std::invalid_argument("/overrides/" + std::to_string(i) +
                                            ": must be a non-empty {path: value} object");
        if (spec["overrides"].size() > kMaxSweepChildren)
            throw std::invalid_argument("/overrides: more than " + std::to_string(kMaxSweepChildren) +
                                        " children");
    } else {
        if (!spec["grid"].is_object() || spec["grid"].empty())
            throw std::invalid_argument("/grid: must be a non-empty {path: [values]} object");
        std::size_t n = 1;
        for (const auto& [path, values] : spec["grid"].items()) {
            if (!values.is_array() || values.empty())
                throw std::invalid_argument("/grid/" + path + ": must be a non-empty list of values");
            n *= values.size();
            if (n > kMaxSweepChildren)
                throw std::invalid_argument("/grid: more than " + std::to_string(kMaxSweepChildren) +
                                            " children");
        }
    }
}

std::vector<json> sweep_points(const json& spec) {
    std::vector<json> points;
    if (spec.contains("overrides")) {
        for (const auto& p : spec["overrides"]) points.push_back(p);
        return points;
    }
    std::vector<std::pair<std::string, json>> axes;
    for (const auto& [path, values] : spec["grid"].items()) axes.emplace_back(path, values);
    std::vector<std::size_t> idx(axes.size(), 0);
    while (true) {
        json point = json::object();
        for (std::size_t a = 0; a < axes.size(); ++a) point[axes[a].first] = axes[a].second[idx[a]];
        points.push_back(std::move(point));
        std::size_t a = axes.size();
        while (a > 0) {
            --a;
            if (++idx[a] < axes[a].second.size()) break;
            idx[a] = 0;
            if (a == 0) return points;
        }
    }
}

}  // namespace

std::vector<std::string> sweep_override_paths(const json& spec) {
    check_spec(spec);
    std::vector<std::string> paths;
    if (spec.contains("grid")) {
        for (const auto& [path, values] : spec["grid"].items()) paths.push_back(path);
        return paths;
    }
    for (const auto& point : spec["overrides"])
        for (const auto& [path, value] : point.items())
            if (std::find(paths.begin(), paths.end(), path) == paths.end()) paths.push_back(path);
    return paths;
}

std::vector<SweepChild> expand_sweep(const json& spec) {
    check_spec(spec);
    const std::vector<std::string> paths = sweep_override_paths(spec);
    const json& base = spec["base"];
    std::string stem = "sweep";
    if (spec.contains("label") && spec["label"].is_string())
        stem = spec["label"].get<std::string>();
    else if (base.contains("label") && base["label"].is_string())
        stem = base["label"].get<std::string>();

    const std::vector<json> points = sweep_points(spec);
    std::vector<SweepChild> children;
    children.reserve(points.size());
    for (std::size_t i = 0; i < points.size(); ++i) {
        SweepChild c;
        c.index = i;
        c.point = points[i];
        c.job = base;
        for (const auto& p : paths) {
            if (!c.point.contains(p)) continue;
            try {
                set_dotted_path(c.job, p, c.point.at(p));
            } catch (const std::invalid_argument& e) {
                throw std::invalid_argument("child " + std::to_string(i + 1) + ": " + e.what());
            }
        }
        c.label = stem + " [sweep " + std::to_string(i + 1) + "/" + std::to_string(points.size()) + ": " +
                  point_text(paths, c.point) + "]";
        c.label = child_label(std::move(c.label));
        c.job["label"] = c.label;
        children.push_back(std::move(c));
    }
    return children;
}

const std::vector<std::string>& sweep_metric_columns() {
    static const std::vector<std::string> columns = {
        "peak_force_N",        "yield_strength_kN_per_m", "elongation_at_yield", "secant_modulus_MPa",
        "initial_modulus_MPa", "puncture_resistance_N",   "broken_bonds",        "steps",
        "wall_seconds"};
    return columns;
}

json sweep_table(const std::vector<std::string>& override_paths, const std::vector<SweepChild>& children,
                 const std::vector<SweepChildOutcome>& outcomes) {
    if (children.size() != outcomes.size()) throw std::invalid_argument("sweep_table: one outcome per child");
    json columns = json::array();
    for (const auto& p : override_paths) columns.push_back(p);
    for (const auto& m : sweep_metric_columns()) columns.push_back(m);
    columns.push_back("status");
    columns.push_back("error");
    json rows = json::array();
    for (std::size_t i = 0; i < children.size(); ++i) {
        json row = json::array();
        for (const auto& p : override_paths)
            row.push_back(children[i].point.contains(p) ? children[i].point.at(p) : json());
        const json& s = outcomes[i].summary;
        for (const auto& m : sweep_metric_columns())
            row.push_back(outcomes[i].succeeded && s.is_object() && s.contains(m) ? s.at(m) : json());
        row.push_back(outcomes[i].succeeded ? "succeeded" : "failed");
        row.push_back(outcomes[i].succeeded ? std::string() : outcomes[i].error);
        rows.push_back(std::move(row));
    }
    return {{"columns", std::move(columns)}, {"rows", std::move(rows)}};
}

json run_sweep(const json& spec, const ChildPreparer& prepare, const ChildRunner& run,
               const SweepHooks& hooks) {
    const auto start = std::chrono::steady_clock::now();
    const std::vector<std::string> paths = sweep_override_paths(spec);
    const std::vector<SweepChild> children = expand_sweep(spec);
    std::vector<SweepChildOutcome> outcomes(children.size());
    std::vector<json> entries(children.size());
    std::size_t succeeded = 0, done = 0;
    std::mutex mutex;               // guards succeeded, done, the hook
    std::atomic<bool> stop{false};  // a child was cancelled: start no other
    std::exception_ptr cancelled;
    auto run_one = [&](std::size_t i) {
        const SweepChild& child = children[i];
        SweepChildOutcome out;
        json job = child.job;
        try {
            job = prepare ? prepare(child.job) : child.job;
            out.summary = run(job, child.label);
            out.succeeded = true;
        } catch (const io::JobCancelled&) {
            std::lock_guard lock(mutex);
            if (!cancelled) cancelled = std::current_exception();
            stop = true;
            return;
        } catch (const std::exception& e) {
            out.error = e.what();
        }
        json entry = {{"index", child.index},
                      {"label", child.label},
                      {"point", child.point},
                      {"status", out.succeeded ? "succeeded" : "failed"},
                      {"job", job}};
        if (out.succeeded)
            entry["summary"] = out.summary;
        else
            entry["error"] = out.error;
        entries[i] = std::move(entry);
        outcomes[i] = std::move(out);
        std::lock_guard lock(mutex);
        if (outcomes[i].succeeded) ++succeeded;
        ++done;
        if (hooks.on_child_done) hooks.on_child_done(done, children.size(), child, outcomes[i]);
    };
    const std::size_t threads = std::min(std::max<std::size_t>(hooks.parallelism, 1), children.size());
    if (threads <= 1) {
        for (std::size_t i = 0; i < children.size() && !stop; ++i) run_one(i);
    } else {
        std::atomic<std::size_t> next{0};
        std::vector<std::thread> pool;
        for (std::size_t t = 0; t < threads; ++t)
            pool.emplace_back([&] {
                for (std::size_t i = next++; i < children.size() && !stop; i = next++) run_one(i);
            });
        for (auto& t : pool) t.join();
    }
    if (cancelled) std::rethrow_exception(cancelled);
    json listed = json::array();
    for (auto& e : entries) listed.push_back(std::move(e));
    return {
        {"table", sweep_table(paths, children, outcomes)},
        {"children", std::move(listed)},
        {"succeeded", succeeded},
        {"failed", children.size() - succeeded},
        {"wall_seconds", std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count()}};
}

}  // namespace gmdem::analysis
