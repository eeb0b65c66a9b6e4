#pragma once
// flyloc localize --stream: estimate lines (flyloc.estimate/1) as the frames arrive
// (docs/cli.md, "localize"). Kept apart from cmd_localize.cpp, which only calls these.
#include <string>

#include "flyloc/pipeline/localize.hpp"
#include "flyloc/pipeline/live.hpp"
#include "flyloc/pipeline/run.hpp"

namespace CLI {
class App;
}

namespace flyloc::cli {

/// The flags --stream cannot take, before any file is read: exit 2 (InputError naming the flag)
/// for --report, --truth, --geojson, --kml, --csv, --at-frame, --frames, and --target auto
/// (`longest_track`: the longest track is known only when every frame is tracked).
void check_stream_flags(const CLI::App& command, bool longest_track);

/// Streams the detections and writes one line per frame per target: to `out` atomically (then
/// each target's last answer as a table on stdout, unless `quiet`), or to stdout line by line,
/// flushed, when `out` is empty. All input is checked before the first line.
void write_stream(const LocalizeInput& input, const LocalizeOptions& options, const std::string& out, bool quiet);

/// The same from pixels (config.pixels): each frame of the source detected, tracked and its
/// confirmed tracks re-solved as it is read, through a RunSession (pipeline/session.hpp), the
/// lines to stdout flushed as each frame is done, or to `out` at the end. A live source is read
/// until it ends. `detections_out`, if set, gets the tracks at the end (with `out`, atomically).
/// Input errors stop the stream where they are met (a frame without a pose, an unreadable frame).
void write_stream(const RunConfig& config, const std::string& out, const std::string& detections_out, bool quiet);

/// The same with live poses (localize --mavlink; pipeline/live.hpp): detections or frames pushed
/// as the telemetry reaches their times, each push's lines written as they come.
void write_stream(const RunConfig& config, LivePoseSource& poses, const LiveRunOptions& options,
                  const std::string& out, const std::string& detections_out, bool quiet);

}  // namespace flyloc::cli
