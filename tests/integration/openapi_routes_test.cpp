// schemas/openapi.json and server/api/routes.cpp describe the same API: every route registered in
// routes.cpp is a path + method of the OpenAPI document, and every OpenAPI operation reaches a handler
// (the router answers neither 405 nor its "no route" 404).
#include <fstream>
#include <regex>
#include <set>
#include <sstream>

#include <gtest/gtest.h>

#include "test_app.hpp"

using namespace gmdem::test;
using nlohmann::json;

namespace {
std::string slurp(const std::filesystem::path& p) {
    std::ifstream in(p);
    std::ostringstream os;
    os << in.rdbuf();
    return os.str();
}
// "/v1/jobs/{id}:cancel" -> "/v1/jobs/00000000-0000-4000-8000-000000000000:cancel" (any {x} gets a sample).
std::string sample_path(std::string pattern) {
    static const std::regex param(R"(\{[a-z_]+\})");
    std::string out;
    std::sregex_iterator it(pattern.begin(), pattern.end(), param), end;
    std::size_t last = 0;
    for (; it != end; ++it) {
        out += pattern.substr(last, static_cast<std::size_t>(it->position()) - last);
        const std::string name = it->str();
        out += name == "{id}"       ? "00000000-0000-4000-8000-000000000000"
               : name == "{schema}" ? "job"
                                    : "sample";
        last = static_cast<std::size_t>(it->position() + it->length());
    }
    return out + pattern.substr(last);
}
std::set<std::pair<std::string, std::string>> registered_routes() {
    const std::string src = slurp(std::filesystem::path(GMDEM_SOURCE_DIR) / "server" / "api" / "routes.cpp");
    static const std::regex add(R"re(router\.add\("([A-Z]+)",\s*"([^"]+)")re");
    std::set<std::pair<std::string, std::string>> out;
    for (std::sregex_iterator it(src.begin(), src.end(), add), end; it != end; ++it)
        out.insert({(*it)[1], (*it)[2]});
    return out;
}
std::string lower(std::string s) {
    for (auto& ch : s) ch = static_cast<char>(std::tolower(static_cast<unsigned char>(ch)));
    return s;
}
}  // namespace

TEST(OpenApiRoutes, EveryRouteIsDocumented) {
    const json doc = read_json(schema_dir() / "openapi.json");
    const auto routes = registered_routes();
    ASSERT_GT(routes.size(), 10u);  // the regex found the routes
    for (const auto& [method, pattern] : routes) {
        ASSERT_TRUE(doc["paths"].contains(pattern)) << pattern << " is routed but not in openapi.json";
        EXPECT_TRUE(doc["paths"][pattern].contains(lower(method)))
            << method << " " << pattern << " is not in openapi.json";
    }
}

TEST(OpenApiRoutes, EveryDocumentedOperationIsRouted) {
    const json doc = read_json(schema_dir() / "openapi.json");
    const auto routes = registered_routes();
    TestApp app;
    int operations = 0;
    for (const auto& [pattern, item] : doc["paths"].items()) {
        for (const auto& [method, op] : item.items()) {
            if (method == "parameters") continue;
            ++operations;
            std::string upper = method;
            for (auto& ch : upper) ch = static_cast<char>(std::toupper(static_cast<unsigned char>(ch)));
            EXPECT_TRUE(routes.count({upper, pattern}))
                << upper << " " << pattern << " is documented but not routed";
            auto r = app.call(upper, sample_path(pattern), upper == "POST" ? "{}" : "");
            EXPECT_NE(r.status, 405) << upper << " " << pattern;
            EXPECT_EQ(r.body.find("no route for"), std::string::npos)
                << upper << " " << pattern << ": " << r.body;
        }
    }
    EXPECT_EQ(static_cast<std::size_t>(operations), routes.size());
}
