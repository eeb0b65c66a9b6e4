#include "localize_stream.hpp"

#include <CLI/CLI.hpp>
#include <cstdio>
#include <map>
#include <utility>

#include "common.hpp"
#include "flyloc/core/error.hpp"
#include "flyloc/io/atomic_file.hpp"
#include "flyloc/io/detections.hpp"
#include "flyloc/io/estimate_lines.hpp"
#include "flyloc/pipeline/session.hpp"
#include "flyloc/pipeline/stream.hpp"

namespace flyloc::cli {
namespace {

// The lines as they come: to stdout, each flushed (a reader of the pipe gets each frame as it is
// solved), or kept for `out`; and each target's last answer for the table.
class Lines {
 public:
  Lines(std::string out, bool quiet) : out_(std::move(out)), quiet_(quiet) {}

  void add(const StreamEstimate& e) {
    const std::string line = io::estimate_line_json(e);
    if (out_.empty()) {
      std::fputs(line.c_str(), stdout);
      std::fflush(stdout);
    } else {
      text_ += line;
    }
    last_.insert_or_assign(e.id, e);
  }
  [[nodiscard]] bool any() const { return !last_.empty(); }

  /// Writes `out` with `more` (all or none), then the table unless quiet or on stdout.
  void finish(io::OutputTransaction& more) {
    if (!out_.empty()) more.add(out_, text_);
    more.commit();
    if (out_.empty() || quiet_) return;
    LocalizeResult table;
    for (auto& [id, e] : last_) {
      TargetResult t{id, e.estimate, std::nullopt, e.observations};
      t.estimate.state.frame = e.frame;
      table.targets.push_back(std::move(t));
    }
    std::fputs(result_table(table).c_str(), stdout);
  }

 private:
  std::string out_;
  bool quiet_;
  std::string text_;
  std::map<int, StreamEstimate> last_;
};

}  // namespace

void check_stream_flags(const CLI::App& c, bool longest_track) {
  const std::string batch = "is written from the batch result; --stream writes estimate lines (--out)";
  for (const char* flag : {"--report", "--truth", "--geojson", "--kml", "--csv"}) reject_if_given(c, flag, batch);
  reject_if_given(c, "--at-frame", "sets the batch's reference frame; every --stream estimate is at its own frame");
  reject_if_given(c, "--frames", "picks the batch's frames; --stream solves each target on its recent frames");
  if (longest_track) {
    throw InputError("--target", 0, "", "auto picks the longest track once every frame is tracked; --stream "
                                        "answers as the frames come: give all or one id");
  }
}

void write_stream(const LocalizeInput& in, const LocalizeOptions& options, const std::string& out, bool quiet) {
  StreamLocalizeOptions so;
  so.localize = options;
  check_valid(so.validate(), {{"at_frame", "--at-frame"}, {"frames", "--frames"}});
  Lines lines(out, quiet);
  stream_localize(in, so, [&](const StreamEstimate& e) { lines.add(e); });
  io::OutputTransaction files;
  lines.finish(files);
}

void write_stream(const RunConfig& config, const std::string& out, const std::string& detections_out, bool quiet) {
  RunSession session(config);
  Lines lines(out, quiet);
  const auto add = [&](const std::vector<StreamEstimate>& answers) {
    for (const StreamEstimate& e : answers) lines.add(e);
  };
  add(session.close_poses());  // the telemetry file holds every pose
  FrameSource& frames = *config.pixels->frames;
  while (auto f = frames.next()) add(session.push_frame(*f));
  io::OutputTransaction files;
  if (!detections_out.empty()) files.add(detections_out, io::detections_to_csv(session.finish().tracks));
  if (!lines.any() && !quiet) {
    std::fprintf(stderr, "flyloc: no target was tracked in %d frames\n", session.frames_posed());
  }
  lines.finish(files);
}

void write_stream(const RunConfig& config, LivePoseSource& poses, const LiveRunOptions& options,
                  const std::string& out, const std::string& detections_out, bool quiet) {
  Lines lines(out, quiet);
  LiveSummary summary;
  const RunRecord record = run_live(
      config, poses, options,
      [&](const std::vector<StreamEstimate>& answers) {
        for (const StreamEstimate& e : answers) lines.add(e);
      },
      &summary);
  io::OutputTransaction files;
  if (!detections_out.empty()) files.add(detections_out, io::detections_to_csv(record.tracks));
  if (!quiet) {
    std::fprintf(stderr, "flyloc: %s: %d positions, %d attitudes; %d frames%s\n", poses.name().c_str(),
                 summary.positions, summary.attitudes, summary.frames_pushed,
                 summary.telemetry_stopped ? ", then the telemetry stopped" : "");
  }
  lines.finish(files);
}

}  // namespace flyloc::cli
