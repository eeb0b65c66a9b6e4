#pragma once
/// The HTML report (docs/report.md): one self-contained file, inline SVG and CSS, frames as small
/// embedded JPEG thumbnails, no network and no framework; a few lines of plain JavaScript link a
/// hovered frame to its camera mark and ray on the map. Deterministic for its input (no time
/// stamps; the version of flyloc is in a <meta name='generator'>).
#include <functional>
#include <optional>
#include <span>
#include <string>
#include <utility>
#include <vector>

#include "flyloc/core/image.hpp"
#include "flyloc/core/records.hpp"
#include "flyloc/geometry/camera.hpp"
#include "flyloc/pipeline/frames.hpp"
#include "flyloc/pipeline/localize.hpp"

namespace flyloc::eval {
struct PaperEvalResult;
struct CaseEvalResult;
}

namespace flyloc::report {

/// A downscaled frame, JPEG-encoded, for the frame strip.
struct Thumbnail {
  int frame = 0;
  double time_s = 0;
  int width = 0, height = 0;  ///< thumbnail size, px
  double scale = 1;           ///< thumbnail pixels per image pixel
  std::string jpeg{};           ///< the encoded bytes
};

struct ThumbnailOptions {
  int width_px = 384;  ///< a 1280x720 frame becomes 384x216 (about 20 kB at quality 70)
  int quality = 70;    ///< JPEG quality, 1..100
  int max_frames = 120;  ///< more frames: every k-th (plus every frame in `keep`), so a long video stays small

  [[nodiscard]] std::string validate() const;  ///< empty when valid, else names the field
};

/// The frame downscaled (area averaging) to options.width_px wide and JPEG-encoded.
[[nodiscard]] Thumbnail make_thumbnail(int frame, double time_s, const ImageBGR& image,
                                       const ThumbnailOptions& options = {});

/// Thumbnails of the frames of a source, one frame in memory at a time. `keep`: frames that are
/// always included (those the estimates used) when max_frames thins the source out.
/// progress(done, total or 0) after each frame, if set. Throws InputError as the source does.
[[nodiscard]] std::vector<Thumbnail> thumbnails_from(FrameSource& source, const ThumbnailOptions& options = {},
                                                     std::span<const int> keep = {},
                                                     const std::function<void(int, int)>& progress = {});

/// Everything a localization report shows. Only result and telemetry are required; each
/// optional part adds its layer (camera: rays and residuals; truth: errors; thumbnails: frames).
struct LocalizationReportInput {
  const LocalizeResult& result;
  const Telemetry& telemetry;
  const CameraModel* camera = nullptr;
  std::span<const Detection> detections{};      ///< tracks: ids are the result's target ids
  std::span<const Detection> raw_detections{};  ///< detector output; those in no track are shown as rejected
  std::span<const Detection> true_boxes{};      ///< renderer's true boxes, drawn dotted
  std::span<const TruthRow> truth{};
  std::span<const TargetResult> alternatives{};  ///< other methods' estimates of the same ids
  std::span<const Thumbnail> thumbnails{};
  /// Detection noise the estimate assumed, px (residual plots' band). Absent: the result's own
  /// assumptions.pixel_sigma_px, or 3 px for a result written before they were recorded.
  std::optional<double> pixel_sigma{};
  std::string title = "flyloc localization report";
  std::string subtitle{};  ///< one line under the title, e.g. what was run
  std::vector<std::pair<std::string, std::string>> inputs{};  ///< (what, file) listed in the header

  /// Empty when valid, else names the field (pixel_sigma must be positive and finite).
  [[nodiscard]] std::string validate() const;
  /// The pixel noise the report draws with (see pixel_sigma).
  [[nodiscard]] double pixel_sigma_px() const;
};

/// The report as HTML text. Throws InputError (the validate() sentence) for invalid input.
[[nodiscard]] std::string localization_report_html(const LocalizationReportInput& input);

/// Where `write_localization_report` finds what is not in memory; empty strings: absent.
struct ReportSources {
  std::string video{};   ///< a video file (frames 1, 2, ...)
  std::string images{};  ///< an image glob (frame number from the file name)
  double fps = 5.0;      ///< for images
  std::string truth{};   ///< truth.csv
  ThumbnailOptions thumbnails{};

  [[nodiscard]] std::string validate() const;  ///< empty when valid, else names the field
};

/// The report with the frames (thumbnails) and truth named in `sources` added to `input`.
/// Throws InputError naming the file on unreadable input, or the validate() sentence of `input`
/// or `sources`.
[[nodiscard]] std::string localization_report_html(const LocalizationReportInput& input,
                                                   const ReportSources& sources,
                                                   const std::function<void(int, int)>& progress = {});

/// Reads the frames (thumbnails) and truth named in `sources`, adds them to `input` and writes
/// the report to `path` atomically. Throws InputError naming the file on unreadable input or a
/// failed write (nothing is written then).
void write_localization_report(const std::string& path, const LocalizationReportInput& input,
                               const ReportSources& sources = {},
                               const std::function<void(int, int)>& progress = {});

/// `flyloc eval paper` as a report: the method-comparison tables, error against direction and
/// against depth (log scale) with the CRLB and the paper's published figures.
[[nodiscard]] std::string eval_report_html(const eval::PaperEvalResult& result,
                                           const std::string& title = "flyloc eval paper");

/// `flyloc eval cases` as a report: relative range error against true range (per pool; filled
/// markers where the 95 % ellipsoid covers the truth), the status and the 95 % coverage per group
/// as bars, then the group table, every case, and the cases that could not be read.
[[nodiscard]] std::string case_eval_report_html(const eval::CaseEvalResult& result,
                                                const std::string& title = "flyloc eval cases");

/// Base64 (RFC 4648, with padding), for data: URIs.
[[nodiscard]] std::string base64(std::string_view bytes);

}  // namespace flyloc::report
