// architecture_no_flags_catches_status: no_flags.cmake must fail on this file (a flag in a status
// message, not an InputError).
Estimate f() {
  // a comment may name --agl-m
  return fail(Status::kInsufficient, "ground needs the camera's height: --agl-m");
}
