#include "flyloc/io/csv.hpp"

#include <gtest/gtest.h>

#include "io_test_util.hpp"

namespace flyloc::io {
namespace {

using flyloc::testing::expect_input_error;
using flyloc::testing::TempDir;

TEST(Csv, SplitsTrimsAndKeepsLineNumbers) {
  const TempDir dir;
  const auto path = dir.write("a.csv",
                              "\xEF\xBB\xBF"
                              "a, b ,c\r\n1,2.5, -3e2\r\n 4 ,5,6\n\n  \n");
  const CsvFile csv = CsvFile::with_header(path);
  EXPECT_EQ(csv.columns(), (std::vector<std::string>{"a", "b", "c"}));
  EXPECT_EQ(csv.header_line(), 1);
  ASSERT_EQ(csv.rows().size(), 2U);
  EXPECT_EQ(csv.rows()[1].line, 3);
  EXPECT_EQ(csv.find("c"), 2U);
  EXPECT_FALSE(csv.find("d"));
  EXPECT_EQ(csv.number(csv.rows()[0], 2), -300.0);
  EXPECT_EQ(csv.integer(csv.rows()[1], 0), 4);
}

TEST(Csv, ParsesNumbersExactly) {
  const TempDir dir;
  const auto path = dir.write("n.csv", "v\n0.1\n1e-320\n-0\n7.0\n");
  const CsvFile csv = CsvFile::with_header(path);
  EXPECT_EQ(csv.number(csv.rows()[0], 0), 0.1);
  EXPECT_EQ(csv.number(csv.rows()[1], 0), 1e-320);  // subnormal: still a finite number
  EXPECT_EQ(csv.integer(csv.rows()[3], 0), 7);      // integral decimals are integers
}

TEST(Csv, NumberErrorsNameLineAndColumn) {
  const TempDir dir;
  const auto path = dir.write("bad.csv", "x,y\n1,abc\n1,nan\n1,inf\n1,\n1,2.5\n1,1e999\n1,3x\n");
  const CsvFile csv = CsvFile::with_header(path);
  const auto& r = csv.rows();
  EXPECT_NE(expect_input_error([&] { (void)csv.number(r[0], 1); }, path, 2, "y")
                .find("not a number: 'abc'"),
            std::string::npos);
  EXPECT_NE(
      expect_input_error([&] { (void)csv.number(r[1], 1); }, path, 3, "y").find("must be finite"),
      std::string::npos);
  expect_input_error([&] { (void)csv.number(r[2], 1); }, path, 4, "y");
  expect_input_error([&] { (void)csv.number(r[3], 1); }, path, 5, "y");
  EXPECT_NE(expect_input_error([&] { (void)csv.integer(r[4], 1); }, path, 6, "y")
                .find("must be an integer: '2.5'"),
            std::string::npos);
  expect_input_error([&] { (void)csv.number(r[5], 1); }, path, 7, "y");
  expect_input_error([&] { (void)csv.integer(r[6], 1); }, path, 8, "y");
}

TEST(Csv, FileLevelErrors) {
  const TempDir dir;
  expect_input_error([&] { (void)CsvFile::with_header(dir.path("missing.csv")); },
                     dir.path("missing.csv"), 0, "");
  expect_input_error([&] { (void)CsvFile::with_header(dir.path("")); }, dir.path(""), 0, "");
  const auto empty = dir.write("empty.csv", "\n \n");
  EXPECT_NE(expect_input_error([&] { (void)CsvFile::with_header(empty); }, empty, 0, "")
                .find("empty file"),
            std::string::npos);
  const auto header_only = dir.write("h.csv", "a,b\n");
  expect_input_error([&] { (void)CsvFile::with_header(header_only); }, header_only, 0, "");
  const auto no_header = dir.write("nh.csv", "1,2\n3,4\n");
  EXPECT_NE(expect_input_error([&] { (void)CsvFile::with_header(no_header); }, no_header, 1, "")
                .find("no header"),
            std::string::npos);
  const auto twice = dir.write("t.csv", "a,a\n1,2\n");
  expect_input_error([&] { (void)CsvFile::with_header(twice); }, twice, 1, "a");
  const auto short_row = dir.write("s.csv", "a,b\n1,2\n3\n");
  EXPECT_NE(expect_input_error([&] { (void)CsvFile::with_header(short_row); }, short_row, 3, "")
                .find("expected 2 fields"),
            std::string::npos);
  const auto inner_blank = dir.write("b.csv", "a\n1\n\n2\n");
  expect_input_error([&] { (void)CsvFile::with_header(inner_blank); }, inner_blank, 3, "");
}

TEST(Csv, HeaderlessNamesColumnsForMessages) {
  const TempDir dir;
  const auto path = dir.write("d.txt", "1,2,3\n");
  const CsvFile csv = CsvFile::without_header(path, {"a", "b"});
  EXPECT_EQ(csv.header_line(), 0);
  ASSERT_EQ(csv.rows().size(), 1U);
  EXPECT_EQ(csv.column_name(1), "b");
  EXPECT_EQ(csv.column_name(2), "column 3");
  expect_input_error([&] { csv.require_fields(csv.rows()[0], 4, 5); }, path, 1, "");
  expect_input_error([&] { (void)csv.require("c"); }, path, 0, "c");
}

}  // namespace
}  // namespace flyloc::io
