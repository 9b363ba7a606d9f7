#pragma once
// A description file (robot, scene, scenario) before JsonReader walks it: its text from
// disk and its JSON, with the errors every reader gives the same way.

#include <filesystem>
#include <nlohmann/json.hpp>
#include <string>
#include <string_view>

#include <wheg/core/expected.hpp>

namespace wheg {

// The document's JSON; an Error at "(document)" with the parser's message when it is not
// JSON.
Expected<nlohmann::json> parse_json_document(std::string_view json_text);

// The whole file; an Error "cannot open <what>" naming the file when it cannot be read.
Expected<std::string> read_text_file(const std::filesystem::path& file, std::string_view what);

}  // namespace wheg
