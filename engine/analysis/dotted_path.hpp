#pragma once
// Dotted paths into a job ("loading.numerical_speed_mm_s", "parameters.overrides.normal_cohesion_Pa"): how
// sweep points name what they change.
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

namespace gmdem::analysis {

// "a.b.c" -> {"a", "b", "c"}; throws std::invalid_argument for an empty path or an empty key ("a..b").
std::vector<std::string> split_dotted_path(const std::string& path);

// Sets job[path] = value, creating nested objects on the way. A path under "parameters.overrides." turns a
// set name ("parameters": "NAME") into {"set": NAME, "overrides": {...}}, and on inline parameters
// ({"inline": {...}}) sets the key inside "inline" instead; parameter resolution runs afterwards.
// Throws std::invalid_argument naming the path when it runs through a value that is not an object.
void set_dotted_path(nlohmann::json& job, const std::string& path, const nlohmann::json& value);

}  // namespace gmdem::analysis
