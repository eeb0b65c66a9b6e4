// Pedestrian sprites from vtest.avi (docs/renderer.md sec. 3).
#include "flyloc/render/sprites.hpp"

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <numeric>
#include <optional>
#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>
#include <opencv2/video/background_segm.hpp>
#include <opencv2/videoio.hpp>
#include <system_error>

#include "flyloc/core/check.hpp"
#include "flyloc/core/error.hpp"

namespace flyloc::render {
namespace {

namespace fs = std::filesystem;

constexpr int kWarmupFrames = 40;       // MOG2 learns the background first
constexpr int kMaxVideoFrames = 800;    // vtest.avi has 795
constexpr int kMargin = 2;              // feather border around the hard mask
constexpr int kMinHeightPx = 60;
constexpr int kMaxHeightPx = 320;
constexpr double kMinAspect = 1.8;      // height / width
constexpr double kMaxAspect = 5.0;
constexpr double kMinFill = 0.35;       // blob area / box area
constexpr char kMagic[8] = {'F', 'L', 'Y', 'S', 'P', 'R', '0', '1'};

std::string missing_message() {
  return "cannot read the pedestrian clip vtest.avi needed to build the renderer's sprites; "
         "scripts/install-deps.sh installs it (Debian package opencv-doc), or set "
         "RenderOptions::vtest_path";
}

struct Blob {
  int frame = 0;
  cv::Rect box;        // hard mask's tight box in the video frame
  cv::Point2d centre;  // box centre
  cv::Mat bgr;         // crop of box grown by kMargin
  cv::Mat mask;        // same size, 0/255 (this component only)
};

struct Track {
  std::vector<Blob> blobs;  // consecutive frames
};

bool matches(const Blob& prev, const Blob& next) {
  const double h = prev.box.height;
  const double dist = cv::norm(next.centre - prev.centre);
  return dist < 0.25 * h && std::abs(next.box.height - h) < 0.15 * h &&
         std::abs(next.box.width - prev.box.width) < 0.4 * prev.box.width;
}

// Step period (frames) from the autocorrelation of the blob width, which peaks once per step.
int gait_cycle_frames(const std::vector<Blob>& blobs, int min_frames, int max_frames) {
  const int n = static_cast<int>(blobs.size());
  std::vector<double> w(n);
  for (int i = 0; i < n; ++i) w[i] = static_cast<double>(blobs[i].box.width) / blobs[i].box.height;
  const double mean = std::accumulate(w.begin(), w.end(), 0.0) / n;
  for (double& x : w) x -= mean;
  const double var = std::inner_product(w.begin(), w.end(), w.begin(), 0.0);
  int best_lag = 0;
  double best = 0.2;  // require a visible periodicity
  for (int lag = std::max(3, min_frames / 2); lag <= max_frames / 2 && lag < n - 2; ++lag) {
    double c = 0;
    for (int i = 0; i + lag < n; ++i) c += w[i] * w[i + lag];
    c = c / var * n / (n - lag);
    if (var > 0 && c > best) {
      best = c;
      best_lag = lag;
    }
  }
  const int cycle = best_lag > 0 ? 2 * best_lag : (min_frames + max_frames) / 2;
  return std::clamp(cycle, min_frames, max_frames);
}

struct Candidate {
  WalkCycle cycle;
  double score = 0;
};

// The best window of `len` consecutive blobs of a track: steady height, sideways motion.
std::optional<Candidate> best_window(const Track& track, int len) {
  const int n = static_cast<int>(track.blobs.size());
  std::optional<Candidate> best;
  int best_start = -1;
  double best_score = -1e300, best_stride = 0, best_dx = 0;
  for (int s = 0; s + len <= n; ++s) {
    double hm = 0;
    for (int i = s; i < s + len; ++i) hm += track.blobs[i].box.height;
    hm /= len;
    double hv = 0;
    for (int i = s; i < s + len; ++i) hv += std::pow(track.blobs[i].box.height - hm, 2);
    const double rel_sd = std::sqrt(hv / len) / hm;
    const cv::Point2d d = track.blobs[s + len - 1].centre - track.blobs[s].centre;
    const double side = std::abs(d.x) / hm / (len - 1);  // heights per frame, sideways
    const double score = side - 2.0 * rel_sd + 0.001 * hm;
    if (rel_sd < 0.08 && side > 0.01 && score > best_score) {
      best_score = score;
      best_start = s;
      best_stride = cv::norm(d) / hm / (len - 1);
      best_dx = d.x;
    }
  }
  if (best_start < 0) return best;
  Candidate c;
  c.score = best_score;
  c.cycle.stride_per_frame = best_stride;
  c.cycle.faces_right = best_dx > 0;
  for (int i = best_start; i < best_start + len; ++i) {
    const Blob& b = track.blobs[i];
    Sprite sp;
    sp.width = b.bgr.cols;
    sp.height = b.bgr.rows;
    sp.margin = kMargin;
    cv::Mat bgr = b.bgr.clone();
    sp.bgr.assign(bgr.data, bgr.data + bgr.total() * 3);
    cv::Mat alpha;
    cv::GaussianBlur(b.mask, alpha, cv::Size(3, 3), 0.8);
    sp.alpha.assign(alpha.data, alpha.data + alpha.total());
    c.cycle.frames.push_back(std::move(sp));
  }
  return c;
}

// ---- cache file ----

template <class T>
void put(std::ostream& os, const T& v) {
  os.write(reinterpret_cast<const char*>(&v), sizeof(T));
}
template <class T>
bool get(std::istream& is, T& v) {
  return static_cast<bool>(is.read(reinterpret_cast<char*>(&v), sizeof(T)));
}

std::optional<SpriteSet> read_cache(const std::string& file) {
  std::ifstream is(file, std::ios::binary);
  if (!is) return std::nullopt;
  char magic[8];
  if (!is.read(magic, 8) || !std::equal(magic, magic + 8, kMagic)) return std::nullopt;
  SpriteSet set;
  std::uint32_t n_cycles = 0;
  if (!get(is, n_cycles) || n_cycles < 2 || n_cycles > 64) return std::nullopt;
  for (std::uint32_t c = 0; c < n_cycles; ++c) {
    WalkCycle wc;
    std::uint8_t right = 0;
    std::uint32_t n_frames = 0;
    if (!get(is, wc.stride_per_frame) || !get(is, right) || !get(is, n_frames)) return std::nullopt;
    if (n_frames < 1 || n_frames > 256 || !std::isfinite(wc.stride_per_frame)) return std::nullopt;
    wc.faces_right = right != 0;
    for (std::uint32_t f = 0; f < n_frames; ++f) {
      Sprite sp;
      std::int32_t w = 0, h = 0, m = 0;
      if (!get(is, w) || !get(is, h) || !get(is, m)) return std::nullopt;
      if (w < 1 || h < 1 || w > 4096 || h > 4096 || m < 0 || 2 * m >= std::min(w, h)) {
        return std::nullopt;
      }
      sp.width = w;
      sp.height = h;
      sp.margin = m;
      sp.bgr.resize(static_cast<std::size_t>(w) * h * 3);
      sp.alpha.resize(static_cast<std::size_t>(w) * h);
      if (!is.read(reinterpret_cast<char*>(sp.bgr.data()), static_cast<std::streamsize>(sp.bgr.size())) ||
          !is.read(reinterpret_cast<char*>(sp.alpha.data()),
                   static_cast<std::streamsize>(sp.alpha.size()))) {
        return std::nullopt;
      }
      wc.frames.push_back(std::move(sp));
    }
    set.cycles.push_back(std::move(wc));
  }
  set.loaded_from_cache = true;
  set.cache_file = file;
  return set;
}

bool write_cache(const SpriteSet& set, const std::string& file) {
  std::error_code ec;
  fs::create_directories(fs::path(file).parent_path(), ec);
  const std::string tmp = file + ".tmp" + std::to_string(reinterpret_cast<std::uintptr_t>(&set));
  {
    std::ofstream os(tmp, std::ios::binary | std::ios::trunc);
    if (!os) return false;
    os.write(kMagic, 8);
    put(os, static_cast<std::uint32_t>(set.cycles.size()));
    for (const WalkCycle& wc : set.cycles) {
      put(os, wc.stride_per_frame);
      put(os, static_cast<std::uint8_t>(wc.faces_right ? 1 : 0));
      put(os, static_cast<std::uint32_t>(wc.frames.size()));
      for (const Sprite& sp : wc.frames) {
        put(os, static_cast<std::int32_t>(sp.width));
        put(os, static_cast<std::int32_t>(sp.height));
        put(os, static_cast<std::int32_t>(sp.margin));
        os.write(reinterpret_cast<const char*>(sp.bgr.data()), static_cast<std::streamsize>(sp.bgr.size()));
        os.write(reinterpret_cast<const char*>(sp.alpha.data()),
                 static_cast<std::streamsize>(sp.alpha.size()));
      }
    }
    if (!os.flush()) {
      fs::remove(tmp, ec);
      return false;
    }
  }
  fs::rename(tmp, file, ec);  // atomic: readers never see a half-written cache
  if (ec) {
    fs::remove(tmp, ec);
    return false;
  }
  return true;
}

}  // namespace

std::string SpriteOptions::validate() const {
  if (min_frames < 2) return "min_frames must be at least 2";
  if (max_frames < min_frames) return "max_frames must be at least min_frames";
  if (max_cycles < 2) return "max_cycles must be at least 2";
  return "";
}

std::string default_cache_dir() {
  if (const char* d = std::getenv("FLYLOC_CACHE_DIR"); d && *d) return d;
  if (const char* d = std::getenv("XDG_CACHE_HOME"); d && *d) return (fs::path(d) / "flyloc").string();
  if (const char* d = std::getenv("HOME"); d && *d) return (fs::path(d) / ".cache" / "flyloc").string();
  std::error_code ec;
  return (fs::temp_directory_path(ec) / "flyloc-cache").string();
}

std::string sprite_cache_file(const SpriteOptions& options) {
  const std::string dir = options.cache_dir.empty() ? default_cache_dir() : options.cache_dir;
  return (fs::path(dir) / ("vtest_sprites_v1_" + std::to_string(options.max_cycles) + "_" +
                           std::to_string(options.min_frames) + "_" +
                           std::to_string(options.max_frames) + ".bin"))
      .string();
}

SpriteSet extract_sprites(const SpriteOptions& options) {
  FLYLOC_CHECK(options.validate().empty(), "extract_sprites: invalid SpriteOptions");
  const std::string& path = options.vtest_path;
  std::error_code ec;
  if (!fs::is_regular_file(path, ec)) throw InputError(path, 0, "", "file not found: " + missing_message());
  cv::VideoCapture cap(path);
  if (!cap.isOpened()) throw InputError(path, 0, "", "cannot open the video: " + missing_message());

  auto mog = cv::createBackgroundSubtractorMOG2(500, 16.0, true);
  const cv::Mat open_k = cv::getStructuringElement(cv::MORPH_ELLIPSE, cv::Size(3, 3));
  const cv::Mat close_k = cv::getStructuringElement(cv::MORPH_ELLIPSE, cv::Size(7, 11));

  std::vector<Track> done;
  std::vector<Track> active;
  cv::Mat frame, fg, mask, labels, stats, centroids;
  for (int i = 0; i < kMaxVideoFrames && cap.read(frame); ++i) {
    mog->apply(frame, fg);
    if (i < kWarmupFrames) continue;
    cv::threshold(fg, mask, 200, 255, cv::THRESH_BINARY);  // shadows (127) out
    cv::morphologyEx(mask, mask, cv::MORPH_OPEN, open_k);
    cv::morphologyEx(mask, mask, cv::MORPH_CLOSE, close_k);
    const int n = cv::connectedComponentsWithStats(mask, labels, stats, centroids, 8, CV_32S);
    std::vector<Blob> blobs;
    for (int k = 1; k < n; ++k) {
      const int x = stats.at<int>(k, cv::CC_STAT_LEFT), y = stats.at<int>(k, cv::CC_STAT_TOP);
      const int w = stats.at<int>(k, cv::CC_STAT_WIDTH), h = stats.at<int>(k, cv::CC_STAT_HEIGHT);
      const int area = stats.at<int>(k, cv::CC_STAT_AREA);
      const double aspect = static_cast<double>(h) / w;
      if (h < kMinHeightPx || h > kMaxHeightPx || aspect < kMinAspect || aspect > kMaxAspect) continue;
      if (area < kMinFill * w * h) continue;
      if (x <= kMargin + 1 || y <= kMargin + 1 || x + w >= frame.cols - kMargin - 1 ||
          y + h >= frame.rows - kMargin - 1) {
        continue;
      }
      Blob b;
      b.frame = i;
      b.box = cv::Rect(x, y, w, h);
      b.centre = cv::Point2d(x + w / 2.0, y + h / 2.0);
      const cv::Rect crop(x - kMargin, y - kMargin, w + 2 * kMargin, h + 2 * kMargin);
      b.bgr = frame(crop).clone();
      cv::compare(labels(crop), k, b.mask, cv::CMP_EQ);
      blobs.push_back(std::move(b));
    }
    // Greedy association with the tracks that had a blob in the previous frame.
    std::vector<bool> used(blobs.size(), false);
    std::vector<Track> next_active;
    for (Track& t : active) {
      int best = -1;
      double best_d = 1e300;
      for (std::size_t j = 0; j < blobs.size(); ++j) {
        if (used[j] || !matches(t.blobs.back(), blobs[j])) continue;
        const double d = cv::norm(blobs[j].centre - t.blobs.back().centre);
        if (d < best_d) {
          best_d = d;
          best = static_cast<int>(j);
        }
      }
      if (best >= 0) {
        used[best] = true;
        t.blobs.push_back(std::move(blobs[best]));
        next_active.push_back(std::move(t));
      } else if (static_cast<int>(t.blobs.size()) >= options.min_frames) {
        done.push_back(std::move(t));
      }
    }
    for (std::size_t j = 0; j < blobs.size(); ++j) {
      if (!used[j]) next_active.push_back(Track{{std::move(blobs[j])}});
    }
    active = std::move(next_active);
  }
  for (Track& t : active) {
    if (static_cast<int>(t.blobs.size()) >= options.min_frames) done.push_back(std::move(t));
  }

  std::vector<Candidate> cands;
  for (const Track& t : done) {
    const int len = gait_cycle_frames(t.blobs, options.min_frames, options.max_frames);
    if (static_cast<int>(t.blobs.size()) < len) continue;
    if (auto c = best_window(t, len)) cands.push_back(std::move(*c));
  }
  std::sort(cands.begin(), cands.end(),
            [](const Candidate& a, const Candidate& b) { return a.score > b.score; });
  SpriteSet set;
  for (Candidate& c : cands) {
    if (static_cast<int>(set.cycles.size()) >= options.max_cycles) break;
    set.cycles.push_back(std::move(c.cycle));
  }
  if (set.cycles.size() < 2) {
    throw InputError(path, 0, "",
                     "found " + std::to_string(set.cycles.size()) +
                         " usable walk cycles, need 2: is this OpenCV's vtest.avi?");
  }
  return set;
}

SpriteSet load_sprites(const SpriteOptions& options) {
  FLYLOC_CHECK(options.validate().empty(), "load_sprites: invalid SpriteOptions");
  const std::string file = sprite_cache_file(options);
  if (auto cached = read_cache(file)) return std::move(*cached);
  SpriteSet set = extract_sprites(options);
  set.loaded_from_cache = false;
  set.cache_file = write_cache(set, file) ? file : std::string();
  return set;
}

}  // namespace flyloc::render
