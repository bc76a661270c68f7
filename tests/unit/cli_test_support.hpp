#pragma once
// Runs the gmdem binary for the CLI tests and captures its exit code, stdout and stderr.
#include <sys/wait.h>
#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

namespace gmdem_test {

inline const std::string kGmdem = GMDEM_BINARY_DIR "/engine/gmdem";
inline const std::filesystem::path kSourceDir = GMDEM_SOURCE_DIR;
inline const std::filesystem::path kExamples = kSourceDir / "schemas" / "examples";

struct CliResult {
    int exit_code = -1;
    std::string out, err;
};

inline std::string slurp(const std::filesystem::path& p) {
    std::ifstream in(p, std::ios::binary);
    std::ostringstream s;
    s << in.rdbuf();
    return s.str();
}

inline std::vector<std::string> lines(const std::string& text) {
    std::vector<std::string> out;
    std::istringstream in(text);
    for (std::string l; std::getline(in, l);)
        if (!l.empty()) out.push_back(l);
    return out;
}

inline std::string quote(const std::string& s) {
    std::string q = "'";
    for (char c : s) q += (c == '\'') ? std::string("'\\''") : std::string(1, c);
    return q + "'";
}

// A fresh scratch folder per test, removed at destruction.
struct ScratchDir {
    std::filesystem::path path;
    explicit ScratchDir(const std::string& name) {
        path = std::filesystem::temp_directory_path() / ("gmdem-" + name + "-" + std::to_string(::getpid()));
        std::filesystem::remove_all(path);
        std::filesystem::create_directories(path);
    }
    ~ScratchDir() {
        std::error_code ec;
        std::filesystem::remove_all(path, ec);
    }
    std::filesystem::path write(const std::string& name, const std::string& text) const {
        std::ofstream(path / name, std::ios::binary) << text;
        return path / name;
    }
    std::filesystem::path write_json(const std::string& name, const nlohmann::json& j) const {
        return write(name, j.dump(2));
    }
};

// args are passed through the shell, each quoted. GMDEM_SCHEMA_DIR points at the source tree's schemas.
inline CliResult run_cli(const std::vector<std::string>& args, const std::filesystem::path& scratch) {
    const auto out = scratch / "stdout.txt", err = scratch / "stderr.txt";
    std::string cmd = "GMDEM_SCHEMA_DIR=" + quote((kSourceDir / "schemas").string()) + " " + quote(kGmdem);
    for (const auto& a : args) cmd += " " + quote(a);
    cmd += " >" + quote(out.string()) + " 2>" + quote(err.string());
    const int status = std::system(cmd.c_str());
    CliResult r;
    r.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
    r.out = slurp(out);
    r.err = slurp(err);
    return r;
}

inline nlohmann::json read_json(const std::filesystem::path& p) {
    return nlohmann::json::parse(slurp(p));
}

}  // namespace gmdem_test
