// Sprite extraction from vtest.avi and its cache (docs/renderer.md sec. 3).
#include "flyloc/render/sprites.hpp"

#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <string>

#include "flyloc/core/error.hpp"
#include "flyloc/render/renderer.hpp"
#include "support/require_installed.hpp"

namespace flyloc::render {
namespace {

namespace fs = std::filesystem;

struct TempDir {
  fs::path path;
  explicit TempDir(const std::string& tag)
      : path(fs::temp_directory_path() / ("flyloc-sprites-" + tag + "-" + std::to_string(::getpid()))) {
    fs::remove_all(path);
    fs::create_directories(path);
  }
  ~TempDir() {
    std::error_code ec;
    fs::remove_all(path, ec);
  }
};

TEST(Sprites, ExtractsPersonShapedWalkCyclesAndReusesTheCache) {
  FLYLOC_REQUIRE_INSTALLED(kDefaultVtestPath, "opencv-doc");
  TempDir dir("cache");
  SpriteOptions o;
  o.cache_dir = (dir.path / "nested").string();  // created on demand
  const SpriteSet first = load_sprites(o);
  EXPECT_FALSE(first.loaded_from_cache);
  ASSERT_FALSE(first.cache_file.empty());
  EXPECT_TRUE(fs::is_regular_file(first.cache_file));
  EXPECT_EQ(first.cache_file, sprite_cache_file(o));

  ASSERT_GE(first.cycles.size(), 2u);
  for (const WalkCycle& wc : first.cycles) {
    EXPECT_GE(wc.frames.size(), 8u);
    EXPECT_LE(wc.frames.size(), 16u);
    EXPECT_GT(wc.stride_per_frame, 0.0);
    EXPECT_LT(wc.stride_per_frame, 0.5);
    for (const Sprite& sp : wc.frames) {
      ASSERT_EQ(sp.bgr.size(), static_cast<std::size_t>(sp.width) * sp.height * 3);
      ASSERT_EQ(sp.alpha.size(), static_cast<std::size_t>(sp.width) * sp.height);
      const double aspect = static_cast<double>(sp.height - 2 * sp.margin) / (sp.width - 2 * sp.margin);
      EXPECT_GE(aspect, 1.8);
      EXPECT_LE(aspect, 5.0);
      // Opaque body, transparent corners.
      int opaque = 0;
      for (std::uint8_t a : sp.alpha) opaque += a >= 128;
      EXPECT_GT(opaque, sp.width * sp.height / 3);
      EXPECT_EQ(sp.alpha[0], 0);
      EXPECT_EQ(sp.alpha.back(), 0);
    }
  }

  // Second load: from the cache, without the video.
  SpriteOptions no_video = o;
  no_video.vtest_path = (dir.path / "no-such-video.avi").string();
  const SpriteSet second = load_sprites(no_video);
  EXPECT_TRUE(second.loaded_from_cache);
  ASSERT_EQ(second.cycles.size(), first.cycles.size());
  for (std::size_t c = 0; c < first.cycles.size(); ++c) {
    ASSERT_EQ(second.cycles[c].frames.size(), first.cycles[c].frames.size());
    EXPECT_EQ(second.cycles[c].stride_per_frame, first.cycles[c].stride_per_frame);
    EXPECT_EQ(second.cycles[c].faces_right, first.cycles[c].faces_right);
    for (std::size_t f = 0; f < first.cycles[c].frames.size(); ++f) {
      EXPECT_EQ(second.cycles[c].frames[f].bgr, first.cycles[c].frames[f].bgr);
      EXPECT_EQ(second.cycles[c].frames[f].alpha, first.cycles[c].frames[f].alpha);
    }
  }

  // A corrupt cache is ignored (and rebuilt from the video when there is one).
  {
    std::FILE* f = std::fopen(first.cache_file.c_str(), "wb");
    ASSERT_NE(f, nullptr);
    std::fputs("garbage", f);
    std::fclose(f);
  }
  EXPECT_THROW((void)load_sprites(no_video), InputError);
}

TEST(Sprites, MissingVideoWithoutCacheNamesThePathAndTheFix) {
  TempDir dir("missing");
  SpriteOptions o;
  o.cache_dir = dir.path.string();
  o.vtest_path = (dir.path / "vtest.avi").string();
  try {
    (void)load_sprites(o);
    FAIL() << "expected InputError";
  } catch (const InputError& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find(o.vtest_path), std::string::npos) << what;
    EXPECT_NE(what.find("scripts/install-deps.sh"), std::string::npos) << what;
    EXPECT_NE(what.find("opencv-doc"), std::string::npos) << what;
    EXPECT_EQ(e.source(), o.vtest_path);
  }
  RenderOptions ro;
  ro.sprite_cache_dir = o.cache_dir;
  ro.vtest_path = o.vtest_path;
  EXPECT_THROW(Renderer{ro}, InputError);
}

TEST(Sprites, OptionsValidateNamesTheField) {
  SpriteOptions o;
  EXPECT_EQ(o.validate(), "");
  o.max_frames = 4;
  EXPECT_NE(o.validate().find("max_frames"), std::string::npos);
  o = SpriteOptions{};
  o.min_frames = 1;
  EXPECT_NE(o.validate().find("min_frames"), std::string::npos);
}

TEST(Sprites, DefaultCacheDirFollowsTheEnvironment) {
  const char* old = std::getenv("FLYLOC_CACHE_DIR");
  const std::string saved = old ? old : "";
  ::setenv("FLYLOC_CACHE_DIR", "/some/where", 1);
  EXPECT_EQ(default_cache_dir(), "/some/where");
  SpriteOptions o;
  EXPECT_EQ(fs::path(sprite_cache_file(o)).parent_path(), fs::path("/some/where"));
  o.cache_dir = "/else";
  EXPECT_EQ(fs::path(sprite_cache_file(o)).parent_path(), fs::path("/else"));
  if (old) {
    ::setenv("FLYLOC_CACHE_DIR", saved.c_str(), 1);
  } else {
    ::unsetenv("FLYLOC_CACHE_DIR");
  }
}

}  // namespace
}  // namespace flyloc::render
