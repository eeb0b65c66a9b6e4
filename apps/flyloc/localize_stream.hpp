#pragma once
// flyloc localize --stream: estimate lines (flyloc.estimate/1) as the frames arrive
// (docs/cli.md, "localize"). Kept apart from cmd_localize.cpp, which only calls these two.
#include <string>

#include "flyloc/pipeline/localize.hpp"

namespace CLI {
class App;
}

namespace flyloc::cli {

/// The flags --stream cannot take, before any file is read: exit 2 (InputError naming the flag)
/// for --video/--images (`pixels`), --report, --truth, --geojson, --kml, --csv, --at-frame and
/// --frames.
void check_stream_flags(const CLI::App& command, bool pixels);

/// Streams the detections and writes one line per frame per target: to `out` atomically (then
/// each target's last answer as a table on stdout, unless `quiet`), or to stdout line by line,
/// flushed, when `out` is empty. All input is checked before the first line.
void write_stream(const LocalizeInput& input, const LocalizeOptions& options, const std::string& out, bool quiet);

}  // namespace flyloc::cli
