// One glob(3) for every --images, and frames ordered by the number in their names (issue #9).
#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>

#include "flyloc/core/error.hpp"
#include "flyloc/io/frames.hpp"

namespace flyloc::io {
namespace {

namespace fs = std::filesystem;

fs::path dir_with(const std::string& name, const std::vector<std::string>& files) {
  const fs::path d = fs::temp_directory_path() / ("flyloc-seq-" + name + "-" + std::to_string(::getpid()));
  fs::remove_all(d);
  fs::create_directories(d);
  for (const auto& f : files) std::ofstream(d / f) << "x";
  return d;
}

std::vector<std::string> names(const std::vector<NumberedFile>& files) {
  std::vector<std::string> out;
  for (const auto& f : files) out.push_back(fs::path(f.path).filename().string() + "=" + std::to_string(f.frame));
  return out;
}

TEST(GlobFiles, TakesPosixPatternsAndSkipsDirectories) {
  const fs::path d = dir_with("glob", {"left01.jpg", "left02.jpg", "left10.jpg", "left.jpg", "leftA1.jpg"});
  fs::create_directories(d / "left99.jpg");  // a directory is no image
  const auto base = [&](const std::vector<std::string>& v) {
    std::vector<std::string> out;
    for (const auto& p : v) out.push_back(fs::path(p).filename().string());
    return out;
  };
  EXPECT_EQ(base(glob_files((d / "left[0-9][0-9].jpg").string(), "--images")),
            (std::vector<std::string>{"left01.jpg", "left02.jpg", "left10.jpg"}));
  EXPECT_EQ(base(glob_files((d / "left?1.jpg").string(), "--images")),
            (std::vector<std::string>{"left01.jpg", "leftA1.jpg"}));
  EXPECT_EQ(base(glob_files((d / "left[!0-9]*.jpg").string(), "--images")),
            (std::vector<std::string>{"leftA1.jpg"}));  // one non-digit, then anything
  EXPECT_EQ(base(glob_files((d / "left.jpg").string(), "--images")), (std::vector<std::string>{"left.jpg"}));
  try {
    (void)glob_files((d / "right*.jpg").string(), "--images");
    FAIL() << "expected InputError";
  } catch (const InputError& e) {
    EXPECT_EQ(e.source(), "--images");
    EXPECT_NE(std::string(e.what()).find("no file matches"), std::string::npos) << e.what();
  }
  fs::remove_all(d);
}

TEST(ImageSequence, OrdersByTheLastNumberNotByText) {
  std::vector<std::string> files;
  for (int i = 1; i <= 12; ++i) files.push_back("f_" + std::to_string(i) + ".png");
  const fs::path d = dir_with("order", files);
  const auto seq = image_sequence((d / "f_*.png").string(), "--images");
  ASSERT_EQ(seq.size(), 12u);
  for (int i = 0; i < 12; ++i) {
    EXPECT_EQ(seq[static_cast<std::size_t>(i)].frame, i + 1);
    EXPECT_EQ(fs::path(seq[static_cast<std::size_t>(i)].path).filename(), "f_" + std::to_string(i + 1) + ".png");
  }
  fs::remove_all(d);
}

TEST(ImageSequence, TheLastRunOfDigitsCountsAndLeadingZerosDoNot) {
  const fs::path d = dir_with("digits", {"cam2_frame_000010.png", "cam2_frame_000009.png", "cam2_frame_0.png"});
  EXPECT_EQ(names(image_sequence((d / "*.png").string(), "--images")),
            (std::vector<std::string>{"cam2_frame_0.png=0", "cam2_frame_000009.png=9", "cam2_frame_000010.png=10"}));
  fs::remove_all(d);
}

TEST(ImageSequence, NamesWithoutNumbersAreNumberedInNameOrder) {
  const fs::path d = dir_with("plain", {"b.png", "a.png", "c.png"});
  EXPECT_EQ(names(image_sequence((d / "*.png").string(), "--images", 5)),
            (std::vector<std::string>{"a.png=5", "b.png=6", "c.png=7"}));
  fs::remove_all(d);
}

TEST(ImageSequence, DuplicateMixedAndHugeNumbersAreInputErrorsNamingTheFiles) {
  const auto what = [](const fs::path& pattern) -> std::string {
    try {
      (void)image_sequence(pattern.string(), "--images");
    } catch (const InputError& e) {
      return e.what();
    }
    return "no error";
  };
  const fs::path dup = dir_with("dup", {"f_3.png", "f_003.png", "f_4.png"});
  const std::string d = what(dup / "*.png");
  EXPECT_NE(d.find("f_3.png"), std::string::npos) << d;
  EXPECT_NE(d.find("f_003.png"), std::string::npos) << d;
  EXPECT_NE(d.find("frame number 3"), std::string::npos) << d;
  const fs::path mixed = dir_with("mixed", {"f_1.png", "last.png"});
  const std::string m = what(mixed / "*.png");
  EXPECT_NE(m.find("last.png"), std::string::npos) << m;
  EXPECT_NE(m.find("f_1.png"), std::string::npos) << m;
  const fs::path huge = dir_with("huge", {"t_1702345678901.png"});
  const std::string h = what(huge / "*.png");
  EXPECT_NE(h.find("t_1702345678901.png"), std::string::npos) << h;
  EXPECT_NE(h.find("too large"), std::string::npos) << h;
  for (const auto& p : {dup, mixed, huge}) fs::remove_all(p);
}

}  // namespace
}  // namespace flyloc::io
