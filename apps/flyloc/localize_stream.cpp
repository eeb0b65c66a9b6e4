#include "localize_stream.hpp"

#include <CLI/CLI.hpp>
#include <cstdio>
#include <map>

#include "common.hpp"
#include "flyloc/core/error.hpp"
#include "flyloc/io/atomic_file.hpp"
#include "flyloc/io/estimate_lines.hpp"
#include "flyloc/pipeline/stream.hpp"

namespace flyloc::cli {

void check_stream_flags(const CLI::App& c, bool pixels) {
  if (pixels) {
    throw InputError("--stream", 0, "", "works with --detections for now; --video and --images are localized "
                                        "as one batch");
  }
  const std::string batch = "is written from the batch result; --stream writes estimate lines (--out)";
  for (const char* flag : {"--report", "--truth", "--geojson", "--kml", "--csv"}) reject_if_given(c, flag, batch);
  reject_if_given(c, "--at-frame", "sets the batch's reference frame; every --stream estimate is at its own frame");
  reject_if_given(c, "--frames", "picks the batch's frames; --stream solves each target on its recent frames");
}

void write_stream(const LocalizeInput& in, const LocalizeOptions& options, const std::string& out, bool quiet) {
  StreamLocalizeOptions so;
  so.localize = options;
  check_valid(so.validate(), {{"at_frame", "--at-frame"}, {"frames", "--frames"}});
  std::map<int, StreamEstimate> last;
  std::string text;
  stream_localize(in, so, [&](const StreamEstimate& e) {
    const std::string line = io::estimate_line_json(e);
    if (out.empty()) {
      std::fputs(line.c_str(), stdout);
      std::fflush(stdout);  // a reader of the pipe gets each frame as it is solved
    } else {
      text += line;
    }
    last.insert_or_assign(e.id, e);
  });
  if (out.empty()) return;
  io::OutputTransaction files;
  files.add(out, text);
  files.commit();
  if (quiet) return;
  LocalizeResult table;
  for (auto& [id, e] : last) {
    TargetResult t{id, e.estimate, std::nullopt, e.observations};
    t.estimate.state.frame = e.frame;
    table.targets.push_back(std::move(t));
  }
  std::fputs(result_table(table).c_str(), stdout);
}

}  // namespace flyloc::cli
