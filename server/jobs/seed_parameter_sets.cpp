#include "server/jobs/seed_parameter_sets.hpp"

#include <fstream>
#include <iostream>

namespace gmdem::server {

int seed_parameter_sets(Store& store, const JobValidator& validator, const std::filesystem::path& dir) {
    std::error_code ec;
    int written = 0;
    std::vector<std::filesystem::path> files;
    for (const auto& entry : std::filesystem::directory_iterator(dir, ec))
        if (entry.path().extension() == ".json") files.push_back(entry.path());
    std::sort(files.begin(), files.end());
    for (const auto& file : files) {
        std::ifstream in(file);
        auto doc = nlohmann::json::parse(in, nullptr, false);
        if (doc.is_discarded()) {
            std::cerr << "gmdemd: " << file << " is not JSON; not seeded\n";
            continue;
        }
        const auto errors = validator.validate("parameter-set", doc);
        if (!errors.empty()) {
            std::cerr << "gmdemd: " << file << ": " << gmdem::io::format_error(errors.front())
                      << "; not seeded\n";
            continue;
        }
        if (store.seed_parameter_set(doc["name"].get<std::string>(), doc.value("description", ""),
                                     doc["parameters"]))
            ++written;
    }
    return written;
}

}  // namespace gmdem::server
