#include "server/jobs/seed_documents.hpp"

#include <algorithm>
#include <fstream>
#include <iostream>

namespace gmdem::server {

int seed_documents(Store& store, const JobValidator& validator, const RevisionedResource& resource,
                   const std::filesystem::path& dir) {
    if (!io::registry_knows(resource.document, validator.registry())) return 0;
    std::error_code ec;
    std::vector<std::filesystem::path> files;
    for (const auto& entry : std::filesystem::directory_iterator(dir, ec))
        if (entry.path().extension() == ".json") files.push_back(entry.path());
    // Name order, so the log reads the same on every start.
    std::sort(files.begin(), files.end());
    int written = 0;
    for (const auto& file : files) {
        std::ifstream in(file);
        auto doc = nlohmann::json::parse(in, nullptr, false);
        if (doc.is_discarded()) {
            std::cerr << "gmdemd: " << file << " is not JSON; not seeded\n";
            continue;
        }
        const auto errors = io::check_document(resource.document, doc, validator.registry());
        if (!errors.empty()) {
            std::cerr << "gmdemd: " << file << ": " << io::format_error(errors.front()) << "; not seeded\n";
            continue;
        }
        // The CLI finds the document by its file name (io::directory_documents): both must agree.
        const std::string name = doc["name"].get<std::string>();  // check_document made sure of it
        if (name != file.stem().string()) {
            std::cerr << "gmdemd: " << file << ": \"name\" is '" << name
                      << "', not the file's name; not seeded\n";
            continue;
        }
        if (store.seed_document(resource, name, doc)) ++written;
    }
    return written;
}

}  // namespace gmdem::server
