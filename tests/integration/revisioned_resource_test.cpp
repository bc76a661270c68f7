// A made-up third revisioned resource ("notes", its own table) through the code parameter sets and
// datasets share: the routes (server/api/revisioned_documents.cpp), the store (documents_store.cpp), the
// seeding (server/jobs/seed_documents.cpp) and the lookup a job's reference resolves against
// (server/jobs/revision_lookup.cpp, engine/io/revisioned_documents.hpp). Nothing in it is notes-specific.
#include <gtest/gtest.h>

#include <fstream>

#include "server/api/handlers.hpp"
#include "server/jobs/revision_lookup.hpp"
#include "server/jobs/seed_documents.hpp"
#include "server/store/sqlite.hpp"
#include "test_app.hpp"

using namespace gmdem;
using nlohmann::json;

namespace {

// A note is {name, text}; the table keeps the text, the list leaves it out and shows its length.
const io::DocumentKind& note_documents() {
    static const io::DocumentKind kind{
        "note", "",
        [](const json& doc, const io::SchemaRegistry&) {
            std::vector<io::ValidationError> errors;
            if (!doc.is_object() || !doc.contains("text") || !doc["text"].is_string())
                errors.push_back({"/text", "must be a string"});
            return errors;
        },
        ""};
    return kind;
}

const server::RevisionedResource& notes() {
    using Type = server::StoredColumn::Type;
    static const server::RevisionedResource resource{
        note_documents(),
        "notes",
        "notes",
        "notes",
        {{"document_json", Type::kJson, false}, {"length", Type::kInteger}},
        [](const json& body) {
            return json{{"document_json", body}, {"length", body["text"].get<std::string>().size()}};
        },
        "document_json",
        true,
        [](const server::DocumentRecord& r, bool full) {
            json v = {{"name", r.name}, {"revision", r.revision}, {"length", r.columns.at("length")}};
            if (full) v["note"] = r.columns.at("document_json");
            return v;
        },
    };
    return resource;
}

struct NotesThroughTheSharedCode : ::testing::Test {
    test::TestApp app;
    void SetUp() override {
        // A real resource gets its table from a migration (server/store/migrations.cpp).
        server::sql::Connection db(app.dir / "gmdem.sqlite");
        db.exec(
            "CREATE TABLE notes (name TEXT NOT NULL, revision INTEGER NOT NULL, document_json TEXT NOT NULL, "
            "length INTEGER NOT NULL, created_at TEXT NOT NULL, PRIMARY KEY (name, revision))");
    }
    server::http::Response post(const json& body) {
        server::http::Request r;
        r.method = "POST";
        r.target = "/v1/notes";
        r.headers["content-type"] = "application/json";
        r.body = body.dump();
        return server::api::documents_create(notes(), app.context, r, {});
    }
    server::http::Response get(const std::string& name, const std::string& query = "") {
        server::http::Request r;
        r.method = "GET";
        r.target = "/v1/notes/" + name + query;
        return server::api::documents_get(notes(), app.context, r, {{"name", name}});
    }
};

std::string header(const server::http::Response& r, const std::string& name) {
    for (const auto& [k, v] : r.headers)
        if (k == name) return v;
    return "";
}

}  // namespace

TEST_F(NotesThroughTheSharedCode, PostingAddsARevisionUnlessTheBodyEqualsTheLatest) {
    auto r = post({{"name", "hello"}, {"text", "first"}});
    EXPECT_EQ(r.status, 201);
    EXPECT_EQ(header(r, "Location"), "/v1/notes/hello?revision=1");
    EXPECT_EQ(post({{"text", "first"}, {"name", "hello"}}).status, 200);
    r = post({{"name", "hello"}, {"text", "second!"}});
    EXPECT_EQ(r.status, 201);
    EXPECT_EQ(json::parse(r.body)["revision"], 2);

    EXPECT_EQ(json::parse(get("hello").body)["note"]["text"], "second!");
    EXPECT_EQ(json::parse(get("hello", "?revision=1").body)["note"]["text"], "first");
    server::http::Request list;
    list.method = "GET";
    list.target = "/v1/notes";
    EXPECT_EQ(json::parse(server::api::documents_list(notes(), app.context, list, {}).body),
              json({{"notes", {{{"name", "hello"}, {"revision", 2}, {"length", 7}}}}}));
}

TEST_F(NotesThroughTheSharedCode, BadBodiesAndMissingRevisionsNameWhatIsWrong) {
    auto r = post({{"name", "hello"}, {"text", 3}});
    EXPECT_EQ(r.status, 422);
    const json problem = json::parse(r.body);
    ASSERT_EQ(problem["errors"].size(), 1u);
    EXPECT_EQ(problem["errors"][0]["pointer"], "/text");
    EXPECT_EQ(problem["detail"], "the note is not valid; see errors");
    // The name every resource is stored under is checked whatever the kind's own checks say.
    EXPECT_EQ(json::parse(post({{"name", "Not A Name"}, {"text", ""}}).body)["errors"][0]["pointer"],
              "/name");

    ASSERT_EQ(post({{"name", "hello"}, {"text", "first"}}).status, 201);
    EXPECT_EQ(json::parse(get("hello", "?revision=4").body)["detail"], "note 'hello' has no revision 4");
    EXPECT_EQ(json::parse(get("nobody").body)["detail"], "no note named 'nobody'");
    EXPECT_EQ(get("hello", "?revision=0").status, 400);
}

TEST_F(NotesThroughTheSharedCode, SeedingWritesRevisionOneOfEachValidFileOnce) {
    const auto dir = app.dir / "seed";
    std::filesystem::create_directories(dir);
    std::ofstream(dir / "good.json") << R"({"name": "good", "text": "seeded"})";
    std::ofstream(dir / "misnamed.json") << R"({"name": "other", "text": "x"})";
    std::ofstream(dir / "bad.json") << R"({"name": "bad"})";
    std::ofstream(dir / "broken.json") << "{";
    EXPECT_EQ(server::seed_documents(app.store, app.validator, notes(), dir), 1);
    EXPECT_EQ(server::seed_documents(app.store, app.validator, notes(), dir), 0);
    EXPECT_EQ(app.store.get_document(notes(), "good")->columns["length"], 6);
    EXPECT_FALSE(app.store.get_document(notes(), "other"));
}

TEST_F(NotesThroughTheSharedCode, AJobsReferenceResolvesAgainstTheStore) {
    ASSERT_EQ(post({{"name", "hello"}, {"text", "first"}}).status, 201);
    ASSERT_EQ(post({{"name", "hello"}, {"text", "second"}}).status, 201);
    const auto lookup = server::store_revision_lookup(app.store, notes());
    std::vector<io::ValidationError> errors;
    auto found = io::find_revision(note_documents(), lookup,
                                   {"hello", std::nullopt, "/note", "/note/revision"}, errors);
    ASSERT_TRUE(found);
    EXPECT_EQ(found->revision, 2);
    EXPECT_EQ(found->document["text"], "second");
    found = io::find_revision(note_documents(), lookup, {"hello", 1, "/note", "/note/revision"}, errors);
    ASSERT_TRUE(found);
    EXPECT_EQ(found->document["text"], "first");
    EXPECT_TRUE(errors.empty());

    EXPECT_FALSE(
        io::find_revision(note_documents(), lookup, {"hello", 3, "/note", "/note/revision"}, errors));
    EXPECT_FALSE(
        io::find_revision(note_documents(), lookup, {"nobody", 1, "/note", "/note/revision"}, errors));
    ASSERT_EQ(errors.size(), 2u);
    EXPECT_EQ(io::format_error(errors[0]), "/note/revision: note 'hello' has no revision 3 (latest: 2)");
    EXPECT_EQ(io::format_error(errors[1]), "/note: unknown note 'nobody'");
}
