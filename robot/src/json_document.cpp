#include <fstream>
#include <sstream>

#include <wheg/robot/json_document.hpp>

namespace wheg {

Expected<nlohmann::json> parse_json_document(std::string_view json_text) {
  try {
    return nlohmann::json::parse(json_text);
  } catch (const nlohmann::json::parse_error& e) {
    return Error{std::string("not valid JSON: ") + e.what(), "(document)"};
  }
}

Expected<std::string> read_text_file(const std::filesystem::path& file, std::string_view what) {
  std::ifstream in(file, std::ios::binary);
  if (!in) return Error{"cannot open " + std::string(what), file.string()};
  std::ostringstream text;
  text << in.rdbuf();
  return text.str();
}

}  // namespace wheg
