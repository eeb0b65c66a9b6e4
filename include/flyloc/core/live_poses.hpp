#pragma once
/// Camera poses that arrive while a run goes on (a MAVLink link; docs/cli.md, "localize
/// --mavlink"), as plain records: the pipeline's live run (pipeline/live.hpp) polls a
/// LivePoseSource, and flightlog implements one on MAVLink. Samples are stamped on the source's
/// clock; frames must be timed on the same clock.
#include <optional>
#include <string>
#include <vector>

#include "flyloc/core/telemetry_streams.hpp"

namespace flyloc {

/// What arrived in one poll: samples of the two streams, each in increasing time.
struct PoseUpdate {
  std::vector<PositionSample> positions;
  std::vector<AttitudeSample> attitudes;
  [[nodiscard]] bool empty() const { return positions.empty() && attitudes.empty(); }
};

class LivePoseSource {
 public:
  virtual ~LivePoseSource() = default;
  /// The samples that arrive within `timeout_s` (0: only what is there); returns early when
  /// some arrived. Throws InputError for a source that fails (a socket error).
  virtual PoseUpdate poll(double timeout_s) = 0;
  /// The clock the samples are stamped on, now, s.
  [[nodiscard]] virtual double now() const = 0;
  /// The world origin of the positions, once the first one arrived (geodetic sources).
  [[nodiscard]] virtual std::optional<Geodetic> origin() const = 0;
  /// Names the source in messages and the record ("udp://:14540").
  [[nodiscard]] virtual std::string name() const = 0;
};

}  // namespace flyloc
