#include "flyloc/io/atomic_file.hpp"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

#include "flyloc/core/error.hpp"

#include "io_test_util.hpp"

namespace flyloc::io {
namespace {

using flyloc::testing::expect_input_error;
using flyloc::testing::TempDir;
using Names = std::vector<std::string>;

TEST(AtomicFile, WritesAndReplaces) {
  const TempDir dir;
  write_file_atomic(dir.path("out.txt"), "first");
  write_file_atomic(dir.path("out.txt"), std::string("sec\0ond", 7));
  EXPECT_EQ(dir.read("out.txt"), std::string("sec\0ond", 7));
  EXPECT_EQ(dir.entries(), Names{"out.txt"});  // no temporaries left
}

// The target is replaced by a rename, never rewritten in place: a reader that opened (here: a
// hard link to) the old file keeps the complete old content, and the name only ever refers to
// a complete file.
TEST(AtomicFile, ReplacesByRenameNotInPlace) {
  const TempDir dir;
  write_file_atomic(dir.path("out.txt"), "old content");
  std::filesystem::create_hard_link(dir.path("out.txt"), dir.path("reader.txt"));
  write_file_atomic(dir.path("out.txt"), "new");
  EXPECT_EQ(dir.read("reader.txt"), "old content");
  EXPECT_EQ(dir.read("out.txt"), "new");
}

TEST(AtomicFile, FailureLeavesTargetAndNoTemporary) {
  const TempDir dir;
  // Renaming a file over a non-empty directory fails after the temporary was written.
  std::filesystem::create_directories(dir.path("target/inner"));
  const std::string what = expect_input_error([&] { write_file_atomic(dir.path("target"), "x"); },
                                              dir.path("target"), 0, "");
  EXPECT_NE(what.find("cannot write: "), std::string::npos);
  EXPECT_TRUE(std::filesystem::is_directory(dir.path("target/inner")));
  EXPECT_EQ(dir.entries(), Names{"target"});
  // A directory that does not exist: the temporary cannot even be created.
  expect_input_error([&] { write_file_atomic(dir.path("nope/out.txt"), "x"); },
                     dir.path("nope/out.txt"), 0, "");
}

TEST(OutputTransaction, CommitWritesAll) {
  const TempDir dir;
  write_file_atomic(dir.path("a.txt"), "old a");
  OutputTransaction tx;
  tx.add(dir.path("a.txt"), "new a");
  tx.add(dir.path("b.txt"), "b");
  EXPECT_EQ(dir.read("a.txt"), "old a");  // nothing visible before commit
  EXPECT_FALSE(std::filesystem::exists(dir.path("b.txt")));
  tx.commit();
  EXPECT_EQ(dir.read("a.txt"), "new a");
  EXPECT_EQ(dir.read("b.txt"), "b");
  EXPECT_EQ(dir.entries(), (Names{"a.txt", "b.txt"}));
}

TEST(OutputTransaction, FailingAddLeavesNothing) {
  const TempDir dir;
  {
    OutputTransaction tx;
    tx.add(dir.path("a.txt"), "a");
    expect_input_error([&] { tx.add(dir.path("missing/b.txt"), "b"); }, dir.path("missing/b.txt"),
                       0, "");
  }  // abandoned: its temporaries go
  EXPECT_TRUE(dir.entries().empty());
}

TEST(OutputTransaction, FailingCommitLeavesNothing) {
  const TempDir dir;
  std::filesystem::create_directories(dir.path("c/inner"));  // c cannot be replaced by a file
  OutputTransaction tx;
  tx.add(dir.path("a.txt"), "a");
  tx.add(dir.path("b.txt"), "b");
  tx.add(dir.path("c"), "c");
  expect_input_error([&] { tx.commit(); }, dir.path("c"), 0, "");
  EXPECT_EQ(dir.entries(), Names{"c"});
  EXPECT_TRUE(std::filesystem::is_directory(dir.path("c/inner")));
}

// Files another writer produces (an image encoder, a video writer) join the transaction: the
// writer gets a hidden temporary with the target's extension, which appears only at commit.
TEST(OutputTransaction, StagedFilesKeepTheirExtensionAndAppearAtCommit) {
  const TempDir dir;
  OutputTransaction tx;
  const std::string temp = tx.stage(dir.path("frame_000001.png"));
  EXPECT_EQ(std::filesystem::path(temp).extension(), ".png");
  EXPECT_EQ(std::filesystem::path(temp).parent_path(), std::filesystem::path(dir.path("")).parent_path());
  std::ofstream(temp) << "pixels";
  tx.add_written(dir.path("video.avi"), [](const std::string& t) { std::ofstream(t) << "video"; });
  EXPECT_FALSE(std::filesystem::exists(dir.path("frame_000001.png")));
  tx.commit();
  EXPECT_EQ(dir.read("frame_000001.png"), "pixels");
  EXPECT_EQ(dir.read("video.avi"), "video");
  EXPECT_EQ(dir.entries(), (Names{"frame_000001.png", "video.avi"}));
}

TEST(OutputTransaction, AWriterErrorNamesTheTargetAndAWriterThatWritesNothingFails) {
  const TempDir dir;
  OutputTransaction tx;
  expect_input_error([&] {
    tx.add_written(dir.path("v.avi"), [](const std::string& t) { throw InputError(t, 0, "", "cannot open"); });
  }, dir.path("v.avi"), 0, "");
  expect_input_error([&] { tx.add_written(dir.path("w.avi"), [](const std::string&) {}); }, dir.path("w.avi"), 0, "");
  expect_input_error([&] { (void)tx.stage(dir.path("missing/x.png")); }, dir.path("missing/x.png"), 0, "");
}

// Folders the transaction created go on rollback (deepest first); folders that were there stay.
TEST(OutputTransaction, RollbackRemovesTheFoldersItCreatedOnly) {
  const TempDir dir;
  std::filesystem::create_directories(dir.path("old"));
  {
    OutputTransaction tx;
    tx.create_directories(dir.path("old/new/frames"));
    tx.add_written(dir.path("old/new/frames/f.png"), [](const std::string& t) { std::ofstream(t) << "x"; });
    tx.add(dir.path("old/new/a.txt"), "a");
  }
  EXPECT_EQ(dir.entries(), Names{"old"});
  EXPECT_TRUE(std::filesystem::is_empty(dir.path("old")));
  // Committed, they stay.
  OutputTransaction tx;
  tx.create_directories(dir.path("old/new/frames"));
  tx.add(dir.path("old/new/a.txt"), "a");
  tx.commit();
  EXPECT_TRUE(std::filesystem::is_directory(dir.path("old/new/frames")));
  EXPECT_EQ(dir.read("old/new/a.txt"), "a");
}

TEST(OutputTransaction, AFailingCommitAlsoRemovesTheFoldersItCreated) {
  const TempDir dir;
  std::filesystem::create_directories(dir.path("c/inner"));
  OutputTransaction tx;
  tx.create_directories(dir.path("run/frames"));
  tx.add(dir.path("run/frames/f.txt"), "f");
  tx.add(dir.path("c"), "c");  // cannot replace a non-empty folder
  expect_input_error([&] { tx.commit(); }, dir.path("c"), 0, "");
  EXPECT_EQ(dir.entries(), Names{"c"});
}

TEST(OutputTransaction, OneTargetTwiceIsAnInputError) {
  const TempDir dir;
  OutputTransaction tx;
  tx.add(dir.path("r.json"), "a");
  expect_input_error([&] { tx.add(dir.path("./r.json"), "b"); }, dir.path("./r.json"), 0, "");
  expect_input_error([&] { (void)tx.stage(dir.path("r.json")); }, dir.path("r.json"), 0, "");
}

TEST(OutputPaths, ProblemsAreNamedBeforeAnyWrite) {
  const TempDir dir;
  dir.write("file", "x");
  std::filesystem::create_directories(dir.path("folder"));
  EXPECT_EQ(output_file_problem(dir.path("r.json")), "");
  EXPECT_NE(output_file_problem(dir.path("nodir/r.json")).find("does not exist"), std::string::npos);
  EXPECT_NE(output_file_problem(dir.path("file/r.json")).find("is not a folder"), std::string::npos);
  EXPECT_NE(output_file_problem(dir.path("folder")).find("is a folder"), std::string::npos);
  EXPECT_EQ(output_folder_problem(dir.path("folder")), "");
  EXPECT_EQ(output_folder_problem(dir.path("new")), "");  // created, its parent exists
  EXPECT_NE(output_folder_problem(dir.path("nodir/new")).find("does not exist"), std::string::npos);
  EXPECT_NE(output_folder_problem(dir.path("file")).find("not a folder"), std::string::npos);
  EXPECT_TRUE(dir.entries() == (Names{"file", "folder"}));  // checking wrote nothing
}

}  // namespace
}  // namespace flyloc::io
