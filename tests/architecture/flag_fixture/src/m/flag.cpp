// architecture_no_flags_catches: no_flags.cmake must fail on this file (a flag in a message).
void f(int frame) {
  if (frame < 0) throw InputError("", 0, "at_frame", "a frame");  // fine: a field
  if (frame > 9)
    throw InputError("", 0, "",
                     fmt::format("frame {} has no row [use --at-frame]", frame));
}
