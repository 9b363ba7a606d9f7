#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

#include <wheg/robot/json_document.hpp>

namespace wheg {
namespace {

TEST(JsonDocument, ParsesJsonAndNamesTheDocumentWhenItIsNot) {
  auto doc = parse_json_document(R"({"a": [1, 2]})");
  ASSERT_TRUE(doc.ok());
  EXPECT_EQ((*doc)["a"][1], 2);
  auto bad = parse_json_document("{\"a\": ");
  ASSERT_FALSE(bad.ok());
  EXPECT_EQ(bad.error().field, "(document)");
  EXPECT_EQ(bad.error().message.rfind("not valid JSON: ", 0), 0U) << bad.error().message;
}

TEST(JsonDocument, ReadsAWholeFileOrNamesTheOneItCannotOpen) {
  const auto file = std::filesystem::temp_directory_path() / "wheg_json_document_test.json";
  {
    std::ofstream out(file, std::ios::binary);
    out << "{\"x\": 1}\n";
  }
  auto text = read_text_file(file, "test file");
  ASSERT_TRUE(text.ok());
  EXPECT_EQ(*text, "{\"x\": 1}\n");
  std::filesystem::remove(file);
  auto missing = read_text_file(file, "test file");
  ASSERT_FALSE(missing.ok());
  EXPECT_EQ(missing.error().message, "cannot open test file");
  EXPECT_EQ(missing.error().field, file.string());
}

}  // namespace
}  // namespace wheg
