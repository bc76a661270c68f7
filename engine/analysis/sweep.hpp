#pragma once
// Parameter sweeps (the paper's figures 6 and 7): a base job and a list or grid of overrides, expanded into
// ordinary child jobs, each run through a ChildRunner, the results gathered into one table.
//
//   {"kind": "sweep", "label"?: "...", "base": JOB,
//    "overrides": [{"parameters.overrides.particle_modulus_Pa": 1e9}, {...}, ...]}     one child per object
//   {"kind": "sweep", "base": JOB, "grid": {"PATH": [v1, v2, ...], ...}}                 cartesian product
//
// Dotted paths set nested keys of the base job (see dotted_path.hpp: a path under parameters.overrides
// turns "parameters": "NAME" into {"set": NAME, "overrides": {...}}). Parameters are resolved after the
// expansion, per child. A child that is invalid or fails fails alone: its row says "failed", with the reason.
#include <cstddef>
#include <functional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "engine/analysis/child_preparation.hpp"
#include "engine/analysis/child_runner.hpp"

namespace gmdem::analysis {

inline constexpr std::size_t kMaxSweepChildren = 10000;

struct SweepChild {
    std::size_t index = 0;  // 0-based position in the sweep
    std::string label;      // "STEM [sweep i/n: path=value ...]"
    nlohmann::json point;   // {path: value, ...}: what this child overrides
    nlohmann::json job;     // the base job with the point applied (parameters not yet resolved)
};

// Expands a sweep spec. Grid: the cartesian product with the paths in key order (nlohmann::json objects
// are sorted), the last path varying fastest. Throws std::invalid_argument (the reason) for a spec without
// a base object, with neither or both of overrides/grid, an empty list, a path that cannot be set, or more
// than kMaxSweepChildren children.
std::vector<SweepChild> expand_sweep(const nlohmann::json& spec);

// The override paths of a sweep, in column order (grid: key order; list: first appearance).
std::vector<std::string> sweep_override_paths(const nlohmann::json& spec);

// The summary metrics every table reports after the override columns, in order.
const std::vector<std::string>& sweep_metric_columns();

struct SweepChildOutcome {
    bool succeeded = false;
    nlohmann::json summary;  // the child's summary when succeeded
    std::string error;       // the reason when failed
};

// {"columns": [paths..., metrics..., "status", "error"], "rows": [[...], ...]}: one row per child, in
// order; a metric absent from a summary is null; status is "succeeded" or "failed", error "" or the reason.
nlohmann::json sweep_table(const std::vector<std::string>& override_paths,
                           const std::vector<SweepChild>& children,
                           const std::vector<SweepChildOutcome>& outcomes);

struct SweepHooks {
    // After each child: (children done, children in all, the child, its outcome). With parallelism > 1 it is
    // called from the runner threads, one call at a time, in the order children end.
    std::function<void(std::size_t, std::size_t, const SweepChild&, const SweepChildOutcome&)> on_child_done;
    // Children run at once: 1 (default) runs them in order on the caller's thread; N > 1 starts
    // min(N, children) threads, each taking the next child (prepare, then run), so prepare and run must be
    // thread-safe. The table and the children list keep the sweep's order either way.
    std::size_t parallelism = 1;
};

// Runs every child (prepare, then run); io::JobCancelled from a child stops the sweep: no further child
// starts, the running ones are waited for, and it is rethrown.
// Result: {"table": {...}, "children": [{"index", "label", "point", "status", "job", "summary" | "error"}],
// "succeeded": N, "failed": M, "wall_seconds": S}. Throws std::invalid_argument as expand_sweep does.
nlohmann::json run_sweep(const nlohmann::json& spec, const ChildPreparer& prepare, const ChildRunner& run,
                         const SweepHooks& hooks = {});

}  // namespace gmdem::analysis
