#pragma once
/// Pedestrian sprites cut from real footage (OpenCV's vtest.avi) by background subtraction, for
/// the renderer. Extracted on first use and cached in one binary file; no third-party pixels live
/// in the repository. Model and cache: docs/renderer.md sec. 3.
#include <cstdint>
#include <string>
#include <vector>

namespace flyloc::render {

/// Where Debian's opencv-doc package puts the clip (scripts/install-deps.sh installs it).
inline constexpr const char* kDefaultVtestPath = "/usr/share/doc/opencv-doc/examples/data/vtest.avi";

/// One cut-out person: BGR pixels and a feathered alpha mask (0 = transparent, 255 = opaque),
/// cropped to the tight box of the hard mask plus `margin` pixels on every side. Row-major, no
/// padding; the foot point is the middle of the hard box's bottom edge, the head of its top edge.
struct Sprite {
  int width = 0;
  int height = 0;
  std::vector<std::uint8_t> bgr;    ///< width * height * 3
  std::vector<std::uint8_t> alpha;  ///< width * height
  int margin = 0;  ///< transparent border kept around the hard mask's tight box (for the feather)
};

/// Consecutive sprites of one person walking: about one gait cycle, so that it loops.
struct WalkCycle {
  std::vector<Sprite> frames;
  /// Distance walked per sprite frame in units of the person's height (the renderer advances
  /// the frame by distance walked: step = stride_per_frame * height_m metres).
  double stride_per_frame = 0.08;
  bool faces_right = true;  ///< the person walked toward image-right in the source clip
};

struct SpriteSet {
  std::vector<WalkCycle> cycles;
  bool loaded_from_cache = false;  ///< false: extracted from the video during this call
  std::string cache_file;          ///< the file read or written (empty: cache not written)
};

struct SpriteOptions {
  std::string vtest_path = kDefaultVtestPath;
  std::string cache_dir;  ///< empty: default_cache_dir()
  int max_cycles = 4;     ///< keep at most this many walk cycles (best first)
  int min_frames = 8;     ///< a cycle has at least this many frames
  int max_frames = 16;    ///< and at most this many

  [[nodiscard]] std::string validate() const;  ///< empty when valid; else names the field
};

/// $FLYLOC_CACHE_DIR, else $XDG_CACHE_HOME/flyloc, else $HOME/.cache/flyloc, else
/// <temp dir>/flyloc-cache.
[[nodiscard]] std::string default_cache_dir();

/// The cache file used for `options` (inside cache_dir, or default_cache_dir()).
[[nodiscard]] std::string sprite_cache_file(const SpriteOptions& options);

/// Reads the cache if it exists and is valid; otherwise extracts from the video and writes the
/// cache (creating the folder; a cache that cannot be written is not an error: cache_file is
/// then empty). Throws flyloc::InputError naming the video when it must be read and is missing
/// or unreadable, or when it yields fewer than 2 walk cycles. Requires options.validate() empty.
[[nodiscard]] SpriteSet load_sprites(const SpriteOptions& options);

/// Extraction only (no cache): MOG2 background subtraction, morphological cleanup, connected
/// components, person-shaped blobs tracked over consecutive frames, one gait cycle per track.
/// Throws like load_sprites.
[[nodiscard]] SpriteSet extract_sprites(const SpriteOptions& options);

}  // namespace flyloc::render
