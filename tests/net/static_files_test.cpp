// Request targets mapped to files under the web root, and everything that tries to leave it.

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <random>
#include <string>

#include <wheg/core/session_recording.hpp>
#include <wheg/net/static_files.hpp>

namespace wheg::net {
namespace {

namespace fs = std::filesystem;
using Result = StaticLookup::Result;

class StaticFiles : public ::testing::Test {
 protected:
  void SetUp() override {
    std::mt19937_64 rng(std::random_device{}());
    base_ = fs::temp_directory_path() / ("wheg-static-" + std::to_string(rng()));
    root_ = base_ / "web";
    fs::create_directories(root_ / "js");
    fs::create_directories(root_ / "docs");
    fs::create_directories(root_ / ".git");
    write(root_ / "index.html", "<html>home</html>");
    write(root_ / "js" / "app.js", "console.log(1)");
    write(root_ / "docs" / "index.html", "docs");
    write(root_ / "a b.txt", "space");
    write(root_ / ".git" / "config", "secret");
    write(base_ / "secret.txt", "outside");
    fs::create_symlink(base_ / "secret.txt", root_ / "link.txt");
  }
  void TearDown() override { fs::remove_all(base_); }

  static void write(const fs::path& path, const std::string& text) { std::ofstream(path) << text; }

  StaticLookup get(const std::string& target) const { return resolve_static_path(root_, target); }

  fs::path base_;
  fs::path root_;
};

TEST_F(StaticFiles, FindsFilesAndIndexes) {
  EXPECT_EQ(get("/").file.filename(), "index.html");
  EXPECT_EQ(get("/").result, Result::found);
  EXPECT_EQ(get("/js/app.js").file, fs::canonical(root_ / "js" / "app.js"));
  EXPECT_EQ(get("/js/app.js?v=3#top").result, Result::found);
  EXPECT_EQ(get("/docs").file, fs::canonical(root_ / "docs" / "index.html"));
  EXPECT_EQ(get("/docs/").file, fs::canonical(root_ / "docs" / "index.html"));
  EXPECT_EQ(get("/a%20b.txt").result, Result::found);
  EXPECT_EQ(get("//js//app.js").result, Result::found);
  EXPECT_EQ(get("/./js/./app.js").result, Result::found);
}

TEST_F(StaticFiles, MissingFilesAreNotFound) {
  EXPECT_EQ(get("/nope.html").result, Result::not_found);
  EXPECT_EQ(get("/js/").result, Result::not_found);  // a folder without index.html
  EXPECT_EQ(resolve_static_path(base_ / "missing-root", "/").result, Result::not_found);
}

TEST_F(StaticFiles, TraversalIsRefused) {
  for (const auto* target : {"/../secret.txt", "/js/../../secret.txt", "/%2e%2e/secret.txt",
                             "/%2E%2E/secret.txt", "/js/%2e%2e/%2e%2e/secret.txt",
                             "/..%2fsecret.txt", "/js/..%2F..%2Fsecret.txt", "/..", "/js/.."}) {
    EXPECT_EQ(get(target).result, Result::forbidden) << target;
  }
  EXPECT_EQ(get("/..\\secret.txt").result, Result::forbidden);
  EXPECT_EQ(get("/js%5c..%5c..%5csecret.txt").result, Result::forbidden);
  EXPECT_EQ(get("/index.html%00.js").result, Result::forbidden);
  EXPECT_EQ(get("/.git/config").result, Result::forbidden);
  EXPECT_EQ(get("/link.txt").result, Result::forbidden);  // a symlink out of the root
}

// docs/api.md: symlinks out of the root are 403, whether or not anything is behind them;
// symlinks within the root are served.
TEST_F(StaticFiles, SymlinksOutOfTheRootAreForbiddenWhateverIsBehindThem) {
  fs::create_directories(base_ / "outside" / "sub");
  write(base_ / "outside" / "page.html", "outside");
  fs::create_directory_symlink(base_ / "outside", root_ / "out");
  fs::create_directory_symlink("../outside", root_ / "relative-out");
  fs::create_symlink(base_ / "nowhere.txt", root_ / "dangling.txt");
  fs::create_directory_symlink(root_ / "js", root_ / "scripts");
  fs::create_symlink("app.js", root_ / "js" / "alias.js");
  for (const auto* target :
       {"/out", "/out/", "/out/page.html", "/out/missing.html", "/out/sub/", "/out/sub/x",
        "/relative-out/page.html", "/relative-out/nothing", "/dangling.txt"}) {
    EXPECT_EQ(get(target).result, Result::forbidden) << target;
  }
  EXPECT_EQ(get("/scripts/app.js").result, Result::found);
  EXPECT_EQ(get("/js/alias.js").file, fs::canonical(root_ / "js" / "app.js"));
  EXPECT_EQ(get("/scripts/missing.js").result, Result::not_found);
}

TEST_F(StaticFiles, MalformedTargetsAreBadRequests) {
  EXPECT_EQ(get("").result, Result::bad_request);
  EXPECT_EQ(get("index.html").result, Result::bad_request);
  EXPECT_EQ(get("http://example.com/").result, Result::bad_request);
  EXPECT_EQ(get("/%zz").result, Result::bad_request);
  EXPECT_EQ(get("/%2").result, Result::bad_request);
  EXPECT_EQ(get("/abc%").result, Result::bad_request);
}

class DataFiles : public StaticFiles {
 protected:
  void SetUp() override {
    StaticFiles::SetUp();
    data_ = base_ / "data";
    fs::create_directories(data_ / "sub");
    write(data_ / "run-1.csv", "t,x\n0,1\n");
    write(data_ / "b_2.csv", "t\n");
    write(data_ / "notes.txt", "not a recording");
    write(data_ / ".hidden.csv", "hidden");
    write(data_ / "sub" / "deep.csv", "deep");
    write(base_ / "outside.csv", "outside");
    fs::create_symlink(base_ / "outside.csv", data_ / "escape.csv");
  }

  StaticLookup data(const std::string& target) const { return resolve_data_path(data_, target); }

  fs::path data_;
};

TEST_F(DataFiles, TheDataRouteIsRecognised) {
  EXPECT_TRUE(is_data_target("/data"));
  EXPECT_TRUE(is_data_target("/data/"));
  EXPECT_TRUE(is_data_target("/data/a.csv?x=1"));
  EXPECT_TRUE(is_data_target("/data?x"));
  EXPECT_FALSE(is_data_target("/database.html"));
  EXPECT_FALSE(is_data_target("/js/data/a.csv"));
  EXPECT_FALSE(is_data_target("/"));
}

TEST_F(DataFiles, ServesPlainCsvNamesOnly) {
  EXPECT_EQ(data("/data/run-1.csv").result, Result::found);
  EXPECT_EQ(data("/data/run-1.csv").file, fs::canonical(data_ / "run-1.csv"));
  EXPECT_FALSE(data("/data/run-1.csv").listing);
  EXPECT_EQ(data("/data/run%2D1.csv?download=1").result, Result::found);
  EXPECT_EQ(data("/data/missing.csv").result, Result::not_found);
  EXPECT_NE(data("/data/missing.csv").reason.find("missing.csv"), std::string::npos);
  EXPECT_EQ(data("/data/notes.txt").result, Result::not_found);
  EXPECT_EQ(data("/data/.hidden.csv").result, Result::not_found);
  EXPECT_EQ(data("/data/a%20b.csv").result, Result::not_found);
  EXPECT_EQ(data("/data/%zz.csv").result, Result::bad_request);
  EXPECT_EQ(resolve_data_path(base_ / "no-data-yet", "/data/run-1.csv").result, Result::not_found);
}

TEST_F(DataFiles, NothingOutsideTheDataFolder) {
  for (const auto* target :
       {"/data/../secret.txt", "/data/..", "/data/%2e%2e/outside.csv", "/data/..%2foutside.csv",
        "/data/sub/deep.csv", "/data/sub%2fdeep.csv", "/data/..%5coutside.csv",
        "/data/run-1.csv%00.txt", "/data//run-1.csv", "/data/escape.csv"}) {
    const auto lookup = data(target);
    EXPECT_EQ(lookup.result, Result::forbidden) << target << ": " << lookup.reason;
  }
}

TEST_F(DataFiles, ListsTheRecordings) {
  EXPECT_TRUE(data("/data/").listing);
  EXPECT_TRUE(data("/data").listing);
  EXPECT_EQ(data_listing_json(data_),
            R"({"files":[{"name":"b_2.csv","bytes":2,"url":"/data/b_2.csv"},)"
            R"({"name":"run-1.csv","bytes":8,"url":"/data/run-1.csv"}]})");
  EXPECT_EQ(data_listing_json(base_ / "no-data-yet"), R"({"files":[]})");
}

TEST(DataNames, LikeTheRecorder) {
  EXPECT_TRUE(is_plain_csv_name("climb-1.csv"));
  EXPECT_TRUE(is_plain_csv_name("a.b_c.csv"));
  EXPECT_FALSE(is_plain_csv_name(".csv"));
  EXPECT_FALSE(is_plain_csv_name("x.CSV"));
  EXPECT_FALSE(is_plain_csv_name("x.csv.txt"));
  EXPECT_FALSE(is_plain_csv_name("a/b.csv"));
  EXPECT_FALSE(is_plain_csv_name(std::string(125, 'a') + ".csv"));
  EXPECT_TRUE(is_plain_csv_name(std::string(124, 'a') + ".csv"));
}

TEST(MimeTypes, ByExtension) {
  EXPECT_EQ(mime_type("index.html"), "text/html; charset=utf-8");
  EXPECT_EQ(mime_type("INDEX.HTML"), "text/html; charset=utf-8");
  EXPECT_EQ(mime_type("app.js"), "text/javascript; charset=utf-8");
  EXPECT_EQ(mime_type("mod.mjs"), "text/javascript; charset=utf-8");
  EXPECT_EQ(mime_type("style.css"), "text/css; charset=utf-8");
  EXPECT_EQ(mime_type("robot.json"), "application/json");
  EXPECT_EQ(mime_type("logo.svg"), "image/svg+xml");
  EXPECT_EQ(mime_type("a.png"), "image/png");
  EXPECT_EQ(mime_type("arc.glb"), "model/gltf-binary");
  EXPECT_EQ(mime_type("run.csv"), "text/csv; charset=utf-8");
  EXPECT_EQ(mime_type("x.wasm"), "application/wasm");
  EXPECT_EQ(mime_type("README"), "application/octet-stream");
  EXPECT_EQ(mime_type("archive.tar.zst"), "application/octet-stream");
}

}  // namespace
}  // namespace wheg::net
