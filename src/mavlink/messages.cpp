// Wire order of each message (docs/mavlink.md, "Wire order"): MAVLink sorts the base fields by the
// size of their element type, largest first, keeping declaration order among equals (an array
// sorts by its element), then appends the extension fields in declaration order. The lists below
// are that order for common.xml (and ardupilotmega.xml for MOUNT_STATUS), checked against node-mavlink by tests/peers/.
#include "flyloc/mavlink/messages.hpp"

#include <algorithm>
#include <bit>
#include <type_traits>

#include "flyloc/core/check.hpp"

namespace flyloc::mavlink {
namespace {

// Visits the fields of a message in wire order; the same list packs and unpacks.
template <class M, class F>
void wire_fields(M& m, F&& f) {
  using T = std::remove_const_t<M>;
  if constexpr (std::is_same_v<T, Heartbeat>) {
    f(m.custom_mode), f(m.type), f(m.autopilot), f(m.base_mode), f(m.system_status),
        f(m.mavlink_version);
  } else if constexpr (std::is_same_v<T, Attitude>) {
    f(m.time_boot_ms), f(m.roll), f(m.pitch), f(m.yaw), f(m.rollspeed), f(m.pitchspeed),
        f(m.yawspeed);
  } else if constexpr (std::is_same_v<T, AttitudeQuaternion>) {
    f(m.time_boot_ms), f(m.q1), f(m.q2), f(m.q3), f(m.q4), f(m.rollspeed), f(m.pitchspeed),
        f(m.yawspeed);
    f(m.repr_offset_q);  // extension
  } else if constexpr (std::is_same_v<T, LocalPositionNed>) {
    f(m.time_boot_ms), f(m.x), f(m.y), f(m.z), f(m.vx), f(m.vy), f(m.vz);
  } else if constexpr (std::is_same_v<T, GlobalPositionInt>) {
    f(m.time_boot_ms), f(m.lat), f(m.lon), f(m.alt), f(m.relative_alt), f(m.vx), f(m.vy), f(m.vz),
        f(m.hdg);
  } else if constexpr (std::is_same_v<T, CommandLong>) {
    f(m.param1), f(m.param2), f(m.param3), f(m.param4), f(m.param5), f(m.param6), f(m.param7),
        f(m.command), f(m.target_system), f(m.target_component), f(m.confirmation);
  } else if constexpr (std::is_same_v<T, CommandAck>) {
    f(m.command), f(m.result);
    f(m.progress), f(m.result_param2), f(m.target_system), f(m.target_component);  // extensions
  } else if constexpr (std::is_same_v<T, SetPositionTargetLocalNed>) {
    f(m.time_boot_ms), f(m.x), f(m.y), f(m.z), f(m.vx), f(m.vy), f(m.vz), f(m.afx), f(m.afy),
        f(m.afz), f(m.yaw), f(m.yaw_rate), f(m.type_mask), f(m.target_system),
        f(m.target_component), f(m.coordinate_frame);
  } else if constexpr (std::is_same_v<T, HomePosition>) {
    f(m.latitude), f(m.longitude), f(m.altitude), f(m.x), f(m.y), f(m.z), f(m.q), f(m.approach_x),
        f(m.approach_y), f(m.approach_z);
    f(m.time_usec);  // extension: the only 8-byte field, yet last, as extensions are not sorted
  } else if constexpr (std::is_same_v<T, CameraTrackingGeoStatus>) {
    f(m.lat), f(m.lon), f(m.alt), f(m.h_acc), f(m.v_acc), f(m.vel_n), f(m.vel_e), f(m.vel_d),
        f(m.vel_acc), f(m.dist), f(m.hdg), f(m.hdg_acc), f(m.tracking_status);
    f(m.camera_device_id);  // extension
  } else if constexpr (std::is_same_v<T, GimbalDeviceAttitudeStatus>) {
    f(m.time_boot_ms), f(m.q), f(m.angular_velocity_x), f(m.angular_velocity_y),
        f(m.angular_velocity_z), f(m.failure_flags), f(m.flags), f(m.target_system),
        f(m.target_component);
    f(m.delta_yaw), f(m.delta_yaw_velocity), f(m.gimbal_device_id);  // extensions
  } else if constexpr (std::is_same_v<T, ExtendedSysState>) {
    f(m.vtol_state), f(m.landed_state);
  } else if constexpr (std::is_same_v<T, MountStatus>) {
    f(m.pointing_a), f(m.pointing_b), f(m.pointing_c), f(m.target_system), f(m.target_component);
    f(m.mount_mode);  // extension
  } else {
    static_assert(!sizeof(T), "no wire order for this message");
  }
}

template <class T>
using Bits = std::conditional_t<sizeof(T) == 1, std::uint8_t,
             std::conditional_t<sizeof(T) == 2, std::uint16_t,
             std::conditional_t<sizeof(T) == 4, std::uint32_t, std::uint64_t>>>;

// Little-endian whatever the host's order.
struct Writer {
  std::span<std::uint8_t> out;
  std::size_t pos = 0;
  template <class T>
  void operator()(const T& value) {
    if constexpr (std::is_array_v<T> || requires { std::tuple_size<T>::value; }) {
      for (const auto& v : value) (*this)(v);
    } else {
      const auto bits = std::bit_cast<Bits<T>>(value);
      for (std::size_t i = 0; i < sizeof(T); ++i) {
        out[pos++] = static_cast<std::uint8_t>((bits >> (8 * i)) & 0xFF);
      }
    }
  }
};

struct Reader {
  std::span<const std::uint8_t> in;
  std::size_t pos = 0;
  template <class T>
  void operator()(T& value) {
    if constexpr (std::is_array_v<T> || requires { std::tuple_size<T>::value; }) {
      for (auto& v : value) (*this)(v);
    } else {
      Bits<T> bits = 0;
      for (std::size_t i = 0; i < sizeof(T); ++i) {
        bits = static_cast<Bits<T>>(bits | (static_cast<Bits<T>>(in[pos++]) << (8 * i)));
      }
      value = std::bit_cast<T>(bits);
    }
  }
};

template <class M>
MessageInfo info_of() {
  return {M::kId, M::kName, M::kCrcExtra, static_cast<std::uint8_t>(M::kBaseLength),
          static_cast<std::uint8_t>(M::kLength)};
}

template <class... M>
std::array<MessageInfo, sizeof...(M)> table_of(std::variant<M...>*) {
  return {info_of<M>()...};
}

template <class M>
std::optional<Message> decode_as(const Frame& frame) {
  return Message(unpack<M>(frame.payload));
}

}  // namespace

template <class M>
std::array<std::uint8_t, M::kLength> pack(const M& message) {
  std::array<std::uint8_t, M::kLength> out{};
  Writer w{out};
  wire_fields(message, w);
  FLYLOC_CHECK(w.pos == M::kLength, "a message's fields fill its declared length");
  return out;
}

template <class M>
M unpack(std::span<const std::uint8_t> payload) {
  std::array<std::uint8_t, M::kLength> padded{};  // zeros stand for truncated and absent fields
  std::copy_n(payload.begin(), std::min(payload.size(), padded.size()), padded.begin());
  M m{};
  Reader r{padded};
  wire_fields(m, r);
  FLYLOC_CHECK(r.pos == M::kLength, "a message's fields fill its declared length");
  return m;
}

const MessageInfo* find_message_info(std::uint32_t msgid) {
  static const auto table = table_of(static_cast<Message*>(nullptr));
  const auto it =
      std::find_if(table.begin(), table.end(), [&](const MessageInfo& i) { return i.id == msgid; });
  return it == table.end() ? nullptr : &*it;
}

std::optional<Message> decode_message(const Frame& frame) {
  switch (frame.msgid) {
    case Heartbeat::kId: return decode_as<Heartbeat>(frame);
    case Attitude::kId: return decode_as<Attitude>(frame);
    case AttitudeQuaternion::kId: return decode_as<AttitudeQuaternion>(frame);
    case LocalPositionNed::kId: return decode_as<LocalPositionNed>(frame);
    case GlobalPositionInt::kId: return decode_as<GlobalPositionInt>(frame);
    case CommandLong::kId: return decode_as<CommandLong>(frame);
    case CommandAck::kId: return decode_as<CommandAck>(frame);
    case SetPositionTargetLocalNed::kId: return decode_as<SetPositionTargetLocalNed>(frame);
    case HomePosition::kId: return decode_as<HomePosition>(frame);
    case CameraTrackingGeoStatus::kId: return decode_as<CameraTrackingGeoStatus>(frame);
    case GimbalDeviceAttitudeStatus::kId: return decode_as<GimbalDeviceAttitudeStatus>(frame);
    case MountStatus::kId: return decode_as<MountStatus>(frame);
    case ExtendedSysState::kId: return decode_as<ExtendedSysState>(frame);
    default: return std::nullopt;
  }
}

// One instantiation per message: the templates' definitions stay here, beside the wire order.
#define FLYLOC_MAVLINK_INSTANTIATE(M)                                            \
  template std::array<std::uint8_t, M::kLength> pack<M>(const M&); \
  template M unpack<M>(std::span<const std::uint8_t>);
FLYLOC_MAVLINK_INSTANTIATE(Heartbeat)
FLYLOC_MAVLINK_INSTANTIATE(Attitude)
FLYLOC_MAVLINK_INSTANTIATE(AttitudeQuaternion)
FLYLOC_MAVLINK_INSTANTIATE(LocalPositionNed)
FLYLOC_MAVLINK_INSTANTIATE(GlobalPositionInt)
FLYLOC_MAVLINK_INSTANTIATE(CommandLong)
FLYLOC_MAVLINK_INSTANTIATE(CommandAck)
FLYLOC_MAVLINK_INSTANTIATE(SetPositionTargetLocalNed)
FLYLOC_MAVLINK_INSTANTIATE(HomePosition)
FLYLOC_MAVLINK_INSTANTIATE(CameraTrackingGeoStatus)
FLYLOC_MAVLINK_INSTANTIATE(GimbalDeviceAttitudeStatus)
FLYLOC_MAVLINK_INSTANTIATE(MountStatus)
FLYLOC_MAVLINK_INSTANTIATE(ExtendedSysState)
#undef FLYLOC_MAVLINK_INSTANTIATE

}  // namespace flyloc::mavlink
