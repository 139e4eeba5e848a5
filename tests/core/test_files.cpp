// File confinement and reading (itasc/core/files.hpp): every file a model names resolves inside
// its folder, symlinks included, and is a regular file of bounded size; only files read through
// read_text_file are ever quoted.
#include <gtest/gtest.h>
#include <sys/stat.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "itasc/core/files.hpp"
#include "itasc/core/source.hpp"

namespace itasc {
namespace {

namespace fs = std::filesystem;
using namespace std::string_literals;

void write(const fs::path& p, const std::string& text) {
  std::ofstream out(p, std::ios::binary);
  out << text;
}

// A model folder with a file, a subfolder and hostile entries, and a canary file beside it.
class Files : public ::testing::Test {
 protected:
  void SetUp() override {
    char tmpl[] = "/tmp/itasc_files_XXXXXX";
    ASSERT_NE(mkdtemp(tmpl), nullptr);
    top_ = tmpl;
    model_ = top_ / "model";
    fs::create_directories(model_ / "sub");
    write(model_ / "a.cpf", "<properties/>\n");
    write(model_ / "sub" / "b.urdf", "<robot/>\n");
    write(top_ / "canary.txt", "CANARY-SECRET\n");
    fs::create_symlink(top_ / "canary.txt", model_ / "to_canary.cpf");
    fs::create_symlink("a.cpf", model_ / "alias.cpf");
    fs::create_symlink(top_ / "missing.txt", model_ / "dangling.cpf");
    fs::create_symlink("/dev/zero", model_ / "zero.cpf");
    fs::create_symlink("/proc/self/environ", model_ / "environ.cpf");
    ASSERT_EQ(mkfifo((model_ / "fifo.cpf").c_str(), 0600), 0);
    scope_ = FileScope::for_model(model_.string());
  }
  void TearDown() override { fs::remove_all(top_); }

  FileRef resolve(std::string_view ref) { return resolve_model_file(ref, model_.string(), scope_); }

  fs::path top_, model_;
  FileScope scope_;
};

TEST_F(Files, ReferencesInsideTheModelFolderResolve) {
  const FileRef a = resolve("file://a.cpf");
  ASSERT_TRUE(a.ok()) << a.message;
  EXPECT_EQ(a.path, (model_ / "a.cpf").string());
  const FileRef b = resolve("sub/b.urdf");  // a plain path, as a property gives it
  ASSERT_TRUE(b.ok()) << b.message;
  EXPECT_EQ(b.path, (model_ / "sub" / "b.urdf").string());
  EXPECT_TRUE(resolve("file://sub/../a.cpf").ok());
  EXPECT_TRUE(resolve("file://alias.cpf").ok());  // a symlink that stays inside
  EXPECT_TRUE(resolve("file://" + (model_ / "a.cpf").string()).ok());  // absolute, inside
}

TEST_F(Files, EscapesAreRefusedAsOutside) {
  for (const std::string& ref : std::vector<std::string>{
           "file://../canary.txt", "../canary.txt", "file://" + (top_ / "canary.txt").string(),
           "file:///etc/passwd", "/etc/passwd", "file://to_canary.cpf",
           "file://sub/../../canary.txt", "file://dangling.cpf", "file://../no_such_file",
           "file://zero.cpf", "file://environ.cpf"}) {
    const FileRef r = resolve(ref);
    EXPECT_EQ(r.status, FileStatus::Outside) << ref << ": " << r.message;
    EXPECT_EQ(r.message, "file '" + ref + "' is outside the model's folder");
    EXPECT_EQ(r.message.find("CANARY"), std::string::npos);
  }
}

TEST_F(Files, OnlyRegularFilesAreAccepted) {
  const FileRef fifo = resolve("file://fifo.cpf");
  EXPECT_EQ(fifo.status, FileStatus::NotRegular);
  EXPECT_EQ(fifo.message, "'" + (model_ / "fifo.cpf").string() + "' is a FIFO, not a file");
  const FileRef dir = resolve("file://sub");
  EXPECT_EQ(dir.status, FileStatus::NotRegular);
  EXPECT_EQ(dir.message, "'" + (model_ / "sub").string() + "' is a folder, not a file");
  EXPECT_EQ(resolve("file://.").status, FileStatus::NotRegular);
}

TEST_F(Files, EmptyNulMissingAndTooLarge) {
  EXPECT_EQ(resolve("").status, FileStatus::Empty);
  EXPECT_EQ(resolve("file://").status, FileStatus::Empty);
  const FileRef nul = resolve("file://a.cpf\0../../canary.txt"s);
  EXPECT_EQ(nul.status, FileStatus::ContainsNul);
  const FileRef missing = resolve("file://nope.cpf");
  EXPECT_EQ(missing.status, FileStatus::NotFound);
  EXPECT_EQ(missing.message, "no such file '" + (model_ / "nope.cpf").string() + "'");
  fs::resize_file((write(model_ / "big.urdf", ""), model_ / "big.urdf"), kMaxFileBytes + 1);
  const FileRef big = resolve("file://big.urdf");
  EXPECT_EQ(big.status, FileStatus::TooLarge);
  EXPECT_EQ(big.message, "file '" + (model_ / "big.urdf").string() + "' is larger than 16 MiB");
}

TEST_F(Files, DiagnosticFormAddsOneErrorAtTheReference) {
  Diagnostics diags;
  EXPECT_FALSE(resolve_model_file("file://../canary.txt", model_.string(), scope_,
                                  "app.robots[1].config[1]", {"app.lua", 7, 3}, diags));
  ASSERT_EQ(diags.size(), 1u);
  EXPECT_EQ(format_line(diags.items()[0]),
            "app.lua:7: err@ app.robots[1].config[1]: file 'file://../canary.txt' is outside the "
            "model's folder");
  EXPECT_NE(diags.items()[0].help.find("copy the file next to the model"), std::string::npos);
}

TEST_F(Files, TheShippedDataFoldersAreInScope) {
  const FileRef pr2 = resolve_model_file(data_dir() + "/robots/pr2.urdf", "", scope_);
  EXPECT_TRUE(pr2.ok()) << pr2.message;
  // The rest of the source tree is not.
  EXPECT_EQ(resolve_model_file(data_dir() + "/CMakeLists.txt", "", scope_).status,
            FileStatus::Outside);
}

TEST_F(Files, ReadRefusesWhatWouldBlockOrNeverEnd) {
  // Each would block (FIFO), never end (/dev/zero), or is no file (a folder, /proc).
  const struct {
    std::string path;
    std::string message;
  } cases[] = {
      {(model_ / "fifo.cpf").string(),
       "'" + (model_ / "fifo.cpf").string() + "' is a FIFO, not a file"},
      {"/dev/zero", "'/dev/zero' is a device, not a file"},
      {model_.string(), "'" + model_.string() + "' is a folder, not a file"},
      {"/proc/self/status",
       "'/proc/self/status' is a file of the system (/proc, /sys), not a model's file"},
      {(model_ / "environ.cpf").string(),
       "'" + (model_ / "environ.cpf").string() +
           "' is a file of the system (/proc, /sys), not a model's file"},
  };
  for (const auto& c : cases) {
    const FileText t = read_text_file(c.path);
    EXPECT_EQ(t.status, FileStatus::NotRegular) << c.path;
    EXPECT_EQ(t.message, c.message);
    EXPECT_TRUE(t.text.empty());
  }
  EXPECT_EQ(read_text_file((model_ / "nope").string()).status, FileStatus::NotFound);
  EXPECT_EQ(read_text_file("a\0b"s).status, FileStatus::ContainsNul);
  EXPECT_EQ(read_text_file("").status, FileStatus::Empty);
}

TEST_F(Files, ReadHoldsTheCap) {
  write(model_ / "ten.txt", "0123456789");
  EXPECT_EQ(read_text_file((model_ / "ten.txt").string(), 10).text, "0123456789");
  const FileText t = read_text_file((model_ / "ten.txt").string(), 9);
  EXPECT_EQ(t.status, FileStatus::TooLarge);
  EXPECT_EQ(t.message, "'" + (model_ / "ten.txt").string() + "' is larger than 9 bytes");
}

TEST_F(Files, ReadModelFileReportsAtTheFileWhenNoPlaceIsGiven) {
  Diagnostics diags;
  EXPECT_FALSE(read_model_file("/dev/zero", "app", {}, diags));
  ASSERT_EQ(diags.size(), 1u);
  EXPECT_EQ(format_line(diags.items()[0]),
            "/dev/zero: err@ app: '/dev/zero' is a device, not a file");
}

TEST_F(Files, OnlyFilesTheToolReadAreQuoted) {
  // The canary was never read: naming it in a diagnostic must not print it.
  const std::string canary = (top_ / "canary.txt").string();
  EXPECT_FALSE(source_line(canary, 1));
  Diagnostics ds;
  ds.error("app", "x", {canary, 1, 1});
  std::ostringstream out;
  render_text(out, ds);
  EXPECT_EQ(out.str(), canary + ":1: err@ app: x\n");
  // A file read is quoted as it was read, even if it changes afterwards.
  const std::string a = (model_ / "a.cpf").string();
  ASSERT_TRUE(read_text_file(a).ok());
  write(model_ / "a.cpf", "changed\n");
  EXPECT_EQ(source_line(a, 1), "<properties/>");
  EXPECT_FALSE(source_line(a, 2));
}

}  // namespace
}  // namespace itasc
