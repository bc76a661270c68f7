#pragma once
// One in-memory server for the fuzzers: SQLite ":memory:", the real schemas, job kinds that never run.
#include <memory>

#include "server/api/request_handler.hpp"
#include "server/jobs/seed_documents.hpp"

namespace gmdem::fuzz {

struct FuzzApp {
    server::Store store{":memory:"};
    server::JobValidator validator{std::filesystem::path(GMDEM_SOURCE_DIR) / "schemas", 2'000'000};
    server::KindRegistry kinds;
    server::Metrics metrics;
    server::ApiContext context{store, kinds, validator, metrics};
    std::unique_ptr<server::api::RequestHandler> handler;
    FuzzApp() {
        for (const char* k : {"tensile", "puncture"})
            kinds.add({k, std::string("job-") + k, "never runs", nullptr});
        server::seed_parameter_sets(store, validator,
                                    std::filesystem::path(GMDEM_SOURCE_DIR) / "schemas" / "parameter-sets");
        context.artifacts_root = "/nonexistent-gmdem-fuzz";
        handler = std::make_unique<server::api::RequestHandler>(context);
    }
    // A fresh store every 5000 inputs, so the in-memory database (every accepted job) stays small.
    static FuzzApp& get() {
        static std::unique_ptr<FuzzApp> app;
        static unsigned runs = 0;
        if (!app || ++runs % 5000 == 0) {
            app.reset();
            app = std::make_unique<FuzzApp>();
        }
        return *app;
    }
};

}  // namespace gmdem::fuzz
