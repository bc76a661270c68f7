#include "server/jobs/seed_datasets.hpp"

#include <algorithm>
#include <fstream>
#include <iostream>

#include "engine/io/dataset_checks.hpp"

namespace gmdem::server {

int seed_datasets(Store& store, const JobValidator& validator, const std::filesystem::path& dir) {
    if (!validator.registry().has("dataset")) return 0;  // a schema folder from before datasets existed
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
        const auto errors = gmdem::io::check_dataset(doc, validator.registry());
        if (!errors.empty()) {
            std::cerr << "gmdemd: " << file << ": " << gmdem::io::format_error(errors.front())
                      << "; not seeded\n";
            continue;
        }
        const std::string name = doc["name"].get<std::string>();
        if (name != file.stem().string()) {
            std::cerr << "gmdemd: " << file << ": \"name\" is '" << name
                      << "', not the file's name; not seeded\n";
            continue;
        }
        if (store.seed_dataset(name, doc)) ++written;
    }
    return written;
}

}  // namespace gmdem::server
