#include "server/api/artifact_paths.hpp"

#include "engine/io/result_file.hpp"
#include "server/util/ids.hpp"

namespace gmdem::server::api {

namespace fs = std::filesystem;

bool valid_artifact_name(const std::string& name) {
    if (name.empty() || name.size() > 255 || name == "." || name == "..") return false;
    for (char ch : name) {
        const bool ok = (ch >= 'A' && ch <= 'Z') || (ch >= 'a' && ch <= 'z') || (ch >= '0' && ch <= '9') ||
                        ch == '.' || ch == '_' || ch == '-';
        if (!ok) return false;
    }
    // A file still being written (kTemporarySuffix) is not an artifact yet: never listed, never served.
    const std::string_view tmp = gmdem::io::kTemporarySuffix;
    if (name.size() >= tmp.size() && name.compare(name.size() - tmp.size(), tmp.size(), tmp) == 0)
        return false;
    return true;
}

fs::path job_artifact_dir(const fs::path& root, const std::string& job_id) {
    return root / job_id;
}

std::optional<fs::path> artifact_file(const fs::path& root, const std::string& job_id,
                                      const std::string& name) {
    if (!looks_like_job_id(job_id) || !valid_artifact_name(name)) return std::nullopt;
    std::error_code ec;
    const fs::path dir = fs::canonical(job_artifact_dir(root, job_id), ec);
    if (ec) return std::nullopt;
    const fs::path file = dir / name;
    const auto st = fs::symlink_status(file, ec);
    if (ec || !fs::is_regular_file(st)) return std::nullopt;
    if (file.parent_path() != dir) return std::nullopt;  // belt and braces: never outside the folder
    return file;
}

std::string artifact_content_type(const std::string& name) {
    auto ends = [&](const std::string& ext) {
        return name.size() >= ext.size() && name.compare(name.size() - ext.size(), ext.size(), ext) == 0;
    };
    if (ends(".h5") || ends(".hdf5")) return "application/x-hdf5";
    if (ends(".xdmf") || ends(".xmf")) return "application/xml";
    if (ends(".json")) return "application/json";
    if (ends(".csv")) return "text/csv";
    if (ends(".txt") || ends(".log")) return "text/plain; charset=utf-8";
    return "application/octet-stream";
}

}  // namespace gmdem::server::api
