#pragma once
// A result folder written all-or-nothing: files go into DIR.tmp-XXXXXX (same parent, so the final
// rename is atomic) and the folder becomes DIR only on commit(); destroyed uncommitted, it is removed.
#include <filesystem>

namespace gmdem::cli {

class StagingDir {
  public:
    // Throws std::runtime_error when the parent folder cannot be created or the staging folder made.
    explicit StagingDir(std::filesystem::path final_dir);
    ~StagingDir();
    StagingDir(const StagingDir&) = delete;
    StagingDir& operator=(const StagingDir&) = delete;

    const std::filesystem::path& path() const { return staging_; }  // write here
    const std::filesystem::path& final_path() const { return final_; }

    // Renames the staging folder to the final one. replace_existing: an existing final folder is moved
    // aside first and removed after the rename; otherwise an existing one is an error. Throws on failure.
    void commit(bool replace_existing);

  private:
    std::filesystem::path final_;
    std::filesystem::path staging_;
    bool committed_ = false;
};

}  // namespace gmdem::cli
