#include "flyloc/io/atomic_file.hpp"

#include <gtest/gtest.h>

#include <filesystem>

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

}  // namespace
}  // namespace flyloc::io
