#include "engine/analysis/dotted_path.hpp"

#include <stdexcept>

namespace gmdem::analysis {

std::vector<std::string> split_dotted_path(const std::string& path) {
    if (path.empty()) throw std::invalid_argument("empty path");
    std::vector<std::string> keys;
    std::string::size_type start = 0;
    while (true) {
        const auto dot = path.find('.', start);
        std::string key = path.substr(start, dot == std::string::npos ? std::string::npos : dot - start);
        if (key.empty()) throw std::invalid_argument("path '" + path + "': empty key");
        keys.push_back(std::move(key));
        if (dot == std::string::npos) break;
        start = dot + 1;
    }
    return keys;
}

void set_dotted_path(nlohmann::json& job, const std::string& path, const nlohmann::json& value) {
    std::vector<std::string> keys = split_dotted_path(path);
    if (keys.size() >= 3 && keys[0] == "parameters" && keys[1] == "overrides" && job.is_object()) {
        nlohmann::json& params = job["parameters"];
        if (params.is_string()) {
            params =
                nlohmann::json{{"set", params.get<std::string>()}, {"overrides", nlohmann::json::object()}};
        } else if (params.is_object() && params.contains("inline")) {
            keys[1] = "inline";  // inline parameters take the value directly
            params.erase("resolved_from");
        }
    }
    nlohmann::json* node = &job;
    for (std::size_t i = 0; i < keys.size(); ++i) {
        if (node->is_null()) *node = nlohmann::json::object();
        if (!node->is_object())
            throw std::invalid_argument("path '" + path + "': " +
                                        (i == 0 ? std::string("the job is not an object")
                                                : "'" + keys[i - 1] + "' is not an object"));
        node = &(*node)[keys[i]];
    }
    *node = value;
}

}  // namespace gmdem::analysis
