#include "engine/cli/staging_dir.hpp"

#include <cerrno>
#include <cstdlib>
#include <cstring>
#include <stdexcept>
#include <string>
#include <vector>

namespace gmdem::cli {

namespace {

std::filesystem::path make_unique_dir(const std::filesystem::path& prefix) {
    std::string templ = prefix.string() + "XXXXXX";
    std::vector<char> buf(templ.begin(), templ.end());
    buf.push_back('\0');
    if (::mkdtemp(buf.data()) == nullptr)
        throw std::runtime_error("cannot create " + templ + ": " + std::strerror(errno));
    return std::filesystem::path(buf.data());
}

}  // namespace

StagingDir::StagingDir(std::filesystem::path final_dir) : final_(std::move(final_dir)) {
    // Normalise "out/" to "out" so the staging folder is a sibling, not a child.
    if (!final_.has_filename()) final_ = final_.parent_path();
    std::filesystem::path parent = final_.parent_path();
    if (parent.empty()) parent = ".";
    std::error_code ec;
    std::filesystem::create_directories(parent, ec);
    if (ec) throw std::runtime_error("cannot create " + parent.string() + ": " + ec.message());
    staging_ = make_unique_dir(final_.string() + ".tmp-");
    // mkdtemp makes it 0700; a result folder is as readable as any other folder.
    using std::filesystem::perms;
    std::filesystem::permissions(
        staging_,
        perms::owner_all | perms::group_read | perms::group_exec | perms::others_read | perms::others_exec,
        ec);
}

StagingDir::~StagingDir() {
    if (committed_) return;
    std::error_code ec;
    std::filesystem::remove_all(staging_, ec);  // best effort; nothing half-written is left as DIR
}

void StagingDir::commit(bool replace_existing) {
    std::error_code ec;
    std::filesystem::path aside;
    if (std::filesystem::exists(final_, ec)) {
        if (!replace_existing)
            throw std::runtime_error(final_.string() + " already exists (use --force to replace it)");
        aside = make_unique_dir(final_.string() + ".old-");
        // POSIX rename() replaces an empty directory.
        std::filesystem::rename(final_, aside, ec);
        if (ec) throw std::runtime_error("cannot move " + final_.string() + " aside: " + ec.message());
    }
    std::filesystem::rename(staging_, final_, ec);
    if (ec) {
        if (!aside.empty()) {
            std::error_code ignore;
            std::filesystem::rename(aside, final_, ignore);
        }
        throw std::runtime_error("cannot rename " + staging_.string() + " to " + final_.string() + ": " +
                                 ec.message());
    }
    committed_ = true;
    if (!aside.empty()) std::filesystem::remove_all(aside, ec);
}

}  // namespace gmdem::cli
