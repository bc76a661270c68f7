// engine/io/revisioned_documents.hpp for any kind: DIR/NAME.json files as revision 1 (checked, named
// after their file, the kind's content member), and the one error a reference that finds nothing gives.
#include "engine/io/revisioned_documents.hpp"

#include <gtest/gtest.h>

#include <unistd.h>

#include <fstream>
#include <stdexcept>

namespace {

using namespace gmdem::io;
using nlohmann::json;

// A made-up kind: {name, body: {...}}; a job reads "body", which must hold "x".
const DocumentKind& widget_documents() {
    static const DocumentKind kind{"widget", "",
                                   [](const json& doc, const SchemaRegistry&) {
                                       std::vector<ValidationError> errors;
                                       if (!doc.contains("body") || !doc["body"].contains("x"))
                                           errors.push_back({"/body/x", "required key is missing"});
                                       return errors;
                                   },
                                   "body"};
    return kind;
}

const SchemaRegistry& registry() {
    static const SchemaRegistry r = SchemaRegistry::load(std::filesystem::path(GMDEM_SOURCE_DIR) / "schemas");
    return r;
}

struct WidgetFolder : ::testing::Test {
    std::filesystem::path dir =
        std::filesystem::temp_directory_path() / ("gmdem-widgets-" + std::to_string(::getpid()));
    void SetUp() override {
        std::filesystem::create_directories(dir);
        std::ofstream(dir / "good.json") << R"({"name": "good", "body": {"x": 1}})";
        std::ofstream(dir / "lacking.json") << R"({"name": "lacking", "body": {}})";
        std::ofstream(dir / "misnamed.json") << R"({"name": "other", "body": {"x": 1}})";
    }
    void TearDown() override { std::filesystem::remove_all(dir); }
    RevisionLookup lookup() const { return directory_documents(dir, widget_documents(), &registry()); }
};

}  // namespace

TEST_F(WidgetFolder, AFileIsRevisionOneOfItsContent) {
    const auto found = lookup()("good", std::nullopt);
    ASSERT_TRUE(found);
    EXPECT_EQ(found->revision, 1);
    EXPECT_EQ(found->document, json({{"x", 1}}));
    EXPECT_TRUE(lookup()("good", 1));
    EXPECT_FALSE(lookup()("good", 2));
    EXPECT_FALSE(lookup()("absent", std::nullopt));
    EXPECT_FALSE(lookup()("../good", std::nullopt));  // no path is built from a bad name
}

TEST_F(WidgetFolder, ABadFileNamesItselfAndItsFirstError) {
    try {
        (void)lookup()("lacking", std::nullopt);
        FAIL() << "no exception";
    } catch (const std::runtime_error& e) {
        EXPECT_NE(std::string(e.what()).find("widget file"), std::string::npos) << e.what();
        EXPECT_NE(std::string(e.what()).find("/body/x"), std::string::npos) << e.what();
    }
    EXPECT_THROW((void)lookup()("misnamed", std::nullopt), std::runtime_error);
}

TEST_F(WidgetFolder, AReferenceThatFindsNothingGivesOneErrorAtTheFieldAtFault) {
    const auto find = [&](const std::string& name, std::optional<int> revision) {
        std::vector<ValidationError> errors;
        const auto found =
            find_revision(widget_documents(), lookup(), {name, revision, "/w", "/w/revision"}, errors);
        EXPECT_FALSE(found);
        EXPECT_EQ(errors.size(), 1u);
        return errors.empty() ? std::string() : format_error(errors[0]);
    };
    EXPECT_EQ(find("good", 2), "/w/revision: widget 'good' has no revision 2 (latest: 1)");
    EXPECT_EQ(find("absent", std::nullopt), "/w: unknown widget 'absent'");
    EXPECT_EQ(find("Bad Name", std::nullopt),
              std::string("/w: must match the pattern ") + kDocumentNamePattern);
    EXPECT_EQ(find("lacking", std::nullopt).rfind("/w: widget 'lacking' cannot be read: widget file", 0), 0u);
}
